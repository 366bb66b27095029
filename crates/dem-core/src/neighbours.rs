//! Neighbour search: a uniform cell grid feeding a Verlet list with a skin (O(N) per build),
//! rebuilt only when the largest displacement since the last build exceeds half the skin.
//! Periodic along each axis the box says so; correct for polydisperse sizes (the cell edge is at
//! least the largest interaction range 2 r_max + skin). The grid (`grid`) takes memory O(n)
//! whatever the particles' extent: dense while that is small, sparse otherwise.
//!
//! The list is a half list in CSR form: for each particle i its candidates j > i in increasing
//! order, so that a pass over the pairs in list order meets each particle's pairs by increasing
//! partner index (the world sums pair forces in that order, which makes the result independent of
//! the thread count and of when the list was last rebuilt).

mod grid;

use glam::DVec3;
use rayon::prelude::*;

use self::grid::CellGrid;
pub(crate) use self::grid::GridKind;

/// The simulation box [lo, hi): periodic along axis a (x, y, z) where `periodic[a]`, open
/// (unbounded, walls aside) along the others.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SimBox {
    pub lo: DVec3,
    pub hi: DVec3,
    /// Periodic along x, y, z.
    pub periodic: [bool; 3],
}

impl SimBox {
    /// The minimum-image separation b − a (see [`MinimumImage`], which hot loops build once).
    #[inline(always)]
    pub fn delta(&self, a: DVec3, b: DVec3) -> DVec3 {
        MinimumImage::of(self).delta(a, b)
    }

    /// Wraps a position into the box along its periodic axes (positions move less than a box
    /// length per step).
    #[inline(always)]
    pub fn wrap(&self, p: DVec3) -> DVec3 {
        if self.periodic == [false; 3] {
            return p;
        }
        let l = self.hi - self.lo;
        let mut q = p;
        for a in 0..3 {
            if self.periodic[a] && (q[a] >= self.hi[a] || q[a] < self.lo[a]) {
                q[a] = self.lo[a] + (p[a] - self.lo[a]).rem_euclid(l[a]);
            }
        }
        q
    }
}

/// The minimum-image convention of a box, precomputed for hot loops: positions are kept wrapped
/// into the box, so one conditional shift per axis suffices (no division, no rounding call, and
/// no test of whether an axis is periodic: an open axis has shift 0 and threshold ∞).
#[derive(Clone, Copy, Debug)]
pub struct MinimumImage {
    len: [f64; 3],
    half: [f64; 3],
}

impl MinimumImage {
    pub fn of(bx: &SimBox) -> Self {
        let l = bx.hi - bx.lo;
        let (mut len, mut half) = ([0.0; 3], [f64::INFINITY; 3]);
        for a in 0..3 {
            if bx.periodic[a] {
                (len[a], half[a]) = (l[a], 0.5 * l[a]);
            }
        }
        Self { len, half }
    }

    /// The shift lengths and thresholds along x, y and z (m; 0 and ∞ along an open axis).
    pub(crate) fn lanes(&self) -> ([f64; 3], [f64; 3]) {
        (self.len, self.half)
    }

    /// b − a, shifted by a box length along each axis where that is shorter.
    #[inline(always)]
    pub fn delta(&self, a: DVec3, b: DVec3) -> DVec3 {
        let shift = |d: f64, l: f64, h: f64| {
            if d > h {
                d - l
            } else if d < -h {
                d + l
            } else {
                d
            }
        };
        let d = b - a;
        DVec3::new(
            shift(d.x, self.len[0], self.half[0]),
            shift(d.y, self.len[1], self.half[1]),
            shift(d.z, self.len[2], self.half[2]),
        )
    }
}

/// The contacts among a chunk of at most `N` candidate pairs, as [`touching`] finds them.
#[derive(Clone, Debug)]
pub struct Touching<const N: usize> {
    /// Positions in the chunk of the pairs in contact, increasing (the first `m` are valid).
    pub slot: [u8; N],
    /// Minimum-image separation x_j − x_i of every candidate, by position in the chunk (m).
    pub sep: [[f64; N]; 3],
    /// Its squared length (m²), `(Δx² + Δy²) + Δz²` unfused as `DVec3::length_squared`.
    pub len2: [f64; N],
}

