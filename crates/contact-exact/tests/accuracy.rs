//! Eq 50's study (§5.2.2, Fig 7): mean relative error of the truncated and ad hoc laws against
//! the exact law over the hemisphere, rigid flat, δ = 100 nm, M = 1 µm⁻¹.
//!
//! Independent checks: for an isotropic solid the three laws are Hertz's, so the errors vanish
//! and the force is the closed form; and the coarse 24 × 8 grid of the regression test gives the
//! same errors as a grid with four times the nodes in each direction.
//!
//! Regression test, not a reference: `eq50_errors_stay_within_margins_of_earlier_runs` holds the
//! errors to bounds around this code's own earlier results on 48 × 16 directions
//! (`cargo run --release -p contact-exact --example accuracy`, table in docs/accuracy.md):
//! truncated 0.02–0.19% for spheres, up to 1.02% (iron, quartz) and 1.89% (zirconia) at e_g = 0.9;
//! ad hoc 8.5–13.5%. It catches a change in the laws or the study, not an error shared by them.
//! The paper claims the truncated law stays "near or under 1%" (0.1% for spheres) and the ad hoc
//! law is "on the order of 10%".

use aniso_elastic::{Material, Stiffness};
use contact_exact::study::{gauss_legendre01, hemisphere_study};
use contact_exact::Gap;

#[test]
fn gauss_legendre_integrates_polynomials_exactly() {
    // ∫₀¹ x^k dx = 1/(k + 1) for k < 2n.
    let nodes = gauss_legendre01(8);
    for k in 0..16 {
        let s: f64 = nodes.iter().map(|(x, w)| w * x.powi(k)).sum();
        assert!((s - 1.0 / (k as f64 + 1.0)).abs() < 1e-14, "k = {k}: {s}");
    }
}

/// For an isotropic solid every law is Hertz's with E* = E/(1 − ν²), whatever the direction:
/// eq 50's errors vanish (to the solver's tolerance), the force does not depend on the direction,
/// and for a sphere on a flat (R = 1/(2M)) it is F = (4/3) E* R^½ δ^{3/2}. For an elliptic gap the
/// three laws still agree.
#[test]
fn isotropic_errors_vanish_and_the_force_is_hertz() {
    let (e, nu, delta, m) = (200e9, 0.3, 1e-7, 1e6);
    let st = Stiffness::isotropic(e, nu).unwrap();
    let e_star = e / (1.0 - nu * nu);
    for eg in [0.0, 0.7] {
        let s =
            hemisphere_study(&st, Gap::new(m, m / (1.0 - eg * eg)).unwrap(), delta, 12, 6).unwrap();
        for law in [s.truncated, s.adhoc] {
            assert!(
                law.mean_rel_error < 1e-9 && law.max_rel_error < 1e-9,
                "{law:?}"
            );
        }
        assert!(s.exact.max_force - s.exact.min_force < 1e-9 * s.exact.mean_force);
        if eg == 0.0 {
            let hertz = 4.0 / 3.0 * e_star * (0.5 / m).sqrt() * delta.powf(1.5);
            assert!((s.exact.mean_force / hertz - 1.0).abs() < 1e-9);
        }
    }
}

/// Eq 50's integral is converged on the regression test's 24 × 8 grid: a grid with four times the
/// nodes in α and in cos β gives the same mean errors to 2% of their value, well inside the
/// regression bounds' margins, so those bounds test the laws rather than the quadrature.
/// (|f/f_e − 1| has kinks where the error changes sign, so the convergence can be algebraic
/// rather than spectral; the two grids differ by up to 0.7% for the ad hoc law and 0.3% for the
/// truncated law on elliptic gaps, 1e-5 for the truncated law on spheres.)
#[test]
fn eq50_errors_are_converged_on_the_coarse_grid() {
    for (name, eg) in [
        ("iron", 0.0),
        ("zirconia", 0.0),
        ("zirconia", 0.7),
        ("quartz", 0.9),
    ] {
        let st = Material::builtin(name).unwrap().stiffness;
        let gap = Gap::new(1e6, 1e6 / (1.0 - eg * eg)).unwrap();
        let coarse = hemisphere_study(&st, gap, 1e-7, 24, 8).unwrap();
        let fine = hemisphere_study(&st, gap, 1e-7, 96, 32).unwrap();
        for (c, f) in [
            (coarse.truncated, fine.truncated),
            (coarse.adhoc, fine.adhoc),
        ] {
            let (c, f) = (c.mean_rel_error, f.mean_rel_error);
            assert!((c / f - 1.0).abs() < 0.02, "{name} e_g={eg}: {c} vs {f}");
        }
    }
}

/// Regression bounds: margins around this code's earlier results (see the module doc).
#[test]
fn eq50_errors_stay_within_margins_of_earlier_runs() {
    // (material, e_g, truncated mean error upper bound, ad hoc mean error range)
    let cases = [
        ("iron", 0.0, 0.001, (0.08, 0.16)),
        ("quartz", 0.0, 0.001, (0.06, 0.12)),
        ("zirconia", 0.0, 0.003, (0.08, 0.17)),
        ("iron", 0.7, 0.007, (0.08, 0.16)),
        ("zirconia", 0.7, 0.012, (0.08, 0.17)),
        ("quartz", 0.9, 0.015, (0.06, 0.12)),
        ("zirconia", 0.9, 0.025, (0.09, 0.18)),
    ];
    for (name, eg, trunc_max, (ad_lo, ad_hi)) in cases {
        let st = Material::builtin(name).unwrap().stiffness;
        let gap = Gap::new(1e6, 1e6 / (1.0 - eg * eg)).unwrap();
        let s = hemisphere_study(&st, gap, 1e-7, 24, 8).unwrap();
        let (t, a) = (s.truncated.mean_rel_error, s.adhoc.mean_rel_error);
        assert!(t < trunc_max, "{name} e_g={eg}: truncated mean error {t}");
        assert!(
            (ad_lo..ad_hi).contains(&a),
            "{name} e_g={eg}: ad hoc mean error {a}"
        );
        // The truncated law is better than the ad hoc law by at least a factor 5 everywhere.
        assert!(5.0 * t < a);
        // Sanity of the force statistics themselves.
        assert!(s.exact.min_force > 0.0 && s.exact.min_force <= s.exact.mean_force);
    }
    // Zirconia at e_g = 0.9 is where the paper's "near or under 1%" does not hold.
    let st = Material::builtin("zirconia").unwrap().stiffness;
    let s = hemisphere_study(&st, Gap::new(1e6, 1e6 / 0.19).unwrap(), 1e-7, 24, 8).unwrap();
    assert!(
        s.truncated.mean_rel_error > 0.012,
        "{}",
        s.truncated.mean_rel_error
    );
}
