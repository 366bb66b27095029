//! Checks of the chain (§6.3, App. I): the quartic of eq 70 (eqs 71a–c and the derived c0)
//! against a direct eigen-solve of the Bloch matrix; an acoustic branch from ω = 0 at k = 0;
//! gaps close at ψ = 0; and the DEM spectrum at ψ/π = 0.45 has little energy in the analytic
//! gaps and band edges near the analytic ones.

use scenarios::chain::{self, ChainConfig};

#[test]
fn quartic_matches_the_bloch_eigen_solve() {
    for kappa in [
        [1.0e7, 2.0e7, 3.0e7],
        [2.2e7, 1.1e7, 1.7e7],
        [1.0, 1.0, 1.0],
    ] {
        for s in 0..=20 {
            let ka = std::f64::consts::PI * s as f64 / 20.0;
            let c = chain::quartic(kappa, ka);
            let ev = chain::bloch_eigenvalues(kappa, ka);
            let scale = kappa.iter().sum::<f64>();
            // Every eigenvalue is a root of the quartic, to round-off.
            for l in ev {
                let p = (((l + c[0]) * l + c[1]) * l + c[2]) * l + c[3];
                assert!(p.abs() < 1e-9 * scale.powi(4), "ka={ka}: p({l}) = {p}");
            }
            // Where the roots are simple the bracketing solver finds the same values.
            let roots = chain::quartic_roots(c);
            if roots.iter().all(|r| r.is_finite()) {
                for (r, l) in roots.iter().zip(ev) {
                    assert!(
                        (r - l).abs() < 1e-8 * scale,
                        "ka={ka}: root {r} vs eigenvalue {l}"
                    );
                }
            }
        }
        // ω = 0 at k = 0: the constant term vanishes and one eigenvalue is zero.
        assert_eq!(chain::quartic(kappa, 0.0)[3], 0.0);
        assert!(chain::bloch_eigenvalues(kappa, 0.0)[0].abs() < 1e-12 * kappa.iter().sum::<f64>());
    }
}

#[test]
fn gaps_close_for_a_uniform_chain_and_open_at_045() {
    let zr = aniso_elastic::Material::builtin("zirconia").unwrap();
    let table = scenarios::truncated_table(&zr).unwrap();
    let pole = chain::pole(&table);
    let cfg0 = ChainConfig {
        psi: 0.0,
        ..ChainConfig::default()
    };
    let k0 = chain::kappas(chain::nonlinear_stiffness(&table, pole, &cfg0), cfg0.f0);
    assert!((k0[0] - k0[2]).abs() < 1e-12 * k0[2] && (k0[1] - k0[2]).abs() < 1e-12 * k0[2]);
    let b0 = chain::pass_bands(k0, cfg0.mass());
    for i in 0..3 {
        assert!(
            (b0[i + 1][0] - b0[i][1]).abs() < 1e-3 * b0[3][1],
            "ψ = 0: gap {i} {:?}",
            b0
        );
    }
    let cfg = ChainConfig::default();
    let k = chain::kappas(chain::nonlinear_stiffness(&table, pole, &cfg), cfg.f0);
    let bands = chain::pass_bands(k, cfg.mass());
    assert!(
        bands[1][0] - bands[0][1] > 0.02 * bands[3][1],
        "first gap open at 0.45π: {bands:?}"
    );
    let signal = chain::run(&cfg, table, pole).unwrap();
    let (f, p) = chain::psd(&signal, cfg.dt);
    let frac = chain::gap_energy_fraction(&f, &p, &bands);
    assert!(frac < 0.02, "gap energy fraction {frac}");
    let measured = chain::measured_bands(&f, &p, &bands);
    let df = f[1] - f[0];
    // The acoustic band's low edge is 0; compare the other edges within 3% of the top edge.
    for b in 0..4 {
        for e in 0..2 {
            if b == 0 && e == 0 {
                continue;
            }
            let (m, a) = (measured[b][e], bands[b][e]);
            assert!(
                (m - a).abs() < 0.03 * bands[3][1] + 2.0 * df,
                "band {b} edge {e}: measured {m} vs {a} Hz"
            );
        }
    }
}

/// Settings no chain can run with are refused by name before any step: the spectrum of fewer
/// than `MIN_STEPS` steps (which would index past an empty spectrum), a NaN orientation, a
/// non-positive precompression, too few spheres.
#[test]
fn invalid_chain_settings_are_named_errors() {
    assert!(ChainConfig::default().check().is_ok());
    for (cfg, needle) in [
        (
            ChainConfig {
                steps: 0,
                ..Default::default()
            },
            "steps",
        ),
        (
            ChainConfig {
                steps: chain::MIN_STEPS - 1,
                ..Default::default()
            },
            "steps",
        ),
        (
            ChainConfig {
                psi: f64::NAN,
                ..Default::default()
            },
            "ψ",
        ),
        (
            ChainConfig {
                f0: -1.0,
                ..Default::default()
            },
            "F0",
        ),
        (
            ChainConfig {
                f0: 0.0,
                ..Default::default()
            },
            "F0",
        ),
        (
            ChainConfig {
                spheres: 2,
                ..Default::default()
            },
            "spheres",
        ),
        (
            ChainConfig {
                dt: f64::INFINITY,
                ..Default::default()
            },
            "time step",
        ),
    ] {
        let msg = cfg.check().expect_err("refused").to_string();
        assert!(msg.contains(needle), "{msg}");
    }
}