impl<const N: usize> Default for Touching<N> {
    fn default() -> Self {
        Self {
            slot: [0; N],
            sep: [[0.0; N]; 3],
            len2: [0.0; N],
        }
    }
}

impl<const N: usize> Touching<N> {
    /// The separation of the candidate at position `l` of the chunk.
    #[inline(always)]
    pub fn separation(&self, l: usize) -> DVec3 {
        DVec3::new(self.sep[0][l], self.sep[1][l], self.sep[2][l])
    }
}

/// The candidate pairs (`owners[l]`, `partners[l]`) of a chunk that touch — centre distance below
/// the sum of radii, `|Δ|² < (r_i + r_j)²` — into `out` (their positions in the chunk, and every
/// candidate's separation); returns their number m. Every form computes the same IEEE operations,
/// so they find the same contacts. On x86-64 CPUs with AVX2 (detected at run time) four candidates
/// share the lanes of one register; elsewhere one at a time. Both append without branching (about
/// half the candidates touch, so a branch would be mispredicted often).
///
/// # Panics
/// If the slices' lengths differ, the chunk has more than `N` (≤ 256) pairs, or an index is out of
/// range. After it returns, every index of the chunk is known to be below `position.len()`.
#[inline]
pub fn touching<const N: usize>(
    image: &MinimumImage,
    position: &[DVec3],
    radius: &[f64],
    owners: &[u32],
    partners: &[u32],
    out: &mut Touching<N>,
) -> usize {
    let len = owners.len();
    assert!(partners.len() == len && len <= N && N <= 256);
    assert_eq!(position.len(), radius.len());
    // The loads below read position[i] and radius[i] unchecked: check the indices once.
    // (The largest index by a plain fold over both slices, which compiles to vector maxima.)
    let n = position.len() as u32;
    let hi = owners
        .iter()
        .zip(partners)
        .fold(0u32, |m, (&a, &b)| m.max(a).max(b));
    assert!(len == 0 || hi < n, "pair index out of range");
    // SAFETY: checked just above.
    unsafe { touching_unchecked(image, position, radius, owners, partners, out) }
}

/// [`touching`] without its checks, for a list whose indices are known to be in range (the
/// world's own list, checked once per step against its largest index, [`NeighbourList::top`]).
///
/// # Safety
/// `owners.len() = partners.len() ≤ N ≤ 256`, `position.len() = radius.len()`, and every index is
/// below `position.len()`.
#[inline]
pub(crate) unsafe fn touching_unchecked<const N: usize>(
    image: &MinimumImage,
    position: &[DVec3],
    radius: &[f64],
    owners: &[u32],
    partners: &[u32],
    out: &mut Touching<N>,
) -> usize {
    debug_assert!(partners.len() == owners.len() && owners.len() <= N && N <= 256);
    debug_assert!(owners
        .iter()
        .chain(partners)
        .all(|&i| (i as usize) < position.len()));
    #[cfg(target_arch = "x86_64")]
    if contact_table::cpu::simd() {
        // SAFETY: AVX2 was detected (`simd` implies it); every index is below position.len() (the caller's
        // contract).
        return touching_avx2(image, position, radius, owners, partners, out);
    }
    touching_portable(image, position, radius, (owners, partners), out, 0, 0)
}

/// [`touching`] one pair at a time, from pair `from` on with `m` contacts already found.
#[inline(always)]
fn touching_portable<const N: usize>(
    image: &MinimumImage,
    position: &[DVec3],
    radius: &[f64],
    (owners, partners): (&[u32], &[u32]),
    out: &mut Touching<N>,
    from: usize,
    mut m: usize,
) -> usize {
    for l in from..owners.len() {
        let (i, j) = (owners[l] as usize, partners[l] as usize);
        let d = image.delta(position[i], position[j]);
        let d2 = d.length_squared();
        let rsum = radius[i] + radius[j];
        (out.sep[0][l], out.sep[1][l], out.sep[2][l], out.len2[l]) = (d.x, d.y, d.z, d2);
        out.slot[m] = l as u8;
        m += (d2 < rsum * rsum) as usize;
    }
    m
}

