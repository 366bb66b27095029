//! Neighbour search: a uniform cell grid feeding a Verlet list with a skin (O(N) per build),
//! rebuilt only when the largest displacement since the last build exceeds half the skin.
//! Periodic in x and y when the box says so; correct for polydisperse sizes (the cell edge is at
//! least the largest interaction range 2 r_max + skin).
//!
//! The list is a half list in CSR form: for each particle i its candidates j > i in increasing
//! order, and the reverse list of the candidates j < i, also increasing. Summing each particle's
//! pair forces in that order (all partners by increasing index) makes the result independent of
//! the thread count and of when the list was last rebuilt.

use glam::DVec3;
use rayon::prelude::*;

/// The simulation box: periodic in x and y over [lo, hi) if `periodic_xy`; z is open.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SimBox {
    pub lo: DVec3,
    pub hi: DVec3,
    pub periodic_xy: bool,
}

impl SimBox {
    /// The minimum-image separation b − a. Positions are kept wrapped into the box, so one
    /// conditional shift per periodic axis suffices (no division, no rounding call).
    #[inline(always)]
    pub fn delta(&self, a: DVec3, b: DVec3) -> DVec3 {
        let mut d = b - a;
        if self.periodic_xy {
            let l = self.hi - self.lo;
            let (hx, hy) = (0.5 * l.x, 0.5 * l.y);
            d.x -= if d.x > hx {
                l.x
            } else if d.x < -hx {
                -l.x
            } else {
                0.0
            };
            d.y -= if d.y > hy {
                l.y
            } else if d.y < -hy {
                -l.y
            } else {
                0.0
            };
        }
        d
    }

    /// Wraps a position into the periodic box (positions move less than a box length per step).
    #[inline(always)]
    pub fn wrap(&self, p: DVec3) -> DVec3 {
        if !self.periodic_xy {
            return p;
        }
        let l = self.hi - self.lo;
        let mut q = p;
        if q.x >= self.hi.x || q.x < self.lo.x {
            q.x = self.lo.x + (p.x - self.lo.x).rem_euclid(l.x);
        }
        if q.y >= self.hi.y || q.y < self.lo.y {
            q.y = self.lo.y + (p.y - self.lo.y).rem_euclid(l.y);
        }
        q
    }
}

/// A Verlet list.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    /// CSR offsets into `partner` for each particle's j > i candidates.
    pub offsets: Vec<u32>,
    pub partner: Vec<u32>,
    /// For each particle, the indices into `partner` (pair ids) of pairs (j, i) with j < i, by
    /// increasing j.
    pub rev_offsets: Vec<u32>,
    pub rev_pair: Vec<u32>,
    /// The first particle of each pair (the owner i of `partner[k]`).
    pub owner: Vec<u32>,
    /// Positions at the last build.
    pub(crate) built_at: Vec<DVec3>,
    pub skin: f64,
    pub builds: usize,
}

impl NeighbourList {
    /// Number of candidate pairs.
    pub fn pairs(&self) -> usize {
        self.partner.len()
    }

    /// True when some particle moved more than half the skin since the last build.
    pub fn needs_rebuild(&self, bx: &SimBox, position: &[DVec3]) -> bool {
        if self.built_at.len() != position.len() {
            return true;
        }
        let lim = 0.25 * self.skin * self.skin;
        position
            .par_iter()
            .zip(&self.built_at)
            .any(|(p, q)| bx.delta(*q, *p).length_squared() > lim)
    }

