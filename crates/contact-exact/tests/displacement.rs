//! An independent check of eq 28, the combined surface displacement under the Hertz–Willis
//! pressure, and of the integrals I_{k,m}(e) it is built from:
//!
//! w(x1, x2) = (3F/(4a1)) { Σ_m a_m [I_{0,m} − (x1²/a1²) I_{1,m} − (x2²/a1²) I_{2,m}]
//!                          + (x1 x2/a1²) Σ_{m≥1} b_m I_{3,m} },
//!
//! for p = p0 (1 − x1²/a1² − x2²/a2²)^{1/2} on the ellipse x1²/a1² + x2²/a2² < 1, F = (2/3)π p0 a1 a2
//! (eq 9), e = √(1 − a2²/a1²), and the Green's function ŵ = h(ψ)/r with
//! h(ψ) = Σ a_m cos 2mψ + b_m sin 2mψ, ψ the polar angle in the (x1, x2) axes (eqs 25–26).
//!
//! **Independent reference: direct convolution (eq 6) in polar coordinates centred at x.**
//! With x' = x + ρ e_ψ, ŵ(x − x') = h(ψ + π)/ρ = h(ψ)/ρ (h is π-periodic) and the Jacobian ρ
//! cancels the 1/ρ:
//!
//! w(x) = ∫₀^{2π} h(ψ) ∫₀^{ρ1(ψ)} p(x + ρ e_ψ) dρ dψ.
//!
//! Along a ray p²/p0² = c0 − 2Bρ − Aρ² with A = cos²ψ/a1² + sin²ψ/a2², B = x1 cosψ/a1² +
//! x2 sinψ/a2², c0 = 1 − x1²/a1² − x2²/a2² > 0, i.e. A(ρ1 − ρ)(ρ − ρ0) with roots ρ0 < 0 < ρ1,
//! centre c = −B/A and half-width r = √(B² + A c0)/A. The ρ-integral is the area of part of a
//! circular segment, derived here with u = ρ − c:
//!
//! ∫₀^{ρ1} √(A(ρ1 − ρ)(ρ − ρ0)) dρ = √A ∫_{−c}^{r} √(r² − u²) du
//!                                 = √A [π r²/4 + (c/2)√(r² − c²) + (r²/2) asin(c/r)],
//!
//! checked in `segment_area_matches_quadrature` against tanh–sinh quadrature of the ρ-integral.
//! (The convolution uses the equivalent (r²/4)(2β − sin 2β)√A, cos β = −c/r, which does not cancel
//! for short rays.) Only the ψ-integral is numerical: its integrand is smooth and 2π-periodic, so
//! the trapezoid rule converges geometrically (N = 2000 and 4000 are asserted to agree to 1e-14
//! of the typical |w|).
//!
//! Checks: the isotropic circle against Hertz's closed form w = π² p0 (2a² − r²)/(4a) (for
//! ŵ = 1/r); eq 28 with only a_m, only b_m, and both, for e = 0, 0.5, 0.9, 0.99 at interior points;
//! eq 27 (h(θ; φ) = h(θ + φ; 0)) for ellipses rotated by φ, convolving in the unrotated frame; and
//! the full exact law ([`contact_exact::solve_exact`]): its (e, φ, a1, a2, p0) must make the
//! convolved displacement equal δ − g0 (eq 4) inside the contact ellipse.
//!
//! Measured when this file was written (run with `--nocapture` to see them):
//! - eq 28 vs convolution, max over e ∈ {0, 0.5, 0.9, 0.99} and 7 interior points, relative to the
//!   typical |w| = (3F/(4a1)) I_{0,0} Σ(|a_m| + |b_m|): a_m only 1.4e-15, b_m only 9e-17, both
//!   1.2e-15. **Eq 28 as printed agrees with the convolution, including the + sign of the
//!   (x1 x2/a1²) Σ b_m I_{3,m} term** (the same follows analytically: pairing ψ with ψ + π gives
//!   the full chord, w = (π p0 a2/2) ∫₀^π h [1/Δ − (x1 sinψ − x2 cosψ)²/(a1² Δ³)] dψ, whose
//!   cross term is +2 x1 x2 sinψ cosψ = + x1 x2 sin 2ψ).
//! - isotropic circle vs Hertz: convolution 1.3e-14, eq 28 2e-16 (relative to π² p0 a/2).
//! - eq 27 + eq 28 vs the convolution in the unrotated frame: 4.3e-15 relative.
//! - exact law: |w − (δ − g0)| ≤ 2e-15 δ (elliptic gaps), 4.8e-14 δ (circular gap).
//! - segment area: printed form 4.8e-15 of √A r², stable form 2.5e-15 relative, against
//!   tanh–sinh (itself converged to 2.8e-15).

