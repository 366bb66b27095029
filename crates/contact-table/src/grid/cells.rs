//! The cubic cube-map interpolant as one bicubic polynomial per cell ([`CubicCells`]): its
//! construction, the public lookups, and their portable forms. Every lookup with an AVX2 + FMA
//! form asks [`crate::cpu::simd`] once and takes the kernel of `avx2.rs` or `avx2_f32.rs`, or
//! else the portable form here.

use glam::DVec3;

#[cfg(target_arch = "x86_64")]
use super::avx2::horner_avx2;
use super::GHOST;

/// a·b + c, fused (one rounding) when `FMA` (only inside code compiled for the `fma` feature,
/// where it is one instruction; elsewhere `mul_add` would be a slow library call).
#[inline(always)]
fn madd<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FMA {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// Σ c[4p + q] tᵖ sᑫ: Horner in t for the four powers of s at once, then in s.
#[inline(always)]
fn horner<const FMA: bool>(c: &[f32; 16], t: f64, s: f64) -> f64 {
    // Each coefficient is widened where it is used (one load-and-convert instruction); widening
    // the whole array first (`c.map(f64::from)`) compiles to a copy that doubles the lookup time.
    let c = |i: usize| f64::from(c[i]);
    let mut p = [0.0; 4];
    for (q, pq) in p.iter_mut().enumerate() {
        *pq = madd::<FMA>(
            madd::<FMA>(madd::<FMA>(c(12 + q), t, c(8 + q)), t, c(4 + q)),
            t,
            c(q),
        );
    }
    madd::<FMA>(madd::<FMA>(madd::<FMA>(p[3], s, p[2]), s, p[1]), s, p[0])
}

/// Power-basis coefficients of the cubic Lagrange weights for nodes −1, 0, 1, 2:
/// `LAGRANGE_POWER[k][p]` is the coefficient of tᵖ in the weight of node k − 1 (see [`lagrange4`]).
const LAGRANGE_POWER: [[f64; 4]; 4] = [
    [0.0, -1.0 / 3.0, 0.5, -1.0 / 6.0],
    [1.0, -0.5, -1.0, 0.5],
    [0.0, 1.0, 0.5, -0.5],
    [0.0, -1.0 / 6.0, 0.0, 1.0 / 6.0],
];

/// The 16 coefficients of one cell's bicubic, `c[4p + q]` multiplying tᵖ sᑫ: single precision,
/// so that a cell is one 64-byte cache line and the cells of a 64-cell table take 768 KiB (432 KiB
/// at 48 cells), which fits common L2 caches; f64 would take twice that. The rounding (≤ 6e-8
/// relative per coefficient) is below the interpolation error of every default table (≥ 5e-7).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct CellPolynomial(pub(super) [f32; 16]);

/// The cubic cube-map interpolant of [`Grid::CubeMap`](super::Grid::CubeMap) with
/// [`Interp::Cubic`](super::Interp::Cubic), rewritten once per table as one bicubic polynomial per
/// cell (Aᵀ V A, with A the Lagrange weights' power-basis coefficients and V the cell's 4 × 4
/// stencil). It is the same polynomial as the node form, so lookups agree with
/// [`Grid::interpolate`](super::Grid::interpolate) to rounding (≤ 1e-15 relative, test
/// `cell_polynomials_equal_the_node_interpolant`), but a lookup is one cache line and 15 fused
/// Horner steps instead of 16 scattered loads and 8 weights.
#[derive(Clone, Debug, PartialEq)]
pub struct CubicCells {
    pub(super) cells: usize,
    pub(super) polys: Vec<CellPolynomial>,
}

impl CubicCells {
    /// From the node values of a `CubeMap { cells, interp: Cubic }` grid (in
    /// [`Grid::nodes`](super::Grid::nodes) order; the length is the caller's invariant).
    pub fn new(values: &[f64], cells: usize) -> Self {
        let side = cells + 1 + 2 * GHOST;
        assert_eq!(
            values.len(),
            3 * side * side,
            "node values for {cells} cells"
        );
        let mut polys = Vec::with_capacity(3 * cells * cells);
        for face in 0..3 {
            for j in GHOST..GHOST + cells {
                for i in GHOST..GHOST + cells {
                    // Stencil V[l][k]: row l (s direction) k (t direction), nodes −1..2.
                    let base = face * side * side + (j - 1) * side + (i - 1);
                    let mut c = [0.0f32; 16];
                    for p in 0..4 {
                        for q in 0..4 {
                            let mut acc = 0.0;
                            for l in 0..4 {
                                let mut row = 0.0;
                                for k in 0..4 {
                                    row += LAGRANGE_POWER[k][p] * values[base + l * side + k];
                                }
                                acc += LAGRANGE_POWER[l][q] * row;
                            }
                            c[4 * p + q] = acc as f32;
                        }
                    }
                    polys.push(CellPolynomial(c));
                }
            }
        }
        Self { cells, polys }
    }

    /// The interpolated value at the unit direction `n` (NaN for a NaN direction); compiled for
    /// AVX2 + FMA when the CPU has them, like [`CubicCells::eval_many`], whose results it equals.
    #[inline]
    pub fn eval(&self, n: DVec3) -> f64 {
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::simd() {
            // SAFETY: the target features were detected on this CPU just above.
            return unsafe { self.eval_fma(n) };
        }
        self.eval_with::<false>(n)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn eval_fma(&self, n: DVec3) -> f64 {
        self.eval_with::<true>(n)
    }

    /// The interpolated value at the unit direction `n` ([`CubicCells::eval`], the same bits)
    /// and its gradient on the sphere (per radian, tangent at `n`), differentiated exactly: the
    /// cell's polynomial P(t, s) is a function of n through the face coordinates, t = (c/2)(u/k)
    /// plus a constant and s = (c/2)(v/k) plus a constant (k the pierced axis' component, u and
    /// v the face's, c the cells per side), so ∇P = (c/2)[P_t (e_u − (u/k) e_k) + P_s (e_v − (v/k) e_k)]/k,
    /// which is homogeneous of degree −1 and hence orthogonal to n. (Across a cell edge the
    /// interpolant is continuous but its gradient jumps by the interpolation error over a cell;
    /// this is the gradient of the cell that `eval` uses.) NaN for a NaN direction.
    pub fn eval_with_gradient(&self, n: DVec3) -> (f64, DVec3) {
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::simd() {
            // SAFETY: the target features were detected on this CPU just above.
            return unsafe { self.eval_with_gradient_fma(n) };
        }
        self.eval_with_gradient_with::<false>(n)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn eval_with_gradient_fma(&self, n: DVec3) -> (f64, DVec3) {
        self.eval_with_gradient_with::<true>(n)
    }

    /// [`CubicCells::eval_with_gradient`] for many directions (`out[k]`, `grad[k]` at `n[k]`;
    /// equal lengths), the same bits. With AVX2 + FMA four directions share the lanes of a
    /// register: a loop of scalar lookups does not overlap one lookup with the next, so this is
    /// several times faster (docs/tables.md).
    pub fn eval_many_with_gradient(&self, n: &[DVec3], out: &mut [f64], grad: &mut [DVec3]) {
        assert!(
            n.len() == out.len() && n.len() == grad.len(),
            "one output per direction"
        );
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::simd() {
            // SAFETY: the target features were detected on this CPU just above.
            return unsafe { self.eval_many_with_gradient_fma(n, out, grad) };
        }
        for ((o, g), &d) in out.iter_mut().zip(grad.iter_mut()).zip(n) {
            (*o, *g) = self.eval_with_gradient_with::<false>(d);
        }
    }

    /// [`CubicCells::eval_with_gradient`]; `FAST` as in [`CubicCells::eval_with`], whose value
    /// (same cell, same (t, s), same polynomial evaluation) it returns.
    #[inline(always)]
    pub(super) fn eval_with_gradient_with<const FAST: bool>(&self, n: DVec3) -> (f64, DVec3) {
        let cells = self.cells;
        let a = n.abs();
        let x_wins = a.x >= a.y && a.x >= a.z;
        let z_wins = !x_wins && a.y < a.z;
        let face = (!x_wins) as usize + z_wins as usize;
        // (k, u, v) = cyclic (x, y, z) from the face, as in `locate`.
        let (ki, ui, vi) = [(0, 1, 2), (1, 2, 0), (2, 0, 1)][face];
        let c = n.to_array();
        let (k, u, v) = (c[ki], c[ui], c[vi]);
        let half = 0.5 * cells as f64;
        let (x, y) = (u * (half / k) + half, v * (half / k) + half);
        let floor = |z: f64| z.floor().max(0.0).min((cells - 1) as f64);
        let (xf, yf) = (floor(x), floor(y));
        let (t, s) = (x - xf, y - yf);
        let cell = (face * cells + yf as usize) * cells + xf as usize;
        let Some(poly) = self.polys.get(cell) else {
            return (f64::NAN, DVec3::splat(f64::NAN));
        };
        let value = self.poly_at::<FAST>((cell, t, s));
        let c = |p: usize, q: usize| f64::from(poly.0[4 * p + q]);
        // ∂P/∂t and ∂P/∂s of Σ c[4p + q] tᵖ sᑫ, by Horner: the derivative's coefficients in the
        // differentiated variable, then the other variable.
        let dt_row = |q: usize| (3.0 * c(3, q) * t + 2.0 * c(2, q)) * t + c(1, q);
        let ds_row = |p: usize| (3.0 * c(p, 3) * s + 2.0 * c(p, 2)) * s + c(p, 1);
        let pt = ((dt_row(3) * s + dt_row(2)) * s + dt_row(1)) * s + dt_row(0);
        let ps = ((ds_row(3) * t + ds_row(2)) * t + ds_row(1)) * t + ds_row(0);
        let (dt, ds) = (pt * half / k, ps * half / k);
        let mut g = [0.0; 3];
        g[ui] = dt;
        g[vi] = ds;
        g[ki] = -(dt * (u / k) + ds * (v / k));
        (value, DVec3::from_array(g))
    }

    /// Cell and local coordinates (t, s) ∈ [0, 1]² of `n`, then the cell's polynomial. `FAST`:
    /// compiled for AVX2 + FMA (floor is one instruction, Horner steps are fused).
    ///
    /// Branch-free, because random contact normals would make branches unpredictable: the face
    /// (the largest |component|, ties to the lower axis as in
    /// [`Grid::interpolate`](super::Grid::interpolate)) indexes the cyclic component list
    /// [x, y, z, x, y] for (k, u, v); the clamped floor becomes an integer by the 1.5·2⁵² trick
    /// (exact for 0 ≤ i < 2³¹) instead of a saturating conversion.
    #[inline(always)]
    pub(super) fn eval_with<const FAST: bool>(&self, n: DVec3) -> f64 {
        self.poly_at::<FAST>(self.locate::<FAST>(n))
    }

    /// Cell index and local coordinates (t, s) ∈ [0, 1]² of the unit direction `n`.
    #[inline(always)]
    fn locate<const FAST: bool>(&self, n: DVec3) -> (usize, f64, f64) {
        let cells = self.cells;
        let a = n.abs();
        let x_wins = a.x >= a.y && a.x >= a.z;
        let z_wins = !x_wins && a.y < a.z;
        let face = (!x_wins) as usize + z_wins as usize;
        // One-hot weights select (k, u, v) = cyclic (x, y, z) from `face` without branches.
        let (wx, wz) = (x_wins as u8 as f64, z_wins as u8 as f64);
        let wy = 1.0 - wx - wz;
        let k = wx * n.x + wy * n.y + wz * n.z;
        let u = wx * n.y + wy * n.z + wz * n.x;
        let v = wx * n.z + wy * n.x + wz * n.y;
        let scale = 0.5 * cells as f64 / k;
        let off = 0.5 * cells as f64;
        // Grid coordinates in cells from the face's first interior node, in [0, cells].
        let (x, y) = (u * scale + off, v * scale + off);
        let floor = |z: f64| {
            let f = if FAST { z.floor() } else { z as i32 as f64 };
            f.max(0.0).min((cells - 1) as f64)
        };
        let (xf, yf) = (floor(x), floor(y));
        const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 · 2⁵²
        let i = (xf + MAGIC).to_bits() as u32 as usize;
        let j = (yf + MAGIC).to_bits() as u32 as usize;
        ((face * cells + j) * cells + i, x - xf, y - yf)
    }

    /// The polynomial of `cell` at (t, s); NaN for a cell out of range (a NaN direction).
    #[inline(always)]
    fn poly_at<const FAST: bool>(&self, (cell, t, s): (usize, f64, f64)) -> f64 {
        match self.polys.get(cell) {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: FAST is only instantiated inside `#[target_feature(enable = "avx2,fma")]`
            // functions, which are only called after detecting those features.
            Some(c) if FAST => unsafe { horner_avx2(c, t, s) },
            Some(c) => horner::<FAST>(&c.0, t, s),
            None => f64::NAN,
        }
    }

    /// [`CubicCells::eval`] for many directions (`out[k]` at `n[k]`; equal lengths), with the same
    /// results to the bit. On x86-64 CPUs with AVX2 and FMA (detected at run time) four directions
    /// share the lanes of one register throughout (`locate4_avx2`, then `poly4_avx2`, in
    /// `grid/avx2.rs`, with the same IEEE operations in the same order as `eval`; the last group
    /// is padded, so a short batch — a DEM chunk holds a few dozen contacts — wastes little);
    /// elsewhere four portable lookups are interleaved. Throughput: docs/tables.md.
    #[inline]
    pub fn eval_many(&self, n: &[DVec3], out: &mut [f64]) {
        assert_eq!(n.len(), out.len(), "one output per direction");
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::simd() {
            // SAFETY: the target features were detected on this CPU just above.
            return unsafe { self.eval_many_fma(n, out) };
        }
        self.eval_many_portable(n, out)
    }

    /// [`CubicCells::eval_many`] of several fields on one grid at once (`out[k][f]` is field f
    /// at `n[k]`), with the same results to the bit: each direction located once for all fields.
    /// Panics unless the fields have the same number of cells and `n` and `out` the same length.
    pub fn eval_many_fields<const F: usize>(
        fields: &[CubicCells; F],
        n: &[DVec3],
        out: &mut [[f64; F]],
    ) {
        assert_eq!(n.len(), out.len(), "one output per direction");
        assert!(F > 0 && fields.iter().all(|c| c.cells == fields[0].cells));
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::simd() {
            // SAFETY: the target features were detected on this CPU just above; the fields'
            // grids were checked to be the same.
            return unsafe { Self::eval_many_fields_fma(fields, n, out) };
        }
        Self::eval_many_fields_portable(fields, n, out)
    }

    /// The portable form of [`CubicCells::eval_many_fields`] (that of
    /// [`CubicCells::eval_many_portable`] per field).
    pub(super) fn eval_many_fields_portable<const F: usize>(
        fields: &[CubicCells; F],
        n: &[DVec3],
        out: &mut [[f64; F]],
    ) {
        for (o, &d) in out.iter_mut().zip(n) {
            let at = fields[0].locate::<false>(d);
            for (v, field) in o.iter_mut().zip(fields) {
                *v = field.poly_at::<false>(at);
            }
        }
    }

    /// Single-precision batched lookups: `out[k]` at the unit direction `n[k]` = [x, y, z, _]
    /// (the fourth component is ignored; equal lengths). The same face, cell and polynomial as
    /// [`CubicCells::eval`], but located and evaluated in f32, eight directions per AVX2
    /// instruction: no widening of the coefficients and twice the lanes, about twice as fast as
    /// [`CubicCells::eval_many`]. Within 3e-7 relative of the f64 lookup (the rounding of the
    /// direction, of the local coordinates and of six Horner steps; tests in `tests/tables.rs`),
    /// which is below the default table's interpolation error (5e-7) and far below the 1e-5
    /// target. The result differs in the last bits between CPUs with and without AVX2 + FMA
    /// (fused and unfused steps). NaN for a NaN direction.
    pub fn eval_many_f32(&self, n: &[[f32; 4]], out: &mut [f32]) {
        assert_eq!(n.len(), out.len(), "one output per direction");
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::simd() {
            // SAFETY: the target features were detected on this CPU just above.
            return unsafe { self.eval_many_f32_avx2(n, out) };
        }
        self.eval_many_f32_portable(n, out)
    }

    /// [`CubicCells::eval_many_f32`] on CPUs without AVX2 + FMA, one direction at a time.
    pub(super) fn eval_many_f32_portable(&self, n: &[[f32; 4]], out: &mut [f32]) {
        let cells = self.cells as f32;
        for (o, &[x, y, z, _]) in out.iter_mut().zip(n) {
            let (ax, ay, az) = (x.abs(), y.abs(), z.abs());
            let x_wins = ax >= ay && ax >= az;
            let z_wins = !x_wins && ay < az;
            let (face, k, u, v) = if x_wins {
                (0, x, y, z)
            } else if z_wins {
                (2, z, x, y)
            } else {
                (1, y, z, x)
            };
            let half = 0.5 * cells;
            let scale = half / k;
            let (gx, gy) = (u * scale + half, v * scale + half);
            // f32::max returns the other operand for NaN, so the cell is in range for any input
            // and a NaN direction gives NaN through (t, s).
            let clamp = |g: f32| g.floor().max(0.0).min(cells - 1.0);
            let (xf, yf) = (clamp(gx), clamp(gy));
            let cell = (face * self.cells + yf as usize) * self.cells + xf as usize;
            let c = &self.polys[cell].0;
            let (t, s) = (gx - xf, gy - yf);
            let p = |q: usize| ((c[12 + q] * t + c[8 + q]) * t + c[4 + q]) * t + c[q];
            *o = ((p(3) * s + p(2)) * s + p(1)) * s + p(0);
        }
    }

    /// The portable batched form (CPUs without AVX2 + FMA): four lookups interleaved.
    pub(super) fn eval_many_portable(&self, n: &[DVec3], out: &mut [f64]) {
        // Lanes of independent lookups side by side: one lookup is a long dependency chain
        // (division, floor, index, load, Horner), so interleaving several keeps the pipeline full.
        const LANES: usize = 4;
        for (n4, o4) in n.chunks(LANES).zip(out.chunks_mut(LANES)) {
            let loc: [_; LANES] = std::array::from_fn(|l| {
                self.locate::<false>(n4.get(l).copied().unwrap_or(DVec3::Z))
            });
            for (o, &at) in o4.iter_mut().zip(&loc) {
                *o = self.poly_at::<false>(at);
            }
        }
    }

    /// Bytes held by the coefficients.
    pub fn memory_bytes(&self) -> usize {
        self.polys.len() * std::mem::size_of::<CellPolynomial>()
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::grid::{Grid, Interp};

    /// Both compiled forms of the cell-polynomial lookup — the portable one (which the public API
    /// takes on CPUs without AVX2/FMA or when [`crate::cpu::force_portable`] says so, and which
    /// this test calls directly) and the AVX2 + FMA one when the CPU has it — equal the node-form
    /// cubic interpolant of the same values (to 2e-7: the f32 coefficients), and each other to
    /// 1e-15, here on a smooth synthetic field (even in n, like a modulus) on a coarse grid.
    #[test]
    fn portable_and_fma_forms_equal_the_node_form() {
        let cells = 5;
        let grid = Grid::CubeMap {
            cells,
            interp: Interp::Cubic,
        };
        let field = |n: DVec3| 2.0 + n.x * n.y + 0.5 * n.z.powi(4) - 0.3 * (n.x * n.z).powi(2);
        let values: Vec<f64> = grid.nodes().into_iter().map(field).collect();
        let cubic = CubicCells::new(&values, cells);
        let dirs = aniso_elastic::modulus::fibonacci_sphere(2000, 0.11);
        for n in dirs {
            let node = grid.interpolate(&values, n);
            let portable = cubic.eval_with::<false>(n);
            assert!(
                (portable / node - 1.0).abs() < 2e-7,
                "{n}: {portable} vs {node}"
            );
            #[cfg(target_arch = "x86_64")]
            if crate::cpu::simd() {
                // SAFETY: the features were detected just above.
                let fast = unsafe { cubic.eval_fma(n) };
                assert!(
                    (fast / portable - 1.0).abs() < 1e-15,
                    "{n}: {fast} vs {portable}"
                );
            }
        }
        assert!(cubic
            .eval_with::<false>(DVec3::new(f64::NAN, 1.0, 0.0))
            .is_nan());
    }

    /// The cubic cells of a smooth synthetic field on a `cells` grid (not a material: the tests
    /// that use it compare lookup forms with each other, not with a modulus).
    pub(in crate::grid) fn synthetic_cells(cells: usize) -> CubicCells {
        let grid = Grid::CubeMap {
            cells,
            interp: Interp::Cubic,
        };
        let field = |n: DVec3| 3.0 + n.x * n.y * n.z + n.y.powi(2) - 0.2 * n.z.powi(6);
        let values: Vec<f64> = grid.nodes().into_iter().map(field).collect();
        CubicCells::new(&values, cells)
    }

    /// The exact gradient of the cell polynomials equals central differences of the interpolant
    /// itself (step 1e-6 rad, which straddles a cell edge for almost no direction) on a smooth
    /// synthetic field, is tangent to the sphere, and comes with `eval`'s value to the bit; on
    /// every face and sign of the pierced axis.
    #[test]
    fn cell_gradient_equals_differences_of_the_interpolant() {
        let cells = 12;
        let grid = Grid::CubeMap {
            cells,
            interp: Interp::Cubic,
        };
        let field = |n: DVec3| 2.0 + n.x * n.y + 0.5 * n.z.powi(4) - 0.3 * (n.x * n.z).powi(2);
        let values: Vec<f64> = grid.nodes().into_iter().map(field).collect();
        let cubic = CubicCells::new(&values, cells);
        let mut worst = 0.0_f64;
        for n in aniso_elastic::modulus::fibonacci_sphere(3000, 0.29) {
            let (e, g) = cubic.eval_with_gradient(n);
            assert_eq!(e.to_bits(), cubic.eval(n).to_bits());
            let (e_portable, g_portable) = cubic.eval_with_gradient_with::<false>(n);
            assert_eq!(e_portable.to_bits(), cubic.eval_with::<false>(n).to_bits());
            assert_eq!(g_portable, g);
            assert!(
                g.dot(n).abs() < 1e-12 * g.length().max(1.0),
                "{n}: not tangent"
            );
            let (a, b) = n.any_orthonormal_pair();
            let h = 1e-6_f64;
            let d = |u: DVec3| {
                (cubic.eval((n + h * u).normalize()) - cubic.eval((n - h * u).normalize()))
                    / (2.0 * h.atan())
            };
            let fd = a * d(a) + b * d(b);
            worst = worst.max((g - fd).length() / e);
        }
        // Differences of single-precision cell values over 2e-6 rad: rounding ~1e-16 / 2e-6.
        assert!(worst < 1e-6, "gradient vs differences: {worst:e}");
        assert!(cubic
            .eval_with_gradient(DVec3::new(f64::NAN, 0.0, 1.0))
            .0
            .is_nan());
    }
}
