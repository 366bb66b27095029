//! Checks of the stick compliance (`tangential.rs`): the Green's tensor against Boussinesq–Cerruti,
//! the isotropic limit against Mindlin, crystal symmetries, positive definiteness, the normal
//! component against the truncated law's Ẽ* (eq 37), frame handling, and quadrature convergence.
//! References are closed forms, symmetry arguments or a finer quadrature, never the code itself.

mod common;
use aniso_elastic::modulus::{composite_modulus, fibonacci_sphere};
use aniso_elastic::tangential::mindlin_modulus;
use aniso_elastic::{Body, ContactBasis, HalfSpace, Material, Quadrature, StickModuli, Stiffness};
use common::{direction, unit_quat};
use glam::{DMat3, DVec3};
use proptest::prelude::*;
use std::f64::consts::PI;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Largest |entry| of a 2 × 2 matrix.
fn max2(m: [[f64; 2]; 2]) -> f64 {
    m.iter().flatten().fold(0.0_f64, |a, v| a.max(v.abs()))
}

fn max3(m: DMat3) -> f64 {
    m.to_cols_array()
        .iter()
        .fold(0.0_f64, |a, v| a.max(v.abs()))
}

/// Shear modulus μ = E/(2(1 + ν)).
fn shear(e: f64, nu: f64) -> f64 {
    e / (2.0 * (1.0 + nu))
}

/// Isotropic (E, ν) pairs covering the admissible range of ν.
const ISOTROPIC: [(f64, f64); 4] = [(200e9, 0.3), (70e9, 0.0), (1e6, 0.49), (100e9, -0.5)];

/// The even part of the isotropic surface Green's tensor (Johnson, *Contact Mechanics*, 1985,
/// ch. 3, Boussinesq and Cerruti, at z = 0): under a point force at the origin, at r t with t the unit
/// vector at angle θ, r·U = [(1 − ν) I + ν t⊗t]/(2πμ) in the tangent plane, (1 − ν)/(2πμ) along n,
/// and no even tangential–normal term (Cerruti's u_z and Boussinesq's u_r are odd in t).
#[test]
fn isotropic_green_tensor_is_boussinesq_cerruti() {
    let mut worst = 0.0_f64;
    for (e, nu) in ISOTROPIC {
        let mu = shear(e, nu);
        let hs = HalfSpace::new(&Stiffness::isotropic(e, nu).unwrap());
        for n in fibonacci_sphere(7, 0.3) {
            let basis = ContactBasis::from_normal(n).unwrap();
            for theta in [0.0, 0.4, 1.3, 2.9] {
                let h = hs.surface_green_even(&basis, theta, 24);
                let t = basis.x * f64::cos(theta) + basis.y * f64::sin(theta);
                let tt = DMat3::from_cols(t * t.x, t * t.y, t * t.z);
                let nn = DMat3::from_cols(n * n.x, n * n.y, n * n.z);
                let tangent_projector = DMat3::IDENTITY - nn;
                let want =
                    (tangent_projector * (1.0 - nu) + tt * nu + nn * (1.0 - nu)) / (2.0 * PI * mu);
                let err = max3(h - want) / max3(want);
                worst = worst.max(err);
                assert!(err < 1e-13, "E={e} ν={nu} n={n} θ={theta}: {h} vs {want}");
            }
        }
    }
    eprintln!("isotropic Green's tensor vs Boussinesq–Cerruti: {worst:.1e}");
}

