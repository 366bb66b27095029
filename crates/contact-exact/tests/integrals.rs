//! Checks of [`contact_exact::Integrals`], the eccentricity integrals of eq 29 (eq 15 for m = 0),
//!
//! I_{0,m}(e) = ∫₀^π cos 2mθ / Δ dθ,        I_{1,m}(e) = ∫₀^π sin²θ cos 2mθ / Δ³ dθ,
//! I_{2,m}(e) = ∫₀^π cos²θ cos 2mθ / Δ³ dθ,  I_{3,m}(e) = ∫₀^π sin 2θ sin 2mθ / Δ³ dθ,
//! Δ = (1 − e² cos²θ)^{1/2},
//!
//! against references computed here, independently of the crate's trapezoid rule:
//!
//! 1. **Complete elliptic integrals by the arithmetic–geometric mean** (m = 0), k = e,
//!    k' = √(1 − e²): K = π / (2 AGM(1, k')), E = K (1 − Σ_n 2^{n−1} c_n²). With
//!    ∫₀^{π/2} dφ/Δ³ = E/k'² and ∫₀^{π/2} sin²φ/Δ³ dφ = (E/k'² − K)/k² (Δ = (1 − k² sin²φ)^{1/2};
//!    θ = π/2 − φ swaps sin and cos) one gets I0 = 2K, I1 = 2(K − E)/e², I2 = 2(E/k'² − K)/e².
//!    Barber's forms cancel as e → 0 (K − E = O(e²)), so they are used for e ≥ 0.1 only.
//! 2. **The binomial series**, derived here: (1 − q cos²θ)^{−p} = Σ_j (p)_j/j! q^j cos^{2j}θ
//!    with q = e², and, writing cos^{2j}θ = 4^{−j} Σ_l C(2j, l) e^{i(2j−2l)θ},
//!    C_{j,m} := ∫₀^π cos^{2j}θ cos 2mθ dθ = π 4^{−j} C(2j, j − m) (0 for m > j; for m = 0 this is
//!    π (2j−1)!!/(2j)!!). Then
//!    I_{0,m} = Σ_j (½)_j/j! q^j C_{j,m},      I_{1,m} = Σ_j (3/2)_j/j! q^j (C_{j,m} − C_{j+1,m}),
//!    I_{2,m} = Σ_j (3/2)_j/j! q^j C_{j+1,m},  I_{3,m} = Σ_j (3/2)_j/j! q^j (C_{j,m−1} − C_{j,m+1})/2
//!    (sin 2θ sin 2mθ = [cos 2(m−1)θ − cos 2(m+1)θ]/2, C_{j,−1} = C_{j,1}), summed to machine
//!    precision for |q| ≤ 0.09 (also for q < 0, the continuation of [`Integrals::from_q`]).
//! 3. **Composite Gauss–Legendre quadrature** (nodes by Newton's method on P_n, 40 per panel,
//!    Neumaier-compensated sums) on [0, π] with panels graded geometrically toward θ = 0 and
//!    θ = π, where the integrand peaks with width k' as e → 1, every panel no longer than π/32;
//!    Δ² is evaluated as k'² + e² sin²θ with k'² = (1 − e)(1 + e), without cancellation, and
//!    nodes near π through u = π − θ (see `quadrature_reference_n`). 40 and 64 nodes per panel
//!    agree to 4e-16 of the family scale for all m ≤ MAX_ORDER, from q = −10 to E_MAX.
//! 4. **Exact values at e = 0**: I_{0,m} = π δ_{m0}; I_{1,m} = π/2 δ_{m0} − π/4 δ_{m1};
//!    I_{2,m} = π/2 δ_{m0} + π/4 δ_{m1}; I_{3,m} = π/2 δ_{m1}.
//! 5. **Growth as e → 1**: I0 = 2K = 2 ln(4/k') + (k'²/2)(ln(4/k') − 1) + O(k'⁴ ln k');
//!    I2 ≈ 2/k'², I1 ≈ 2(ln(4/k') − 1) (only logarithmic: sin²θ vanishes at the peak).
//! 6. **Errors**: e outside [0, E_MAX], NaN, ±∞, q outside [−10, E_MAX²], and order > MAX_ORDER
//!    return `Err` (no panic, no NaN).
//!
//! Errors of m ≥ 1 members are measured against the family scale, I_{0,0} for k = 0 and
//! I_{1,0} + I_{2,0} = ∫₀^π Δ^{−3} dθ for k = 1, 2, 3 (a bound on ∫|integrand|).
//!
//! Measured when this file was written (run with `--nocapture` to see them):
//! - m = 0 vs AGM: ≤ 3e-15 relative for e ≥ 0.3 up to 0.9999; 2.0e-14 at e = 0.1, which is the
//!   AGM form's own cancellation (the series and the implementation agree there to 5e-16).
//! - vs the binomial series, m ≤ 8, 1e-8 ≤ e ≤ 0.3 and −0.09 ≤ q < 0: ≤ 1.1e-15 of the scale.
//! - vs Gauss–Legendre, m ≤ 8: ≤ 5e-15 for e ≤ 0.9999, rising to 1.1e-13 for k' ≈ 1.5e-3
//!   (e ≈ 0.999999, see `gl_tolerance`); q < 0: ≤ 3e-14 (at q = −10).
//! - e = 0, m ≤ 8: ≤ 1.6e-15 absolute.
//!
//! These tests found two defects, since fixed in `src/integrals.rs`: orders m ≥ 9 were aliased
//! (the rule's N did not grow with the order; `all_orders_exact_at_e_zero`,
//! `all_orders_match_quadrature`), and `from_q(q)` formed k'² from √q instead of the exact
//! 1 − q (`from_q_near_one_matches_quadrature`).

