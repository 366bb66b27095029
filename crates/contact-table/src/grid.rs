//! Interpolation grids over contact directions (the look-up table of §4.1.2 and Appendix D).
//!
//! - [`Grid::LatLong`]: the paper's grid — equispaced α ∈ [0, 2π] and β ∈ [0, π] (eq 35b),
//!   bilinear interpolation. Its poles β = 0, π collapse a whole row of nodes onto one direction,
//!   where α is undefined; interpolation there is still continuous because every node of a pole row
//!   holds the same value.
//! - [`Grid::CubeMap`]: the direction is projected onto the face of the cube [−1, 1]³ that it
//!   pierces. Because Ẽ*(n) = Ẽ*(−n) only three faces are needed (n and −n land on the same point
//!   of the same face). Each face carries a uniform (u, v) grid with two ghost layers whose nodes are
//!   evaluated at their own (valid) directions beyond the face edge, so a stencil never crosses a
//!   face and there are no poles and no seam. Bilinear or tensor-product cubic Lagrange
//!   interpolation (fourth-order accurate, continuous).

use glam::DVec3;

/// Interpolation within a cube-map face.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Interp {
    Bilinear,
    Cubic,
}

/// A grid of contact directions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Grid {
    /// `n_alpha` intervals in α ∈ [0, 2π] and `n_beta` intervals in β ∈ [0, π]; nodes include both
    /// ends ((n_alpha + 1) × (n_beta + 1) values).
    LatLong { n_alpha: usize, n_beta: usize },
    /// `cells` intervals per face side, on 3 faces, with [`GHOST`] ghost layers.
    CubeMap { cells: usize, interp: Interp },
}

/// Ghost layers around each cube-map face.
pub const GHOST: usize = 2;

impl Grid {
    /// Checks the resolution is usable (at least 2 cells, at most 4096).
    pub fn validate(&self) -> Result<(), String> {
        let ok = |n: usize| (2..=4096).contains(&n);
        match *self {
            Grid::LatLong { n_alpha, n_beta } if ok(n_alpha) && ok(n_beta) => Ok(()),
            Grid::CubeMap { cells, .. } if ok(cells) => Ok(()),
            g => Err(format!("grid resolution out of range 2..=4096: {g:?}")),
        }
    }

    /// Number of stored values.
    pub fn len(&self) -> usize {
        match *self {
            Grid::LatLong { n_alpha, n_beta } => (n_alpha + 1) * (n_beta + 1),
            Grid::CubeMap { cells, .. } => 3 * (cells + 1 + 2 * GHOST).pow(2),
        }
    }

    /// Always false: a grid has at least one node.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The direction of every node, in storage order.
    pub fn nodes(&self) -> Vec<DVec3> {
        match *self {
            Grid::LatLong { n_alpha, n_beta } => {
                let mut v = Vec::with_capacity(self.len());
                for j in 0..=n_beta {
                    let beta = std::f64::consts::PI * j as f64 / n_beta as f64;
                    for i in 0..=n_alpha {
                        let alpha = std::f64::consts::TAU * i as f64 / n_alpha as f64;
                        // Pole rows hold the exact pole direction.
                        let n = if j == 0 {
                            DVec3::Z
                        } else if j == n_beta {
                            -DVec3::Z
                        } else {
                            aniso_elastic::modulus::normal_from_angles(alpha, beta)
                        };
                        v.push(n);
                    }
                }
                v
            }
            Grid::CubeMap { cells, .. } => {
                let side = cells + 1 + 2 * GHOST;
                let h = 2.0 / cells as f64;
                let mut v = Vec::with_capacity(self.len());
                for face in 0..3 {
                    let (k, a, b) = FACE_AXES[face];
                    for j in 0..side {
                        let vv = -1.0 + h * (j as f64 - GHOST as f64);
                        for i in 0..side {
                            let uu = -1.0 + h * (i as f64 - GHOST as f64);
                            let mut n = [0.0; 3];
                            n[k] = 1.0;
                            n[a] = uu;
                            n[b] = vv;
                            v.push(DVec3::from_array(n).normalize());
                        }
                    }
                }
                v
            }
        }
    }

    /// Interpolates `values` (in [`Grid::nodes`] order) at the unit direction `n`.
    #[inline(always)]
    pub fn interpolate(&self, values: &[f64], n: DVec3) -> f64 {
        match *self {
            Grid::LatLong { n_alpha, n_beta } => latlong(values, n_alpha, n_beta, n),
            Grid::CubeMap {
                cells,
                interp: Interp::Cubic,
            } => cube_cubic(values, cells, n),
            Grid::CubeMap {
                cells,
                interp: Interp::Bilinear,
            } => cube_bilinear(values, cells, n),
        }
    }
}

/// (pierced axis k, u axis, v axis) of the three faces, cyclic.
const FACE_AXES: [(usize, usize, usize); 3] = [(0, 1, 2), (1, 2, 0), (2, 0, 1)];

#[inline]
fn latlong(values: &[f64], n_alpha: usize, n_beta: usize, n: DVec3) -> f64 {
    let (alpha, beta) = aniso_elastic::modulus::angles_from_normal(n);
    let alpha = if alpha < 0.0 {
        alpha + std::f64::consts::TAU
    } else {
        alpha
    };
    let x = alpha / std::f64::consts::TAU * n_alpha as f64;
    let y = beta / std::f64::consts::PI * n_beta as f64;
    let i = (x as i32 as usize).min(n_alpha - 1);
    let j = (y as i32 as usize).min(n_beta - 1);
    let (tx, ty) = (x - i as f64, y - j as f64);
    let row = n_alpha + 1;
    let v00 = values[j * row + i];
    let v10 = values[j * row + i + 1];
    let v01 = values[(j + 1) * row + i];
    let v11 = values[(j + 1) * row + i + 1];
    (1.0 - ty) * ((1.0 - tx) * v00 + tx * v10) + ty * ((1.0 - tx) * v01 + tx * v11)
}

