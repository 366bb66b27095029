//! Checks of the truncated (eq 37) and ad hoc (eq 43) moduli against closed forms, published
//! tables, invariances and the crystal-class ordering. Every reference value is independent of
//! the code under test.

// Published reference values are quoted exactly as printed (3.141593 is their rounded π).
#![allow(clippy::approx_constant)]

mod common;
use aniso_elastic::green::{ContactBasis, HalfSpace};
use aniso_elastic::modulus::{
    angles_from_normal, fibonacci_sphere, normal_from_angles, polar_axes,
};
use common::{direction, unit_quat};

fn fibonacci_sphere_01(k: usize) -> Vec<DVec3> {
    fibonacci_sphere(k, 0.1)
}
use aniso_elastic::{Body, ElasticError, Material, Quadrature, Stiffness};
use glam::{DMat3, DQuat, DVec3};
use proptest::prelude::*;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Isotropic limit: Ẽ* = E/(1 − ν²) in every direction (§3.2.2), both laws.
#[test]
fn isotropic_limit_is_plane_strain_modulus() {
    for (e, nu) in [(200e9, 0.3), (70e9, 0.0), (1e6, 0.49), (100e9, -0.5)] {
        let body = Body::new(&Stiffness::isotropic(e, nu).unwrap());
        let expect = e / (1.0 - nu * nu);
        for n in fibonacci_sphere_01(50) {
            let t = body.truncated_modulus(n, Quadrature::DEFAULT).unwrap();
            let a = body.adhoc(n).unwrap();
            // The integrand is then a trigonometric polynomial: the rule is exact to round-off.
            assert!(
                rel(t, expect) < 1e-13,
                "truncated {t} vs {expect} (E={e}, nu={nu})"
            );
            assert!(
                rel(a.e_star, expect) < 1e-13,
                "ad hoc {} vs {expect}",
                a.e_star
            );
            assert!(rel(a.young_n, e) < 1e-13 && (a.poisson_n - nu).abs() < 1e-13);
        }
    }
}

/// Delafargue & Ulm (2004), Int. J. Solids Struct. 41, 7351, eq 9: exact indentation modulus of a
/// transversely isotropic solid indented along its symmetry axis X3,
/// M3 = 2 sqrt[ (C11 C33 − C13²)/C11 · 1/(1/C44 + 2/(sqrt(C11 C33) + C13)) ].
fn delafargue_ulm_m3(c: &Stiffness) -> f64 {
    let (c11, c33, c13, c44) = (c.c(1, 1), c.c(3, 3), c.c(1, 3), c.c(4, 4));
    2.0 * ((c11 * c33 - c13 * c13) / c11 / (1.0 / c44 + 2.0 / ((c11 * c33).sqrt() + c13))).sqrt()
}

#[test]
fn transversely_isotropic_along_axis_matches_delafargue_ulm() {
    let strongly_anisotropic = Stiffness::hexagonal(300e9, 80e9, 20e9, 120e9, 40e9).unwrap();
    let cases = [
        (
            "magnesium",
            Material::builtin("magnesium").unwrap().stiffness,
        ),
        ("synthetic", strongly_anisotropic),
        (
            "zinc-like",
            Stiffness::hexagonal(163.7e9, 63.9e9, 38.8e9, 36.4e9, 53.0e9).unwrap(),
        ),
    ];
    for (name, c) in cases {
        let body = Body::new(&c);
        let expect = delafargue_ulm_m3(&c);
        // Near round-off with a converged rule.
        let fine = body
            .truncated_modulus(DVec3::Z, Quadrature::REFERENCE)
            .unwrap();
        assert!(
            rel(fine, expect) < 1e-13,
            "{name}: {fine} vs {expect}, rel {}",
            rel(fine, expect)
        );
        // The default rule's stated accuracy (1e-10) holds for the real crystals; the synthetic
        // solid (C11/C44 = 15) is far more anisotropic than any built-in crystal and the default
        // gives only 3.5e-7 there (docs/green-convergence.md states this limit).
        let got = body
            .truncated_modulus(DVec3::Z, Quadrature::DEFAULT)
            .unwrap();
        let tol = if name == "synthetic" { 1e-6 } else { 1e-10 };
        assert!(
            rel(got, expect) < tol,
            "{name}: {got} vs {expect}, rel {}",
            rel(got, expect)
        );
        // Along the axis h(θ) is constant, so the ad hoc law has no reason to agree; the
        // truncated and exact laws coincide there.
    }
}