use contact_exact::integrals::{E_MAX, MAX_ORDER};
use contact_exact::{ContactError, Integrals};
use proptest::prelude::*;
use std::f64::consts::PI;

// ---------------------------------------------------------------------------------------------
// Reference 1: complete elliptic integrals by the AGM.
// ---------------------------------------------------------------------------------------------

/// (K(k), E(k)) for modulus k ∈ [0, 1), by the arithmetic–geometric mean.
fn ellip_ke(k: f64) -> (f64, f64) {
    let kp = ((1.0 - k) * (1.0 + k)).sqrt();
    let (mut a, mut b, mut c) = (1.0_f64, kp, k);
    // Σ 2^{n−1} c_n², starting with n = 0: c_0 = k.
    let mut sum = 0.5 * c * c;
    let mut pow = 0.5_f64;
    for _ in 0..40 {
        if c.abs() < 1e-18 * a {
            break;
        }
        let an = 0.5 * (a + b);
        let bn = (a * b).sqrt();
        c = 0.5 * (a - b);
        a = an;
        b = bn;
        pow *= 2.0;
        sum += pow * c * c;
    }
    let kk = PI / (2.0 * a);
    (kk, kk * (1.0 - sum))
}

/// (I0, I1, I2) at m = 0 from K and E.
fn elliptic_reference(e: f64) -> [f64; 3] {
    let (k, ee) = ellip_ke(e);
    let kp2 = (1.0 - e) * (1.0 + e);
    let e2 = e * e;
    [2.0 * k, 2.0 * (k - ee) / e2, 2.0 * (ee / kp2 - k) / e2]
}

// ---------------------------------------------------------------------------------------------
// Reference 2: the binomial series in q = e².
// ---------------------------------------------------------------------------------------------

/// C_{j,m} = ∫₀^π cos^{2j}θ cos 2mθ dθ = π 4^{−j} C(2j, j − |m|).
fn cos_moment(j: usize, m: i64) -> f64 {
    let m = m.unsigned_abs() as usize;
    if m > j {
        return 0.0;
    }
    // 4^{−j} C(2j, j − m) as a running product, to avoid overflow.
    let n = 2 * j;
    let r = j - m;
    let mut v = 1.0_f64;
    for i in 0..r {
        v *= (n - i) as f64 / (r - i) as f64;
    }
    PI * v * 0.25_f64.powi(j as i32)
}

/// [I0, I1, I2, I3][m] for m = 0 … order by the binomial series, |q| ≤ 0.1.
fn series_reference(q: f64, order: usize) -> [Vec<f64>; 4] {
    assert!(q.abs() <= 0.1, "series reference used outside its range");
    let mut out = [
        vec![0.0; order + 1],
        vec![0.0; order + 1],
        vec![0.0; order + 1],
        vec![0.0; order + 1],
    ];
    // (1/2)_j / j! and (3/2)_j / j! times q^j.
    let (mut t1, mut t3) = (1.0_f64, 1.0_f64);
    for j in 0..80 {
        for m in 0..=order {
            let mi = m as i64;
            out[0][m] += t1 * cos_moment(j, mi);
            out[1][m] += t3 * (cos_moment(j, mi) - cos_moment(j + 1, mi));
            out[2][m] += t3 * cos_moment(j + 1, mi);
            if m >= 1 {
                out[3][m] += t3 * 0.5 * (cos_moment(j, mi - 1) - cos_moment(j, mi + 1));
            }
        }
        let jf = j as f64;
        t1 *= (0.5 + jf) / (jf + 1.0) * q;
        t3 *= (1.5 + jf) / (jf + 1.0) * q;
    }
    out
}

