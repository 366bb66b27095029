//! Checks of the exact law (eqs 28–34) and the elliptic Hertz law (eqs 16–20) against independent
//! references: Hertz's closed form, the complete-elliptic-integral form of the eccentricity
//! equation (Barber, *Contact Mechanics*, 2018, §3.3), the equations 32a–d themselves, symmetries,
//! and the truncated law as the m = 0 member of the exact one.

use aniso_elastic::fourier::FourierCoefficients;
use aniso_elastic::modulus::{normal_from_angles, polar_axes};
use aniso_elastic::{Body, ContactBasis, HalfSpace, Material, Quadrature, Stiffness};
use contact_exact::exact::summed_coefficients;
use contact_exact::{elliptic_hertz, exact_law, solve_exact, ContactBody, ExactSettings, Gap};
use glam::DVec3;
use proptest::prelude::*;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Complete elliptic integrals K(k), E(k) by the arithmetic–geometric mean (Abramowitz & Stegun
/// 17.6), an independent route to the integrals of eq 15.
fn ellip_ke(k: f64) -> (f64, f64) {
    let (mut a, mut b) = (1.0_f64, (1.0 - k * k).sqrt());
    let mut c2sum = 0.5 * k * k;
    let mut pow = 0.5;
    for _ in 0..40 {
        let an = 0.5 * (a + b);
        let bn = (a * b).sqrt();
        let cn = 0.5 * (a - b);
        pow *= 2.0;
        c2sum += pow * cn * cn;
        a = an;
        b = bn;
        if cn.abs() < 1e-17 {
            break;
        }
    }
    let kk = std::f64::consts::PI / (2.0 * a);
    (kk, kk * (1.0 - c2sum))
}

/// Barber's form of eq 17: N/M = (E/k'² − K)/(K − E), solved by bisection in e.
fn barber_eccentricity(ratio: f64) -> f64 {
    let f = |e: f64| {
        let (k, ee) = ellip_ke(e);
        (ee / (1.0 - e * e) - k) / (k - ee) - ratio
    };
    let (mut lo, mut hi) = (1e-6_f64, 1.0 - 1e-12);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Large gap ratios N/M, where e → 1: eq 17 converges (to its relative tolerance, 1e-12 of the
/// terms' scale) where an absolute tolerance of 1e-14 sat below round-off from N/M ≈ 120 on. The
/// solved e is checked independently: Barber's elliptic-integral form of eq 17 (K, E by the AGM)
/// gives N/M back, e agrees with a bisection of that form, e → 1 follows the limit
/// N/M ≈ 1 / (k'² (ln(4/k') − 1)) (k'² = 1 − e², to O(k'² ln² k')), and the exact law with an
/// isotropic Green's function solves the same gap to the same e. Beyond the largest e the
/// integrals support (1 − e = 1e-6, N/M ≈ 7e4) the answer is an error, not a number.
#[test]
fn elliptic_hertz_converges_for_large_gap_ratios() {
    let e_star = 200e9 / (1.0 - 0.09);
    let (m, delta) = (1e3_f64, 1e-7_f64);
    for ratio in [120.0, 130.0, 200.0, 500.0, 1e3, 3e3, 1e4, 3e4] {
        let gap = Gap::new(m, m * ratio).unwrap();
        let hz =
            elliptic_hertz(e_star, gap, delta).unwrap_or_else(|err| panic!("N/M = {ratio}: {err}"));
        let e = hz.e;
        let k2 = (1.0 - e) * (1.0 + e);
        let (k, ee) = ellip_ke(e);
        let back = (ee / k2 - k) / (k - ee);
        assert!(
            rel(back, ratio) < 1e-9,
            "N/M = {ratio}: Barber gives {back} at e = {e}"
        );
        let e_ref = barber_eccentricity(ratio);
        assert!(
            ((1.0 - e) - (1.0 - e_ref)).abs() < 1e-9 * (1.0 - e_ref),
            "N/M = {ratio}: 1 - e = {} vs Barber {}",
            1.0 - e,
            1.0 - e_ref
        );
        let kp = k2.sqrt();
        let limit = 1.0 / (k2 * ((4.0 / kp).ln() - 1.0));
        assert!(
            rel(limit, ratio) < 2.0 * k2 * (4.0 / kp).ln().powi(2),
            "N/M = {ratio}: e → 1 limit {limit}"
        );
        assert!(hz.force.is_finite() && hz.force > 0.0 && hz.a2 < hz.a1);
        if ratio <= 1e4 {
            let ex = solve_exact(&isotropic_coefficients(e_star, 8), gap, delta)
                .unwrap_or_else(|err| panic!("exact law, N/M = {ratio}: {err}"));
            assert!(
                (ex.contact.e - e).abs() < 1e-8 * (1.0 - e),
                "N/M = {ratio}: exact e {} vs {e}",
                ex.contact.e
            );
            assert!(rel(ex.contact.force, hz.force) < 1e-8);
        }
    }
    let err = elliptic_hertz(e_star, Gap::new(m, m * 1e6).unwrap(), delta).unwrap_err();
    assert!(err.to_string().contains("N/M = 1000000"), "{err}");
}

fn isotropic_coefficients(e_star: f64, order: usize) -> FourierCoefficients {
    let mut a = vec![0.0; order + 1];
    a[0] = 1.0 / (std::f64::consts::PI * e_star);
    FourierCoefficients {
        a,
        b: vec![0.0; order + 1],
    }
}

#[test]
fn isotropic_exact_is_hertz_and_elliptic_hertz_matches_barber() {
    let e_star = 200e9 / (1.0 - 0.09);
    let r = 2.5e-3_f64;
    let delta = 1e-6_f64;
    // Spheres: eq 20, F = 4/3 E* R^½ δ^{3/2}, a = √(Rδ).
    let hertz = 4.0 / 3.0 * e_star * r.sqrt() * delta.powf(1.5);
    let gap = Gap::sphere(r).unwrap();
    let ex = solve_exact(&isotropic_coefficients(e_star, 8), gap, delta).unwrap();
    assert!(rel(ex.contact.force, hertz) < 1e-13);
    assert!(!ex.phi_determined && ex.contact.e == 0.0);
    assert!(rel(ex.contact.a1, (r * delta).sqrt()) < 1e-13);
    // Steel from its stiffness tensor, through the Green's function.
    let steel = HalfSpace::new(&Material::builtin("steel").unwrap().stiffness);
    let basis = ContactBasis::new(DVec3::new(0.3, 0.2, 0.9), DVec3::X).unwrap();
    let ex = exact_law(
        &[ContactBody {
            half_space: &steel,
            basis,
        }],
        gap,
        delta,
        ExactSettings::default(),
    )
    .unwrap();
    assert!(
        rel(ex.contact.force, hertz) < 1e-12,
        "{} vs {hertz}",
        ex.contact.force
    );

    // Elliptic gaps: eq 17 against Barber's elliptic-integral form, eq 18 in K, E.
    for eg in [0.1, 0.3, 0.5, 0.7, 0.9, 0.95, 0.99] {
        let m = 1e6;
        let n = m / (1.0 - eg * eg);
        let gap = Gap::new(m, n).unwrap();
        let e_ref = barber_eccentricity(n / m);
        let (k, ee) = ellip_ke(e_ref);
        let i0 = 2.0 * k;
        let i1 = 2.0 * (k - ee) / (e_ref * e_ref);
        let f_ref = 4.0 * std::f64::consts::PI / 3.0 * e_star * i1.sqrt() / i0.powf(1.5) / m.sqrt()
            * delta.powf(1.5);
        let hz = elliptic_hertz(e_star, gap, delta).unwrap();
        assert!(
            (hz.e - e_ref).abs() < 1e-10,
            "e_g={eg}: e {} vs Barber {e_ref}",
            hz.e
        );
        assert!(
            rel(hz.force, f_ref) < 1e-10,
            "e_g={eg}: F {} vs {f_ref}",
            hz.force
        );
        // a2/a1 = √(1 − e²) and eq 9.
        assert!(rel(hz.a2 / hz.a1, (1.0 - e_ref * e_ref).sqrt()) < 1e-9);
        assert!(
            rel(
                2.0 / 3.0 * std::f64::consts::PI * hz.p0 * hz.a1 * hz.a2,
                hz.force
            ) < 1e-13
        );
        // The exact law with an isotropic Green's function is eq 18, φ = 0.
        let ex = solve_exact(&isotropic_coefficients(e_star, 8), gap, delta).unwrap();
        assert!(
            rel(ex.contact.force, f_ref) < 1e-10,
            "exact {} vs {f_ref}",
            ex.contact.force
        );
        assert!(ex.contact.phi.abs() < 1e-9 && ex.phi_determined);
        assert!((ex.contact.e - e_ref).abs() < 1e-9);
    }
}

fn frame(alpha: f64, beta: f64) -> ContactBasis {
    let n = normal_from_angles(alpha, beta);
    ContactBasis::new(n, polar_axes(alpha, beta).0).unwrap()
}

/// Truncating the Fourier series to m = 0 recovers the truncated law (eqs 37–39) exactly.
#[test]
fn order_zero_is_the_truncated_law() {
    for name in ["iron", "quartz", "zirconia"] {
        let st = Material::builtin(name).unwrap().stiffness;
        let hs = HalfSpace::new(&st);
        let body = Body::new(&st);
        for (alpha, beta) in [(0.3, 0.4), (2.0, 1.3), (4.0, 2.6)] {
            let basis = frame(alpha, beta);
            let settings = ExactSettings {
                order: 0,
                quadrature: Quadrature::DEFAULT,
            };
            let e_t = body
                .truncated_modulus(basis.n, Quadrature::DEFAULT)
                .unwrap();
            for eg in [0.0, 0.6, 0.9] {
                let gap = Gap::new(1e6, 1e6 / (1.0 - eg * eg)).unwrap();
                let ex = exact_law(
                    &[ContactBody {
                        half_space: &hs,
                        basis,
                    }],
                    gap,
                    1e-7,
                    settings,
                )
                .unwrap();
                let tr = elliptic_hertz(e_t, gap, 1e-7).unwrap();
                assert!(
                    rel(ex.contact.force, tr.force) < 1e-11,
                    "{name} e_g={eg}: {} vs {}",
                    ex.contact.force,
                    tr.force
                );
                assert!((ex.contact.e - tr.e).abs() < 1e-9 && ex.contact.phi.abs() < 1e-9);
            }
        }
    }
}

/// Swapping the bodies (n → −n, so y → −y and θ → −θ) leaves F and e unchanged and mirrors φ;
/// turning the gap by π (x → −x) changes nothing.
#[test]
fn swapping_bodies_and_turning_the_gap_leave_the_force_unchanged() {
    let z = HalfSpace::new(&Material::builtin("zirconia").unwrap().stiffness);
    let q = HalfSpace::new(&Material::builtin("quartz").unwrap().stiffness);
    let gap = Gap::new(1e6, 2e6).unwrap();
    // Physical frame expressed in each body's crystal frame: body 2 is rotated.
    let rot = glam::DQuat::from_euler(glam::EulerRot::ZYX, 0.7, -0.4, 1.9);
    let (n1, x1) = (
        DVec3::new(0.2, 0.5, 0.84).normalize(),
        DVec3::new(1.0, 0.0, 0.3),
    );
    let (n2, x2) = (rot * n1, rot * x1);
    let s = ExactSettings::default();
    let b1 = ContactBasis::new(n1, x1).unwrap();
    let b2 = ContactBasis::new(n2, x2).unwrap();
    let a = exact_law(
        &[
            ContactBody {
                half_space: &z,
                basis: b1,
            },
            ContactBody {
                half_space: &q,
                basis: b2,
            },
        ],
        gap,
        1e-7,
        s,
    )
    .unwrap();
    let b1s = ContactBasis::new(-n2, x2).unwrap();
    let b2s = ContactBasis::new(-n1, x1).unwrap();
    let b = exact_law(
        &[
            ContactBody {
                half_space: &q,
                basis: b1s,
            },
            ContactBody {
                half_space: &z,
                basis: b2s,
            },
        ],
        gap,
        1e-7,
        s,
    )
    .unwrap();
    assert!(
        rel(b.contact.force, a.contact.force) < 1e-10,
        "{} vs {}",
        b.contact.force,
        a.contact.force
    );
    assert!((b.contact.e - a.contact.e).abs() < 1e-9);
    assert!(
        (b.contact.phi + a.contact.phi).abs() < 1e-9,
        "φ {} vs {}",
        b.contact.phi,
        a.contact.phi
    );
    let c = exact_law(
        &[
            ContactBody {
                half_space: &z,
                basis: ContactBasis::new(n1, -x1).unwrap(),
            },
            ContactBody {
                half_space: &q,
                basis: ContactBasis::new(n2, -x2).unwrap(),
            },
        ],
        gap,
        1e-7,
        s,
    )
    .unwrap();
    assert!(
        rel(c.contact.force, a.contact.force) < 1e-12
            && (c.contact.phi - a.contact.phi).abs() < 1e-9
    );
    // A circular gap: the exact contact is still elliptic (footnote 5).
    let round = exact_law(
        &[ContactBody {
            half_space: &z,
            basis: b1,
        }],
        Gap::new(1e6, 1e6).unwrap(),
        1e-7,
        s,
    )
    .unwrap();
    assert!(round.contact.e > 0.1 && round.phi_determined);
}

/// The Fourier series converges: order 8 (the default) against order 14 from 64 θ samples.
#[test]
fn fourier_truncation_converges() {
    let fine = ExactSettings {
        order: 14,
        quadrature: Quadrature {
            n_theta: 64,
            n_gamma: 32,
        },
    };
    for name in ["iron", "quartz", "zirconia"] {
        let hs = HalfSpace::new(&Material::builtin(name).unwrap().stiffness);
        for (alpha, beta) in [(0.3, 0.4), (2.0, 1.3)] {
            let basis = frame(alpha, beta);
            let gap = Gap::new(1e6, 2e6).unwrap();
            let d = exact_law(
                &[ContactBody {
                    half_space: &hs,
                    basis,
                }],
                gap,
                1e-7,
                ExactSettings::default(),
            )
            .unwrap();
            let f = exact_law(
                &[ContactBody {
                    half_space: &hs,
                    basis,
                }],
                gap,
                1e-7,
                fine,
            )
            .unwrap();
            assert!(
                rel(d.contact.force, f.contact.force) < 1e-9,
                "{name}: {} vs {}",
                d.contact.force,
                f.contact.force
            );
        }
    }
}

/// Stability: e_g from 0 to 0.99, near-isotropic cubic crystals (AR 1 → 4), very stiff against very
/// soft: every answer converged with small residual, or an explicit error — no NaN.
#[test]
fn stable_where_methods_fail() {
    let zr = HalfSpace::new(&Material::builtin("zirconia").unwrap().stiffness);
    let basis = frame(0.9, 1.1);
    for i in 0..=99 {
        let eg = i as f64 / 100.0;
        let gap = Gap::new(1e6, 1e6 / (1.0 - eg * eg)).unwrap();
        let ex = exact_law(
            &[ContactBody {
                half_space: &zr,
                basis,
            }],
            gap,
            1e-7,
            ExactSettings::default(),
        )
        .unwrap_or_else(|e| panic!("e_g = {eg}: {e}"));
        assert!(
            ex.residual < 1e-9 && ex.contact.force.is_finite() && ex.contact.e < 1.0,
            "e_g = {eg}: {ex:?}"
        );
    }
    let (c11, c12) = (231.4e9, 134.7e9);
    for ar in [
        1.0,
        1.0 + 1e-9,
        1.0 + 1e-6,
        1.001,
        1.05,
        1.5,
        2.41,
        3.0,
        4.0,
    ] {
        let st = Stiffness::cubic(c11, c12, 0.5 * ar * (c11 - c12)).unwrap();
        let hs = HalfSpace::new(&st);
        for eg in [0.0, 0.7] {
            let gap = Gap::new(1e6, 1e6 / (1.0 - eg * eg)).unwrap();
            let ex = exact_law(
                &[ContactBody {
                    half_space: &hs,
                    basis,
                }],
                gap,
                1e-7,
                ExactSettings::default(),
            )
            .unwrap_or_else(|e| panic!("AR = {ar}, e_g = {eg}: {e}"));
            assert!(
                ex.residual < 1e-9 && ex.contact.force.is_finite(),
                "AR = {ar}: {ex:?}"
            );
            if ar == 1.0 && eg == 0.0 {
                assert!(!ex.phi_determined, "isotropic sphere: φ undetermined");
            }
        }
    }
    let soft = HalfSpace::new(&Stiffness::isotropic(1e6, 0.45).unwrap());
    for eg in [0.0, 0.8] {
        let gap = Gap::new(1e6, 1e6 / (1.0 - eg * eg)).unwrap();
        let ex = exact_law(
            &[
                ContactBody {
                    half_space: &zr,
                    basis,
                },
                ContactBody {
                    half_space: &soft,
                    basis: ContactBasis::new(DVec3::Z, DVec3::X).unwrap(),
                },
            ],
            gap,
            1e-7,
            ExactSettings::default(),
        )
        .unwrap();
        // The soft body dominates: within its share of the compliance of isotropic Hertz.
        let iso = elliptic_hertz(1e6 / (1.0 - 0.45f64 * 0.45), gap, 1e-7).unwrap();
        assert!(
            rel(ex.contact.force, iso.force) < 1e-4,
            "{} vs {}",
            ex.contact.force,
            iso.force
        );
    }
    // Bad input is an error, not a panic.
    assert!(Gap::new(2e6, 1e6).is_err() && Gap::new(f64::NAN, 1.0).is_err());
    let c = summed_coefficients(
        &[ContactBody {
            half_space: &zr,
            basis,
        }],
        ExactSettings::default(),
    )
    .unwrap();
    assert!(solve_exact(&c, Gap::new(1e6, 1e6).unwrap(), -1.0).is_err());
    assert!(solve_exact(&c, Gap::new(1e6, 1e6).unwrap(), f64::NAN).is_err());
}

fn material_strategy() -> impl Strategy<Value = &'static str> {
    prop_oneof![Just("iron"), Just("quartz"), Just("zirconia")]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// The solution satisfies eqs 32a–d to 1e-9 for random orientations, circular and elliptic
    /// gaps, one body on a rigid flat or two bodies.
    #[test]
    fn solution_satisfies_eqs_32(
        name in material_strategy(),
        alpha in 0.0..std::f64::consts::TAU,
        beta in 0.0..std::f64::consts::PI,
        xang in 0.0..std::f64::consts::TAU,
        eg in prop_oneof![Just(0.0), 0.0..0.97f64],
        two in any::<bool>(),
    ) {
        let hs = HalfSpace::new(&Material::builtin(name).unwrap().stiffness);
        let n = normal_from_angles(alpha, beta);
        let (ea, eb) = polar_axes(alpha, beta);
        let x = ea * xang.cos() + eb * xang.sin();
        let basis = ContactBasis::new(n, x).unwrap();
        let gap = Gap::new(1e6, 1e6 / (1.0 - eg * eg)).unwrap();
        let other = HalfSpace::new(&Material::builtin("quartz").unwrap().stiffness);
        let mut bodies = vec![ContactBody { half_space: &hs, basis }];
        if two {
            bodies.push(ContactBody { half_space: &other, basis: ContactBasis::new(DVec3::new(n.z, n.x, n.y), DVec3::new(x.z, x.x, x.y)).unwrap() });
        }
        let ex = exact_law(&bodies, gap, 1e-7, ExactSettings::default()).unwrap();
        prop_assert!(ex.residual < 1e-9, "residual {}", ex.residual);
        prop_assert!(ex.contact.a2 <= ex.contact.a1 && (-std::f64::consts::FRAC_PI_2..std::f64::consts::FRAC_PI_2).contains(&ex.contact.phi));
    }
}
