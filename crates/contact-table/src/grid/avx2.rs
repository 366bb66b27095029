//! The f64 AVX2 + FMA kernels of [`CubicCells`]: the Horner step of one cell, four directions
//! per register for the values ([`CubicCells::eval_many`]) and for the gradients
//! ([`CubicCells::eval_many_with_gradient`]). Each gives its scalar FMA form's bits (the same
//! IEEE operations in the same order, lane by lane); the tests below check it.
//!
//! Only called after [`crate::cpu::simd`] (or the tests) detected AVX2 and FMA.

#[cfg(target_arch = "x86_64")]
use glam::DVec3;

#[cfg(target_arch = "x86_64")]
use super::CellPolynomial;
use super::CubicCells;

/// `horner::<true>` of `cells.rs`, four lanes at once: the rows of t-powers are widened four
/// coefficients at a time and the Horner steps in t run on all four s-powers together. The same
/// operations in the same order, so the same result to the bit (IEEE lanes are independent).
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
pub(super) unsafe fn horner_avx2(c: &CellPolynomial, t: f64, s: f64) -> f64 {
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
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn eval_many_with_gradient_fma(
        &self,
        n: &[DVec3],
        out: &mut [f64],
        grad: &mut [DVec3],
    ) {
        for ((n4, o4), g4) in n.chunks(4).zip(out.chunks_mut(4)).zip(grad.chunks_mut(4)) {
            // The last group padded with +z, as in `eval_many`.
            let mut pad = [DVec3::Z; 4];
            pad[..n4.len()].copy_from_slice(n4);
            let (v, g) = self.gradient4_avx2(&pad);
            o4.copy_from_slice(&v[..o4.len()]);
            g4.copy_from_slice(&g[..g4.len()]);
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn eval_many_fma(&self, n: &[DVec3], out: &mut [f64]) {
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

    /// [`CubicCells::eval_many_fields`] compiled for AVX2 + FMA: each group of four directions
    /// located once (on the first field; the fields share the grid), then every field's
    /// polynomials there ([`CubicCells::eval_many_fma`]'s steps, so its bits).
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA; the fields have the same number of cells.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn eval_many_fields_fma<const F: usize>(
        fields: &[CubicCells; F],
        n: &[DVec3],
        out: &mut [[f64; F]],
    ) {
        const GROUPS: usize = 16;
        let mut cell = [[0i32; 4]; GROUPS];
        let mut ts = [[[0.0; 4]; 2]; GROUPS];
        for (nb, ob) in n.chunks(4 * GROUPS).zip(out.chunks_mut(4 * GROUPS)) {
            let groups = nb.len().div_ceil(4);
            for (g, n4) in nb.chunks(4).enumerate() {
                let mut pad = [DVec3::Z; 4];
                pad[..n4.len()].copy_from_slice(n4);
                (cell[g], ts[g]) = fields[0].locate4_avx2(&pad);
            }
            for (g, o4) in ob.chunks_mut(4).enumerate().take(groups) {
                for (f, field) in fields.iter().enumerate() {
                    let r = field.poly4_avx2(&cell[g], &ts[g]);
                    for (o, v) in o4.iter_mut().zip(r) {
                        o[f] = v;
                    }
                }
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::cells::tests::synthetic_cells;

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

    /// Several fields looked up together equal each field's own batched lookup to the bit, with
    /// the AVX2 kernel and the portable loop, on the tie directions and short remainders.
    #[test]
    fn fields_together_equal_each_field_alone_to_the_bit() {
        let cells = 6;
        let fields = [
            synthetic_cells(cells),
            synthetic_cells(cells),
            synthetic_cells(cells),
        ];
        // Different values per field: scale the second, shift the third's polynomials.
        let mut fields = fields;
        for c in &mut fields[1].polys {
            c.0 = c.0.map(|v| 2.5 * v);
        }
        for c in &mut fields[2].polys {
            c.0[0] += 1.0;
        }
        let dirs = tie_directions(cells);
        for len in [dirs.len(), dirs.len() - 1, dirs.len() - 3] {
            let d = &dirs[..len];
            let (mut together, mut together_portable) = (vec![[0.0; 3]; len], vec![[0.0; 3]; len]);
            CubicCells::eval_many_fields(&fields, d, &mut together);
            CubicCells::eval_many_fields_portable(&fields, d, &mut together_portable);
            for (f, field) in fields.iter().enumerate() {
                let (mut alone, mut portable) = (vec![0.0; len], vec![0.0; len]);
                field.eval_many(d, &mut alone);
                field.eval_many_portable(d, &mut portable);
                for k in 0..len {
                    assert_eq!(
                        together[k][f].to_bits(),
                        alone[k].to_bits(),
                        "field {f} at {k}"
                    );
                    let p = together_portable[k][f];
                    assert_eq!(
                        p.to_bits(),
                        portable[k].to_bits(),
                        "portable field {f} at {k}"
                    );
                }
            }
        }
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