// ---------------------------------------------------------------------------------------------
// Reference 3: composite Gauss–Legendre quadrature, graded toward θ = 0 and π.
// ---------------------------------------------------------------------------------------------

/// Gauss–Legendre nodes and weights on [−1, 1] by Newton's method on P_n.
fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n {
        let mut z = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0_f64, z);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * z * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

/// Panel breakpoints on [0, π/2]: geometric toward θ = 0 down to below k'/8, then every panel split
/// into pieces no longer than π/32.
fn breakpoints(kp: f64) -> Vec<f64> {
    let half = 0.5 * PI;
    let mut levels = 3;
    while half * 0.5_f64.powi(levels) > kp / 8.0 && levels < 60 {
        levels += 1;
    }
    let mut coarse = vec![0.0];
    for l in (0..levels).rev() {
        coarse.push(half * 0.5_f64.powi(l));
    }
    let mut fine = vec![0.0];
    for w in coarse.windows(2) {
        let pieces = ((w[1] - w[0]) / (PI / 32.0)).ceil().max(1.0) as usize;
        for p in 1..=pieces {
            fine.push(w[0] + (w[1] - w[0]) * p as f64 / pieces as f64);
        }
    }
    fine
}

/// Neumaier-compensated sum, so that the references' rounding stays at ~1 ulp even for the
/// ~2 000-term quadratures near e = 1.
#[derive(Clone, Copy, Default)]
struct Sum {
    s: f64,
    c: f64,
}

impl Sum {
    fn add(&mut self, x: f64) {
        let t = self.s + x;
        if self.s.abs() >= x.abs() {
            self.c += (self.s - t) + x;
        } else {
            self.c += (x - t) + self.s;
        }
        self.s = t;
    }
    fn value(self) -> f64 {
        self.s + self.c
    }
}

/// [I0, I1, I2, I3][m] by composite Gauss–Legendre (`nodes` per panel) over [0, π], for
/// Δ² = kp2 + q sin²θ (kp2 = 1 − q, passed separately so that it can be formed without
/// cancellation).
///
/// The panels of [0, π/2] are graded toward 0; those of [π/2, π] are their mirror images, and
/// there the integrand is evaluated through u = π − θ ∈ [0, π/2] by the identities sin θ = sin u,
/// cos θ = −cos u, sin 2θ = −sin 2u, cos 2mθ = cos 2mu, sin 2mθ = −sin 2mu. (Evaluating sin θ
/// at a node θ ≈ π stored in f64 would put the node up to half an ulp of π (2e-16) off, which at
/// the peak of width k' = 1.4e-3 is a 1e-13 relative error per node.)
fn quadrature_reference_n(q: f64, kp2: f64, order: usize, nodes: usize) -> [Vec<f64>; 4] {
    let (x, w) = gauss_legendre(nodes);
    let kp = if q > 0.0 { kp2.sqrt() } else { 1.0 };
    let bp = breakpoints(kp);
    let mut acc = vec![[Sum::default(); 4]; order + 1];
    for pan in bp.windows(2) {
        let (lo, hi) = (pan[0], pan[1]);
        let (mid, hw) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        for (xi, wi) in x.iter().zip(&w) {
            let u = mid + hw * xi;
            let (s, c) = u.sin_cos();
            let d2 = kp2 + q * s * s;
            let inv1 = 1.0 / d2.sqrt();
            let inv3 = inv1 / d2;
            let s2u = (2.0 * u).sin();
            let ww = wi * hw;
            for m in 0..=order {
                let (sm, cm) = (2.0 * m as f64 * u).sin_cos();
                // θ = u and θ = π − u.
                for sign in [1.0, -1.0] {
                    acc[m][0].add(ww * cm * inv1);
                    acc[m][1].add(ww * s * s * cm * inv3);
                    acc[m][2].add(ww * c * c * cm * inv3);
                    acc[m][3].add(ww * (sign * s2u) * (sign * sm) * inv3);
                }
            }
        }
    }
    let fam = |k: usize| acc.iter().map(|a| a[k].value()).collect::<Vec<f64>>();
    [fam(0), fam(1), fam(2), fam(3)]
}

