//! The single-precision AVX2 + FMA kernels of [`CubicCells::eval_many_f32`]: eight directions
//! per register, located and evaluated in f32. Within 3e-7 relative of the f64 lookup, as its
//! portable form (`eval_many_f32_portable` in `cells.rs`); the test below checks both.
//!
//! Only called after [`crate::cpu::simd`] (or the tests) detected AVX2 and FMA.

use super::CubicCells;

impl CubicCells {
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
}

#[cfg(test)]
mod tests {
    use crate::grid::cells::tests::synthetic_cells;
    use glam::DVec3;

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
}