/// Mindlin's stiffness k_t = 8μa/(2 − ν) per body, i.e. E_t = 4μ/(2 − ν) I, with E_n = E/(1 − ν²)
/// and no coupling, in any direction and tangent basis. Two bodies: K_t = 8G*a with
/// 1/G* = (2 − ν₁)/μ₁ + (2 − ν₂)/μ₂, i.e. E_t = 4G* I.
#[test]
fn isotropic_limit_is_mindlin() {
    let bodies: Vec<(f64, f64, Body)> = ISOTROPIC
        .iter()
        .map(|&(e, nu)| (e, nu, Body::new(&Stiffness::isotropic(e, nu).unwrap())))
        .collect();
    let mut worst = 0.0_f64;
    for n in fibonacci_sphere(12, 0.2) {
        let basis = ContactBasis::new(n, DVec3::new(0.3, -0.8, 0.5)).unwrap();
        let moduli: Vec<StickModuli> = bodies
            .iter()
            .map(|(_, _, b)| b.stick_moduli(&basis, Quadrature::DEFAULT).unwrap())
            .collect();
        for (i, (e1, nu1, _)) in bodies.iter().enumerate() {
            let (m1, mu1) = (moduli[i], shear(*e1, *nu1));
            let want = mindlin_modulus(mu1, *nu1);
            worst = worst.max(check_isotropic_tensor(&m1, want, e1 / (1.0 - nu1 * nu1)));
            for (j, (e2, nu2, _)) in bodies.iter().enumerate() {
                let mu2 = shear(*e2, *nu2);
                let g_star = 1.0 / ((2.0 - nu1) / mu1 + (2.0 - nu2) / mu2);
                let e_star =
                    composite_modulus(e1 / (1.0 - nu1 * nu1), Some(e2 / (1.0 - nu2 * nu2)));
                let both = m1.composite(Some(&moduli[j]));
                worst = worst.max(check_isotropic_tensor(&both, 4.0 * g_star, e_star));
                // K_t = 2a E_t against 8 G* a at a = 1 mm.
                let a = 1e-3;
                let k = both.stiffness(a);
                assert!(rel(k.col(0)[0], 8.0 * g_star * a) < 1e-12);
            }
        }
    }
    eprintln!("isotropic stick moduli vs Mindlin: worst relative error {worst:.1e}");
}

/// E_t = e_t I and E_n = e_n to 1e-12 relative, coupling below 1e-12; returns the worst error.
fn check_isotropic_tensor(m: &StickModuli, e_t: f64, e_n: f64) -> f64 {
    let et = m.tangential_modulus();
    let errs = [
        rel(et[0][0], e_t),
        rel(et[1][1], e_t),
        et[0][1].abs() / e_t,
        et[1][0].abs() / e_t,
        rel(m.normal_modulus(), e_n),
        m.coupling(),
    ];
    let worst = errs.iter().fold(0.0_f64, |a, &v| a.max(v));
    assert!(
        worst < 1e-12,
        "E_t {et:?} vs {e_t}, E_n {} vs {e_n}, κ {}",
        m.normal_modulus(),
        m.coupling()
    );
    worst
}

/// A transversely isotropic solid indented along its axis X3 = n: L(t) is the same for every t in
/// the plane and, the planes containing the axis being mirror planes, splits into the antiplane
/// part L_tt = (C44 C66)^½ (antiplane shear with moduli C66 along m and C44 along n; Ting 1996,
/// ch. 5–7) and the in-plane part, diagonal, with L_nn = M3/2 (Delafargue & Ulm 2004, eq 9, the
/// indentation modulus) and L_mm = (C11/C33)^½ L_nn (orthotropic symmetry, Ting 1996). So
/// E_t = 4/(1/L_tt + 1/L_mm) I and E_n = 2 L_nn: a closed form of the tangential modulus of an
/// anisotropic body. Cases: a strongly anisotropic solid (C11/C44 = 15; converged 64 × 64 rule, as
/// in `tests/moduli.rs`), one with C33 > C11, a mildly anisotropic one, and magnesium.
#[test]
fn transversely_isotropic_along_axis_closed_form() {
    let magnesium = Material::builtin("magnesium").unwrap().stiffness;
    let cases = [
        Stiffness::hexagonal(300e9, 80e9, 20e9, 120e9, 40e9).unwrap(),
        Stiffness::hexagonal(100e9, 200e9, 30e9, 40e9, 50e9).unwrap(),
        Stiffness::hexagonal(200e9, 180e9, 50e9, 60e9, 70e9).unwrap(),
        magnesium,
    ];
    let mut worst = 0.0_f64;
    for c in cases {
        let (c11, c33, c44, c12, c13) = (c.c(1, 1), c.c(3, 3), c.c(4, 4), c.c(1, 2), c.c(1, 3));
        let c66 = 0.5 * (c11 - c12);
        let l_nn =
            ((c11 * c33 - c13 * c13) / c11 / (1.0 / c44 + 2.0 / ((c11 * c33).sqrt() + c13))).sqrt();
        let (l_tt, l_mm) = ((c44 * c66).sqrt(), (c11 / c33).sqrt() * l_nn);
        let want = 4.0 / (1.0 / l_tt + 1.0 / l_mm);
        let basis = ContactBasis::new(DVec3::Z, DVec3::new(0.6, 0.8, 0.0)).unwrap();
        let quad = Quadrature::new(64, 64).unwrap();
        let m = Body::new(&c).stick_moduli(&basis, quad).unwrap();
        worst = worst.max(check_isotropic_tensor(&m, want, 2.0 * l_nn));
    }
    eprintln!("transversely isotropic along its axis vs closed form: {worst:.1e}");
}