/// Published look-up-table nodes of the paper's authors (quoted here from
/// Mowlavi & Kamrin 2021, Granular Matter 23:26, companion code
/// github.com/smowlavi/AnisotropicGrains, stored_lookup_tables/{Fe,SiO2,ZrO2}.mat), rounded to
/// 1e-4 GPa.
#[test]
fn matches_published_lookup_table_nodes() {
    let nodes: &[(&str, &[[f64; 3]])] = &[
        (
            "iron",
            &[
                [0.0, 0.0, 215.6671],
                [0.745463, 0.541654, 230.2416],
                [2.129893, 1.083308, 236.5603],
                [0.0, 1.516631, 215.8481],
                [1.59742, 1.516631, 215.8918],
                [4.685765, 1.624962, 215.8918],
                [3.514324, 2.166616, 234.8785],
                [0.0, 3.141593, 215.6671],
            ],
        ),
        (
            "quartz",
            &[
                [0.0, 0.0, 104.9787],
                [0.745463, 0.541654, 101.4839],
                [2.129893, 1.083308, 93.2916],
                [0.0, 1.516631, 89.262],
                [1.59742, 1.516631, 89.5298],
                [4.685765, 1.624962, 89.5298],
                [3.514324, 2.166616, 90.9447],
                [0.0, 3.141593, 104.9787],
            ],
        ),
        (
            "zirconia",
            &[
                [0.0, 0.0, 214.7713],
                [0.745463, 0.541654, 204.1143],
                [2.129893, 1.083308, 295.0399],
                [0.0, 1.516631, 287.7752],
                [1.59742, 1.516631, 284.966],
                [4.685765, 1.624962, 284.6936],
                [3.514324, 2.166616, 220.2243],
                [0.0, 3.141593, 214.7713],
            ],
        ),
    ];
    for (name, list) in nodes {
        let body = Body::new(&Material::builtin(name).unwrap().stiffness);
        for &[alpha, beta, gpa] in list.iter() {
            let got = body
                .truncated_modulus(normal_from_angles(alpha, beta), Quadrature::DEFAULT)
                .unwrap()
                / 1e9;
            // The published angles are rounded to 1e-6 rad and the moduli to 1e-4 GPa.
            assert!(
                (got - gpa).abs() < 1.5e-4,
                "{name} at ({alpha}, {beta}): {got} vs {gpa} GPa"
            );
        }
    }
}

/// Cubic crystals: Ẽ*[100] < Ẽ*[110] < Ẽ*[111] when 2C44/(C11 − C12) > 1, reversed below 1.
#[test]
fn cubic_ordering_follows_anisotropy_ratio() {
    let dirs = [DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::ONE];
    let cases = [
        Material::builtin("iron").unwrap().stiffness,
        Material::builtin("copper").unwrap().stiffness,
        Material::builtin("aluminium").unwrap().stiffness,
        Stiffness::cubic(200e9, 100e9, 30e9).unwrap(), // ratio 0.6
        Stiffness::cubic(250e9, 150e9, 20e9).unwrap(), // ratio 0.4
    ];
    for c in cases {
        let ar = c.zener_ratio();
        let body = Body::new(&c);
        let e: Vec<f64> = dirs
            .iter()
            .map(|&n| body.truncated_modulus(n, Quadrature::DEFAULT).unwrap())
            .collect();
        let a: Vec<f64> = dirs
            .iter()
            .map(|&n| body.adhoc(n).unwrap().e_star)
            .collect();
        for v in [&e, &a] {
            if ar > 1.0 {
                assert!(v[0] < v[1] && v[1] < v[2], "AR = {ar}: {v:?}");
            } else {
                assert!(v[0] > v[1] && v[1] > v[2], "AR = {ar}: {v:?}");
            }
        }
    }
}

/// The default quadrature reaches 1e-10 relative accuracy (against a 128 × 128 rule) for iron,
/// quartz and zirconia in 100 directions (the study behind docs/green-convergence.md).
#[test]
fn default_quadrature_converged_to_1e_10() {
    for name in ["iron", "quartz", "zirconia"] {
        let body = Body::new(&Material::builtin(name).unwrap().stiffness);
        let mut worst = 0.0_f64;
        for n in fibonacci_sphere_01(100) {
            let d = body.truncated_modulus(n, Quadrature::DEFAULT).unwrap();
            let r = body.truncated_modulus(n, Quadrature::REFERENCE).unwrap();
            worst = worst.max(rel(d, r));
        }
        assert!(worst < 1e-10, "{name}: worst relative error {worst:e}");
        // And the error is not trivially zero: a coarse rule is measurably worse, so the test
        // compares two genuinely different computations.
        let coarse =
            body.truncated_modulus(DVec3::new(0.3, 0.5, 0.8), Quadrature::new(8, 8).unwrap());
        let r = body
            .truncated_modulus(DVec3::new(0.3, 0.5, 0.8), Quadrature::REFERENCE)
            .unwrap();
        assert!(rel(coarse.unwrap(), r) > 1e-7);
    }
}

