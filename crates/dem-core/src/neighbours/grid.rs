//! The cell grid behind a Verlet-list build: cells of edge at least the interaction range
//! 2 r_max + skin over the particles' extent (the box along its periodic axes), so that a
//! particle's candidates lie in its own and the 26 neighbouring cells (Allen & Tildesley 2017,
//! §5.3.2, with the periodic wrap along periodic axes).
//!
//! Its memory follows the particle count, not the extent. The dense form, a counting sort of the
//! particles into every cell of the grid (one offset per cell), is used while the grid has at
//! most [`DENSE_CELLS_PER_PARTICLE`] n + [`DENSE_CELLS_SLACK`] cells; a sparse scene (a few
//! particles far from the rest, say) uses the sparse form instead: the particles sorted by cell
//! key and a hash map from each occupied cell to its run, O(n) whatever the extent. Both list a
//! cell's particles by increasing index, and the list built from them does not depend on the
//! grid at all (a particle's candidates are those within r_i + r_j + skin, sorted).

use std::collections::HashMap;

use glam::DVec3;

use super::SimBox;

/// The dense grid is used while it has at most this many cells per particle, plus
/// [`DENSE_CELLS_SLACK`].
pub(crate) const DENSE_CELLS_PER_PARTICLE: usize = 4;
/// Cells the dense grid may have beyond [`DENSE_CELLS_PER_PARTICLE`] per particle (a small scene
/// in a large box stays dense).
pub(crate) const DENSE_CELLS_SLACK: usize = 4096;
/// Cells per axis at most: the dense grid's (its offsets fit in memory whatever the extent) and
/// the sparse grid's (its keys fit in 60 bits). Beyond them cells are longer than the range,
/// which costs candidates, never correctness.
const DENSE_MAX_PER_AXIS: usize = 1 << 10;
const SPARSE_MAX_PER_AXIS: usize = 1 << 20;

/// Which form of the grid a build uses (tests force each).
#[cfg_attr(not(test), allow(dead_code))]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum GridKind {
    /// Dense while it fits its budget ([`DENSE_CELLS_PER_PARTICLE`]), sparse otherwise.
    Auto,
    Dense,
    Sparse,
}

/// The particles of each cell, by increasing index.
enum Cells {
    /// `start[l]..start[l + 1]` of `members` for cell l (one entry per cell, and one more).
    Dense(Vec<u32>),
    /// Each occupied cell's run of `members`.
    Sparse(HashMap<u64, (u32, u32)>),
}

/// A cell grid over a set of particles.
pub(crate) struct CellGrid {
    dims: [usize; 3],
    periodic: [bool; 3],
    /// Each particle's cell.
    cell: Vec<[usize; 3]>,
    /// The particles, cell by cell (by increasing index within a cell).
    members: Vec<u32>,
    cells: Cells,
}