/// In-plane anisotropy of E_t: (λ_max − λ_min)/(λ_max + λ_min) (0 for a multiple of I).
fn in_plane_anisotropy(m: &StickModuli) -> f64 {
    let (lo, hi) = m.tangential_eigenvalues();
    (hi - lo) / (hi + lo)
}

/// A normal along an n-fold axis with n ≥ 3 makes any symmetric 2-tensor in the plane a multiple
/// of I, and any in-plane vector (the coupling) zero: cubic crystals along [001] and [111] (4- and
/// 3-fold), quartz and sapphire along X3 (3-fold), magnesium along X3 (6-fold). The θ samples jπ/24
/// are closed under turns by π/2 and π/3, so this holds to round-off, for every tangent axis. A
/// 2-fold axis (cubic [110], zirconia's unique axis X2) still kills the coupling but not the
/// in-plane anisotropy, which must then be large: the check can tell.
#[test]
fn symmetry_axes_are_isotropic_in_the_plane() {
    let hints = [
        DVec3::X,
        DVec3::new(1.0, 1.0, 0.3),
        DVec3::new(-0.2, 0.7, 0.1),
    ];
    let cases: [(&str, DVec3); 8] = [
        ("iron", DVec3::Z),
        ("copper", DVec3::Z),
        ("tungsten", DVec3::Z),
        ("aluminium", DVec3::Z),
        ("iron", DVec3::ONE),
        ("quartz", DVec3::Z),
        ("sapphire", DVec3::Z),
        ("magnesium", DVec3::Z),
    ];
    let mut worst = 0.0_f64;
    for (name, n) in cases {
        let body = Body::new(&Material::builtin(name).unwrap().stiffness);
        for hint in hints {
            let basis = ContactBasis::new(n, hint).unwrap();
            let m = body.stick_moduli(&basis, Quadrature::DEFAULT).unwrap();
            let (an, k) = (in_plane_anisotropy(&m), m.coupling());
            worst = worst.max(an).max(k);
            assert!(
                an < 1e-12 && k < 1e-12,
                "{name} along {n}: anisotropy {an:e}, κ {k:e}"
            );
        }
    }
    for (name, n, min_anisotropy) in [
        ("iron", DVec3::new(1.0, 1.0, 0.0), 0.05),
        ("zirconia", DVec3::Y, 0.01),
    ] {
        let body = Body::new(&Material::builtin(name).unwrap().stiffness);
        let m = body
            .stick_moduli(&ContactBasis::from_normal(n).unwrap(), Quadrature::DEFAULT)
            .unwrap();
        eprintln!(
            "{name} along {n} (2-fold): in-plane anisotropy {:.3e}, κ {:.1e}",
            in_plane_anisotropy(&m),
            m.coupling()
        );
        assert!(
            m.coupling() < 1e-12,
            "{name} along {n}: κ = {:e}",
            m.coupling()
        );
        assert!(
            in_plane_anisotropy(&m) > min_anisotropy,
            "{name} along {n}: {:e}",
            in_plane_anisotropy(&m)
        );
    }
    eprintln!("symmetry axes: worst in-plane anisotropy or coupling {worst:.1e}");
}

