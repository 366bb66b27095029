//! The fast law for many contacts at once: the composite modulus of eq 40 (Algorithm 3 of
//! Appendix E) over a batch of contacts, in blocks of [`BLOCK`]. Each block takes three passes:
//!
//! 1. both bodies' crystal-frame normals n^X = Rᵀ n (eq 60a), as AVX2 column sums;
//! 2. their moduli, four lookups per AVX2 register in f64 ([`ModulusTable::lookup_many`]) or eight
//!    per register in f32 ([`CubicCells::eval_many_f32`]);
//! 3. eq 40 in f64, four contacts per register.
//!
//! [`composite_moduli`] gives the single-contact [`composite_modulus`] to the bit: the column
//! sums are the same unfused IEEE products and sums as glam's `DMat3 * DVec3`.
//! [`composite_moduli_f32`] rounds the normals to f32 and looks them up in f32. It stays within
//! 3e-7 relative of that reference, below the default tables' interpolation error (≤ 5e-7), and
//! takes about half the time (docs/tables.md, `cargo bench -p contact-table`).

use glam::{DMat3, DVec3};

use crate::grid::CubicCells;
use crate::law::composite_modulus;
use crate::table::ModulusTable;

/// Contacts per block: both bodies' normals and moduli stay in L1.
pub const BLOCK: usize = 64;

/// Composite moduli Ẽ* (eq 40, Pa) of `out.len()` contacts, equal to the bit to
/// [`composite_modulus`] contact by contact. Each contact is between a body of table `t1` and a
/// body of table `t2`; pass the same table twice for one material. `contact(k)` gives contact
/// k's two crystal-from-global matrices (the transposes of the orientation matrices, as for
/// [`composite_modulus`]) and its global unit normal. Neither body is rigid here: a rigid body's
/// contacts go through [`composite_modulus`] with `None`.
pub fn composite_moduli<'a, F>(t1: &ModulusTable, t2: &ModulusTable, contact: F, out: &mut [f64])
where
    F: Fn(usize) -> (&'a DMat3, &'a DMat3, DVec3),
{
    #[cfg(target_arch = "x86_64")]
    if crate::cpu::simd() {
        // SAFETY: the target features were detected on this CPU just above.
        return unsafe { composite_moduli_avx2(t1, t2, contact, out) };
    }
    for (k, o) in out.iter_mut().enumerate() {
        let (r1, r2, n) = contact(k);
        *o = composite_modulus(t1, r1, Some((t2, r2)), n);
    }
}

/// [`composite_moduli`] in single precision: the normals rounded to f32 and looked up eight per
/// register, within 3e-7 relative of [`composite_modulus`] (test
/// `batched_composite_moduli_agree_with_the_single_contact_law`); eq 40 in f64.
///
/// It takes this path with AVX2 + FMA and two cubic cube-map tables (every default table).
/// Otherwise it is [`composite_moduli`], so results differ between CPUs by up to the stated 3e-7.
pub fn composite_moduli_f32<'a, F>(
    t1: &ModulusTable,
    t2: &ModulusTable,
    contact: F,
    out: &mut [f64],
) where
    F: Fn(usize) -> (&'a DMat3, &'a DMat3, DVec3),
{
    #[cfg(target_arch = "x86_64")]
    if let (Some(c1), Some(c2)) = (t1.cubic_cells(), t2.cubic_cells()) {
        if crate::cpu::simd() {
            // SAFETY: the target features were detected on this CPU just above.
            return unsafe { composite_moduli_f32_avx2(c1, c2, contact, out) };
        }
    }
    composite_moduli(t1, t2, contact, out)
}

/// Rᵀn for `r` = Rᵀ as the sum of its columns weighted by n's components, broadcast in `n`: lanes
/// x, y, z hold ((c₀ n_x + c₁ n_y) + c₂ n_z), the same unfused operations as glam's
/// `DMat3 * DVec3`, so the same bits. The fourth lane holds a neighbouring entry of the matrix
/// and is to be ignored.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn rotate(r: &DMat3, n: [std::arch::x86_64::__m256d; 3]) -> std::arch::x86_64::__m256d {
    use std::arch::x86_64::*;
    let p = r as *const DMat3 as *const f64;
    // Columns at 0, 3 and 6 of the nine packed entries (`DMat3` is repr(C), checked below); the
    // third is loaded from 5 and rotated so that no load reads past the matrix.
    let (x_col, y_col) = (_mm256_loadu_pd(p), _mm256_loadu_pd(p.add(3)));
    let z_col = _mm256_permute4x64_pd::<0b00_11_10_01>(_mm256_loadu_pd(p.add(5)));
    _mm256_add_pd(
        _mm256_add_pd(_mm256_mul_pd(x_col, n[0]), _mm256_mul_pd(y_col, n[1])),
        _mm256_mul_pd(z_col, n[2]),
    )
}