use aniso_elastic::fourier::FourierCoefficients;
use contact_exact::{solve_exact, Gap, Integrals};
use std::f64::consts::PI;

/// The arbitrary Green's-function coefficients (arbitrary units) used by these checks.
const A: [f64; 4] = [1.0, 0.2, -0.1, 0.05];
const B: [f64; 4] = [0.0, 0.15, 0.07, -0.03];

/// h(ψ) = Σ a_m cos 2mψ + b_m sin 2mψ.
fn h(a: &[f64], b: &[f64], psi: f64) -> f64 {
    a.iter()
        .zip(b)
        .enumerate()
        .map(|(m, (am, bm))| {
            let (s, c) = (2.0 * m as f64 * psi).sin_cos();
            am * c + bm * s
        })
        .sum()
}

/// A ray from (x1, x2) in direction (cψ, sψ) through the ellipse: p²/p0² = A(ρ1 − ρ)(ρ − ρ0).
struct Ray {
    /// A = cos²ψ/a1² + sin²ψ/a2².
    a: f64,
    /// c0 = 1 − x1²/a1² − x2²/a2² (p²/p0² at ρ = 0).
    c0: f64,
    /// Centre c = (ρ0 + ρ1)/2 and half-width r of the chord.
    c: f64,
    r: f64,
    rho0: f64,
    rho1: f64,
}

fn ray(a1: f64, a2: f64, x1: f64, x2: f64, cp: f64, sp: f64) -> Ray {
    let a = cp * cp / (a1 * a1) + sp * sp / (a2 * a2);
    let b = x1 * cp / (a1 * a1) + x2 * sp / (a2 * a2);
    let c0 = 1.0 - x1 * x1 / (a1 * a1) - x2 * x2 / (a2 * a2);
    assert!(c0 > 0.0, "point outside the ellipse");
    let c = -b / a;
    let r = (b * b + a * c0).sqrt() / a;
    // Roots without cancellation: the larger-magnitude one directly, the other from ρ0 ρ1 = −c0/A.
    let (rho0, rho1) = if c < 0.0 {
        let rho0 = c - r;
        (rho0, -c0 / a / rho0)
    } else {
        let rho1 = c + r;
        (-c0 / a / rho1, rho1)
    };
    Ray {
        a,
        c0,
        c,
        r,
        rho0,
        rho1,
    }
}

/// The closed form as derived (see the module doc):
/// √A [π r²/4 + (c/2)√(r² − c²) + (r²/2) asin(c/r)]. It cancels for rays leaving the ellipse
/// quickly (c → −r), so the convolution uses the equivalent [`segment_area`].
fn segment_area_printed(g: &Ray) -> f64 {
    let (c, r) = (g.c, g.r);
    g.a.sqrt()
        * (PI * r * r / 4.0
            + 0.5 * c * (r * r - c * c).max(0.0).sqrt()
            + 0.5 * r * r * (c / r).asin())
}

/// The same integral as (r²/4)(2β − sin 2β) √A with cos β = −c/r, sin β = √(c0/A)/r
/// (u = r cos t in ∫_{−c}^{r} √(r² − u²) du), summing the series of 2β − sin 2β for small β.
fn segment_area(g: &Ray) -> f64 {
    let beta = ((g.c0 / g.a).sqrt() / g.r).atan2(-g.c / g.r);
    let x = 2.0 * beta;
    let f = if x < 0.5 {
        // x − sin x = x³/3! − x⁵/5! + …
        let (mut term, mut sum, mut k) = (x * x * x / 6.0, 0.0_f64, 3.0);
        while term.abs() > 1e-18 * sum.abs().max(f64::MIN_POSITIVE) {
            sum += term;
            term *= -x * x / ((k + 1.0) * (k + 2.0));
            k += 2.0;
        }
        sum
    } else {
        x - x.sin()
    };
    g.a.sqrt() * g.r * g.r / 4.0 * f
}

/// ∫₀^{ρ1} (1 − x1'²/a1² − x2'²/a2²)^{1/2} dρ along the ray at angle ψ (ellipse frame).
fn ray_integral(a1: f64, a2: f64, x1: f64, x2: f64, psi: f64) -> f64 {
    let (sp, cp) = psi.sin_cos();
    segment_area(&ray(a1, a2, x1, x2, cp, sp))
}