/// E_t symmetric to round-off and positive definite, C (3 × 3) positive definite (κ < 1), for
/// every built-in material in 300 directions.
#[test]
fn positive_definite_in_every_direction() {
    for name in Material::builtin_names() {
        let body = Body::new(&Material::builtin(name).unwrap().stiffness);
        let (mut lo, mut asym, mut kmax) = (f64::INFINITY, 0.0_f64, 0.0_f64);
        for n in fibonacci_sphere(300, 0.1) {
            let m = body
                .stick_moduli(&ContactBasis::from_normal(n).unwrap(), Quadrature::DEFAULT)
                .unwrap();
            check_positive(&m, name, n);
            let et = m.tangential_modulus();
            lo = lo.min(m.tangential_eigenvalues().0 / max2(et));
            asym = asym.max((et[0][1] - et[1][0]).abs() / max2(et));
            kmax = kmax.max(m.coupling());
        }
        eprintln!(
            "{name}: min eigenvalue/max |E_t| {lo:.3}, asymmetry {asym:.1e}, max κ {kmax:.3}"
        );
    }
}

fn check_positive(m: &StickModuli, name: &str, n: DVec3) {
    let et = m.tangential_modulus();
    let scale = max2(et);
    assert!(
        (et[0][1] - et[1][0]).abs() < 1e-13 * scale,
        "{name} {n}: E_t not symmetric {et:?}"
    );
    let (lo, _) = m.tangential_eigenvalues();
    assert!(
        lo > 0.0 && et[0][0] > 0.0,
        "{name} {n}: E_t not positive definite {et:?}"
    );
    let c = m.compliance;
    let minor2 = c.col(0)[0] * c.col(1)[1] - c.col(0)[1] * c.col(1)[0];
    assert!(
        c.col(0)[0] > 0.0 && minor2 > 0.0 && c.determinant() > 0.0,
        "{name} {n}: C not positive definite {c}"
    );
    assert!(m.coupling() < 1.0, "{name} {n}: κ = {}", m.coupling());
    // κ's meaning, against the 3 × 3 inverse: [C⁻¹]_nn = E_n/(1 − κ²).
    let k2 = m.coupling().powi(2);
    let want = m.normal_modulus() / (1.0 - k2);
    assert!(
        rel(m.coupled_normal_modulus(), want) < 1e-12,
        "{name} {n}: [C⁻¹]_nn = {} vs E_n/(1 − κ²) = {want}",
        m.coupled_normal_modulus()
    );
}

/// The normal component is the truncated law's Ẽ* = 1/(π a₀) (eq 37): the same quadrature gives
/// the same number to round-off (a different summation), and against the 128 × 128 rule it is
/// within the default rule's stated 1e-10 (docs/green-convergence.md).
#[test]
fn normal_component_is_truncated_modulus() {
    let (mut same, mut vs_ref) = (0.0_f64, 0.0_f64);
    for name in ["iron", "quartz", "zirconia"] {
        let body = Body::new(&Material::builtin(name).unwrap().stiffness);
        for n in fibonacci_sphere(20, 0.4) {
            let basis = ContactBasis::from_normal(n).unwrap();
            let en = body
                .stick_moduli(&basis, Quadrature::DEFAULT)
                .unwrap()
                .normal_modulus();
            same = same.max(rel(
                en,
                body.truncated_modulus(n, Quadrature::DEFAULT).unwrap(),
            ));
            vs_ref = vs_ref.max(rel(
                en,
                body.truncated_modulus(n, Quadrature::REFERENCE).unwrap(),
            ));
        }
    }
    eprintln!("E_n vs Ẽ*: same rule {same:.1e}, vs 128×128 {vs_ref:.1e}");
    assert!(same < 1e-13, "{same:e}");
    assert!(vs_ref < 1e-10, "{vs_ref:e}");
}