/// Eq 40 for the `m` pairs (a[k], b[k]) into `out`, four per register: the same IEEE operations
/// as [`composite_modulus`], e₁e₂/(e₁ + e₂).
///
/// # Safety
/// The CPU must support AVX2; `a` and `b` hold at least `out.len()` values.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn eq40(a: &[f64], b: &[f64], out: &mut [f64]) {
    use std::arch::x86_64::*;
    let m = out.len();
    let full = m / 4 * 4;
    for k in (0..full).step_by(4) {
        let (x, y) = (
            _mm256_loadu_pd(a.as_ptr().add(k)),
            _mm256_loadu_pd(b.as_ptr().add(k)),
        );
        let e = _mm256_div_pd(_mm256_mul_pd(x, y), _mm256_add_pd(x, y));
        _mm256_storeu_pd(out.as_mut_ptr().add(k), e);
    }
    for k in full..m {
        out[k] = a[k] * b[k] / (a[k] + b[k]);
    }
}

/// The block loop of both precisions: for each block of [`BLOCK`] contacts, both bodies'
/// crystal-frame normals ([`rotate`], kept in the form `store` writes), their moduli in f64
/// (`moduli` fills one array per body from the block's normals), then eq 40 into `out`.
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn in_blocks<'a, N, F, S, M>(zero: N, contact: F, store: S, mut moduli: M, out: &mut [f64])
where
    N: Copy,
    F: Fn(usize) -> (&'a DMat3, &'a DMat3, DVec3),
    S: Fn(std::arch::x86_64::__m256d, &mut N),
    M: FnMut(&[N], &[N], &mut [f64], &mut [f64]),
{
    use std::arch::x86_64::*;
    let mut n1 = [zero; BLOCK];
    let mut n2 = [zero; BLOCK];
    let mut e1 = [0.0; BLOCK];
    let mut e2 = [0.0; BLOCK];
    for (b, ob) in out.chunks_mut(BLOCK).enumerate() {
        let m = ob.len();
        for k in 0..m {
            let (r1, r2, n) = contact(b * BLOCK + k);
            let nb = [
                _mm256_set1_pd(n.x),
                _mm256_set1_pd(n.y),
                _mm256_set1_pd(n.z),
            ];
            store(rotate(r1, nb), &mut n1[k]);
            store(rotate(r2, nb), &mut n2[k]);
        }
        moduli(&n1[..m], &n2[..m], &mut e1[..m], &mut e2[..m]);
        eq40(&e1, &e2, ob);
    }
}

/// [`composite_moduli`] with AVX2 + FMA (the lookups' compilation).
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn composite_moduli_avx2<'a, F>(
    t1: &ModulusTable,
    t2: &ModulusTable,
    contact: F,
    out: &mut [f64],
) where
    F: Fn(usize) -> (&'a DMat3, &'a DMat3, DVec3),
{
    use std::arch::x86_64::*;
    // x and y, then z: a `DVec3` is three packed f64.
    let store = |v: __m256d, d: &mut DVec3| {
        let p = d as *mut DVec3 as *mut f64;
        _mm_storeu_pd(p, _mm256_castpd256_pd128(v));
        _mm_store_sd(p.add(2), _mm256_extractf128_pd::<1>(v));
    };
    let moduli = |n1: &[DVec3], n2: &[DVec3], e1: &mut [f64], e2: &mut [f64]| {
        t1.lookup_many(n1, e1);
        t2.lookup_many(n2, e2);
    };
    in_blocks(DVec3::ZERO, contact, store, moduli, out);
}

/// [`composite_moduli_f32`] with AVX2 + FMA: the normals rounded to f32, the moduli looked up in
/// f32 and widened for eq 40.
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn composite_moduli_f32_avx2<'a, F>(
    c1: &CubicCells,
    c2: &CubicCells,
    contact: F,
    out: &mut [f64],
) where
    F: Fn(usize) -> (&'a DMat3, &'a DMat3, DVec3),
{
    use std::arch::x86_64::*;
    let store = |v: __m256d, d: &mut [f32; 4]| _mm_storeu_ps(d.as_mut_ptr(), _mm256_cvtpd_ps(v));
    let moduli = |n1: &[[f32; 4]], n2: &[[f32; 4]], e1: &mut [f64], e2: &mut [f64]| {
        let mut e = [0.0f32; BLOCK];
        for (c, n, wide) in [(c1, n1, e1), (c2, n2, e2)] {
            let m = n.len();
            c.eval_many_f32_avx2(n, &mut e[..m]);
            for (w, &x) in wide.iter_mut().zip(&e[..m]) {
                *w = f64::from(x);
            }
        }
    };
    in_blocks([0.0f32; 4], contact, store, moduli, out);
}

const _: () = assert!(std::mem::size_of::<DMat3>() == 9 * std::mem::size_of::<f64>());
const _: () = assert!(std::mem::size_of::<DVec3>() == 3 * std::mem::size_of::<f64>());