/// Face, and continuous grid coordinates (x, y) measured in cells from the first ghost node
/// (both ≥ GHOST − ε, so truncation toward zero is the floor). Branch-free face selection: random
/// contact normals would make a branch unpredictable.
#[inline(always)]
fn face_coords(n: DVec3, cells: usize) -> (usize, f64, f64) {
    let a = n.abs();
    let x_wins = a.x >= a.y && a.x >= a.z;
    let y_wins = !x_wins && a.y >= a.z;
    let face = if x_wins {
        0
    } else if y_wins {
        1
    } else {
        2
    };
    // Select (k, u, v) components without indexing by a runtime face.
    let k = if x_wins {
        n.x
    } else if y_wins {
        n.y
    } else {
        n.z
    };
    let u = if x_wins {
        n.y
    } else if y_wins {
        n.z
    } else {
        n.x
    };
    let v = if x_wins {
        n.z
    } else if y_wins {
        n.x
    } else {
        n.y
    };
    let inv = 1.0 / k;
    let scale = 0.5 * cells as f64;
    let off = scale + GHOST as f64;
    (face, u * inv * scale + off, v * inv * scale + off)
}

#[inline(always)]
fn cube_bilinear(values: &[f64], cells: usize, n: DVec3) -> f64 {
    let side = cells + 1 + 2 * GHOST;
    let (face, x, y) = face_coords(n, cells);
    let i = (x as i32 as usize).min(cells + GHOST - 1);
    let j = (y as i32 as usize).min(cells + GHOST - 1);
    let (tx, ty) = (x - i as f64, y - j as f64);
    let base = face * side * side + j * side + i;
    let v = &values[base..base + side + 2];
    let (v00, v10, v01, v11) = (v[0], v[1], v[side], v[side + 1]);
    (1.0 - ty) * ((1.0 - tx) * v00 + tx * v10) + ty * ((1.0 - tx) * v01 + tx * v11)
}

/// Cubic Lagrange weights for nodes −1, 0, 1, 2 at t ∈ [0, 1].
#[inline(always)]
fn lagrange4(t: f64) -> [f64; 4] {
    let (tm1, tm2, tp1) = (t - 1.0, t - 2.0, t + 1.0);
    [
        -t * tm1 * tm2 * (1.0 / 6.0),
        tp1 * tm1 * tm2 * 0.5,
        -tp1 * t * tm2 * 0.5,
        tp1 * t * tm1 * (1.0 / 6.0),
    ]
}

#[inline(always)]
fn cube_cubic(values: &[f64], cells: usize, n: DVec3) -> f64 {
    let side = cells + 1 + 2 * GHOST;
    let (face, x, y) = face_coords(n, cells);
    // The cell [i, i+1] with i in GHOST..GHOST+cells−1: the stencil i−1 … i+2 stays in the ghosts.
    let i = (x as i32 as usize).max(GHOST).min(GHOST + cells - 1);
    let j = (y as i32 as usize).max(GHOST).min(GHOST + cells - 1);
    let wx = lagrange4(x - i as f64);
    let wy = lagrange4(y - j as f64);
    let base = face * side * side + (j - 1) * side + (i - 1);
    // One bounds check for the whole 4 × 4 stencil.
    let block = &values[base..base + 3 * side + 4];
    let mut acc = 0.0;
    for (r, wyr) in wy.iter().enumerate() {
        let row: &[f64; 4] = block[r * side..r * side + 4].try_into().unwrap();
        acc += wyr * (wx[0] * row[0] + wx[1] * row[1] + wx[2] * row[2] + wx[3] * row[3]);
    }
    acc
}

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
    // the whole array first (`c.map(f64::from)`) compiled to a copy and doubled the lookup.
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

/// [`horner`] with FMA, four lanes at once: the rows of t-powers are widened four coefficients at
/// a time and the Horner steps in t run on all four s-powers together. The same operations in the
/// same order as `horner::<true>`, so the same result to the bit (IEEE lanes are independent).
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn horner_avx2(c: &CellPolynomial, t: f64, s: f64) -> f64 {
    use std::arch::x86_64::*;
    // `CellPolynomial` is 64-byte aligned, so each row of four f32 is 16-byte aligned.
    let p = c.0.as_ptr();
    let row = |k: usize| _mm256_cvtps_pd(_mm_load_ps(p.add(4 * k)));
    let tv = _mm256_set1_pd(t);
    let pv = _mm256_fmadd_pd(
        _mm256_fmadd_pd(_mm256_fmadd_pd(row(3), tv, row(2)), tv, row(1)),
        tv,
        row(0),
    );
    let mut q = [0.0; 4];
    _mm256_storeu_pd(q.as_mut_ptr(), pv);
    q[3].mul_add(s, q[2]).mul_add(s, q[1]).mul_add(s, q[0])
}