fn quadrature_reference(q: f64, kp2: f64, order: usize) -> [Vec<f64>; 4] {
    quadrature_reference_n(q, kp2, order, 40)
}

fn quadrature_reference_e(e: f64, order: usize) -> [Vec<f64>; 4] {
    quadrature_reference(e * e, (1.0 - e) * (1.0 + e), order)
}

// ---------------------------------------------------------------------------------------------
// Comparison helpers.
// ---------------------------------------------------------------------------------------------

fn families(i: &Integrals) -> [&[f64]; 4] {
    [&i.i0[..], &i.i1[..], &i.i2[..], &i.i3[..]]
}

/// Scale of family k: ∫|integrand| bound, I_{0,0} for k = 0 and I_{1,0} + I_{2,0} = ∫ 1/Δ³ for
/// k = 1, 2, 3. Errors of the m ≥ 1 members (which can be tiny) are measured against it.
fn scales(r: &[Vec<f64>; 4]) -> [f64; 4] {
    let s3 = r[1][0] + r[2][0];
    [r[0][0], s3, s3, s3]
}

/// Largest |computed − reference| / scale_k over k = 0 … 3, m = 0 … order (m ≥ 1 for k = 3).
fn max_scaled_error(got: &Integrals, r: &[Vec<f64>; 4], order: usize) -> (f64, usize, usize) {
    let sc = scales(r);
    let mut worst = (0.0, 0, 0);
    for (k, fam) in families(got).iter().enumerate() {
        for m in 0..=order {
            let err = (fam[m] - r[k][m]).abs() / sc[k];
            if err > worst.0 || err.is_nan() {
                worst = (err, k, m);
            }
        }
    }
    worst
}

/// Tolerance of the Gauss–Legendre comparisons at eccentricity e, as a fraction of the family
/// scale: 3e-14 plus 2e-16/k'. The second term is the implementation's own floor as e → 1: its
/// trapezoid nodes θ_j = jπ/N near θ = π are rounded f64 values (an ulp of π is 4.4e-16) inside a
/// peak of width k' resolved by only ~N k'/π ≈ 8 nodes, so their position errors do not average
/// out; measured up to 1.1e-13 at k' = 1.5e-3 (the reference itself is good to ~4e-16 there).
fn gl_tolerance(e: f64) -> f64 {
    3e-14 + 2e-16 / ((1.0 - e) * (1.0 + e)).sqrt()
}

// ---------------------------------------------------------------------------------------------
// Tests.
// ---------------------------------------------------------------------------------------------

/// The references agree with each other where they overlap (so a failure below points at the
/// integrals, not at a reference): AGM vs series at e = 0.1, 0.3; AGM vs Gauss–Legendre at m = 0
/// for e up to 0.9999; series vs Gauss–Legendre for all m at e = 0.3 and q = −0.09.
#[test]
fn references_agree_with_each_other() {
    let mut worst_agm_series = 0.0_f64;
    for e in [0.1, 0.3] {
        let a = elliptic_reference(e);
        let s = series_reference(e * e, 0);
        for k in 0..3 {
            worst_agm_series = worst_agm_series.max(((a[k] - s[k][0]) / s[k][0]).abs());
        }
    }
    let mut worst_agm_gl = 0.0_f64;
    for e in [0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 0.999, 0.9999] {
        let a = elliptic_reference(e);
        let g = quadrature_reference_e(e, 0);
        for k in 0..3 {
            worst_agm_gl = worst_agm_gl.max(((a[k] - g[k][0]) / g[k][0]).abs());
        }
    }
    let mut worst_series_gl = 0.0_f64;
    for (q, kp2) in [(0.09, 1.0 - 0.09), (-0.09, 1.09)] {
        let s = series_reference(q, 12);
        let g = quadrature_reference(q, kp2, 12);
        let sc = scales(&g);
        for k in 0..4 {
            for m in 0..=12 {
                worst_series_gl = worst_series_gl.max((s[k][m] - g[k][m]).abs() / sc[k]);
            }
        }
    }
    let mut worst_gl_gl = 0.0_f64;
    for (q, kp2) in [
        (-10.0, 11.0),
        (0.5, 0.5),
        (0.99 * 0.99, 0.01 * 1.99),
        (0.9999 * 0.9999, 1e-4 * 1.9999),
        (E_MAX * E_MAX, (1.0 - E_MAX) * (1.0 + E_MAX)),
    ] {
        let a = quadrature_reference_n(q, kp2, MAX_ORDER, 40);
        let b = quadrature_reference_n(q, kp2, MAX_ORDER, 64);
        let sc = scales(&b);
        for k in 0..4 {
            for m in 0..=MAX_ORDER {
                worst_gl_gl = worst_gl_gl.max((a[k][m] - b[k][m]).abs() / sc[k]);
            }
        }
    }
    eprintln!(
        "references: AGM vs series {worst_agm_series:.2e}, AGM vs Gauss-Legendre {worst_agm_gl:.2e}, \
         series vs Gauss-Legendre {worst_series_gl:.2e}, Gauss-Legendre 40 vs 64 nodes {worst_gl_gl:.2e}"
    );
    assert!(
        worst_gl_gl < 5e-15,
        "Gauss-Legendre 40 vs 64 nodes {worst_gl_gl:e}"
    );
    assert!(
        worst_agm_series < 5e-14,
        "AGM vs series {worst_agm_series:e}"
    );
    assert!(
        worst_agm_gl < 5e-14,
        "AGM vs Gauss-Legendre {worst_agm_gl:e}"
    );
    assert!(
        worst_series_gl < 2e-15,
        "series vs Gauss-Legendre {worst_series_gl:e}"
    );
}