/// For each 4-bit mask of touching lanes, their lane numbers in increasing order as the bytes of
/// a little-endian u32 (the remaining bytes zero).
#[cfg(target_arch = "x86_64")]
const SLOTS: [u32; 16] = {
    let mut t = [0u32; 16];
    let mut mask = 0;
    while mask < 16 {
        let (mut lane, mut k) = (0, 0);
        while lane < 4 {
            if mask >> lane & 1 == 1 {
                t[mask] |= (lane as u32) << (8 * k);
                k += 1;
            }
            lane += 1;
        }
        mask += 1;
    }
    t
};

/// `[base[i₀], base[i₁], base[i₂], base[i₃]]` by four scalar loads.
///
/// # Safety
/// The CPU must support AVX; every `base + iₖ` must be a valid f64 read.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline]
unsafe fn load4(base: *const f64, i: [usize; 4]) -> std::arch::x86_64::__m256d {
    use std::arch::x86_64::*;
    let lo = _mm_loadh_pd(_mm_load_sd(base.add(i[0])), base.add(i[1]));
    let hi = _mm_loadh_pd(_mm_load_sd(base.add(i[2])), base.add(i[3]));
    _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(lo), hi)
}

/// [`touching`] four pairs at a time in AVX2 lanes (positions and radii loaded per lane).
///
/// # Safety
/// The CPU must support AVX2; every index must be below `position.len() = radius.len()` and
/// `owners.len() = partners.len() ≤ N`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn touching_avx2<const N: usize>(
    image: &MinimumImage,
    position: &[DVec3],
    radius: &[f64],
    owners: &[u32],
    partners: &[u32],
    out: &mut Touching<N>,
) -> usize {
    use std::arch::x86_64::*;
    let xyz = position.as_ptr() as *const f64; // DVec3 is three packed f64
    let r = radius.as_ptr();
    let [lx, ly, lz] = image.len.map(|l| _mm256_set1_pd(l));
    let [hx, hy, hz] = image.half.map(|h| _mm256_set1_pd(h));
    let [nhx, nhy, nhz] = image.half.map(|h| _mm256_set1_pd(-h));
    // The scalar shift: d − l where d > h, d + l where d < −h (one of the two at most).
    let shift = |d: __m256d, l: __m256d, h: __m256d, nh: __m256d| {
        let up = _mm256_and_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(d, h), l);
        let down = _mm256_and_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(d, nh), l);
        _mm256_add_pd(_mm256_sub_pd(d, up), down)
    };
    let mut m = 0;
    let groups = owners.len() / 4;
    for g in 0..groups {
        let l0 = 4 * g;
        // Four scalar loads per component rather than AVX2 gathers: where the microcode
        // mitigates Gather Data Sampling (Skylake to Ice Lake) a gather took ~26 cycles, three
        // times as long as four loads, and the touching test half of a step (docs/dem.md).
        let (oi, pj) = (
            std::ptr::read_unaligned(owners.as_ptr().add(l0) as *const [u32; 4]),
            std::ptr::read_unaligned(partners.as_ptr().add(l0) as *const [u32; 4]),
        );
        let (o3, p3) = (oi.map(|i| 3 * i as usize), pj.map(|i| 3 * i as usize));
        let dx = _mm256_sub_pd(load4(xyz, p3), load4(xyz, o3));
        let dy = _mm256_sub_pd(load4(xyz.add(1), p3), load4(xyz.add(1), o3));
        let dz = _mm256_sub_pd(load4(xyz.add(2), p3), load4(xyz.add(2), o3));
        let (dx, dy, dz) = (
            shift(dx, lx, hx, nhx),
            shift(dy, ly, hy, nhy),
            shift(dz, lz, hz, nhz),
        );
        let d2 = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
            _mm256_mul_pd(dz, dz),
        );
        _mm256_storeu_pd(out.sep[0].as_mut_ptr().add(l0), dx);
        _mm256_storeu_pd(out.sep[1].as_mut_ptr().add(l0), dy);
        _mm256_storeu_pd(out.sep[2].as_mut_ptr().add(l0), dz);
        _mm256_storeu_pd(out.len2.as_mut_ptr().add(l0), d2);
        let rsum = _mm256_add_pd(
            load4(r, oi.map(|i| i as usize)),
            load4(r, pj.map(|i| i as usize)),
        );
        let hit = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(d2, _mm256_mul_pd(rsum, rsum)));
        // The touching lanes' positions, in order, as four bytes from a table (l0 + 3 < 256, so
        // adding l0 to every byte carries nothing), stored at slot m (m ≤ l0, so m + 4 ≤ N);
        // the bytes beyond the hits are overwritten later or ignored.
        let slots = SLOTS[hit as usize] + (l0 as u32) * 0x0101_0101;
        std::ptr::write_unaligned(out.slot.as_mut_ptr().add(m) as *mut u32, slots.to_le());
        m += hit.count_ones() as usize;
    }
    touching_portable(
        image,
        position,
        radius,
        (owners, partners),
        out,
        4 * groups,
        m,
    )
}