/// a₀ is the mean of h over θ: it does not depend on the choice of tangent axes.
#[test]
fn a0_independent_of_tangent_axes() {
    let hs = HalfSpace::new(&Material::builtin("zirconia").unwrap().stiffness);
    let n = DVec3::new(0.2, -0.7, 0.4).normalize();
    let q = Quadrature::DEFAULT;
    let mut values = vec![];
    for hint in [DVec3::X, DVec3::Y, DVec3::new(1.0, 2.0, 3.0)] {
        let basis = ContactBasis::new(n, hint).unwrap();
        let h = hs.h_samples(&basis, q);
        values.push(h.iter().sum::<f64>() / h.len() as f64);
    }
    for v in &values {
        assert!(rel(*v, values[0]) < 1e-12);
    }
}

#[test]
fn bad_tensors_are_rejected_with_the_right_error() {
    let mut c = *Stiffness::isotropic(200e9, 0.3).unwrap().voigt();
    let mut nan = c;
    nan[2][4] = f64::NAN;
    assert!(matches!(
        Stiffness::from_voigt(nan),
        Err(ElasticError::NonFinite { .. })
    ));
    let mut asym = c;
    asym[0][3] = 5e9;
    match Stiffness::from_voigt(asym) {
        Err(ElasticError::Asymmetric { i: 1, j: 4, .. }) => {}
        other => panic!("expected asymmetry C14/C41, got {other:?}"),
    }
    // Indefinite: C12 > C11 makes the (1, −1, 0) normal strain mode negative.
    c[0][1] = 300e9;
    c[1][0] = 300e9;
    match Stiffness::from_voigt(c) {
        Err(ElasticError::NotPositiveDefinite { min_eigenvalue, .. }) => {
            assert!(min_eigenvalue < 0.0);
            let msg = Stiffness::from_voigt(c).unwrap_err().to_string();
            assert!(msg.contains("smallest eigenvalue"), "{msg}");
        }
        other => panic!("expected not positive definite, got {other:?}"),
    }
    // Cubic stability needs C44 > 0 and C11 > |C12|, C11 + 2 C12 > 0.
    assert!(Stiffness::cubic(200e9, 100e9, -1e9).is_err());
    assert!(Stiffness::cubic(100e9, -60e9, 50e9).is_err());
    assert!(Stiffness::isotropic(200e9, 0.5).is_err());
    assert!(Stiffness::isotropic(-1.0, 0.3).is_err());
    // Bad directions and rotations.
    let body = Body::new(&Stiffness::isotropic(200e9, 0.3).unwrap());
    assert!(body
        .truncated_modulus(DVec3::ZERO, Quadrature::DEFAULT)
        .is_err());
    assert!(body
        .truncated_modulus(DVec3::new(f64::NAN, 0.0, 1.0), Quadrature::DEFAULT)
        .is_err());
    assert!(body.adhoc(DVec3::new(f64::INFINITY, 0.0, 1.0)).is_err());
    let s = Stiffness::isotropic(200e9, 0.3).unwrap();
    assert!(s
        .rotated(DMat3::from_diagonal(DVec3::new(1.0, 1.0, -1.0)))
        .is_err());
    assert!(s
        .rotated_by_quat(DQuat::from_xyzw(0.0, 0.0, 0.0, 2.0))
        .is_err());
    assert!(Quadrature::new(2, 24).is_err());
}

#[test]
fn angle_helpers_round_trip() {
    for n in fibonacci_sphere_01(30) {
        let (a, b) = angles_from_normal(n);
        assert!((normal_from_angles(a, b) - n).length() < 1e-14);
        let (ea, eb) = polar_axes(a, b);
        assert!(ea.dot(n).abs() < 1e-14 && eb.dot(n).abs() < 1e-14 && ea.dot(eb).abs() < 1e-14);
        assert!((ea.cross(n) - eb).length() < 1e-14);
    }
}

fn material_strategy() -> impl Strategy<Value = &'static str> {
    prop_oneof![
        Just("iron"),
        Just("quartz"),
        Just("zirconia"),
        Just("sapphire")
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Rotating the crystal and the normal together leaves both moduli unchanged; n and −n agree.
    #[test]
    fn moduli_invariant_under_joint_rotation(name in material_strategy(), q in unit_quat(), n in direction()) {
        let c = Material::builtin(name).unwrap().stiffness;
        let rotated = c.rotated_by_quat(q).unwrap();
        let (b0, b1) = (Body::new(&c), Body::new(&rotated));
        let e0 = b0.truncated_modulus(n, Quadrature::DEFAULT).unwrap();
        let e1 = b1.truncated_modulus(q * n, Quadrature::DEFAULT).unwrap();
        let e2 = b0.truncated_modulus(-n, Quadrature::DEFAULT).unwrap();
        prop_assert!(rel(e1, e0) < 1e-10, "rotated {} vs {}", e1, e0);
        prop_assert!(rel(e2, e0) < 1e-12, "-n {} vs {}", e2, e0);
        let a0 = b0.adhoc(n).unwrap().e_star;
        let a1 = b1.adhoc(q * n).unwrap().e_star;
        prop_assert!(rel(a1, a0) < 1e-10);
        prop_assert!(rel(b0.adhoc(-n).unwrap().e_star, a0) < 1e-14);
    }
}
