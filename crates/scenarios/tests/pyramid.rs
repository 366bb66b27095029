//! Checks of the pyramid scene (§6.2): settled floor reactions carry the weight; arrangement (a)
//! is symmetric under the square's symmetries to within 1.5% of the largest reaction (orientation
//! 1 puts the stiff band horizontal, but the band is not exactly isotropic about its pole, so the
//! symmetry is approximate — measured 0.8%); in (b) the two corners on the strong diagonal y = x
//! carry more than the other two, as the paper reports.

use std::collections::HashMap;

use scenarios::pyramid::{self, Arrangement, PyramidConfig};

/// A symmetry of the 10 × 10 base grid.
type GridMap = fn(usize, usize) -> (usize, usize);

fn settle(arr: Arrangement) -> HashMap<(usize, usize), f64> {
    let zr = aniso_elastic::Material::builtin("zirconia").unwrap();
    let table = scenarios::truncated_table(&zr).unwrap();
    let pole = scenarios::orientation::band_pole(&table);
    let cfg = PyramidConfig::default();
    let pool = rayon::ThreadPoolBuilder::new().build().unwrap();
    let (r, _) = pool
        .install(|| pyramid::run(&cfg, table, arr, pole, &|_| {}))
        .unwrap();
    assert!(
        r.settled,
        "({}) not settled after {} steps",
        arr.key(),
        r.steps
    );
    assert!(
        ((r.floor_reaction_sum_n - r.weight_n) / r.weight_n).abs() < 1e-6,
        "floor {} vs weight {}",
        r.floor_reaction_sum_n,
        r.weight_n
    );
    let sum: f64 = r.base.iter().map(|b| b.fz_over_mg).sum();
    assert!((sum - 385.0).abs() < 385.0 * 1e-6, "Σ F_z/mg = {sum}");
    r.base
        .iter()
        .map(|b| ((b.ix, b.iy), b.fz_over_mg))
        .collect()
}

#[test]
fn arrangement_a_is_symmetric_and_b_favours_the_strong_diagonal() {
    let a = settle(Arrangement::A);
    let max = a.values().cloned().fold(0.0, f64::max);
    let syms: [GridMap; 7] = [
        |x, y| (y, x),
        |x, y| (9 - x, y),
        |x, y| (x, 9 - y),
        |x, y| (9 - y, 9 - x),
        |x, y| (9 - x, 9 - y),
        |x, y| (y, 9 - x),
        |x, y| (9 - y, x),
    ];
    let dev = a
        .keys()
        .flat_map(|&(x, y)| syms.iter().map(move |f| (x, y, f(x, y))))
        .map(|(x, y, s)| (a[&(x, y)] - a[&s]).abs())
        .fold(0.0, f64::max);
    assert!(dev < 0.015 * max, "(a) asymmetry {dev} of {max}");
    let b = settle(Arrangement::B);
    let strong = b[&(0, 0)].min(b[&(9, 9)]);
    let weak = b[&(9, 0)].max(b[&(0, 9)]);
    assert!(
        strong > weak * 1.05,
        "(b) strong-diagonal corners {strong} vs others {weak}"
    );
}

/// Settings with which the pile cannot settle are refused by name before any step: negative or
/// NaN damping (which would run all 2 · 10⁶ steps and report an unsettled pile), a zero or
/// negative settling tolerance, a NaN step, no steps.
#[test]
fn invalid_pyramid_settings_are_named_errors() {
    assert!(PyramidConfig::default().check().is_ok());
    for (cfg, needle) in [
        (
            PyramidConfig {
                gamma_n: -5.0,
                ..Default::default()
            },
            "damping",
        ),
        (
            PyramidConfig {
                gamma_n: f64::NAN,
                ..Default::default()
            },
            "damping",
        ),
        (
            PyramidConfig {
                force_tolerance: 0.0,
                ..Default::default()
            },
            "tolerance",
        ),
        (
            PyramidConfig {
                force_tolerance: -1.0,
                ..Default::default()
            },
            "tolerance",
        ),
        (
            PyramidConfig {
                dt: f64::NAN,
                ..Default::default()
            },
            "time step",
        ),
        (
            PyramidConfig {
                max_steps: 0,
                ..Default::default()
            },
            "step",
        ),
        (
            PyramidConfig {
                base: 0,
                ..Default::default()
            },
            "base",
        ),
    ] {
        let msg = cfg.check().expect_err("refused").to_string();
        assert!(msg.contains(needle), "{msg}");
    }
}
