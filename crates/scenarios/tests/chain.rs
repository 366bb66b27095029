//! Checks of the chain (§6.3, App. I): the quartic of eq 70 (eqs 71a–c and the derived c0)
//! against a direct eigen-solve of the Bloch matrix; an acoustic branch from ω = 0 at k = 0;
//! gaps close at ψ = 0; and the DEM spectrum at ψ/π = 0.45 has little energy in the analytic
//! gaps and band edges at the finite chain's extreme normal modes, within the spectrum's
//! resolution.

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
    // Why the measured edges are not the analytic ones. The analytic bands are those of the
    // infinite periodic chain; the DEM chain is finite (102 spheres, 25.5 cells, between fixed
    // walls), so its spectrum is made of its 102 normal modes. They sit at discrete k and miss the
    // band edges by up to ~200 Hz (the k nearest an edge is about π/(25.5 a) from it); the walls
    // carry modes inside the gaps (at ψ/π = 0.45 one at 8095 Hz, 94 Hz below the second band: the
    // 114 Hz "error" of that edge); and the modes nearest some edges barely move the last sphere,
    // where the force is recorded, so they fall under the detector's 1% threshold. Neither the
    // bin width nor the threshold's level explains the offsets, so the reference for the measured
    // edges is the finite chain's own normal modes, computed here from the same κ's without the
    // DEM, each with the power it puts into the recorded force.
    let modes = finite_chain_modes(k, cfg.mass(), cfg.spheres);
    // Every mode of the finite chain lies in an analytic band or is a wall mode in a gap (at
    // most one per gap and wall, two walls).
    for g in 0..3 {
        let in_gap = modes
            .iter()
            .filter(|m| m.f > bands[g][1] + 1e-6 * bands[3][1] && m.f < bands[g + 1][0])
            .count();
        assert!(in_gap <= 2, "gap {g}: {in_gap} modes of the finite chain");
    }
    // The edge detector (`measured_bands`) returns the lowest and highest bin, within a band's
    // window (the analytic band widened to the gaps' midpoints), whose PSD exceeds 1% of the
    // window's peak. Through the Hann window a mode at f0 has its main lobe within ±2 bins of f0
    // (zeros at ±2/T) and side lobes ≤ −31 dB (7e-4) of its own peak: bins above the threshold
    // lie less than 2 bins from a mode above (about) the threshold. Predicted edge: the extreme
    // mode of the window whose power exceeds 1% of the window's strongest mode, uncertain between
    // the modes above 1/3 % and above 3 % (the bin's scalloping loss of up to 1.4 dB, modes
    // closer than a bin adding in one lobe, and the Hertz law's slight nonlinearity move a mode
    // across the threshold by less than this factor of 3). Tolerance: the main lobe's
    // half-width, 2 bins, with df = 1/(steps Δt) = 25 Hz.
    let df = f[1] - f[0];
    assert!((df - 1.0 / (cfg.steps as f64 * cfg.dt)).abs() < 1e-9 * df);
    let tol = 2.0 * df;
    // [innermost, outermost] candidate for edge e (0 low, 1 high) of band b.
    let predicted = |b: usize, e: usize| {
        let [lo, hi] = chain::band_window(&bands, b);
        let inside: Vec<&Mode> = modes.iter().filter(|m| m.f >= lo && m.f <= hi).collect();
        let peak = inside.iter().map(|m| m.power).fold(0.0, f64::max);
        let extreme = |level: f64| {
            let above = inside
                .iter()
                .filter(|m| m.power > level * peak)
                .map(|m| m.f);
            if e == 0 {
                above.fold(f64::INFINITY, f64::min)
            } else {
                above.fold(f64::NEG_INFINITY, f64::max)
            }
        };
        [extreme(0.03), extreme(0.01 / 3.0)]
    };
    // A misplaced edge the test must catch: one off by the first gap's width (494 Hz).
    let first_gap = bands[1][0] - bands[0][1];
    assert!(first_gap > 400.0, "first gap {first_gap} Hz");
    let within = |m: f64, [inner, outer]: [f64; 2]| {
        let (a, z) = (inner.min(outer), inner.max(outer));
        m > a - tol && m < z + tol
    };
    for b in 0..4 {
        for e in 0..2 {
            // The acoustic band's low edge is 0 Hz, below the record's resolution of the lowest
            // modes (and the mean is removed): not compared.
            if b == 0 && e == 0 {
                continue;
            }
            let (m, x) = (measured[b][e], predicted(b, e));
            assert!(
                within(m, x),
                "band {b} edge {e}: measured {m} Hz, finite-chain modes {x:?} Hz (analytic edge \
                 {} Hz)",
                bands[b][e]
            );
            // The same comparison rejects an edge moved by a gap's width either way.
            for shift in [-first_gap, first_gap] {
                assert!(
                    !within(m + shift, x),
                    "band {b} edge {e} moved by {shift} Hz passes"
                );
            }
        }
    }
}