/// m = 0 against the complete elliptic integrals (AGM): relative error per family.
#[test]
fn m0_matches_complete_elliptic_integrals() {
    let mut report = String::new();
    let mut worst = 0.0_f64;
    for e in [0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 0.999, 0.9999] {
        let i = Integrals::new(e, 0).unwrap();
        let r = elliptic_reference(e);
        let got = [i.i0[0], i.i1[0], i.i2[0]];
        let mut here = 0.0_f64;
        for k in 0..3 {
            here = here.max(((got[k] - r[k]) / r[k]).abs());
        }
        report += &format!(" e={e}: {here:.1e};");
        // The elliptic form of I1, I2 loses ~1/e² digits to K − E: allow for it at e = 0.1.
        let tol = 2e-14_f64.max(2e-15 / (e * e));
        assert!(
            here < tol,
            "e = {e}: relative error {here:e} (tolerance {tol:e}); got {got:?}, AGM {r:?}"
        );
        worst = worst.max(here);
    }
    eprintln!("m = 0 vs AGM, max relative error:{report} overall {worst:.2e}");
}

/// Small |q| (both signs) against the binomial series, all k and m ≤ 8.
#[test]
fn small_e_matches_binomial_series() {
    let order = 8;
    let mut worst = 0.0_f64;
    let mut report = String::new();
    for e in [1e-8, 1e-4, 1e-3, 0.01, 0.03, 0.05, 0.1, 0.2, 0.3] {
        let i = Integrals::new(e, order).unwrap();
        let r = series_reference(e * e, order);
        let (err, k, m) = max_scaled_error(&i, &r, order);
        report += &format!(" e={e}: {err:.1e} (k={k},m={m});");
        assert!(
            err < 3e-15,
            "e = {e}: I_{{{k},{m}}} off by {err:e} of the family scale"
        );
        worst = worst.max(err);
    }
    for q in [-1e-6, -0.01, -0.05, -0.09] {
        let i = Integrals::from_q(q, order).unwrap();
        let r = series_reference(q, order);
        let (err, k, m) = max_scaled_error(&i, &r, order);
        report += &format!(" q={q}: {err:.1e} (k={k},m={m});");
        assert!(
            err < 3e-15,
            "q = {q}: I_{{{k},{m}}} off by {err:e} of the family scale"
        );
        worst = worst.max(err);
    }
    eprintln!("small e vs binomial series (m <= 8), max error / family scale:{report} overall {worst:.2e}");
}