/// The 4 × 4 transpose of four registers: element q of the result's register p is element p of
/// register q.
///
/// # Safety
/// The CPU must support AVX2 and FMA (the compilation of its callers).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn transpose4(r: [std::arch::x86_64::__m256d; 4]) -> [std::arch::x86_64::__m256d; 4] {
    use std::arch::x86_64::*;
    let (t0, t1) = (
        _mm256_unpacklo_pd(r[0], r[1]),
        _mm256_unpackhi_pd(r[0], r[1]),
    );
    let (t2, t3) = (
        _mm256_unpacklo_pd(r[2], r[3]),
        _mm256_unpackhi_pd(r[2], r[3]),
    );
    [
        _mm256_permute2f128_pd::<0x20>(t0, t2),
        _mm256_permute2f128_pd::<0x20>(t1, t3),
        _mm256_permute2f128_pd::<0x31>(t0, t2),
        _mm256_permute2f128_pd::<0x31>(t1, t3),
    ]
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
/// so that a cell is one 64-byte cache line and the default table's cells take 768 KiB, which fits
/// common L2 caches (f64 would take 1.5 MiB; on this machine's 2 MiB L2 the two measured the same
/// within noise). The rounding (≤ 6e-8 relative per coefficient) is below the interpolation error
/// (5e-7).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct CellPolynomial([f32; 16]);

/// The cubic cube-map interpolant of [`Grid::CubeMap`] with [`Interp::Cubic`], rewritten once per
/// table as one bicubic polynomial per cell (Aᵀ V A, with A the Lagrange weights' power-basis
/// coefficients and V the cell's 4 × 4 stencil). It is the same polynomial as the node form, so
/// lookups agree with [`Grid::interpolate`] to rounding (≤ 1e-15 relative, test
/// `cell_polynomials_equal_the_node_interpolant`), but a lookup is one cache line and 15 fused
/// Horner steps instead of 16 scattered loads and 8 weights.
#[derive(Clone, Debug, PartialEq)]
pub struct CubicCells {
    cells: usize,
    polys: Vec<CellPolynomial>,
}

/// Four directions located on the cube map, lane by lane ([`CubicCells::frame4_avx2`]).
#[cfg(target_arch = "x86_64")]
struct Frame4 {
    /// All-ones where the x face is pierced, and where the z face is.
    x_wins: std::arch::x86_64::__m256d,
    z_wins: std::arch::x86_64::__m256d,
    /// The pierced component and the face's two, cyclic from the pierced axis.
    k: std::arch::x86_64::__m256d,
    u: std::arch::x86_64::__m256d,
    v: std::arch::x86_64::__m256d,
    /// Local coordinates in the cell.
    t: std::arch::x86_64::__m256d,
    s: std::arch::x86_64::__m256d,
    cell: [i32; 4],
}