impl CellGrid {
    /// The grid for particles at `position` with interaction range `range` (m) in box `bx`.
    pub(crate) fn new(bx: &SimBox, position: &[DVec3], range: f64, kind: GridKind) -> Self {
        let n = position.len();
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for p in position {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let periodic = bx.periodic;
        for a in 0..3 {
            if periodic[a] {
                (lo[a], hi[a]) = (bx.lo[a], bx.hi[a]);
            }
        }
        let ext = (hi - lo).max(DVec3::splat(range));
        let dims_at = |max: usize| {
            let mut dims = [0usize; 3];
            for a in 0..3 {
                dims[a] = ((ext[a] / range).floor() as usize).clamp(1, max);
                // Along a periodic axis, fewer than 3 cells would make a cell its own neighbour
                // twice.
                if periodic[a] && dims[a] < 3 {
                    dims[a] = 1;
                }
            }
            dims
        };
        let dense_dims = dims_at(DENSE_MAX_PER_AXIS);
        let dense_cells = dense_dims.iter().product::<usize>();
        let dense = match kind {
            GridKind::Auto => dense_cells <= DENSE_CELLS_PER_PARTICLE * n + DENSE_CELLS_SLACK,
            GridKind::Dense => true,
            GridKind::Sparse => false,
        };
        let dims = if dense {
            dense_dims
        } else {
            dims_at(SPARSE_MAX_PER_AXIS)
        };
        let cell_size = DVec3::new(
            ext.x / dims[0] as f64,
            ext.y / dims[1] as f64,
            ext.z / dims[2] as f64,
        );
        let cell: Vec<[usize; 3]> = position
            .iter()
            .map(|p| {
                let w = bx.wrap(*p);
                let mut c = [0usize; 3];
                for a in 0..3 {
                    let k = ((w[a] - lo[a]) / cell_size[a]).floor().max(0.0) as usize;
                    c[a] = k.min(dims[a] - 1);
                }
                c
            })
            .collect();
        let mut grid = CellGrid {
            dims,
            periodic,
            cell,
            members: vec![],
            cells: Cells::Dense(vec![]),
        };
        if dense {
            // Counting sort (particle order within a cell is increasing).
            let ncell = dense_cells;
            let mut start = vec![0u32; ncell + 1];
            for c in &grid.cell {
                start[grid.key(*c) as usize + 1] += 1;
            }
            for k in 0..ncell {
                start[k + 1] += start[k];
            }
            let mut fill = start.clone();
            let mut members = vec![0u32; n];
            for (i, c) in grid.cell.iter().enumerate() {
                let l = grid.key(*c) as usize;
                members[fill[l] as usize] = i as u32;
                fill[l] += 1;
            }
            grid.members = members;
            grid.cells = Cells::Dense(start);
        } else {
            let keys: Vec<u64> = grid.cell.iter().map(|c| grid.key(*c)).collect();
            let mut members: Vec<u32> = (0..n as u32).collect();
            members.sort_unstable_by_key(|&i| (keys[i as usize], i));
            let mut runs = HashMap::new();
            let mut k0 = 0;
            while k0 < n {
                let key = keys[members[k0] as usize];
                let k1 = k0 + members[k0..].partition_point(|&i| keys[i as usize] == key);
                runs.insert(key, (k0 as u32, k1 as u32));
                k0 = k1;
            }
            grid.members = members;
            grid.cells = Cells::Sparse(runs);
        }
        grid
    }

    /// The key of cell `c` (its linear index in the dense grid).
    #[inline(always)]
    fn key(&self, c: [usize; 3]) -> u64 {
        let d = self.dims.map(|d| d as u64);
        (c[2] as u64 * d[1] + c[1] as u64) * d[0] + c[0] as u64
    }

    /// The number of cells the grid holds in memory: every cell of the dense form, the occupied
    /// ones of the sparse form.
    pub(crate) fn allocated_cells(&self) -> usize {
        match &self.cells {
            Cells::Dense(start) => start.len() - 1,
            Cells::Sparse(runs) => runs.len(),
        }
    }

    /// Whether the grid is in its dense form.
    pub(crate) fn is_dense(&self) -> bool {
        matches!(self.cells, Cells::Dense(_))
    }

    /// The particles of particle `i`'s cell and of the cells around it (each cell once: along a
    /// periodic axis the grid has one cell or at least three, so the wrap meets no cell twice),
    /// cell by cell into `out`; returns how many cells were written.
    #[inline]
    pub(crate) fn near_cells<'g>(&'g self, i: usize, out: &mut [&'g [u32]; 27]) -> usize {
        match &self.cells {
            Cells::Dense(start) => self.around(i, out, |l| {
                let l = l as usize;
                &self.members[start[l] as usize..start[l + 1] as usize]
            }),
            Cells::Sparse(runs) => self.around(i, out, |l| {
                runs.get(&l)
                    .map_or(&[][..], |&(a, b)| &self.members[a as usize..b as usize])
            }),
        }
    }

    /// [`CellGrid::near_cells`] with the cells' particles from `members_of` (a key to its
    /// particles), monomorphised for each form.
    #[inline(always)]
    fn around<'g>(
        &'g self,
        i: usize,
        out: &mut [&'g [u32]; 27],
        members_of: impl Fn(u64) -> &'g [u32],
    ) -> usize {
        // The distinct neighbouring cell coordinates along each axis, and their number.
        let along = |a: usize| -> ([u64; 3], usize) {
            let (c, d) = (self.cell[i][a] as u64, self.dims[a] as u64);
            if self.periodic[a] {
                if d == 1 {
                    ([0; 3], 1)
                } else {
                    ([(c + d - 1) % d, c, (c + 1) % d], 3)
                }
            } else {
                let lo = c.saturating_sub(1);
                ([lo, lo + 1, lo + 2], ((c + 1).min(d - 1) - lo + 1) as usize)
            }
        };
        let ((xs, nx), (ys, ny), (zs, nz)) = (along(0), along(1), along(2));
        let (d0, d1) = (self.dims[0] as u64, self.dims[1] as u64);
        let mut ns = 0;
        for &z in &zs[..nz] {
            for &y in &ys[..ny] {
                let row = (z * d1 + y) * d0;
                for &x in &xs[..nx] {
                    out[ns] = members_of(row + x);
                    ns += 1;
                }
            }
        }
        ns
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbours::NeighbourList;

    /// Every pair i < j closer than r_i + r_j + skin (minimum image), by a direct O(n²) search.
    fn brute_force(bx: &SimBox, x: &[DVec3], r: &[f64], skin: f64) -> Vec<(u32, u32)> {
        let mut v = vec![];
        for i in 0..x.len() {
            for j in i + 1..x.len() {
                let cut = r[i] + r[j] + skin;
                if bx.delta(x[i], x[j]).length_squared() < cut * cut {
                    v.push((i as u32, j as u32));
                }
            }
        }
        v
    }

    fn pairs_of(list: &NeighbourList) -> Vec<(u32, u32)> {
        (0..list.pairs())
            .map(|k| (list.owner[k], list.partner[k]))
            .collect()
    }

    /// The dense and the sparse grid (each forced, and the automatic choice) give identical
    /// lists, offsets, owners and largest index, equal to a direct search, on random polydisperse
    /// scenes (radii 2–5 mm, some clustered, some with far outliers; and 6–7 mm in a box so small
    /// that a periodic axis has a single cell) for every combination of periodic and open axes.
    #[test]
    fn dense_and_sparse_grids_give_identical_lists() {
        let mut u = crate::test_support::uniform(0x9e37_79b9_7f4a_7c15);
        let mut sparse_chosen = 0;
        for scene in 0..32 {
            let l = if scene / 8 == 3 { 0.03 } else { 0.06 };
            let periodic = [scene & 1 != 0, scene & 2 != 0, scene & 4 != 0];
            let n = 20 + (u() * 400.0) as usize;
            let skin = 1e-4 + 2e-3 * u();
            let bx = SimBox {
                lo: DVec3::ZERO,
                hi: DVec3::splat(l),
                periodic,
            };
            let mut x: Vec<DVec3> = (0..n)
                .map(|_| match scene / 8 {
                    // Uniform over the box, clustered in a corner, or a few far outliers.
                    0 => DVec3::new(u(), u(), u()) * l,
                    1 => DVec3::new(u(), u(), u()) * (0.3 * l),
                    _ => DVec3::new(u(), u(), u()) * l,
                })
                .collect();
            // Far outliers, one along each open axis (some ten times the box away: beyond the
            // dense grid's budget, which forcing it here ignores).
            let open: Vec<usize> = (0..3).filter(|&a| !periodic[a]).collect();
            if scene / 8 == 2 {
                for (k, &a) in open.iter().enumerate() {
                    x[k * n / 3][a] = [0.6, -0.4, 0.5][k];
                }
            }
            let r: Vec<f64> = (0..n)
                .map(|_| match scene / 8 {
                    3 => 0.006 + 0.001 * u(),
                    _ => 0.002 + 0.003 * u(),
                })
                .collect();
            let dense = NeighbourList::build_on(&bx, &x, &r, skin, GridKind::Dense);
            let sparse = NeighbourList::build_on(&bx, &x, &r, skin, GridKind::Sparse);
            let auto = NeighbourList::build(&bx, &x, &r, skin);
            assert!(dense.grid_dense && !sparse.grid_dense);
            sparse_chosen += !auto.grid_dense as usize;
            for other in [&sparse, &auto] {
                assert_eq!(dense.offsets, other.offsets, "scene {scene}");
                assert_eq!(dense.partner, other.partner, "scene {scene}");
                assert_eq!(dense.owner, other.owner, "scene {scene}");
                assert_eq!(dense.top, other.top, "scene {scene}");
            }
            assert_eq!(pairs_of(&dense), brute_force(&bx, &x, &r, skin), "{scene}");
            assert!(sparse.grid_cells <= n);
            if scene / 8 == 3 {
                let range = 2.0 * r.iter().cloned().fold(0.0, f64::max) + skin;
                let g = CellGrid::new(&bx, &x, range, GridKind::Dense);
                assert!(
                    (0..3).all(|a| !periodic[a] || g.dims[a] == 1),
                    "{:?}",
                    g.dims
                );
            }
            if scene / 8 != 2 {
                assert!(
                    dense.pairs() > n / 4,
                    "scene {scene} has pairs: {}",
                    dense.pairs()
                );
            }
        }
        assert!(sparse_chosen > 0, "some outlier scene is sparse by itself");
    }

    /// 200 spheres (d = 10 mm) in a 0.1 m cube and one at z = 1000 m, in a box 1000 m wide
    /// periodic in x and y: the automatic grid is sparse, holds at most one cell per particle,
    /// and builds the direct search's list quickly (the dense grid, 2¹⁰ cells per axis, held
    /// 8.6 GB and took 18 s).
    #[test]
    fn a_far_outlier_keeps_the_grid_small_and_quick() {
        let mut u = crate::test_support::uniform(0x2545_f491_4f6c_dd1d);
        let n = 201;
        let mut x: Vec<DVec3> = (0..n).map(|_| DVec3::new(u(), u(), u()) * 0.1).collect();
        x[137] = DVec3::new(0.05, 0.05, 1000.0);
        let r = vec![0.005; n];
        let bx = SimBox {
            lo: DVec3::ZERO,
            hi: DVec3::splat(1000.0),
            periodic: [true, true, false],
        };
        let t = std::time::Instant::now();
        let list = NeighbourList::build(&bx, &x, &r, 1e-3);
        let took = t.elapsed().as_secs_f64();
        assert!(!list.grid_dense);
        assert!(list.grid_cells <= n, "{} cells", list.grid_cells);
        assert!(took < 0.5, "{took} s");
        assert_eq!(pairs_of(&list), brute_force(&bx, &x, &r, 1e-3));
        assert!(list.pairs() > 50, "{} pairs", list.pairs());
        // The same spheres without the outlier in an open box stay dense (within the budget).
        let mut near = x.clone();
        near[137] = DVec3::splat(0.05);
        let open = SimBox {
            periodic: [false; 3],
            ..bx
        };
        let dense = NeighbourList::build(&open, &near, &r, 1e-3);
        assert!(dense.grid_dense);
        assert!(dense.grid_cells <= DENSE_CELLS_PER_PARTICLE * n + DENSE_CELLS_SLACK);
    }
}