/// A Verlet list.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    /// CSR offsets into `partner` for each particle's j > i candidates.
    pub offsets: Vec<u32>,
    pub partner: Vec<u32>,
    /// The first particle of each pair (the owner i of `partner[k]`).
    pub owner: Vec<u32>,
    /// The largest index in the list (the largest partner; 0 without pairs).
    pub top: u32,
    /// Positions at the last build.
    pub(crate) built_at: Vec<DVec3>,
    pub skin: f64,
    pub builds: usize,
    /// Cells the last build's grid held in memory, and whether it was the dense form (read by
    /// tests).
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) grid_cells: usize,
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) grid_dense: bool,
}

impl NeighbourList {
    /// Number of candidate pairs.
    pub fn pairs(&self) -> usize {
        self.partner.len()
    }

    /// True when some particle moved more than half the skin since the last build, given the
    /// largest squared displacement (m², as [`crate::integrator::semi_implicit_euler`] reports
    /// it in the same pass as the step).
    pub fn moved_too_far(&self, max_displacement2: f64) -> bool {
        max_displacement2 > 0.25 * self.skin * self.skin
    }

    /// Builds the list with cells of edge ≥ 2 r_max + skin (the grid's memory is O(n) whatever
    /// the particles' extent: dense or sparse, as the module `grid` chooses).
    pub fn build(bx: &SimBox, position: &[DVec3], radius: &[f64], skin: f64) -> Self {
        Self::build_on(bx, position, radius, skin, GridKind::Auto)
    }

