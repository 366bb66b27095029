//! The study's figures (SVG, `svg-plot`): P(f) at a level for both models, the loading curves,
//! and the coordination number, the strong network and the force heterogeneity against load,
//! each with the models' mean over seeds (solid) and their range (dashed).

use svg_plot::{Mark, Plot, Series};

use super::stats::{LevelComparison, Spread};
use super::{Model, RunOutput};

/// The two models' colours.
pub fn colour(model: Model) -> &'static str {
    match model {
        Model::Anisotropic => "#c0392b",
        Model::Vrh => "#2471a3",
    }
}

const LABEL: [(Model, &str); 2] = [
    (Model::Anisotropic, "anisotropic quartz"),
    (Model::Vrh, "isotropic VRH quartz"),
];

/// P(f) at `level` for both models: mean over seeds with its range, log y.
pub fn pdf(level: &LevelComparison, seeds: usize) -> String {
    let w = level.pdf_bin_width;
    let f: Vec<f64> = (0..level.pdf_vrh.len())
        .map(|k| (k as f64 + 0.5) * w)
        .collect();
    let cols = |s: &[Spread]| -> [Vec<f64>; 3] {
        // Empty bins are not drawn on the log axis.
        let pos = |x: f64| if x > 0.0 { x } else { f64::NAN };
        [
            s.iter().map(|b| pos(b.mean)).collect(),
            s.iter().map(|b| pos(b.min)).collect(),
            s.iter().map(|b| pos(b.max)).collect(),
        ]
    };
    let data = [
        (Model::Anisotropic, cols(&level.pdf_anisotropic)),
        (Model::Vrh, cols(&level.pdf_vrh)),
    ];
    let mut series = vec![];
    for ((model, label), (_, c)) in LABEL.iter().zip(&data) {
        series.push(
            Series::new(
                format!("{label} (mean of {seeds})"),
                &f,
                &c[0],
                Mark::LinePoints,
            )
            .colour(colour(*model)),
        );
        for k in 1..3 {
            series.push(Series::new("", &f, &c[k], Mark::Dashed).colour(colour(*model)));
        }
    }
    Plot {
        title: format!(
            "P(f), f = F_n/⟨F_n⟩, at σ_zz ≈ {:.0} MPa",
            level.level_pa / 1e6
        ),
        x_label: "f".into(),
        y_label: "P(f)".into(),
        series,
        log_y: true,
        notes: vec!["dashed: the range over seeds".into()],
        ..Default::default()
    }
    .render()
}

/// The loading curves σ_zz(ε) of every run (top wall), log y.
pub fn stress_strain(runs: &[RunOutput]) -> String {
    let cols: Vec<(Model, Vec<f64>, Vec<f64>)> = runs
        .iter()
        .map(|r| {
            (
                r.model,
                r.curve.iter().map(|p| 100.0 * p.strain).collect(),
                r.curve.iter().map(|p| p.stress_top_pa / 1e6).collect(),
            )
        })
        .collect();
    let mut series = vec![];
    let mut labelled = [false; 2];
    for (model, x, y) in &cols {
        let k = (*model == Model::Vrh) as usize;
        let label = if labelled[k] { "" } else { LABEL[k].1 };
        labelled[k] = true;
        series.push(Series::new(label, x, y, Mark::Line).colour(colour(*model)));
    }
    Plot {
        title: "Loading curves: wall stress against axial strain (one line per seed)".into(),
        x_label: "axial strain ε (%) from the jam stress".into(),
        y_label: "σ_zz (MPa)".into(),
        series,
        log_y: true,
        notes: vec![
            "the drops are the holds at each level (the wall stops and the packing relaxes)".into(),
        ],
        ..Default::default()
    }
    .render()
}

/// An observable (by its name in [`super::stats::OBSERVABLES`]) against the wall stress, both
/// models' means and ranges, log x.
pub fn against_load(levels: &[LevelComparison], name: &str, title: &str, y_label: &str) -> String {
    let x: Vec<f64> = levels
        .iter()
        .map(|l| l.observables["stress_zz_pa"].vrh.mean / 1e6)
        .collect();
    let xa: Vec<f64> = levels
        .iter()
        .map(|l| l.observables["stress_zz_pa"].anisotropic.mean / 1e6)
        .collect();
    let pick = |model: Model, f: fn(&Spread) -> f64| -> Vec<f64> {
        levels
            .iter()
            .map(|l| {
                let c = &l.observables[name];
                f(match model {
                    Model::Anisotropic => &c.anisotropic,
                    Model::Vrh => &c.vrh,
                })
            })
            .collect()
    };
    let cols: Vec<(Model, [Vec<f64>; 3])> = [Model::Anisotropic, Model::Vrh]
        .iter()
        .map(|&m| {
            (
                m,
                [pick(m, |s| s.mean), pick(m, |s| s.min), pick(m, |s| s.max)],
            )
        })
        .collect();
    let mut series = vec![];
    for ((model, label), (_, c)) in LABEL.iter().zip(&cols) {
        let xs = if *model == Model::Anisotropic {
            &xa
        } else {
            &x
        };
        series.push(Series::new(*label, xs, &c[0], Mark::LinePoints).colour(colour(*model)));
        for k in 1..3 {
            series.push(Series::new("", xs, &c[k], Mark::Dashed).colour(colour(*model)));
        }
    }
    Plot {
        title: title.into(),
        x_label: "σ_zz (MPa)".into(),
        y_label: y_label.into(),
        series,
        log_x: true,
        notes: vec!["solid: mean over seeds; dashed: their range".into()],
        ..Default::default()
    }
    .render()
}