/// w(x) by direct convolution: trapezoid rule with n points in ψ ∈ [0, 2π).
#[allow(clippy::too_many_arguments)]
fn w_convolution(
    a: &[f64],
    b: &[f64],
    a1: f64,
    a2: f64,
    p0: f64,
    x1: f64,
    x2: f64,
    n: usize,
) -> f64 {
    let dpsi = 2.0 * PI / n as f64;
    let mut sum = 0.0;
    for j in 0..n {
        let psi = j as f64 * dpsi;
        sum += h(a, b, psi) * ray_integral(a1, a2, x1, x2, psi);
    }
    p0 * sum * dpsi
}

/// w(x) by eq 28 with the crate's integrals.
fn w_eq28(a: &[f64], b: &[f64], a1: f64, a2: f64, p0: f64, x1: f64, x2: f64) -> f64 {
    let e = (1.0 - (a2 / a1).powi(2)).max(0.0).sqrt();
    let order = a.len() - 1;
    let i = Integrals::new(e, order).unwrap();
    let force = 2.0 / 3.0 * PI * p0 * a1 * a2;
    let (u1, u2) = (x1 / a1, x2 / a1);
    let mut s = 0.0;
    for m in 0..=order {
        s += a[m] * (i.i0[m] - u1 * u1 * i.i1[m] - u2 * u2 * i.i2[m]);
    }
    for m in 1..=order {
        s += u1 * u2 * b[m] * i.i3[m];
    }
    3.0 * force / (4.0 * a1) * s
}

/// Interior points, as fractions (ξ1, ξ2) of (a1, a2).
const POINTS: [(f64, f64); 7] = [
    (0.0, 0.0),
    (0.3, 0.2),
    (-0.5, 0.4),
    (0.7, -0.6),
    (0.1, -0.9),
    (-0.85, -0.3),
    (0.6, 0.6),
];

/// ∫₀^{ρ1} √(A(ρ1 − ρ)(ρ − ρ0)) dρ by tanh–sinh quadrature with step h: ρ = (ρ1/2)(1 + tanh u),
/// u = (π/2) sinh t, the distances to both ends formed without cancellation. The doubly
/// exponential clustering at ρ = 0 resolves the nearby root ρ0 when it is close (points near the
/// ellipse's edge).
fn segment_area_tanh_sinh(g: &Ray, h: f64) -> f64 {
    let (r0, r1) = (g.rho0, g.rho1);
    let mut sum = 0.0;
    let kmax = (4.5 / h).ceil() as i64;
    for k in -kmax..=kmax {
        let t = k as f64 * h;
        let u = 0.5 * PI * t.sinh();
        let to_end = r1 / (1.0 + (2.0 * u).exp()); // ρ1 − ρ
        let from_start = r1 / (1.0 + (-2.0 * u).exp()); // ρ − 0
        let weight = 0.5 * r1 * 0.5 * PI * t.cosh() / u.cosh().powi(2);
        sum += weight * (g.a * to_end * (from_start - r0)).sqrt();
    }
    sum * h
}

/// The two ρ closed forms against tanh–sinh quadrature (which is itself converged: steps 1/32 and
/// 1/64 agree). The printed form is compared in absolute terms (scale √A r², it cancels for short
/// rays), the stable one relatively.
#[test]
fn segment_area_matches_quadrature() {
    let (mut worst_printed, mut worst_stable, mut worst_ts) = (0.0_f64, 0.0_f64, 0.0_f64);
    for (a1, a2) in [(1.0, 1.0), (1.7, 0.9), (2.0, 0.3)] {
        for &(f1, f2) in POINTS
            .iter()
            .chain(&[(0.99, 0.1), (-0.3, 0.95), (0.0, -0.9999)])
        {
            let (x1, x2) = (f1 * a1, f2 * a2);
            for j in 0..37 {
                let psi = 2.0 * PI * j as f64 / 37.0 + 0.1;
                let (sp, cp) = psi.sin_cos();
                let g = ray(a1, a2, x1, x2, cp, sp);
                // The factored quadratic is the original one.
                for t in [0.37, 0.9] {
                    let rho = g.rho0 + t * (g.rho1 - g.rho0);
                    let direct = 1.0
                        - (x1 + rho * cp).powi(2) / (a1 * a1)
                        - (x2 + rho * sp).powi(2) / (a2 * a2);
                    let factored = g.a * (g.rho1 - rho) * (rho - g.rho0);
                    assert!((direct - factored).abs() < 1e-14, "{direct} vs {factored}");
                }
                let q = segment_area_tanh_sinh(&g, 1.0 / 64.0);
                let q2 = segment_area_tanh_sinh(&g, 1.0 / 32.0);
                worst_ts = worst_ts.max(((q - q2) / q).abs());
                let scale = g.a.sqrt() * g.r * g.r;
                worst_printed = worst_printed.max((segment_area_printed(&g) - q).abs() / scale);
                worst_stable = worst_stable.max(((segment_area(&g) - q) / q).abs());
            }
        }
    }
    eprintln!(
        "segment area vs tanh-sinh: printed form {worst_printed:.2e} of sqrt(A) r^2, stable form \
         {worst_stable:.2e} relative (tanh-sinh h = 1/32 vs 1/64: {worst_ts:.2e})"
    );
    assert!(
        worst_ts < 1e-13,
        "tanh-sinh reference not converged: {worst_ts:e}"
    );
    assert!(
        worst_printed < 2e-14,
        "printed segment-area formula off by {worst_printed:e}"
    );
    assert!(
        worst_stable < 2e-14,
        "stable segment-area formula off by {worst_stable:e}"
    );
}

