//! The fast law for many contacts at once: the composite modulus of eq 40 (Algorithm 3 of
//! Appendix E) over a batch of contacts, in blocks of [`BLOCK`]. Each block takes three passes:
//! both bodies' crystal-frame normals n^X = Rᵀ n (eq 60a) as AVX2 column sums, stored in single
//! precision; their moduli by single-precision cube-map lookups, eight per instruction
//! ([`CubicCells::eval_many_f32`]); and eq 40 in double precision, four contacts per instruction.
//!
//! The single-contact [`composite_modulus`] is the f64 reference. This path agrees with it to
//! within 3e-7 relative (test `batched_composite_moduli_agree_with_the_single_contact_law`).
//! That error is below the default tables' interpolation error (≤ 5e-7) and it runs at about
//! twice the speed (`cargo bench -p contact-table`, docs/tables.md).

use glam::{DMat3, DVec3};

use crate::grid::CubicCells;
use crate::law::composite_modulus;
use crate::table::ModulusTable;

/// Contacts per block: both bodies' normals (2 × 64 × 16 B) and moduli stay in L1.
pub const BLOCK: usize = 64;

/// Composite moduli Ẽ* (eq 40, Pa) of `out.len()` contacts, each between a body of table `t1`
/// and a body of table `t2` (pass the same table twice for one material). `contact(k)` gives
/// contact k's two crystal-from-global matrices, i.e. the transposes of the orientation
/// matrices as in [`composite_modulus`], and its global unit normal. Neither body is rigid
/// here; a rigid body's contacts go through [`composite_modulus`] with `None`.
///
/// With AVX2 + FMA and two cubic cube-map tables (every default table), this takes the
/// single-precision path of the module documentation. Otherwise each contact goes through
/// [`composite_modulus`] (f64). Results therefore differ between those CPUs by up to the
/// stated 3e-7.
pub fn composite_moduli<'a, F>(t1: &ModulusTable, t2: &ModulusTable, contact: F, out: &mut [f64])
where
    F: Fn(usize) -> (&'a DMat3, &'a DMat3, DVec3),
{
    #[cfg(target_arch = "x86_64")]
    if let (Some(c1), Some(c2)) = (t1.cubic_cells(), t2.cubic_cells()) {
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the target features were detected on this CPU just above.
            return unsafe { composite_moduli_avx2(c1, c2, contact, out) };
        }
    }
    for (k, o) in out.iter_mut().enumerate() {
        let (r1, r2, n) = contact(k);
        *o = composite_modulus(t1, r1, Some((t2, r2)), n);
    }
}

/// [`composite_moduli`] with AVX2 + FMA.
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn composite_moduli_avx2<'a, F>(
    c1: &CubicCells,
    c2: &CubicCells,
    contact: F,
    out: &mut [f64],
) where
    F: Fn(usize) -> (&'a DMat3, &'a DMat3, DVec3),
{
    use std::arch::x86_64::*;
    let mut n1 = [[0.0f32; 4]; BLOCK];
    let mut n2 = [[0.0f32; 4]; BLOCK];
    let mut e1 = [0.0f32; BLOCK];
    let mut e2 = [0.0f32; BLOCK];
    for (b, ob) in out.chunks_mut(BLOCK).enumerate() {
        let m = ob.len();
        for k in 0..m {
            let (r1, r2, n) = contact(b * BLOCK + k);
            let (nx, ny, nz) = (
                _mm256_set1_pd(n.x),
                _mm256_set1_pd(n.y),
                _mm256_set1_pd(n.z),
            );
            // Rᵀn as the sum of Rᵀ's columns weighted by n's components, in the lanes x, y, z
            // (the fourth lane holds a neighbouring entry of the matrix and is ignored).
            let rotate = |r: &DMat3| {
                let p = r as *const DMat3 as *const f64;
                // Columns at 0, 3 and 6 of the nine packed entries (`DMat3` is repr(C)); the
                // third is loaded from 5 and rotated so that no load reads past the matrix.
                let (x_col, y_col) = (_mm256_loadu_pd(p), _mm256_loadu_pd(p.add(3)));
                let z_col = _mm256_permute4x64_pd::<0b00_11_10_01>(_mm256_loadu_pd(p.add(5)));
                let v = _mm256_fmadd_pd(
                    z_col,
                    nz,
                    _mm256_fmadd_pd(y_col, ny, _mm256_mul_pd(x_col, nx)),
                );
                _mm256_cvtpd_ps(v)
            };
            _mm_storeu_ps(n1[k].as_mut_ptr(), rotate(r1));
            _mm_storeu_ps(n2[k].as_mut_ptr(), rotate(r2));
        }
        c1.eval_many_f32_avx2(&n1[..m], &mut e1[..m]);
        c2.eval_many_f32_avx2(&n2[..m], &mut e2[..m]);
        // Eq 40 in f64, four contacts at a time, then the remainder.
        let full = m / 4 * 4;
        for k in (0..full).step_by(4) {
            let a = _mm256_cvtps_pd(_mm_loadu_ps(e1.as_ptr().add(k)));
            let b = _mm256_cvtps_pd(_mm_loadu_ps(e2.as_ptr().add(k)));
            let e = _mm256_div_pd(_mm256_mul_pd(a, b), _mm256_add_pd(a, b));
            _mm256_storeu_pd(ob.as_mut_ptr().add(k), e);
        }
        for k in full..m {
            let (a, b) = (f64::from(e1[k]), f64::from(e2[k]));
            ob[k] = a * b / (a + b);
        }
    }
}

const _: () = assert!(std::mem::size_of::<DMat3>() == 9 * std::mem::size_of::<f64>());