/// Turning the tangent axes by φ is the rotation of the tensor; C depends on n only (not on the
/// tangent axis used for the θ samples, to the quadrature's accuracy) and is the same for −n.
#[test]
fn frame_conventions() {
    let body = Body::new(&Material::builtin("zirconia").unwrap().stiffness);
    let n = DVec3::new(0.3, -0.5, 0.8);
    let base = ContactBasis::new(n, DVec3::X).unwrap();
    let m0 = body.stick_moduli(&base, Quadrature::DEFAULT).unwrap();
    for phi in [0.3, 1.2, -2.0] {
        let x = base.x * f64::cos(phi) + base.y * f64::sin(phi);
        let turned = ContactBasis::new(n, x).unwrap();
        let direct = body
            .half_space()
            .contact_compliance(n, Quadrature::DEFAULT)
            .unwrap()
            .in_basis(&turned);
        let err = max3(direct.compliance - m0.rotated(phi).compliance) / max3(m0.compliance);
        assert!(err < 1e-14, "φ = {phi}: {err:e}");
    }
    let c = |v: DVec3, hint: DVec3, q: Quadrature| {
        let basis = ContactBasis::new(v, hint).unwrap();
        let hs = body.half_space();
        let mut sum = DMat3::ZERO;
        for t in q.thetas() {
            sum += hs.surface_green_even(&basis, t, q.n_gamma);
        }
        sum * (PI / q.n_theta as f64)
    };
    let reference = c(n, DVec3::X, Quadrature::REFERENCE);
    let scale = max3(reference);
    for (v, hint) in [(n, DVec3::Y), (-n, DVec3::Z), (-n, DVec3::X)] {
        let err = max3(c(v, hint, Quadrature::REFERENCE) - reference) / scale;
        assert!(err < 1e-13, "n = {v}, x hint {hint}: {err:e}");
    }
}

/// E_t, E_n and κ at the default 24 × 24 rule against 128 × 128, for iron, quartz and zirconia in
/// 40 directions: the largest |ΔE_t|/|E_t| and |Δκ| are below 1e-9 (measured: see stderr).
#[test]
fn default_quadrature_converged() {
    let (mut et_err, mut k_err) = (0.0_f64, 0.0_f64);
    for name in ["iron", "quartz", "zirconia"] {
        let body = Body::new(&Material::builtin(name).unwrap().stiffness);
        for n in fibonacci_sphere(40, 0.7) {
            let basis = ContactBasis::from_normal(n).unwrap();
            let d = body.stick_moduli(&basis, Quadrature::DEFAULT).unwrap();
            let r = body.stick_moduli(&basis, Quadrature::REFERENCE).unwrap();
            let (a, b) = (d.tangential_modulus(), r.tangential_modulus());
            let diff = [
                [a[0][0] - b[0][0], a[0][1] - b[0][1]],
                [a[1][0] - b[1][0], a[1][1] - b[1][1]],
            ];
            et_err = et_err.max(max2(diff) / max2(b));
            k_err = k_err.max((d.coupling() - r.coupling()).abs());
        }
    }
    eprintln!("default vs reference rule: E_t {et_err:.1e}, κ {k_err:.1e}");
    assert!(et_err < 1e-9 && k_err < 1e-9, "E_t {et_err:e}, κ {k_err:e}");
}

fn material_strategy() -> impl Strategy<Value = &'static str> {
    prop_oneof![
        Just("iron"),
        Just("quartz"),
        Just("zirconia"),
        Just("sapphire"),
        Just("magnesium")
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Rotating the crystal by q and the contact frame with it leaves the contact-frame tensor
    /// unchanged (to the quadrature's accuracy, the θ samples being taken from other axes), and it
    /// is positive definite.
    #[test]
    fn invariant_under_joint_rotation(name in material_strategy(), q in unit_quat(), n in direction(), hint in direction()) {
        prop_assume!(n.cross(hint).length() > 0.1);
        let c = Material::builtin(name).unwrap().stiffness;
        let (b0, b1) = (Body::new(&c), Body::new(&c.rotated_by_quat(q).unwrap()));
        let basis0 = ContactBasis::new(n, hint).unwrap();
        let basis1 = ContactBasis::new(q * n, q * hint).unwrap();
        let m0 = b0.stick_moduli(&basis0, Quadrature::DEFAULT).unwrap();
        let m1 = b1.stick_moduli(&basis1, Quadrature::DEFAULT).unwrap();
        check_positive(&m0, name, n);
        let err = max3(m0.compliance - m1.compliance) / max3(m0.compliance);
        prop_assert!(err < 1e-9, "{} {}: {:e}", name, n, err);
    }
}

/// A basis of another normal is refused (debug builds).
#[cfg(debug_assertions)]
#[test]
#[should_panic(expected = "is not the compliance's")]
fn in_basis_refuses_another_normal() {
    let body = Body::new(&Material::builtin("quartz").unwrap().stiffness);
    let c = body
        .half_space()
        .contact_compliance(DVec3::Z, Quadrature::DEFAULT)
        .unwrap();
    let _ = c.in_basis(&ContactBasis::from_normal(DVec3::X).unwrap());
}