/// h = 1 on a circle: Hertz's classical w = π p0 (2a² − r²)/(4a E*) for ŵ = 1/(πE* r), i.e.
/// w = π² p0 (2a² − r²)/(4a) for ŵ = 1/r,
/// against both the convolution and eq 28.
#[test]
fn isotropic_circle_matches_hertz() {
    let (a, p0) = (1.3, 0.7);
    let mut worst = (0.0_f64, 0.0_f64);
    let scale = PI * PI * p0 * a / 2.0;
    for &(f1, f2) in &POINTS {
        let (x1, x2) = (f1 * a, f2 * a);
        let hertz = PI * PI * p0 * (2.0 * a * a - x1 * x1 - x2 * x2) / (4.0 * a);
        let conv = w_convolution(&[1.0], &[0.0], a, a, p0, x1, x2, 2000);
        let e28 = w_eq28(&[1.0], &[0.0], a, a, p0, x1, x2);
        worst.0 = worst.0.max((conv - hertz).abs() / scale);
        worst.1 = worst.1.max((e28 - hertz).abs() / scale);
    }
    eprintln!(
        "isotropic circle: convolution vs Hertz {:.2e}, eq 28 vs Hertz {:.2e}",
        worst.0, worst.1
    );
    assert!(worst.0 < 1e-13 && worst.1 < 1e-13, "{worst:?}");
}

/// Eq 28 against the convolution, for the a_m alone, the b_m alone, and both; e = 0, 0.5, 0.9,
/// 0.99. Errors are relative to the typical magnitude of w, (3F/(4a1)) I_{0,0} Σ(|a_m| + |b_m|).
#[test]
fn eq28_matches_convolution() {
    let zero = [0.0; 4];
    let sets: [(&str, &[f64], &[f64]); 3] = [
        ("a only", &A, &zero),
        ("b only", &zero, &B),
        ("a and b", &A, &B),
    ];
    let (a1, p0) = (1.7, 2.3);
    let mut report = String::new();
    for (name, a, b) in sets {
        let mut worst = 0.0_f64;
        let mut worst_at = (0.0, 0.0, 0.0, 0.0, 0.0);
        for e in [0.0_f64, 0.5, 0.9, 0.99] {
            let a2 = a1 * ((1.0 - e) * (1.0 + e)).sqrt();
            let i00 = Integrals::new(e, 0).unwrap().i0[0];
            let norm: f64 = A.iter().chain(&B).map(|v| v.abs()).sum();
            let scale = 3.0 * (2.0 / 3.0 * PI * p0 * a1 * a2) / (4.0 * a1) * i00 * norm;
            for &(f1, f2) in &POINTS {
                let (x1, x2) = (f1 * a1, f2 * a2);
                let conv = w_convolution(a, b, a1, a2, p0, x1, x2, 2000);
                let conv2 = w_convolution(a, b, a1, a2, p0, x1, x2, 4000);
                assert!(
                    (conv - conv2).abs() < 1e-14 * scale,
                    "ψ quadrature not converged: {conv} vs {conv2}"
                );
                let e28 = w_eq28(a, b, a1, a2, p0, x1, x2);
                let err = (e28 - conv).abs() / scale;
                if err > worst {
                    worst = err;
                    worst_at = (e, x1, x2, e28, conv);
                }
                assert!(
                    err < 1e-10,
                    "{name}: e = {e}, x = ({x1}, {x2}): eq 28 gives {e28}, convolution {conv} \
                     (difference {:e}, {err:e} of the typical |w|)",
                    e28 - conv
                );
            }
        }
        report += &format!(" {name}: {worst:.1e} (worst at e, x1, x2, eq28, conv = {worst_at:?});");
    }
    eprintln!("eq 28 vs convolution, max error / typical |w|:{report}");
}