/// m = 0 … 8 and I3 against graded composite Gauss–Legendre for e up to E_MAX.
#[test]
fn orders_up_to_8_match_graded_gauss_legendre() {
    let order = 8;
    let mut worst = 0.0_f64;
    let mut worst_rel = 0.0_f64;
    let mut report = String::new();
    for e in [
        0.0, 0.2, 0.4, 0.6, 0.8, 0.9, 0.95, 0.97, 0.99, 0.995, 0.999, 0.9995, 0.9999, 0.99999,
        E_MAX,
    ] {
        let i = Integrals::new(e, order).unwrap();
        let r = quadrature_reference_e(e, order);
        let (err, k, m) = max_scaled_error(&i, &r, order);
        report += &format!(" e={e}: {err:.1e} (k={k},m={m});");
        assert!(
            err < gl_tolerance(e),
            "e = {e}: I_{{{k},{m}}} = {} vs {} ({err:e} of the family scale)",
            families(&i)[k][m],
            r[k][m]
        );
        worst = worst.max(err);
        // The dominant members must also be right relative to themselves.
        for (k, fam) in families(&i).iter().enumerate() {
            let m = if k == 3 { 1 } else { 0 };
            let rel = ((fam[m] - r[k][m]) / r[k][m]).abs();
            assert!(rel < 5e-14, "e = {e}: I_{{{k},{m}}} relative error {rel:e}");
            worst_rel = worst_rel.max(rel);
        }
    }
    eprintln!(
        "m <= 8 vs graded Gauss-Legendre, max error / family scale:{report} overall {worst:.2e}; \
         dominant members (I_{{0..2,0}}, I_{{3,1}}) max relative error {worst_rel:.2e}"
    );
}

/// q < 0 (the continuation used inside the exact solve) against Gauss–Legendre, q down to −10.
#[test]
fn negative_q_matches_quadrature() {
    let order = 8;
    let mut worst = 0.0_f64;
    let mut report = String::new();
    for q in [-0.001, -0.1, -0.5, -1.0, -2.0, -5.0, -9.0, -10.0] {
        let i = Integrals::from_q(q, order).unwrap();
        assert_eq!(i.e, 0.0);
        let r = quadrature_reference(q, 1.0 - q, order);
        let (err, k, m) = max_scaled_error(&i, &r, order);
        report += &format!(" q={q}: {err:.1e} (k={k},m={m});");
        assert!(
            err < 5e-14,
            "q = {q}: I_{{{k},{m}}} = {} vs {} ({err:e})",
            families(&i)[k][m],
            r[k][m]
        );
        worst = worst.max(err);
    }
    eprintln!("q < 0 vs Gauss-Legendre, max error / family scale:{report} overall {worst:.2e}");
}

/// from_q(e²) and new(e) are the same integrals.
#[test]
fn from_q_agrees_with_new() {
    for e in [0.0, 0.3, 0.9, 0.999] {
        let a = Integrals::new(e, 6).unwrap();
        let b = Integrals::from_q(e * e, 6).unwrap();
        for (fa, fb) in families(&a).iter().zip(families(&b)) {
            for m in 0..=6 {
                // q = fl(e²) is itself rounded: a relative input error ε/(1 − e²) near e → 1.
                let cond = 1.0 + 0.1 / (1.0 - e * e);
                let tol = 4e-15 * cond * (fa[0].abs() + fa[1].abs());
                assert!(
                    (fa[m] - fb[m]).abs() <= tol,
                    "e = {e}, m = {m}: {} vs {}",
                    fa[m],
                    fb[m]
                );
            }
        }
    }
}

/// Exact values at e = 0 for m = 0 … 8.
#[test]
fn exact_values_at_e_zero() {
    let i = Integrals::new(0.0, 8).unwrap();
    let mut worst = 0.0_f64;
    for m in 0..=8 {
        let d0 = if m == 0 { 1.0 } else { 0.0 };
        let d1 = if m == 1 { 1.0 } else { 0.0 };
        let want = [
            PI * d0,
            PI / 2.0 * d0 - PI / 4.0 * d1,
            PI / 2.0 * d0 + PI / 4.0 * d1,
            PI / 2.0 * d1,
        ];
        let got = [i.i0[m], i.i1[m], i.i2[m], i.i3[m]];
        for k in 0..4 {
            let err = (got[k] - want[k]).abs();
            assert!(
                err < 4e-15,
                "I_{{{k},{m}}}(0) = {} want {}",
                got[k],
                want[k]
            );
            worst = worst.max(err);
        }
    }
    eprintln!("e = 0 exact values (m <= 8), max abs error {worst:.2e}");
}