/// A normal mode of the finite chain: frequency (Hz) and, up to one factor common to all modes,
/// the power it puts into the force on the last sphere when the first is set moving.
struct Mode {
    f: f64,
    power: f64,
}

/// The normal modes (ascending) of the linearised finite chain: `spheres` spheres of mass `mass`
/// between two fixed walls, joined by springs κ1 (middle–middle), κ2 (edge–middle), κ3
/// (edge–edge), the walls counting as edge particles. λ = mω² are the eigenvalues of the
/// tridiagonal stiffness matrix K, by Sturm-sequence bisection. A velocity v0 on sphere 1 moves
/// sphere N as Σ_j v0 φ_j(1) φ_j(N) sin(ω_j t)/ω_j (orthonormal eigenvectors φ_j), and for a
/// tridiagonal matrix |φ_j(1) φ_j(N)| = Π|K_{i,i+1}| / Π_{k≠j} |λ_k − λ_j| (the residue of
/// (K − λ)⁻¹_{1N} = ± Π K_{i,i+1} / det(K − λ) at λ_j), so the power is (φ_j(1) φ_j(N)/ω_j)².
fn finite_chain_modes(kappa: [f64; 3], mass: f64, spheres: usize) -> Vec<Mode> {
    let n = spheres + 2;
    let middle = |p: usize| p != 0 && p != n - 1 && chain::is_middle(p - 1);
    let spring = |p: usize| match (middle(p), middle(p + 1)) {
        (true, true) => kappa[0],
        (false, false) => kappa[2],
        _ => kappa[1],
    };
    // Mobile sphere i is particle i + 1; spring p joins particles p and p + 1.
    let diag: Vec<f64> = (0..spheres).map(|i| spring(i) + spring(i + 1)).collect();
    let off: Vec<f64> = (1..spheres).map(|i| -spring(i)).collect();
    // Number of eigenvalues below x: negative pivots of the LDLᵀ factorisation of K − x.
    let below = |x: f64| {
        let (mut count, mut q) = (0, 1.0);
        for i in 0..spheres {
            let e2 = if i == 0 { 0.0 } else { off[i - 1] * off[i - 1] };
            q = diag[i] - x - e2 / q;
            if q == 0.0 {
                q = -f64::MIN_POSITIVE;
            }
            if q < 0.0 {
                count += 1;
            }
        }
        count
    };
    // Gershgorin: every eigenvalue is in [0, 2 max diag].
    let top = 2.0 * diag.iter().cloned().fold(0.0, f64::max);
    let lambda: Vec<f64> = (0..spheres)
        .map(|k| {
            let (mut a, mut b) = (0.0, top);
            for _ in 0..200 {
                let c = 0.5 * (a + b);
                if below(c) > k {
                    b = c;
                } else {
                    a = c;
                }
            }
            0.5 * (a + b)
        })
        .collect();
    let log_off: f64 = off.iter().map(|e| e.abs().ln()).sum();
    lambda
        .iter()
        .enumerate()
        .map(|(j, &l)| {
            let omega = (l / mass).sqrt();
            let log_r = log_off
                - lambda
                    .iter()
                    .enumerate()
                    .filter(|(q, _)| *q != j)
                    .map(|(_, lq)| (lq - l).abs().ln())
                    .sum::<f64>();
            Mode {
                f: omega / std::f64::consts::TAU,
                power: (log_r.exp() / omega).powi(2),
            }
        })
        .collect()
}

