//! The comparison of the two models over seeds: each observable's mean, sample standard
//! deviation and range per model and level ([`Spread`]), and the paired difference (anisotropic
//! minus VRH on the same seed, i.e. the same assembly and orientations), which removes the
//! seed-to-seed spread that both models share. A difference is called resolved when every seed's
//! paired difference has the same sign and the mean exceeds twice its standard error
//! (|mean| > 2 s/√n, about a 95% two-sided level for a few seeds' t-distribution only roughly:
//! with n = 3 the 95% factor is 4.3, so the sign condition carries most of the weight).

use std::collections::BTreeMap;

use anyhow::{bail, Result};
use serde::Serialize;

use super::{Model, RunOutput, Snapshot};

/// Mean, sample standard deviation (n − 1; 0 for one value), minimum and maximum.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Spread {
    pub mean: f64,
    pub std: f64,
    pub min: f64,
    pub max: f64,
    pub n: usize,
}

impl Spread {
    pub fn of(v: &[f64]) -> Self {
        let n = v.len();
        let mean = v.iter().sum::<f64>() / n as f64;
        let std = if n > 1 {
            (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        let (min, max) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
                (l.min(x), h.max(x))
            });
        Self {
            mean,
            std,
            min,
            max,
            n,
        }
    }
}

/// One observable at one level: both models and their paired difference.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    pub anisotropic: Spread,
    pub vrh: Spread,
    /// Anisotropic minus VRH, seed by seed.
    pub difference: Spread,
    /// The mean difference over the VRH mean.
    pub relative_difference: f64,
    /// Module documentation.
    pub resolved: bool,
}

impl Comparison {
    fn of(a: &[f64], v: &[f64]) -> Self {
        let d: Vec<f64> = a.iter().zip(v).map(|(x, y)| x - y).collect();
        let difference = Spread::of(&d);
        let same_sign = d.iter().all(|&x| x > 0.0) || d.iter().all(|&x| x < 0.0);
        let se = difference.std / (d.len() as f64).sqrt();
        let vrh = Spread::of(v);
        Self {
            anisotropic: Spread::of(a),
            relative_difference: difference.mean / vrh.mean,
            vrh,
            difference,
            resolved: d.len() > 1 && same_sign && difference.mean.abs() > 2.0 * se,
        }
    }
}

/// How an observable is read from a [`Snapshot`].
pub type Observable = fn(&Snapshot) -> f64;

/// The scalar observables of a [`Snapshot`] that are compared, by name.
pub const OBSERVABLES: &[(&str, Observable)] = &[
    ("stress_zz_pa", |s| s.stress_top_pa),
    ("strain", |s| s.strain),
    ("packing_fraction", |s| s.packing_fraction),
    ("coordination", |s| s.coordination),
    ("rattler_fraction", |s| s.rattler_fraction),
    ("strong_fraction", |s| s.strong_fraction),
    ("strong_force_share", |s| s.strong_force_share),
    ("force_cv", |s| s.force_cv),
    ("lateral_ratio", |s| s.lateral_ratio),
    ("sliding_fraction", |s| s.sliding_fraction),
    ("mean_force_n", |s| s.mean_force_n),
];

/// The comparison at one level.
#[derive(Clone, Debug, Serialize)]
pub struct LevelComparison {
    pub level_pa: f64,
    pub observables: BTreeMap<String, Comparison>,
    /// P(f) per bin: each model's spread over seeds.
    pub pdf_bin_width: f64,
    pub pdf_anisotropic: Vec<Spread>,
    pub pdf_vrh: Vec<Spread>,
}

/// The runs of one model, in seed order.
fn of_model(runs: &[RunOutput], model: Model) -> Vec<&RunOutput> {
    let mut r: Vec<&RunOutput> = runs.iter().filter(|r| r.model == model).collect();
    r.sort_by_key(|r| r.seed);
    r
}

/// The comparison of every level, pairing the two models' runs by seed. Errors unless both
/// models ran the same seeds and every run recorded the same levels.
pub fn compare(runs: &[RunOutput]) -> Result<Vec<LevelComparison>> {
    let (a, v) = (
        of_model(runs, Model::Anisotropic),
        of_model(runs, Model::Vrh),
    );
    let seeds = |r: &[&RunOutput]| r.iter().map(|r| r.seed).collect::<Vec<_>>();
    if a.is_empty() || seeds(&a) != seeds(&v) {
        bail!(
            "the models ran different seeds (anisotropic {:?}, vrh {:?})",
            seeds(&a),
            seeds(&v)
        );
    }
    let levels = a[0].levels.len();
    if a.iter().chain(&v).any(|r| r.levels.len() != levels) {
        bail!("the runs recorded different numbers of levels");
    }
    let mut out = vec![];
    for k in 0..levels {
        let take = |rs: &[&RunOutput], f: Observable| -> Vec<f64> {
            rs.iter().map(|r| f(&r.levels[k])).collect()
        };
        let observables = OBSERVABLES
            .iter()
            .map(|(name, f)| {
                (
                    name.to_string(),
                    Comparison::of(&take(&a, *f), &take(&v, *f)),
                )
            })
            .collect();
        let pdf = |rs: &[&RunOutput]| -> Vec<Spread> {
            let bins = rs[0].levels[k].histogram.density.len();
            (0..bins)
                .map(|b| {
                    Spread::of(
                        &rs.iter()
                            .map(|r| r.levels[k].histogram.density[b])
                            .collect::<Vec<_>>(),
                    )
                })
                .collect()
        };
        out.push(LevelComparison {
            level_pa: a[0].levels[k].level_pa,
            observables,
            pdf_bin_width: a[0].levels[k].histogram.bin_width,
            pdf_anisotropic: pdf(&a),
            pdf_vrh: pdf(&v),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_and_paired_difference() {
        let s = Spread::of(&[1.0, 2.0, 3.0]);
        assert_eq!((s.mean, s.std, s.min, s.max, s.n), (2.0, 1.0, 1.0, 3.0, 3));
        // Shifted by a seed-independent 0.5: resolved although the ranges overlap.
        let c = Comparison::of(&[1.5, 2.6, 3.4], &[1.0, 2.0, 3.0]);
        assert!(c.resolved && (c.difference.mean - 0.5).abs() < 1e-12);
        // Differences of both signs: not resolved.
        let c = Comparison::of(&[1.5, 1.6, 3.4], &[1.0, 2.0, 3.0]);
        assert!(!c.resolved);
    }
}