    /// Builds the list with cells of edge ≥ 2 r_max + skin.
    pub fn build(bx: &SimBox, position: &[DVec3], radius: &[f64], skin: f64) -> Self {
        let n = position.len();
        let r_max = radius.iter().cloned().fold(0.0_f64, f64::max);
        let range = 2.0 * r_max + skin;
        // Cell grid over the particles' extent (the box in x, y when periodic).
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for p in position {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        if bx.periodic_xy {
            lo.x = bx.lo.x;
            lo.y = bx.lo.y;
            hi.x = bx.hi.x;
            hi.y = bx.hi.y;
        }
        let ext = (hi - lo).max(DVec3::splat(range));
        let mut dims = [0usize; 3];
        for a in 0..3 {
            dims[a] = ((ext[a] / range).floor() as usize).clamp(1, 1 << 10);
        }
        // With periodic axes, fewer than 3 cells would make a cell its own neighbour twice.
        let periodic = [bx.periodic_xy, bx.periodic_xy, false];
        for a in 0..2 {
            if periodic[a] && dims[a] < 3 {
                dims[a] = 1;
            }
        }
        let cell_size = DVec3::new(
            ext.x / dims[0] as f64,
            ext.y / dims[1] as f64,
            ext.z / dims[2] as f64,
        );
        let cell_of = |p: DVec3| -> [usize; 3] {
            let w = bx.wrap(p);
            let mut c = [0usize; 3];
            for a in 0..3 {
                c[a] = (((w[a] - lo[a]) / cell_size[a]).floor().max(0.0) as usize).min(dims[a] - 1);
            }
            c
        };
        let ncell = dims[0] * dims[1] * dims[2];
        let lin = |c: [usize; 3]| (c[2] * dims[1] + c[1]) * dims[0] + c[0];
        // Counting sort of particles into cells (particle order within a cell is increasing).
        let cells: Vec<[usize; 3]> = position.iter().map(|p| cell_of(*p)).collect();
        let mut start = vec![0u32; ncell + 1];
        for c in &cells {
            start[lin(*c) + 1] += 1;
        }
        for k in 0..ncell {
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        let mut members = vec![0u32; n];
        for (i, c) in cells.iter().enumerate() {
            let l = lin(*c);
            members[fill[l] as usize] = i as u32;
            fill[l] += 1;
        }
        let lists: Vec<Vec<u32>> = (0..n)
            .into_par_iter()
            .map(|i| {
                let c = cells[i];
                let mut out = Vec::new();
                let mut seen = [usize::MAX; 27];
                let mut ns = 0;
                for dz in -1i64..=1 {
                    for dy in -1i64..=1 {
                        for dx in -1i64..=1 {
                            let mut cc = [0usize; 3];
                            let mut ok = true;
                            for (a, d) in [dx, dy, dz].into_iter().enumerate() {
                                let v = c[a] as i64 + d;
                                if v < 0 || v >= dims[a] as i64 {
                                    if periodic[a] {
                                        cc[a] = v.rem_euclid(dims[a] as i64) as usize;
                                    } else {
                                        ok = false;
                                    }
                                } else {
                                    cc[a] = v as usize;
                                }
                            }
                            if !ok {
                                continue;
                            }
                            let l = lin(cc);
                            if seen[..ns].contains(&l) {
                                continue;
                            }
                            seen[ns] = l;
                            ns += 1;
                            for &j in &members[start[l] as usize..start[l + 1] as usize] {
                                let j = j as usize;
                                if j <= i {
                                    continue;
                                }
                                let cut = radius[i] + radius[j] + skin;
                                if bx.delta(position[i], position[j]).length_squared() < cut * cut {
                                    out.push(j as u32);
                                }
                            }
                        }
                    }
                }
                out.sort_unstable();
                out
            })
            .collect();
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0u32);
        let mut partner = Vec::new();
        for l in &lists {
            partner.extend_from_slice(l);
            offsets.push(partner.len() as u32);
        }
        // Reverse list: pairs (j, i) with j < i, for each i by increasing j (j ascending because
        // pairs are visited with j = the owner in increasing order).
        let mut rev_count = vec![0u32; n + 1];
        for &p in &partner {
            rev_count[p as usize + 1] += 1;
        }
        for k in 0..n {
            rev_count[k + 1] += rev_count[k];
        }
        let mut rev_fill = rev_count.clone();
        let mut rev_pair = vec![0u32; partner.len()];
        for owner in 0..n {
            for k in offsets[owner]..offsets[owner + 1] {
                let i = partner[k as usize] as usize;
                rev_pair[rev_fill[i] as usize] = k;
                rev_fill[i] += 1;
            }
        }
        let mut owner = vec![0u32; partner.len()];
        for i in 0..n {
            for k in offsets[i]..offsets[i + 1] {
                owner[k as usize] = i as u32;
            }
        }
        NeighbourList {
            offsets,
            owner,
            partner,
            rev_offsets: rev_count,
            rev_pair,
            built_at: position.to_vec(),
            skin,
            builds: 1,
        }
    }
}