/// The finite-chain modes of a uniform chain (κ1 = κ2 = κ3) are the closed forms
/// ω_j = 2 √(κ/m) sin(jπ / (2(N + 1))), φ_j(i) = √(2/(N + 1)) sin(ijπ/(N + 1)), j = 1 … N.
#[test]
fn finite_chain_modes_of_a_uniform_chain_are_the_closed_form() {
    let (kappa, mass, n) = (3.0e7, 0.003, 102);
    let modes = finite_chain_modes([kappa; 3], mass, n);
    for (j, m) in modes.iter().enumerate() {
        let f = m.f;
        let w = 2.0
            * (kappa / mass).sqrt()
            * ((j + 1) as f64 * std::f64::consts::PI / (2.0 * (n + 1) as f64)).sin();
        assert!(
            (f / (w / std::f64::consts::TAU) - 1.0).abs() < 1e-9,
            "{j}: {f}"
        );
        let phi = |i: usize| {
            (2.0 / (n + 1) as f64).sqrt()
                * (i as f64 * (j + 1) as f64 * std::f64::consts::PI / (n + 1) as f64).sin()
        };
        let power = (phi(1) * phi(n) / w).powi(2);
        assert!(
            (m.power / power - 1.0).abs() < 1e-6,
            "{j}: {} vs {power}",
            m.power
        );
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

/// A precompression whose static overlap is not small against the radius (`--f0 1e9`: 0.33 m
/// for spheres of 5 mm radius, which pass through each other) is refused by `build` and `run`,
/// naming F0 and the overlap, before any step; the largest accepted F0 is just below the limit.
#[test]
fn precompression_beyond_small_strain_is_refused() {
    let zr = aniso_elastic::Material::builtin("zirconia").unwrap();
    let table = scenarios::truncated_table(&zr).unwrap();
    let pole = chain::pole(&table);
    let ok = ChainConfig::default();
    chain::check_overlaps(&table, pole, &ok).expect("F0 = 10 N is small strain");
    for f0 in [1e9, f64::MAX] {
        let cfg = ChainConfig { f0, ..ok.clone() };
        for msg in [
            chain::build(&cfg, table.clone(), pole)
                .err()
                .expect("refused")
                .to_string(),
            chain::run(&cfg, table.clone(), pole)
                .expect_err("refused")
                .to_string(),
        ] {
            assert!(msg.contains("F0") && msg.contains(&f0.to_string()), "{msg}");
            assert!(msg.contains("overlap") && msg.contains("radius"), "{msg}");
        }
    }
    // The limit itself: the F0 that gives δ⁰ = 5% of R on the softest contact passes, 1% more fails.
    let k = chain::nonlinear_stiffness(&table, pole, &ok);
    let kmin = k.into_iter().fold(f64::INFINITY, f64::min);
    let f_lim = kmin * (chain::MAX_OVERLAP_OF_RADIUS * 0.5 * ok.diameter).powf(1.5);
    let at = |f0: f64| chain::check_overlaps(&table, pole, &ChainConfig { f0, ..ok.clone() });
    assert!(at(0.99 * f_lim).is_ok());
    assert!(at(1.01 * f_lim).is_err());
}

/// A spectrum that says nothing — a chain that never moves gives an all-zero PSD and no measured
/// band edges — is an error, not a result.
#[test]
fn empty_spectrum_is_an_error() {
    let bands = [[0.0, 1e3], [2e3, 3e3], [4e3, 5e3], [6e3, 7e3]];
    let (f, p) = chain::psd(&[0.0; 4096], 1e-6);
    let measured = chain::measured_bands(&f, &p, &bands);
    let msg = chain::check_spectrum(&p, &measured)
        .expect_err("all-zero PSD")
        .to_string();
    assert!(msg.contains("zero"), "{msg}");
    let mut nan = p.clone();
    nan[3] = f64::NAN;
    assert!(chain::check_spectrum(&nan, &measured).is_err());
    // A live spectrum with a band that has no edges.
    let signal: Vec<f64> = (0..4096).map(|i| (0.01 * i as f64).sin()).collect();
    let (f, p) = chain::psd(&signal, 1e-6);
    let mut measured = chain::measured_bands(&f, &p, &bands);
    measured[2] = [f64::NAN; 2];
    let msg = chain::check_spectrum(&p, &measured)
        .expect_err("band without edges")
        .to_string();
    assert!(msg.contains("band 3"), "{msg}");
}

/// `--steps 100000000000` would need 800 GB of samples: `check` refuses it by arithmetic alone,
/// naming the steps and the bytes, and `run` refuses it before allocating.
#[test]
fn steps_beyond_the_recording_cap_are_refused() {
    let steps = 100_000_000_000_u64;
    let cfg = ChainConfig {
        steps,
        ..Default::default()
    };
    let msg = cfg.check().expect_err("refused").to_string();
    assert!(msg.contains("100000000000 steps"), "{msg}");
    assert!(msg.contains("800000000000 bytes"), "{msg}");
    for steps in [chain::MAX_STEPS + 1, u64::MAX] {
        let cfg = ChainConfig {
            steps,
            ..Default::default()
        };
        assert!(cfg.check().is_err(), "{steps}");
    }
    let at_cap = ChainConfig {
        steps: chain::MAX_STEPS,
        ..Default::default()
    };
    assert!(at_cap.check().is_ok());
    let zr = aniso_elastic::Material::builtin("zirconia").unwrap();
    let table = scenarios::truncated_table(&zr).unwrap();
    let pole = chain::pole(&table);
    let msg = chain::run(&cfg, table, pole)
        .expect_err("refused")
        .to_string();
    assert!(msg.contains("bytes"), "{msg}");
}
