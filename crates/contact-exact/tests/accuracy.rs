//! The paper's accuracy claims (§5.2.2, Fig 7), measured: mean relative error (eq 50) of the
//! truncated and ad hoc laws against the exact law over the hemisphere, rigid flat, δ = 100 nm,
//! M = 1 µm⁻¹. The paper claims the truncated law stays "near or under 1%" (0.1% for spheres) and
//! the ad hoc law is "on the order of 10%". Measured on 48 × 16 directions
//! (`cargo run --release -p contact-exact --example accuracy`, table in docs/accuracy.md):
//! truncated 0.02–0.19% for spheres, up to 1.02% (iron, quartz) and 1.89% (zirconia) at e_g = 0.9;
//! ad hoc 8.5–13.5%. This test pins those findings on a coarser 24 × 8 grid, within a margin.

use aniso_elastic::Material;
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

#[test]
fn paper_accuracy_claims_as_measured() {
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