impl CubicCells {
    /// From the node values of a `CubeMap { cells, interp: Cubic }` grid (in [`Grid::nodes`]
    /// order; the length is the caller's invariant).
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
    unsafe fn eval_fma(&self, n: DVec3) -> f64 {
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

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn eval_many_with_gradient_fma(&self, n: &[DVec3], out: &mut [f64], grad: &mut [DVec3]) {
        for ((n4, o4), g4) in n.chunks(4).zip(out.chunks_mut(4)).zip(grad.chunks_mut(4)) {
            // The last group padded with +z, as in `eval_many`.
            let mut pad = [DVec3::Z; 4];
            pad[..n4.len()].copy_from_slice(n4);
            let (v, g) = self.gradient4_avx2(&pad);
            o4.copy_from_slice(&v[..o4.len()]);
            g4.copy_from_slice(&g[..g4.len()]);
        }
    }

    /// [`CubicCells::eval_with_gradient`]; `FAST` as in [`CubicCells::eval_with`], whose value
    /// (same cell, same (t, s), same polynomial evaluation) it returns.
    #[inline(always)]
    fn eval_with_gradient_with<const FAST: bool>(&self, n: DVec3) -> (f64, DVec3) {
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
    /// (the largest |component|, ties to the lower axis as in [`Grid::interpolate`]) indexes the
    /// cyclic component list [x, y, z, x, y] for (k, u, v); the clamped floor becomes an integer by
    /// the 1.5·2⁵² trick (exact for 0 ≤ i < 2³¹) instead of a saturating conversion.
    #[inline(always)]
    fn eval_with<const FAST: bool>(&self, n: DVec3) -> f64 {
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
    /// share the lanes of one register throughout ([`CubicCells::locate4_avx2`], then
    /// [`CubicCells::poly4_avx2`], with the same IEEE operations in the same order as `eval`; the last group is
    /// padded, so a short batch — a DEM chunk holds a few dozen contacts — wastes little); elsewhere
    /// four portable lookups are interleaved. Throughput: docs/tables.md.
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

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn eval_many_fma(&self, n: &[DVec3], out: &mut [f64]) {
        // In blocks of `GROUPS` groups of four: first every group's cells and local coordinates,
        // then every group's polynomials. A group's cell loads wait for its long arithmetic
        // chain (division, floors, index); with the chains of a whole block done first, the
        // loads of many groups are in flight at once instead of about three.
        const GROUPS: usize = 16;
        let mut cell = [[0i32; 4]; GROUPS];
        let mut ts = [[[0.0; 4]; 2]; GROUPS];
        for (nb, ob) in n.chunks(4 * GROUPS).zip(out.chunks_mut(4 * GROUPS)) {
            let groups = nb.len().div_ceil(4);
            for (g, n4) in nb.chunks(4).enumerate() {
                let n4: [DVec3; 4] = if n4.len() == 4 {
                    n4.try_into().expect("four directions")
                } else {
                    // The last group padded with +z, rather than scalar lookups.
                    let mut pad = [DVec3::Z; 4];
                    pad[..n4.len()].copy_from_slice(n4);
                    pad
                };
                (cell[g], ts[g]) = self.locate4_avx2(&n4);
            }
            for (g, o4) in ob.chunks_mut(4).enumerate().take(groups) {
                let r = self.poly4_avx2(&cell[g], &ts[g]);
                o4.copy_from_slice(&r[..o4.len()]);
            }
        }
    }

    /// [`CubicCells::locate`] for four directions in the lanes of AVX2 registers: the cells
    /// (clamped into range for any input) and the local coordinates [t, s]. The 3 × 4 components
    /// are transposed to x, y, z registers (9 shuffles); face, division, floors and cell index
    /// are then one instruction each for all four.
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn locate4_avx2(&self, n: &[DVec3; 4]) -> ([i32; 4], [[f64; 4]; 2]) {
        use std::arch::x86_64::*;
        let f = self.frame4_avx2(n);
        let mut ts = [[0.0; 4]; 2];
        _mm256_storeu_pd(ts[0].as_mut_ptr(), f.t);
        _mm256_storeu_pd(ts[1].as_mut_ptr(), f.s);
        (f.cell, ts)
    }

    /// The steps of [`CubicCells::locate4_avx2`], with what the gradient needs besides the cell
    /// and (t, s): the face masks and the pierced and face components (k, u, v) of each lane.
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn frame4_avx2(&self, n: &[DVec3; 4]) -> Frame4 {
        use std::arch::x86_64::*;
        // a = [x0 y0 z0 x1], b = [y1 z1 x2 y2], c = [z2 x3 y3 z3] (DVec3 is three packed f64).
        let base = n.as_ptr() as *const f64;
        let (a, b, c) = (
            _mm256_loadu_pd(base),
            _mm256_loadu_pd(base.add(4)),
            _mm256_loadu_pd(base.add(8)),
        );
        let p = _mm256_permute2f128_pd::<0x30>(a, b); // x0 y0 x2 y2
        let q = _mm256_permute2f128_pd::<0x21>(a, c); // z0 x1 z2 x3
        let r = _mm256_permute2f128_pd::<0x30>(b, c); // y1 z1 y3 z3
        let nx = _mm256_blend_pd::<0b1010>(p, q);
        let ny = _mm256_shuffle_pd::<0b0101>(p, r);
        let nz = _mm256_blend_pd::<0b1010>(q, r);
        // Face: x wins on ties with y and z, then y on ties with z (as in `locate`).
        let sign = _mm256_set1_pd(-0.0);
        let (ax, ay, az) = (
            _mm256_andnot_pd(sign, nx),
            _mm256_andnot_pd(sign, ny),
            _mm256_andnot_pd(sign, nz),
        );
        let x_wins = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_GE_OQ>(ax, ay),
            _mm256_cmp_pd::<_CMP_GE_OQ>(ax, az),
        );
        let z_wins = _mm256_andnot_pd(x_wins, _mm256_cmp_pd::<_CMP_LT_OQ>(ay, az));
        // (k, u, v) = (x, y, z), (y, z, x) or (z, x, y).
        let k = _mm256_blendv_pd(_mm256_blendv_pd(ny, nz, z_wins), nx, x_wins);
        let u = _mm256_blendv_pd(_mm256_blendv_pd(nz, nx, z_wins), ny, x_wins);
        let v = _mm256_blendv_pd(_mm256_blendv_pd(nx, ny, z_wins), nz, x_wins);
        let cells = self.cells as f64;
        let half = _mm256_set1_pd(0.5 * cells);
        let scale = _mm256_div_pd(half, k);
        // Unfused, as in `locate`.
        let x = _mm256_add_pd(_mm256_mul_pd(u, scale), half);
        let y = _mm256_add_pd(_mm256_mul_pd(v, scale), half);
        // max(NaN, 0) is 0 here (the second operand), so the index is in range for any input; a
        // NaN direction still gives NaN through t or s (every face reads all three components
        // unless x wins, which no comparison with NaN allows).
        let (zero, last) = (_mm256_setzero_pd(), _mm256_set1_pd(cells - 1.0));
        let xf = _mm256_min_pd(_mm256_max_pd(_mm256_floor_pd(x), zero), last);
        let yf = _mm256_min_pd(_mm256_max_pd(_mm256_floor_pd(y), zero), last);
        let (t, s) = (_mm256_sub_pd(x, xf), _mm256_sub_pd(y, yf));
        let one = _mm256_set1_pd(1.0);
        let face = _mm256_add_pd(_mm256_andnot_pd(x_wins, one), _mm256_and_pd(z_wins, one));
        let cv = _mm256_set1_pd(cells);
        // (face · cells + j) · cells + i: small integers, exact in f64.
        let cell = _mm256_fmadd_pd(_mm256_fmadd_pd(face, cv, yf), cv, xf);
        let mut idx = [0i32; 4];
        _mm_storeu_si128(idx.as_mut_ptr() as *mut __m128i, _mm256_cvtpd_epi32(cell));
        debug_assert!(idx.iter().all(|&i| (i as usize) < self.polys.len()));
        Frame4 {
            x_wins,
            z_wins,
            k,
            u,
            v,
            t,
            s,
            cell: idx,
        }
    }

    /// [`CubicCells::eval_with_gradient`] for four directions, the same IEEE operations lane by
    /// lane: the value by [`CubicCells::poly4_avx2`], ∂P/∂t and ∂P/∂s by the scalar form's
    /// unfused Horner steps (over a cell's rows for ∂P/∂t and its columns for ∂P/∂s, then a
    /// transpose across the lanes), then the face's components.
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn gradient4_avx2(&self, n: &[DVec3; 4]) -> ([f64; 4], [DVec3; 4]) {
        use std::arch::x86_64::*;
        let f = self.frame4_avx2(n);
        let mut ts = [[0.0; 4]; 2];
        _mm256_storeu_pd(ts[0].as_mut_ptr(), f.t);
        _mm256_storeu_pd(ts[1].as_mut_ptr(), f.s);
        let value = self.poly4_avx2(&f.cell, &ts);
        let (three, two) = (_mm256_set1_pd(3.0), _mm256_set1_pd(2.0));
        // (3 c₃ x + 2 c₂) x + c₁, unfused, for vectors of coefficients c₃, c₂, c₁.
        let d_row = |c3: __m256d, c2: __m256d, c1: __m256d, x: __m256d| {
            _mm256_add_pd(
                _mm256_mul_pd(
                    _mm256_add_pd(
                        _mm256_mul_pd(_mm256_mul_pd(three, c3), x),
                        _mm256_mul_pd(two, c2),
                    ),
                    x,
                ),
                c1,
            )
        };
        // Lane l's dt_row(q) over q and ds_row(p) over p.
        let mut dt_rows = [_mm256_setzero_pd(); 4];
        let mut ds_rows = [_mm256_setzero_pd(); 4];
        for lane in 0..4 {
            // SAFETY: `frame4_avx2` returns cells below polys.len().
            let c = self.polys.get_unchecked(f.cell[lane] as usize).0.as_ptr();
            let row = |p: usize| _mm256_cvtps_pd(_mm_load_ps(c.add(4 * p)));
            let rows = [row(0), row(1), row(2), row(3)];
            let cols = transpose4(rows);
            let (tl, sl) = (_mm256_set1_pd(ts[0][lane]), _mm256_set1_pd(ts[1][lane]));
            dt_rows[lane] = d_row(rows[3], rows[2], rows[1], tl);
            ds_rows[lane] = d_row(cols[3], cols[2], cols[1], sl);
        }
        // Across the lanes: dq[q] is every lane's dt_row(q), dp[p] every lane's ds_row(p).
        let (dq, dp) = (transpose4(dt_rows), transpose4(ds_rows));
        let horner = |c: [__m256d; 4], x: __m256d| {
            let step = |acc: __m256d, c: __m256d| _mm256_add_pd(_mm256_mul_pd(acc, x), c);
            step(step(step(c[3], c[2]), c[1]), c[0])
        };
        let half = _mm256_set1_pd(0.5 * self.cells as f64);
        let pt = horner(dq, f.s);
        let ps = horner(dp, f.t);
        let dt = _mm256_div_pd(_mm256_mul_pd(pt, half), f.k);
        let ds = _mm256_div_pd(_mm256_mul_pd(ps, half), f.k);
        // Negation flips the sign bit, as the scalar `-`.
        let gk = _mm256_xor_pd(
            _mm256_set1_pd(-0.0),
            _mm256_add_pd(
                _mm256_mul_pd(dt, _mm256_div_pd(f.u, f.k)),
                _mm256_mul_pd(ds, _mm256_div_pd(f.v, f.k)),
            ),
        );
        // (g_k, g_u, g_v) = (gk, dt, ds) back to x, y, z: face x (k, u, v) = (x, y, z), face y
        // (y, z, x), face z (z, x, y).
        let pick = |on_x: __m256d, on_y: __m256d, on_z: __m256d| {
            _mm256_blendv_pd(_mm256_blendv_pd(on_y, on_z, f.z_wins), on_x, f.x_wins)
        };
        let (gx, gy, gz) = (pick(gk, ds, dt), pick(dt, gk, ds), pick(ds, dt, gk));
        let mut g = [[0.0; 4]; 3];
        _mm256_storeu_pd(g[0].as_mut_ptr(), gx);
        _mm256_storeu_pd(g[1].as_mut_ptr(), gy);
        _mm256_storeu_pd(g[2].as_mut_ptr(), gz);
        let grad = std::array::from_fn(|l| DVec3::new(g[0][l], g[1][l], g[2][l]));
        (value, grad)
    }

    /// [`horner_avx2`] for four cells and local coordinates from [`CubicCells::locate4_avx2`]:
    /// each lane's cell is Horner-evaluated in t over its four rows (4 widening loads, 3 FMAs); a
    /// 4 × 4 transpose then lines the four lanes' s-polynomials up so the Horner step in s is 3
    /// FMAs for all four.
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA, and every cell must be below `polys.len()` (as
    /// `locate4_avx2` returns them).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn poly4_avx2(&self, idx: &[i32; 4], ts: &[[f64; 4]; 2]) -> [f64; 4] {
        use std::arch::x86_64::*;
        let (t, s) = (
            _mm256_loadu_pd(ts[0].as_ptr()),
            _mm256_loadu_pd(ts[1].as_ptr()),
        );
        // Horner in t over the rows of one lane's cell: the four s-coefficients Σ_p c[4p+q] tᵖ.
        let rows = |lane: usize, tl: __m256d| {
            // SAFETY: the caller's contract: the index is below polys.len().
            let c = self.polys.get_unchecked(idx[lane] as usize).0.as_ptr();
            let row = |k: usize| _mm256_cvtps_pd(_mm_load_ps(c.add(4 * k)));
            _mm256_fmadd_pd(
                _mm256_fmadd_pd(_mm256_fmadd_pd(row(3), tl, row(2)), tl, row(1)),
                tl,
                row(0),
            )
        };
        let r0 = rows(0, _mm256_permute4x64_pd::<0x00>(t));
        let r1 = rows(1, _mm256_permute4x64_pd::<0x55>(t));
        let r2 = rows(2, _mm256_permute4x64_pd::<0xAA>(t));
        let r3 = rows(3, _mm256_permute4x64_pd::<0xFF>(t));
        // Transpose: sq[q] holds the four lanes' coefficient of s^q.
        let [s0, s1, s2, s3] = transpose4([r0, r1, r2, r3]);
        let val = _mm256_fmadd_pd(_mm256_fmadd_pd(_mm256_fmadd_pd(s3, s, s2), s, s1), s, s0);
        let mut out = [0.0; 4];
        _mm256_storeu_pd(out.as_mut_ptr(), val);
        out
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
    fn eval_many_f32_portable(&self, n: &[[f32; 4]], out: &mut [f32]) {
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

    /// [`CubicCells::eval_many_f32`] with AVX2 + FMA: blocks of eight groups of eight, every
    /// group's cells first and then every group's polynomials (as in `eval_many_fma`, so that the
    /// cell loads of a whole block are in flight together); a last partial group is padded with
    /// +z.
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) unsafe fn eval_many_f32_avx2(&self, n: &[[f32; 4]], out: &mut [f32]) {
        const GROUPS: usize = 8;
        let mut cell = [[0i32; 8]; GROUPS];
        let mut ts = [[[0.0f32; 8]; 2]; GROUPS];
        for (nb, ob) in n.chunks(8 * GROUPS).zip(out.chunks_mut(8 * GROUPS)) {
            let groups = nb.len().div_ceil(8);
            for (g, n8) in nb.chunks(8).enumerate() {
                if n8.len() == 8 {
                    (cell[g], ts[g]) = self.locate8_f32(n8.try_into().expect("eight"));
                } else {
                    let mut pad = [[0.0, 0.0, 1.0, 0.0]; 8];
                    pad[..n8.len()].copy_from_slice(n8);
                    (cell[g], ts[g]) = self.locate8_f32(&pad);
                }
            }
            for (g, o8) in ob.chunks_mut(8).enumerate().take(groups) {
                let r = self.poly8_f32(&cell[g], &ts[g]);
                if o8.len() == 8 {
                    o8.copy_from_slice(&r);
                } else {
                    o8.copy_from_slice(&r[..o8.len()]);
                }
            }
        }
    }

    /// The cells (in range for any input) and local coordinates [t, s] of eight directions, in
    /// f32 lanes: the 8 × 4 components are transposed to x, y, z registers (four loads, four
    /// insertions, six shuffles), then the steps of [`CubicCells::locate`] run once for all eight.
    /// The in-face index j·cells + i is formed in f32, exact below 2²⁴ (cells ≤ 4096).
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn locate8_f32(&self, n: &[[f32; 4]; 8]) -> ([i32; 8], [[f32; 8]; 2]) {
        use std::arch::x86_64::*;
        let p = n.as_ptr() as *const f32;
        // Directions a and b in the low and high halves of one register.
        let pair = |a: usize, b: usize| {
            _mm256_insertf128_ps::<1>(
                _mm256_castps128_ps256(_mm_loadu_ps(p.add(4 * a))),
                _mm_loadu_ps(p.add(4 * b)),
            )
        };
        let (a, b, c, d) = (pair(0, 4), pair(1, 5), pair(2, 6), pair(3, 7));
        // A 4 × 4 transpose in each half: lanes 0–3 and 4–7 in order.
        let (t0, t1) = (_mm256_unpacklo_ps(a, b), _mm256_unpacklo_ps(c, d));
        let t2 = _mm256_unpackhi_ps(a, b);
        let t3 = _mm256_unpackhi_ps(c, d);
        let nx = _mm256_shuffle_ps::<0x44>(t0, t1);
        let ny = _mm256_shuffle_ps::<0xEE>(t0, t1);
        let nz = _mm256_shuffle_ps::<0x44>(t2, t3);
        let sign = _mm256_set1_ps(-0.0);
        let (ax, ay, az) = (
            _mm256_andnot_ps(sign, nx),
            _mm256_andnot_ps(sign, ny),
            _mm256_andnot_ps(sign, nz),
        );
        let x_wins = _mm256_and_ps(
            _mm256_cmp_ps::<_CMP_GE_OQ>(ax, ay),
            _mm256_cmp_ps::<_CMP_GE_OQ>(ax, az),
        );
        let z_wins = _mm256_andnot_ps(x_wins, _mm256_cmp_ps::<_CMP_LT_OQ>(ay, az));
        let k = _mm256_blendv_ps(_mm256_blendv_ps(ny, nz, z_wins), nx, x_wins);
        let u = _mm256_blendv_ps(_mm256_blendv_ps(nz, nx, z_wins), ny, x_wins);
        let v = _mm256_blendv_ps(_mm256_blendv_ps(nx, ny, z_wins), nz, x_wins);
        let cells = self.cells as f32;
        let half = _mm256_set1_ps(0.5 * cells);
        let scale = _mm256_div_ps(half, k);
        let x = _mm256_fmadd_ps(u, scale, half);
        let y = _mm256_fmadd_ps(v, scale, half);
        // max(NaN, 0) is 0 (the second operand), so the cell is in range for any input.
        let (zero, last) = (_mm256_setzero_ps(), _mm256_set1_ps(cells - 1.0));
        let xf = _mm256_min_ps(_mm256_max_ps(_mm256_floor_ps(x), zero), last);
        let yf = _mm256_min_ps(_mm256_max_ps(_mm256_floor_ps(y), zero), last);
        let within = _mm256_cvttps_epi32(_mm256_fmadd_ps(yf, _mm256_set1_ps(cells), xf));
        // Face offsets 0, c², 2c²: c² for "not x", plus c² for "z".
        let face_cells = _mm256_set1_epi32((self.cells * self.cells) as i32);
        let offset = _mm256_add_epi32(
            _mm256_andnot_si256(_mm256_castps_si256(x_wins), face_cells),
            _mm256_and_si256(_mm256_castps_si256(z_wins), face_cells),
        );
        let mut idx = [0i32; 8];
        _mm256_storeu_si256(
            idx.as_mut_ptr() as *mut __m256i,
            _mm256_add_epi32(within, offset),
        );
        debug_assert!(idx.iter().all(|&i| (i as usize) < self.polys.len()));
        let mut ts = [[0.0f32; 8]; 2];
        _mm256_storeu_ps(ts[0].as_mut_ptr(), _mm256_sub_ps(x, xf));
        _mm256_storeu_ps(ts[1].as_mut_ptr(), _mm256_sub_ps(y, yf));
        (idx, ts)
    }

    /// The polynomials of eight cells at their (t, s), in f32: lanes l and l + 4 share a
    /// register, whose halves run the Horner steps in t over their cell's rows (4 loads, 4
    /// insertions, 3 FMAs per pair); a 4 × 4 transpose in each half lines the s-polynomials up for
    /// 3 FMAs over all eight.
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA, and every cell must be below `polys.len()` (as
    /// `locate8_f32` returns them).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn poly8_f32(&self, idx: &[i32; 8], ts: &[[f32; 8]; 2]) -> [f32; 8] {
        use std::arch::x86_64::*;
        let t = _mm256_loadu_ps(ts[0].as_ptr());
        let s = _mm256_loadu_ps(ts[1].as_ptr());
        let pair = |l: usize, tl: __m256| {
            // SAFETY: the caller's contract: the indices are below polys.len(). A cell is
            // 64-byte aligned, so each row of four f32 is 16-byte aligned.
            let a = self.polys.get_unchecked(idx[l] as usize).0.as_ptr();
            let b = self.polys.get_unchecked(idx[l + 4] as usize).0.as_ptr();
            let row = |k: usize| {
                _mm256_insertf128_ps::<1>(
                    _mm256_castps128_ps256(_mm_load_ps(a.add(4 * k))),
                    _mm_load_ps(b.add(4 * k)),
                )
            };
            _mm256_fmadd_ps(
                _mm256_fmadd_ps(_mm256_fmadd_ps(row(3), tl, row(2)), tl, row(1)),
                tl,
                row(0),
            )
        };
        // t of lanes (l, l + 4) broadcast to their halves.
        let r0 = pair(0, _mm256_shuffle_ps::<0x00>(t, t));
        let r1 = pair(1, _mm256_shuffle_ps::<0x55>(t, t));
        let r2 = pair(2, _mm256_shuffle_ps::<0xAA>(t, t));
        let r3 = pair(3, _mm256_shuffle_ps::<0xFF>(t, t));
        let (t0, t1) = (_mm256_unpacklo_ps(r0, r1), _mm256_unpacklo_ps(r2, r3));
        let (t2, t3) = (_mm256_unpackhi_ps(r0, r1), _mm256_unpackhi_ps(r2, r3));
        let s0 = _mm256_shuffle_ps::<0x44>(t0, t1);
        let s1 = _mm256_shuffle_ps::<0xEE>(t0, t1);
        let s2 = _mm256_shuffle_ps::<0x44>(t2, t3);
        let s3 = _mm256_shuffle_ps::<0xEE>(t2, t3);
        let val = _mm256_fmadd_ps(_mm256_fmadd_ps(_mm256_fmadd_ps(s3, s, s2), s, s1), s, s0);
        let mut out = [0.0f32; 8];
        _mm256_storeu_ps(out.as_mut_ptr(), val);
        out
    }

    /// The portable batched form (CPUs without AVX2 + FMA): four lookups interleaved.
    fn eval_many_portable(&self, n: &[DVec3], out: &mut [f64]) {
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
mod tests {
    use super::*;

    /// Both compiled forms of the cell-polynomial lookup — the portable one (used on CPUs without
    /// AVX2/FMA, so never taken by the public API on this machine) and the AVX2 + FMA one when the
    /// CPU has it — equal the node-form cubic interpolant of the same values, here a smooth
    /// synthetic field (even in n, like a modulus) on a coarse grid.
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
    fn synthetic_cells(cells: usize) -> CubicCells {
        let grid = Grid::CubeMap {
            cells,
            interp: Interp::Cubic,
        };
        let field = |n: DVec3| 3.0 + n.x * n.y * n.z + n.y.powi(2) - 0.2 * n.z.powi(6);
        let values: Vec<f64> = grid.nodes().into_iter().map(field).collect();
        CubicCells::new(&values, cells)
    }

    /// Both single-precision forms — the portable one (CPUs without AVX2 + FMA) and the AVX2
    /// lanes — stay within 3e-7 of the f64 lookup on a smooth synthetic field, at random
    /// directions, face ties and cell boundaries, with every remainder of the eight lanes.
    #[test]
    fn f32_forms_agree_with_the_f64_lookup() {
        let cells = 24;
        let cubic = synthetic_cells(cells);
        let mut dirs = aniso_elastic::modulus::fibonacci_sphere(3001, 0.19);
        for i in 0..=cells {
            let u = -1.0 + 2.0 * i as f64 / cells as f64;
            dirs.push(DVec3::new(u, -1.0, 0.5 * u).normalize());
            dirs.push(DVec3::new(1.0, 1.0, u).normalize());
        }
        let d32: Vec<[f32; 4]> = dirs
            .iter()
            .map(|n| [n.x as f32, n.y as f32, n.z as f32, 0.0])
            .collect();
        for len in [d32.len(), d32.len() - 1, d32.len() - 5, 7] {
            let mut out = vec![0.0f32; len];
            cubic.eval_many_f32_portable(&d32[..len], &mut out);
            let mut forms = vec![("portable", out)];
            #[cfg(target_arch = "x86_64")]
            if crate::cpu::simd() {
                let mut out = vec![0.0f32; len];
                // SAFETY: the features were detected just above.
                unsafe { cubic.eval_many_f32_avx2(&d32[..len], &mut out) };
                forms.push(("avx2", out));
            }
            for (form, out) in forms {
                for (n, &o) in dirs.iter().zip(&out) {
                    let exact = cubic.eval(*n);
                    let rel = (f64::from(o) / exact - 1.0).abs();
                    assert!(rel < 3e-7, "{form} at {n}: {o} vs {exact}");
                }
            }
        }
        let mut out = [0.0f32; 2];
        cubic.eval_many_f32_portable(&[[0.0, 0.0, 1.0, 0.0], [f32::NAN, 0.0, 1.0, 0.0]], &mut out);
        assert!(out[0].is_finite() && out[1].is_nan(), "{out:?}");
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

    /// Fibonacci directions plus those where the face or the cell changes: the ties |x| = |y|,
    /// |y| = |z|, |x| = |y| = |z| with every sign, the axes, and the cell boundaries of a
    /// `cells` grid on one face.
    fn tie_directions(cells: usize) -> Vec<DVec3> {
        let mut dirs = aniso_elastic::modulus::fibonacci_sphere(1001, 0.37);
        for (a, b, c) in [
            (1.0, 1.0, 0.3),
            (0.2, 1.0, 1.0),
            (1.0, 1.0, 1.0),
            (1.0, 0.0, 0.0),
        ] {
            for sx in [-1.0, 1.0] {
                for sy in [-1.0, 1.0] {
                    for sz in [-1.0, 1.0] {
                        for perm in 0..3 {
                            let v = [sx * a, sy * b, sz * c];
                            let v = DVec3::new(v[perm], v[(perm + 1) % 3], v[(perm + 2) % 3]);
                            dirs.push(v.normalize());
                        }
                    }
                }
            }
        }
        for i in 0..=cells {
            let u = -1.0 + 2.0 * i as f64 / cells as f64;
            dirs.push(DVec3::new(u, -1.0, 0.5 * u).normalize());
        }
        dirs
    }

    /// The batched gradient lookups equal the single ones to the bit, value and gradient, on the
    /// same directions and remainders as the batched values below; a NaN direction gives NaN in
    /// its lane only.
    #[test]
    fn batched_gradients_equal_single_lookups_to_the_bit() {
        let cells = 6;
        let cubic = synthetic_cells(cells);
        let mut dirs = tie_directions(cells);
        dirs.insert(5, DVec3::new(f64::NAN, 0.0, 1.0));
        let bits = |g: DVec3| g.to_array().map(f64::to_bits);
        for len in [dirs.len(), dirs.len() - 1, dirs.len() - 2, dirs.len() - 3] {
            let d = &dirs[..len];
            let (mut out, mut grad) = (vec![0.0; len], vec![DVec3::ZERO; len]);
            cubic.eval_many_with_gradient(d, &mut out, &mut grad);
            for ((n, o), g) in d.iter().zip(&out).zip(&grad) {
                let (v1, g1) = cubic.eval_with_gradient(*n);
                assert_eq!(o.to_bits(), v1.to_bits(), "{n}: {o} vs {v1}");
                assert_eq!(bits(*g), bits(g1), "{n}: {g} vs {g1}");
                assert_eq!(o.is_nan(), n.is_nan(), "{n}");
            }
        }
    }

    /// The batched forms equal the single lookups to the bit — the AVX2 lanes against the FMA
    /// scalar form, the portable batch against the portable scalar form — on random directions,
    /// on the ties where the face changes (|x| = |y|, |y| = |z|, |x| = |y| = |z|), on cell
    /// boundaries and the axes, with batch lengths that leave every possible remainder.
    #[test]
    fn batched_forms_equal_single_lookups_to_the_bit() {
        let cells = 6;
        let cubic = synthetic_cells(cells);
        let dirs = tie_directions(cells);
        for len in [dirs.len(), dirs.len() - 1, dirs.len() - 2, dirs.len() - 3] {
            let d = &dirs[..len];
            let mut out = vec![0.0; len];
            cubic.eval_many_portable(d, &mut out);
            for (n, o) in d.iter().zip(&out) {
                assert_eq!(o.to_bits(), cubic.eval_with::<false>(*n).to_bits(), "{n}");
            }
            #[cfg(target_arch = "x86_64")]
            if crate::cpu::simd() {
                // SAFETY: the features were detected just above.
                unsafe { cubic.eval_many_fma(d, &mut out) };
                for (n, o) in d.iter().zip(&out) {
                    let single = unsafe { cubic.eval_fma(*n) };
                    assert_eq!(o.to_bits(), single.to_bits(), "{n}: {o} vs {single}");
                }
            }
        }
        // Non-finite and degenerate directions give NaN in every form, never a wild index.
        for bad in [
            DVec3::new(f64::NAN, 0.0, 1.0),
            DVec3::new(1.0, f64::NAN, 0.0),
            DVec3::new(0.5, 0.1, f64::NAN),
            DVec3::ZERO,
        ] {
            let mut out = [0.0; 3];
            cubic.eval_many_portable(&[DVec3::X, bad, DVec3::Y], &mut out);
            assert!(
                out[0].is_finite() && out[1].is_nan() && out[2].is_finite(),
                "{bad}"
            );
            #[cfg(target_arch = "x86_64")]
            if crate::cpu::simd() {
                // SAFETY: the features were detected just above.
                unsafe { cubic.eval_many_fma(&[DVec3::X, bad, DVec3::Y], &mut out) };
                assert!(
                    out[0].is_finite() && out[1].is_nan() && out[2].is_finite(),
                    "{bad}"
                );
            }
        }
    }
}
