//! Impacts against closed forms: a head-on Hertz impact (Johnson 1985 §11.4; Chung & Ooi 2011
//! tests 1–2), restitution falling with damping, and the anisotropic duration from the composite
//! modulus.

use super::support::*;

#[test]
fn head_on_impact_matches_hertz() {
    let v = 1.0;
    let dt = 1e-8;
    let m = RHO * std::f64::consts::PI * 1e-6 / 6.0;
    let imp = impact(
        MaterialModel::Isotropic { e_star: E_STEEL },
        DQuat::IDENTITY,
        false,
        v,
        0.0,
        dt,
    );
    let tc = hertz_duration(0.5 * m, 0.0025, 0.5 * E_STEEL, v);
    assert!(
        (imp.duration / tc - 1.0).abs() < 5e-3,
        "duration {} vs Hertz {tc}",
        imp.duration
    );
    assert!(
        (imp.restitution - 1.0).abs() < 1e-6,
        "restitution {}",
        imp.restitution
    );
    // Semi-implicit Euler conserves a modified energy; the error is O(ω dt) during contact and
    // vanishes once the spheres part (the restitution above).
    assert!(
        imp.energy_error < 2e-3,
        "energy error during contact {}",
        imp.energy_error
    );
    let wall = impact(
        MaterialModel::Isotropic { e_star: E_STEEL },
        DQuat::IDENTITY,
        true,
        v,
        0.0,
        dt,
    );
    let tc_wall = hertz_duration(m, 0.005, E_STEEL, v);
    assert!(
        (wall.duration / tc_wall - 1.0).abs() < 5e-3,
        "wall: {} vs {tc_wall}",
        wall.duration
    );
    assert!((wall.restitution - 1.0).abs() < 1e-6);
}

#[test]
fn damping_lowers_restitution_monotonically() {
    let mut last = 1.0 + 1e-6;
    for gamma in [0.0, 1.0, 3.0, 10.0] {
        let e = impact(
            MaterialModel::Isotropic { e_star: E_STEEL },
            DQuat::IDENTITY,
            false,
            1.0,
            gamma,
            2e-8,
        )
        .restitution;
        assert!(e < last, "γ = {gamma}: {e} not below {last}");
        if gamma > 0.0 {
            assert!(e < 1.0 - 1e-4);
        }
        last = e;
    }
}

/// With anisotropic zirconia the duration follows the composite modulus: t_c ∝ Ẽ*^{−2/5}.
#[test]
fn anisotropic_duration_follows_the_composite_modulus() {
    let zr = Material::builtin("zirconia").unwrap();
    let table = truncated_table(&zr);
    let body = aniso_elastic::Body::new(&zr.stiffness);
    // Contact normal along x in the global frame: crystal direction q⁻¹ x.
    let orientations = [
        DQuat::IDENTITY,
        DQuat::from_rotation_z(std::f64::consts::FRAC_PI_2),
        DQuat::from_euler(glam::EulerRot::ZYX, 0.4, 1.0, 0.3),
    ];
    let mut base = None;
    let mut moduli = vec![];
    for q in orientations {
        let e_body = body
            .truncated_modulus(q.inverse() * DVec3::X, Quadrature::DEFAULT)
            .unwrap();
        moduli.push(e_body);
        let imp = impact(
            MaterialModel::Table(table.clone()),
            q,
            false,
            1.0,
            0.0,
            1e-8,
        );
        let (d0, e0) = *base.get_or_insert((imp.duration, e_body));
        let predicted = (e_body / e0).powf(-0.4);
        assert!(
            (imp.duration / d0 / predicted - 1.0).abs() < 2e-3,
            "{} vs {predicted}",
            imp.duration / d0
        );
    }
    let (lo, hi) = moduli
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(a, b), &e| (a.min(e), b.max(e)));
    assert!(
        hi / lo > 1.05,
        "the orientations differ enough to test something: {moduli:?}"
    );
}