/// Eq 27 with eq 28: an ellipse whose x1 axis is at angle φ from x, the Green's function given by
/// its coefficients at φ = 0 (h0(α), α measured from x). The convolution is done in the (x, y)
/// frame with h0; eq 28 uses x1 = x cos φ + y sin φ, x2 = −x sin φ + y cos φ (inverse of eq 30)
/// and a_m(φ), b_m(φ) from eq 27.
#[test]
fn eq27_rotation_matches_convolution() {
    let (a1, a2, p0) = (1.2, 0.7, 1.0);
    let mut worst = 0.0_f64;
    for phi in [0.3, -1.1, 2.0, PI / 2.0] {
        // Eq 27.
        let mut am = A.to_vec();
        let mut bm = B.to_vec();
        for m in 1..A.len() {
            let (s, c) = (2.0 * m as f64 * phi).sin_cos();
            am[m] = A[m] * c + B[m] * s;
            bm[m] = -A[m] * s + B[m] * c;
        }
        let (sp, cp) = phi.sin_cos();
        for &(f1, f2) in &POINTS {
            let (x1, x2) = (f1 * a1, f2 * a2);
            // The same point in the gap frame (eq 30).
            let (x, y) = (x1 * cp - x2 * sp, x2 * cp + x1 * sp);
            // Convolution in the gap frame: rays at angle α from x, i.e. ψ = α − φ from x1.
            let n = 2000;
            let mut sum = 0.0;
            for j in 0..n {
                let alpha = 2.0 * PI * j as f64 / n as f64;
                // The ray's direction and start point expressed in the ellipse frame.
                let (sa, ca) = alpha.sin_cos();
                let (d1, d2) = (ca * cp + sa * sp, -ca * sp + sa * cp);
                let (s1, s2) = (x * cp + y * sp, -x * sp + y * cp);
                let psi = d2.atan2(d1);
                sum += h(&A, &B, alpha) * ray_integral(a1, a2, s1, s2, psi);
            }
            let conv = p0 * sum * 2.0 * PI / n as f64;
            let e28 = w_eq28(&am, &bm, a1, a2, p0, x1, x2);
            let scale = e28.abs().max(conv.abs());
            let err = (e28 - conv).abs() / scale;
            assert!(
                err < 1e-10,
                "φ = {phi}, x = ({x}, {y}): eq 27+28 {e28}, convolution {conv}"
            );
            worst = worst.max(err);
        }
    }
    eprintln!("eq 27 + eq 28 vs convolution in the gap frame, max relative error {worst:.2e}");
}

/// The exact law end to end: for the solved (e, φ, a1, p0), the convolved displacement equals
/// δ − g0 = δ − M x² − N y² (eq 4) at points inside the contact ellipse, for an elliptic and a
/// circular gap.
#[test]
fn exact_solution_satisfies_the_boundary_condition() {
    let coeffs = FourierCoefficients {
        a: A.to_vec(),
        b: B.to_vec(),
    };
    let delta = 1e-3;
    let mut report = String::new();
    for (m, n) in [(1.0, 2.5), (1.0, 1.0), (1.0, 8.0)] {
        let gap = Gap::new(m, n).unwrap();
        let sol = solve_exact(&coeffs, gap, delta).unwrap();
        let c = sol.contact;
        let (sp, cp) = c.phi.sin_cos();
        let mut worst = 0.0_f64;
        for &(f1, f2) in &POINTS {
            let (x1, x2) = (f1 * c.a1, f2 * c.a2);
            let (x, y) = (x1 * cp - x2 * sp, x2 * cp + x1 * sp);
            let nn = 2000;
            let mut sum = 0.0;
            for j in 0..nn {
                let alpha = 2.0 * PI * j as f64 / nn as f64;
                let (sa, ca) = alpha.sin_cos();
                let psi = (-ca * sp + sa * cp).atan2(ca * cp + sa * sp);
                sum += h(&A, &B, alpha) * ray_integral(c.a1, c.a2, x1, x2, psi);
            }
            let w = c.p0 * sum * 2.0 * PI / nn as f64;
            let want = delta - m * x * x - n * y * y;
            let err = (w - want).abs() / delta;
            worst = worst.max(err);
            assert!(
                err < 1e-9,
                "gap ({m}, {n}): e = {}, φ = {}: at ({x}, {y}) w = {w}, δ − g0 = {want} ({err:e} δ)",
                c.e,
                c.phi
            );
        }
        report += &format!(
            " M={m}, N={n} (e = {:.4}, φ = {:.4}): {worst:.1e};",
            c.e, c.phi
        );
    }
    eprintln!("exact law: |w - (δ - g0)| / δ inside the contact:{report}");
}