/// Every order the API accepts (m ≤ MAX_ORDER) at e = 0, against the exact values.
#[test]
fn all_orders_exact_at_e_zero() {
    let i = Integrals::new(0.0, MAX_ORDER).unwrap();
    let mut bad = Vec::new();
    for m in 0..=MAX_ORDER {
        let d0 = if m == 0 { 1.0 } else { 0.0 };
        let d1 = if m == 1 { 1.0 } else { 0.0 };
        let want = [
            PI * d0,
            PI / 2.0 * d0 - PI / 4.0 * d1,
            PI / 2.0 * d0 + PI / 4.0 * d1,
            PI / 2.0 * d1,
        ];
        let got = [i.i0[m], i.i1[m], i.i2[m], i.i3[m]];
        for k in 0..4 {
            if (got[k] - want[k]).abs() > 1e-14 {
                bad.push(format!(
                    "I_{{{k},{m}}}(0) = {:.6} (exact {:.6})",
                    got[k], want[k]
                ));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "wrong at e = 0 with order = MAX_ORDER = {MAX_ORDER}: {}",
        bad.join(", ")
    );
}

/// Every order the API accepts (m ≤ MAX_ORDER) against Gauss–Legendre over a range of e and q < 0.
/// The failure message lists the worst error per m.
#[test]
fn all_orders_match_quadrature() {
    let mut per_m = vec![(0.0_f64, 0.0_f64, 0_usize); MAX_ORDER + 1];
    let mut cases: Vec<(Integrals, [Vec<f64>; 4], f64, f64)> = Vec::new();
    for e in [
        0.0, 0.01, 0.05, 0.1, 0.16, 0.2, 0.3, 0.5, 0.7, 0.9, 0.99, 0.999, 0.9999,
    ] {
        let r = quadrature_reference_e(e, MAX_ORDER);
        cases.push((
            Integrals::new(e, MAX_ORDER).unwrap(),
            r,
            e * e,
            gl_tolerance(e),
        ));
    }
    for q in [-10.0, -1.0, -0.1, -0.01] {
        let r = quadrature_reference(q, 1.0 - q, MAX_ORDER);
        cases.push((Integrals::from_q(q, MAX_ORDER).unwrap(), r, q, 5e-14));
    }
    let mut bad = Vec::new();
    for (i, r, q, tol) in &cases {
        let sc = scales(r);
        for (k, fam) in families(i).iter().enumerate() {
            for m in 0..=MAX_ORDER {
                let err = (fam[m] - r[k][m]).abs() / sc[k];
                if err > per_m[m].0 {
                    per_m[m] = (err, *q, k);
                }
                if err >= *tol || err.is_nan() {
                    bad.push(m);
                }
            }
        }
    }
    let table: Vec<String> = per_m
        .iter()
        .enumerate()
        .map(|(m, (err, q, k))| format!("m={m}: {err:.1e} (I_{k}, q={q})"))
        .collect();
    eprintln!(
        "m <= MAX_ORDER vs Gauss-Legendre, worst per m: {}",
        table.join("; ")
    );
    bad.sort_unstable();
    bad.dedup();
    assert!(
        bad.is_empty(),
        "orders {bad:?} are inaccurate (error / family scale, worst per m: {})",
        table.join("; ")
    );
}

/// `from_q(q)` as q → 1 against the quadrature of its own definition, Δ² = (1 − q) + q sin²θ
/// (1 − q is exact in f64 for q ≥ 1/2). Recomputing k'² as (1 − √q)(1 + √q) would put a
/// relative error of about ε/(1 − q) into k'² and hence into I2.
#[test]
fn from_q_near_one_matches_quadrature() {
    let mut worst = (0.0_f64, 0.0_f64);
    for j in 0..=40 {
        let omq = 10f64.powf(-2.0 - 3.7 * j as f64 / 40.0);
        let q = 1.0 - omq;
        if q > E_MAX * E_MAX {
            continue;
        }
        let i = Integrals::from_q(q, 4).unwrap();
        let r = quadrature_reference(q, 1.0 - q, 4);
        let (err, _, _) = max_scaled_error(&i, &r, 4);
        if err > worst.0 {
            worst = (err, q);
        }
    }
    let (err, q) = worst;
    eprintln!(
        "from_q near q = 1 vs its definition: worst {err:.2e} of the family scale at q = {q}"
    );
    let tol = gl_tolerance(q.sqrt());
    assert!(
        err < tol,
        "from_q({q}) off by {err:e} of the family scale (tolerance {tol:e})"
    );
}

/// I0 − 2 ln(4/k') → 0 as e → 1 (relative difference shrinking like k'²), and with the next term
/// (k'²/2)(ln(4/k') − 1) the remainder is O(k'⁴ ln(1/k')). I2 ~ 2/k'² and I1, I3 grow only like
/// ln(1/k') (their integrands vanish like θ² at the peak).
#[test]
fn growth_as_e_tends_to_one() {
    let mut prev = f64::INFINITY;
    let mut report = String::new();
    for kp in [1e-1_f64, 3e-2, 1e-2, 3e-3, 1.5e-3] {
        let e = (1.0 - kp * kp).sqrt();
        let kp = ((1.0 - e) * (1.0 + e)).sqrt();
        let i = Integrals::new(e, 1).unwrap();
        let l = (4.0 / kp).ln();
        let lead = 2.0 * l;
        let rel = ((i.i0[0] - lead) / i.i0[0]).abs();
        assert!(
            rel < prev,
            "relative difference to 2 ln(4/k') not shrinking: {rel:e} after {prev:e}"
        );
        assert!(rel < 0.6 * kp * kp * l, "k' = {kp}: {rel:e}");
        prev = rel;
        let two = lead + 0.5 * kp * kp * (l - 1.0);
        let rem = (i.i0[0] - two).abs();
        assert!(
            rem < kp.powi(4) * (l + 1.0),
            "k' = {kp}: two-term remainder {rem:e}"
        );
        let r2 = i.i2[0] * kp * kp / 2.0;
        assert!(
            (r2 - 1.0).abs() < 2.0 * kp * kp * l,
            "k' = {kp}: I2 k'^2/2 = {r2}"
        );
        let r1 = i.i1[0] / (2.0 * (l - 1.0));
        assert!(
            (r1 - 1.0).abs() < 3.0 * kp * kp * l,
            "k' = {kp}: I1 / (2 (ln(4/k') - 1)) = {r1}"
        );
        report += &format!(" k'={kp:.1e}: {rel:.1e};");
    }
    eprintln!("I0 vs 2 ln(4/k'), relative difference:{report}");
}

/// Invalid arguments are errors, not panics or NaNs.
#[test]
fn invalid_arguments_are_errors() {
    let bad_e = [
        -1e-300,
        -0.1,
        -1.0,
        1.0 - 1e-7,
        1.0,
        1.5,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    for e in bad_e {
        let r = std::panic::catch_unwind(|| Integrals::new(e, 4));
        match r {
            Ok(Err(ContactError::Eccentricity(_))) => {}
            other => panic!("Integrals::new({e}, 4) gave {other:?}, want Err(Eccentricity)"),
        }
    }
    // Just inside the boundary is accepted and finite.
    let i = Integrals::new(E_MAX, 4).unwrap();
    assert!(i
        .i0
        .iter()
        .chain(&i.i1)
        .chain(&i.i2)
        .chain(&i.i3)
        .all(|v| v.is_finite()));
    let bad_q = [
        -10.0 - 1e-9,
        -1e3,
        1.0,
        E_MAX * E_MAX + 1e-9,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    for q in bad_q {
        match std::panic::catch_unwind(|| Integrals::from_q(q, 4)) {
            Ok(Err(ContactError::Eccentricity(_))) => {}
            other => panic!("Integrals::from_q({q}, 4) gave {other:?}, want Err(Eccentricity)"),
        }
    }
    assert!(Integrals::from_q(-10.0, MAX_ORDER).is_ok());
    for order in [MAX_ORDER + 1, MAX_ORDER + 100, usize::MAX] {
        assert_eq!(Integrals::new(0.5, order), Err(ContactError::Order(order)));
        assert_eq!(
            Integrals::from_q(-0.5, order),
            Err(ContactError::Order(order))
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 128,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Random e ∈ [0, E_MAX] (uniform in ln k', k' ≥ 1.42e-3), m ≤ 8, against graded
    /// Gauss–Legendre.
    #[test]
    fn random_e_matches_quadrature(lnkp in (1.42e-3_f64).ln()..0.0) {
        let kp = lnkp.exp();
        let e = ((1.0 - kp) * (1.0 + kp)).sqrt();
        let i = Integrals::new(e, 8).unwrap();
        let r = quadrature_reference_e(e, 8);
        let (err, k, m) = max_scaled_error(&i, &r, 8);
        prop_assert!(err < gl_tolerance(e), "e = {}: I_{{{},{}}} off by {:e}", e, k, m, err);
    }

    /// Random q ∈ [−10, 0), m ≤ 8.
    #[test]
    fn random_negative_q_matches_quadrature(q in -10.0_f64..-1e-12) {
        let i = Integrals::from_q(q, 8).unwrap();
        let r = quadrature_reference(q, 1.0 - q, 8);
        let (err, k, m) = max_scaled_error(&i, &r, 8);
        prop_assert!(err < 5e-14, "q = {}: I_{{{},{}}} off by {:e}", q, k, m, err);
    }
}