    /// [`NeighbourList::build`] on the given form of the cell grid (the list is the same).
    pub(crate) fn build_on(
        bx: &SimBox,
        position: &[DVec3],
        radius: &[f64],
        skin: f64,
        kind: GridKind,
    ) -> Self {
        let n = position.len();
        let r_max = radius.iter().cloned().fold(0.0_f64, f64::max);
        let grid = CellGrid::new(bx, position, 2.0 * r_max + skin, kind);
        let image = MinimumImage::of(bx);
        let lists: Vec<Vec<u32>> = (0..n)
            .into_par_iter()
            .map(|i| {
                let mut out = Vec::new();
                let mut cells = [&[][..]; 27];
                let near = grid.near_cells(i, &mut cells);
                for members in &cells[..near] {
                    for &j in *members {
                        let j = j as usize;
                        if j <= i {
                            continue;
                        }
                        let cut = radius[i] + radius[j] + skin;
                        if image.delta(position[i], position[j]).length_squared() < cut * cut {
                            out.push(j as u32);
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
            let len = u32::try_from(partner.len());
            offsets.push(len.expect("at most 2^32 − 1 candidate pairs are supported"));
        }
        let mut owner = vec![0u32; partner.len()];
        for i in 0..n {
            for k in offsets[i]..offsets[i + 1] {
                owner[k as usize] = i as u32;
            }
        }
        NeighbourList {
            top: partner.iter().copied().max().unwrap_or(0),
            offsets,
            owner,
            partner,
            built_at: position.to_vec(),
            skin,
            builds: 1,
            grid_cells: grid.allocated_cells(),
            grid_dense: grid.is_dense(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lane form and the portable form of `touching` find exactly the contacts a direct
    /// minimum-image distance test finds, in order, for every chunk length (all remainders), with
    /// pairs across the periodic seams of each axis, exactly touching pairs, and every
    /// combination of periodic and open axes.
    #[test]
    fn touching_forms_agree_with_the_direct_test() {
        let mut u = crate::test_support::uniform(0x1234_5678_9abc_def1u64);
        let n = 300;
        let mut position: Vec<DVec3> = (0..n).map(|_| DVec3::new(u(), u(), 0.2 * u())).collect();
        let mut radius: Vec<f64> = (0..n).map(|_| 0.02 + 0.06 * u()).collect();
        // An exactly touching pair (distance = sum of radii, all exact in binary: not in contact)
        // and pairs that touch only across the seams x = 0 ≡ 1, y = 0 ≡ 1 and z = 0 ≡ 0.2.
        (radius[0], radius[1]) = (0.031_25, 0.062_5);
        position[0] = DVec3::new(0.5, 0.5, 0.1);
        position[1] = DVec3::new(0.593_75, 0.5, 0.1);
        position[2] = DVec3::new(0.001, 0.5, 0.1);
        position[3] = DVec3::new(0.999, 0.5, 0.1);
        position[4] = DVec3::new(0.3, 0.001, 0.1);
        position[5] = DVec3::new(0.3, 0.999, 0.1);
        position[6] = DVec3::new(0.7, 0.3, 0.001);
        position[7] = DVec3::new(0.7, 0.3, 0.199);
        (radius[6], radius[7]) = (0.03, 0.03);
        for mask in 0..8u8 {
            let periodic = [mask & 1 != 0, mask & 2 != 0, mask & 4 != 0];
            let bx = SimBox {
                lo: DVec3::ZERO,
                hi: DVec3::new(1.0, 1.0, 0.2),
                periodic,
            };
            let image = MinimumImage::of(&bx);
            let pairs: Vec<(u32, u32)> = (0..n as u32)
                .flat_map(|i| (i + 1..n as u32).map(move |j| (i, j)))
                .filter(|&(i, j)| !(i + 7 * j).is_multiple_of(5) || i < 8)
                .take(4000)
                .collect();
            let mut found_any = 0;
            for chunk in pairs
                .chunks(61)
                .chain(pairs.chunks(64))
                .chain(pairs.chunks(3))
            {
                let owners: Vec<u32> = chunk.iter().map(|p| p.0).collect();
                let partners: Vec<u32> = chunk.iter().map(|p| p.1).collect();
                let direct: Vec<u8> = (0..chunk.len())
                    .filter(|&l| {
                        let (i, j) = (owners[l] as usize, partners[l] as usize);
                        let d = image.delta(position[i], position[j]).length_squared();
                        d < (radius[i] + radius[j]).powi(2)
                    })
                    .map(|l| l as u8)
                    .collect();
                let mut out = Touching::<64>::default();
                let m = touching(&image, &position, &radius, &owners, &partners, &mut out);
                assert_eq!(&out.slot[..m], &direct[..]);
                for l in 0..chunk.len() {
                    let (i, j) = (owners[l] as usize, partners[l] as usize);
                    let d = image.delta(position[i], position[j]);
                    assert_eq!(out.separation(l), d);
                    assert_eq!(out.len2[l], d.length_squared());
                }
                let mut portable = Touching::<64>::default();
                let m = touching_portable(
                    &image,
                    &position,
                    &radius,
                    (&owners, &partners),
                    &mut portable,
                    0,
                    0,
                );
                assert_eq!(&portable.slot[..m], &direct[..]);
                found_any += m;
            }
            assert!(found_any > 100, "the test scene has contacts: {found_any}");
            // The seam pairs touch only through the periodic image, each along its axis (four
            // copies of a pair fill the lanes of the AVX2 form).
            let mut out = Touching::<4>::default();
            for (a, (i, j)) in [(2, 3), (4, 5), (6, 7)].into_iter().enumerate() {
                let m = touching(&image, &position, &radius, &[i; 4], &[j; 4], &mut out);
                assert_eq!(m, 4 * periodic[a] as usize, "axis {a}, {periodic:?}");
                let m = touching(&image, &position, &radius, &[i], &[j], &mut out);
                assert_eq!(m, periodic[a] as usize, "axis {a}, {periodic:?}");
            }
            let m = touching(&image, &position, &radius, &[0], &[1], &mut out);
            assert_eq!(m, 0, "exactly touching is not a contact");
        }
    }
}
