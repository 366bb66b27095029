//! `cargo xtask validate [--quick] [--out DIR]`: the paper's accuracy study (§5.2), speed
//! against accuracy, and where the DEM time step fails, written to `docs/validation/` by
//! default: figures (hand-written SVG), the numbers behind each (CSV beside it and
//! `summary.json`) and `report.md`. About 30 s on two cores after the build; `--quick` about 4 s.
//!
//! - `mean_relative_error[material][law][e_g]` (e_g = 0, 0.5, 0.7, 0.9) and `eg_sweep`: eq 50
//!   against the exact law over the hemisphere (48 × 16 directions, `--quick` 16 × 6), rigid
//!   flat, δ = 100 nm, M = 1 µm⁻¹, for e_g = 0 … 0.95 (`--quick`: 5 values). Figs 6 (force
//!   statistics, `fig6_<material>.svg`) and 7 (`fig7.svg`); `eg_sweep.csv`.
//! - `ar_sweep`: the same for a cubic material with iron's C11, C12 and AR = 2C44/(C11 − C12)
//!   from 0.3 to 4 (eq 51), e_g = 0 and 0.7: Figs 8, 9; `ar_sweep.csv`.
//! - `polar_maps`: stereographic maps ([`maps::polar_data`], 41 squares per diameter, `--quick`
//!   17) of the force of the three laws (Figs 4, 5: `fig4_<material>.svg` for M = N = 1 µm⁻¹,
//!   `fig5_…` for M = 1, N = 2 µm⁻¹) and of the exact e, φ, a1 (Figs 15, 16);
//!   `polar_<gap>_<material>.csv`.
//! - `speed_accuracy`: for spheres (e_g = 0) on zirconia, the cost of one contact evaluation
//!   (ns, timed here over the same directions, single thread, median of 5 passes) and the mean and
//!   largest relative error of the force against the exact law (and of each table against the
//!   direct law it tabulates), for the exact law, the truncated and ad hoc laws direct and from
//!   tables, and isotropic Hertz with the Voigt–Reuss–Hill modulus: `speed_accuracy.svg`.
//! - `dem_speed_accuracy` ([`dem_speed`]): particle-steps per second of the settling zirconia
//!   pyramid against the error of its floor reactions, per table grid and interpolation, against
//!   a cube-cubic-256 reference: `dem_speed_accuracy.svg`/`.csv` (`--quick`: a 91-sphere pyramid,
//!   four grids, reference cube cubic 128).
//! - `blowup` ([`blowup`]): the energy error of a damping-free chain against time for time
//!   steps in multiples of the engine's estimate, and the largest error against the multiple:
//!   `blowup_energy.svg`, `blowup_scaling.svg`, `blowup.csv`.

pub mod blowup;
pub mod dem_speed;
pub mod maps;

use std::path::{Path, PathBuf};
use std::time::Instant;

use aniso_elastic::modulus::polar_axes;
use aniso_elastic::{Body, ContactBasis, HalfSpace, Material, Quadrature, Stiffness};
use anyhow::{Context, Result};
use contact_exact::sampling::{polar_raster, stereographic};
use contact_exact::study::{gauss_legendre01, HemisphereStudy, LawStats};
use contact_exact::{exact_law, ContactBody, ExactSettings, Gap};
use contact_table::{Grid, Interp, Law, ModulusTable};
use glam::DVec3;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde_json::{json, Map, Value};
use svg_plot::{polar_map, ColourScale, Mark, Plot, PolarPanel, Series};

#[derive(clap::Args)]
pub struct Args {
    /// Coarser hemisphere grids (for CI).
    #[arg(long)]
    quick: bool,
    /// Output directory [default: docs/validation, or target/validate-quick with --quick, so
    /// that a quick run never overwrites the committed full study].
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Isotropic E* from the Voigt–Reuss–Hill averages of the bulk and shear moduli (Hill 1952).
pub fn vrh_plane_strain_modulus(c: &Stiffness) -> f64 {
    let v = c.voigt();
    let s = c.compliance_voigt();
    let kv = ((v[0][0] + v[1][1] + v[2][2]) + 2.0 * (v[0][1] + v[1][2] + v[0][2])) / 9.0;
    let gv = ((v[0][0] + v[1][1] + v[2][2]) - (v[0][1] + v[1][2] + v[0][2])
        + 3.0 * (v[3][3] + v[4][4] + v[5][5]))
        / 15.0;
    let kr = 1.0 / ((s[0][0] + s[1][1] + s[2][2]) + 2.0 * (s[0][1] + s[1][2] + s[0][2]));
    let gr = 15.0
        / (4.0 * (s[0][0] + s[1][1] + s[2][2]) - 4.0 * (s[0][1] + s[1][2] + s[0][2])
            + 3.0 * (s[3][3] + s[4][4] + s[5][5]));
    let (k, g) = (0.5 * (kv + kr), 0.5 * (gv + gr));
    let e = 9.0 * k * g / (3.0 * k + g);
    let nu = (3.0 * k - 2.0 * g) / (2.0 * (3.0 * k + g));
    e / (1.0 - nu * nu)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// A progress bar for one phase of the run.
fn bar(len: u64, msg: &str) -> ProgressBar {
    let b = ProgressBar::new(len);
    b.set_style(
        ProgressStyle::with_template("{msg:32} [{bar:30}] {pos}/{len} {elapsed}")
            .expect("template")
            .progress_chars("=> "),
    );
    b.set_message(msg.to_string());
    b
}

fn write(out: &Path, name: &str, text: &str) -> Result<()> {
    std::fs::write(out.join(name), text).with_context(|| format!("writing {name}"))
}

/// The e_g key of `mean_relative_error`: "0", "0.5", …
fn eg_key(eg: f64) -> String {
    if eg == 0.0 {
        "0".to_string()
    } else {
        format!("{eg}")
    }
}

const MATS: [&str; 3] = ["iron", "quartz", "zirconia"];
/// The laws' colours in every figure: exact, truncated, ad hoc.
const LAW_COLOUR: [&str; 3] = ["#222222", "#1f77b4", "#d62728"];
const MAT_COLOUR: [&str; 3] = ["#1f77b4", "#2ca02c", "#d62728"];

pub fn run(a: Args) -> Result<std::process::ExitCode> {
    let quick = a.quick;
    let (na, nm) = if quick { (16, 6) } else { (48, 16) };
    let out = a.out.unwrap_or_else(|| {
        PathBuf::from(if quick {
            "target/validate-quick"
        } else {
            "docs/validation"
        })
    });
    let out = out.as_path();
    std::fs::create_dir_all(out)?;
    let start = Instant::now();
    let mut summary = Map::new();
    let mut report = String::from("# Validation\n\nGenerated by `cargo xtask validate");
    report.push_str(if quick { " --quick" } else { "" });
    report.push_str(&format!(
        "` ({na} × {nm} hemisphere directions for eq 50). Figures and CSV files are beside this \
         report; README.md explains them.\n\n"
    ));

    // --- Figs 6–7: eq 50 and the force statistics against e_g. ---
    let egs: Vec<f64> = if quick {
        vec![0.0, 0.25, 0.5, 0.7, 0.9]
    } else {
        (0..20).map(|k| k as f64 / 20.0).collect()
    };
    let iron = Material::builtin("iron").expect("built-in").stiffness;
    let cases: Vec<(Stiffness, f64)> = MATS
        .iter()
        .flat_map(|m| {
            let st = Material::builtin(m).expect("built-in").stiffness;
            egs.iter().map(move |e| (st.clone(), *e))
        })
        .collect();
    let b = bar(cases.len() as u64, "eq 50 against e_g (Figs 6-7)");
    let eg_studies = maps::studies(&cases, (na, nm), &|| b.inc(1))?;
    b.finish_and_clear();
    let mut mre = Map::new();
    report.push_str("## Mean relative error of eq 50 against the exact law\n\n| material | e_g | truncated | ad hoc | exact force mean / min / max (mN) |\n|---|---|---|---|---|\n");
    let mut csv = String::from(
        "material,e_g,law,mean_rel_error,max_rel_error,mean_force_n,min_force_n,max_force_n\n",
    );
    let mut sweep_json = vec![];
    for (k, s) in eg_studies.iter().enumerate() {
        let (m, eg) = (MATS[k / egs.len()], egs[k % egs.len()]);
        for (law, st) in [
            ("exact", s.exact),
            ("truncated", s.truncated),
            ("adhoc", s.adhoc),
        ] {
            csv.push_str(&format!(
                "{m},{eg},{law},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e}\n",
                st.mean_rel_error, st.max_rel_error, st.mean_force, st.min_force, st.max_force
            ));
        }
        sweep_json.push(json!({"material": m, "e_g": eg, "study": s}));
        if [0.0, 0.5, 0.7, 0.9].contains(&eg) {
            let entry = mre
                .entry(m.to_string())
                .or_insert_with(|| json!({"truncated": {}, "adhoc": {}}));
            entry["truncated"][eg_key(eg)] = json!(s.truncated.mean_rel_error);
            entry["adhoc"][eg_key(eg)] = json!(s.adhoc.mean_rel_error);
            report.push_str(&format!(
                "| {m} | {eg} | {:.3}% | {:.2}% | {:.3} / {:.3} / {:.3} |\n",
                100.0 * s.truncated.mean_rel_error,
                100.0 * s.adhoc.mean_rel_error,
                1e3 * s.exact.mean_force,
                1e3 * s.exact.min_force,
                1e3 * s.exact.max_force
            ));
        }
    }
    write(out, "eg_sweep.csv", &csv)?;
    summary.insert("mean_relative_error".into(), Value::Object(mre));
    summary.insert("eg_sweep".into(), json!(sweep_json));
    let per_mat = |mi: usize| &eg_studies[mi * egs.len()..(mi + 1) * egs.len()];
    for (mi, m) in MATS.iter().enumerate() {
        let st = per_mat(mi);
        write(
            out,
            &format!("fig6_{m}.svg"),
            &stats_plot(
                &format!("Fig 6 ({m}): force over all contact normals against e_g, δ = 100 nm"),
                "gap eccentricity e_g",
                &egs,
                st,
            ),
        )?;
    }
    let err_series: Vec<(String, Vec<f64>, Mark, usize)> = MATS
        .iter()
        .enumerate()
        .flat_map(|(mi, m)| {
            let st = per_mat(mi);
            [
                (
                    format!("{m}, truncated"),
                    st.iter()
                        .map(|s| 100.0 * s.truncated.mean_rel_error)
                        .collect(),
                    Mark::LinePoints,
                    mi,
                ),
                (
                    format!("{m}, ad hoc"),
                    st.iter().map(|s| 100.0 * s.adhoc.mean_rel_error).collect(),
                    Mark::Dashed,
                    mi,
                ),
            ]
        })
        .collect();
    write(
        out,
        "fig7.svg",
        &Plot {
            title: "Fig 7: mean relative error of eq 50 against e_g (log scale)".into(),
            x_label: "gap eccentricity e_g".into(),
            y_label: "mean relative error (%)".into(),
            series: err_series
                .iter()
                .map(|(l, y, mk, c)| Series::new(l.clone(), &egs, y, *mk).colour(MAT_COLOUR[*c]))
                .collect(),
            hlines: vec![
                (0.1, "0.1% (paper, spheres)".into()),
                (1.0, "1% (paper, ellipsoids)".into()),
                (10.0, "10% (paper, ad hoc)".into()),
            ],
            log_y: true,
            ..Default::default()
        }
        .render(),
    )?;

    // --- Figs 8–9: against the anisotropy ratio of a cubic material (eq 51). ---
    let ars: Vec<f64> = if quick {
        vec![0.5, 1.0, 1.5, 2.41, 3.0]
    } else {
        vec![
            0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.25, 1.5, 1.75, 2.0, 2.41, 2.75, 3.0,
            3.5, 4.0,
        ]
    };
    let ar_egs = [0.0, 0.7];
    let ar_cases: Vec<(Stiffness, f64)> = ar_egs
        .iter()
        .flat_map(|eg| {
            let iron = &iron;
            ars.iter()
                .map(move |ar| (maps::cubic_of_ratio(iron, *ar), *eg))
        })
        .collect();
    let b = bar(ar_cases.len() as u64, "eq 50 against AR (Figs 8-9)");
    let ar_studies = maps::studies(&ar_cases, (na, nm), &|| b.inc(1))?;
    b.finish_and_clear();
    let mut csv = String::from(
        "ar,e_g,law,mean_rel_error,max_rel_error,mean_force_n,min_force_n,max_force_n\n",
    );
    let mut ar_json = vec![];
    for (k, s) in ar_studies.iter().enumerate() {
        let (eg, ar) = (ar_egs[k / ars.len()], ars[k % ars.len()]);
        for (law, st) in [
            ("exact", s.exact),
            ("truncated", s.truncated),
            ("adhoc", s.adhoc),
        ] {
            csv.push_str(&format!(
                "{ar},{eg},{law},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e}\n",
                st.mean_rel_error, st.max_rel_error, st.mean_force, st.min_force, st.max_force
            ));
        }
        ar_json.push(json!({"ar": ar, "e_g": eg, "study": s}));
    }
    write(out, "ar_sweep.csv", &csv)?;
    summary.insert("ar_sweep".into(), json!(ar_json));
    let ar_at = |ei: usize| &ar_studies[ei * ars.len()..(ei + 1) * ars.len()];
    write(
        out,
        "fig8.svg",
        &stats_plot(
            "Fig 8: force over all contact normals against AR (cubic, iron's C11, C12), e_g = 0",
            "anisotropy ratio AR = 2 C44 / (C11 − C12)",
            &ars,
            ar_at(0),
        ),
    )?;
    let ar_err: Vec<(String, Vec<f64>, Mark, &str)> = ar_egs
        .iter()
        .enumerate()
        .flat_map(|(ei, eg)| {
            let st = ar_at(ei);
            let mk = if ei == 0 {
                Mark::LinePoints
            } else {
                Mark::Dashed
            };
            [
                (
                    format!("truncated, e_g = {eg}"),
                    st.iter()
                        .map(|s| 100.0 * s.truncated.mean_rel_error)
                        .collect(),
                    mk,
                    LAW_COLOUR[1],
                ),
                (
                    format!("ad hoc, e_g = {eg}"),
                    st.iter().map(|s| 100.0 * s.adhoc.mean_rel_error).collect(),
                    mk,
                    LAW_COLOUR[2],
                ),
            ]
        })
        .collect();
    let iso = ars
        .iter()
        .position(|&r| r == 1.0)
        .expect("AR = 1 is in the sweep");
    let iso_err = ar_egs
        .iter()
        .enumerate()
        .map(|(ei, _)| {
            let s = ar_at(ei)[iso];
            s.truncated.mean_rel_error.max(s.adhoc.mean_rel_error)
        })
        .fold(0.0, f64::max);
    write(
        out,
        "fig9.svg",
        &Plot {
            title: "Fig 9: mean relative error of eq 50 against AR (log scale)".into(),
            x_label: "anisotropy ratio AR = 2 C44 / (C11 − C12)".into(),
            y_label: "mean relative error (%)".into(),
            series: ar_err
                .iter()
                .map(|(l, y, mk, c)| Series::new(l.clone(), &ars, y, *mk).colour(*c))
                .collect(),
            hlines: vec![(1.0, "1%".into()), (10.0, "10%".into())],
            log_y: true,
            y_min: Some(1e-4),
            notes: vec![format!(
                "AR = 1 (isotropic): largest error {iso_err:.1e} (%: {:.1e}), below the axis; iron is AR = 2.41",
                100.0 * iso_err
            )],
            ..Default::default()
        }
        .render(),
    )?;
    summary.insert("ar_isotropic_max_rel_error".into(), json!(iso_err));

    // --- Figs 4–5 and 15–16: polar maps. ---
    let n_raster = if quick { 17 } else { 41 };
    let raster = polar_raster(n_raster);
    let squares: Vec<(usize, usize)> = raster.iter().map(|c| (c.ix, c.iy)).collect();
    let gaps = [
        ("circular", "M = N = 1 µm⁻¹", Gap::new(1e6, 1e6)?, 4, 15),
        ("elliptic", "M = 1, N = 2 µm⁻¹", Gap::new(1e6, 2e6)?, 5, 16),
    ];
    let b = bar(
        (raster.len() * MATS.len() * gaps.len()) as u64,
        "polar maps (Figs 4-5, 15-16)",
    );
    let mut polar_json = Map::new();
    report.push_str(&format!(
        "\n## Polar maps (Figs 4, 5, 15, 16), {n_raster} squares per diameter, {} directions\n\n| gap | material | exact F min … max (mN) | truncated max rel. error | ad hoc max rel. error | unsolved |\n|---|---|---|---|---|---|\n",
        raster.len()
    ));
    for (gname, gdesc, gap, fig_f, fig_g) in gaps {
        for m in MATS {
            let st = Material::builtin(m).expect("built-in").stiffness;
            let cells = maps::polar_data(&st, gap, &raster, &|| b.inc(1));
            let mut csv = String::from("alpha_rad,beta_rad,x,y,force_exact_n,force_truncated_n,force_adhoc_n,e,phi_rad,a1_m\n");
            for c in &cells {
                let (x, y) = stereographic(c.alpha, c.beta);
                csv.push_str(&format!(
                    "{:.6},{:.6},{x:.6},{y:.6},{:.6e},{:.6e},{:.6e},{:.6},{:.6},{:.6e}\n",
                    c.alpha, c.beta, c.exact, c.truncated, c.adhoc, c.e, c.phi, c.a1
                ));
            }
            write(out, &format!("polar_{gname}_{m}.csv"), &csv)?;
            let mn = |v: Vec<f64>| v.into_iter().map(|f| 1e3 * f).collect::<Vec<_>>();
            let fe = mn(cells.iter().map(|c| c.exact).collect());
            let ft = mn(cells.iter().map(|c| c.truncated).collect());
            let fa = mn(cells.iter().map(|c| c.adhoc).collect());
            let scale = ColourScale::spanning(fe.iter().chain(&ft).chain(&fa).cloned(), "F (mN)");
            let panels: Vec<PolarPanel> = [
                ("exact", fe.clone()),
                ("truncated", ft.clone()),
                ("ad hoc", fa.clone()),
            ]
            .into_iter()
            .map(|(t, v)| PolarPanel {
                title: t.into(),
                squares: &squares,
                values: v,
                scale: 0,
            })
            .collect();
            write(
                out,
                &format!("fig{fig_f}_{m}.svg"),
                &polar_map(
                    &format!("Fig {fig_f} ({m}): normal force, rigid flat, {gdesc}, δ = 100 nm"),
                    &panels,
                    &[scale],
                    n_raster,
                ),
            )?;
            let e: Vec<f64> = cells.iter().map(|c| c.e).collect();
            let phi: Vec<f64> = cells.iter().map(|c| c.phi.to_degrees()).collect();
            let a1: Vec<f64> = cells.iter().map(|c| 1e9 * c.a1).collect();
            let scales = [
                ColourScale::spanning(e.iter().cloned(), "e"),
                ColourScale::spanning(phi.iter().cloned(), "φ (degrees, from e_α)"),
                ColourScale::spanning(a1.iter().cloned(), "a1 (nm)"),
            ];
            let panels: Vec<PolarPanel> = [
                ("eccentricity e", e),
                ("orientation φ", phi),
                ("semi-major axis a1", a1),
            ]
            .into_iter()
            .enumerate()
            .map(|(k, (t, v))| PolarPanel {
                title: t.into(),
                squares: &squares,
                values: v,
                scale: k,
            })
            .collect();
            write(
                out,
                &format!("fig{fig_g}_{m}.svg"),
                &polar_map(
                    &format!(
                        "Fig {fig_g} ({m}): exact contact ellipse, rigid flat, {gdesc}, δ = 100 nm"
                    ),
                    &panels,
                    &scales,
                    n_raster,
                ),
            )?;
            let unsolved = cells.iter().filter(|c| !c.exact.is_finite()).count();
            let rel = |f: &dyn Fn(&maps::CellResult) -> f64| {
                cells
                    .iter()
                    .map(|c| ((f(c) - c.exact) / c.exact).abs())
                    .filter(|v| v.is_finite())
                    .fold(0.0, f64::max)
            };
            let (tmax, amax) = (rel(&|c| c.truncated), rel(&|c| c.adhoc));
            let (lo, hi) = fe
                .iter()
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                    (l.min(*v), h.max(*v))
                });
            report.push_str(&format!(
                "| {gdesc} | {m} | {lo:.3} … {hi:.3} | {:.2}% | {:.1}% | {unsolved} |\n",
                100.0 * tmax,
                100.0 * amax
            ));
            polar_json.insert(
                format!("{gname}/{m}"),
                json!({"exact_force_min_n": lo / 1e3, "exact_force_max_n": hi / 1e3,
                       "truncated_max_rel_error": tmax, "adhoc_max_rel_error": amax,
                       "unsolved": unsolved, "cells": cells.len()}),
            );
        }
    }
    b.finish_and_clear();
    summary.insert("polar_maps".into(), Value::Object(polar_json));
    summary.insert("polar_raster".into(), json!(n_raster));

    // --- Speed against accuracy of one contact evaluation. ---
    let sa = speed_accuracy(na, nm, &mut report)?;
    write(out, "speed_accuracy.svg", &speed_plot(&sa))?;
    summary.insert("speed_accuracy".into(), json!(sa));

    // --- DEM speed against accuracy: the pyramid's floor reactions. ---
    let (grids, _) = dem_speed::grids(quick);
    let b = bar(2 * grids.len() as u64 + 2, "DEM speed-accuracy (pyramid)");
    let (runs, reference) = dem_speed::run(quick, &|msg| {
        b.set_message(msg.to_string());
        b.inc(1);
    })?;
    b.finish_and_clear();
    report.push_str(&format!(
        "\n## DEM speed against accuracy (zirconia pyramid (b), {} spheres)\n\nReference: {} ({} steps, its table within {:.1e} of the direct truncated law). Error: floor reaction under each base sphere against the reference run.\n\n| table | nodes | table max rel. error | steps | particle-steps/s | floor reactions mean rel. error | max rel. error |\n|---|---|---|---|---|---|---|\n",
        reference.particles, reference.table, reference.steps, reference.table_max_rel_error
    ));
    let mut csv = String::from("table,nodes,table_max_rel_error,table_mean_rel_error,steps,particles,seconds,particle_steps_per_s,mean_rel_error,max_rel_error\n");
    for r in runs.iter().chain(std::iter::once(&reference)) {
        csv.push_str(&format!(
            "{},{},{:.3e},{:.3e},{},{},{:.3},{:.4e},{:.3e},{:.3e}\n",
            r.table,
            r.nodes,
            r.table_max_rel_error,
            r.table_mean_rel_error,
            r.steps,
            r.particles,
            r.seconds,
            r.particle_steps_per_s,
            r.mean_rel_error,
            r.max_rel_error
        ));
        report.push_str(&format!(
            "| {}{} | {} | {:.1e} | {} | {:.3e} | {:.1e} | {:.1e} |\n",
            r.table,
            if std::ptr::eq(r, &reference) {
                " (reference)"
            } else {
                ""
            },
            r.nodes,
            r.table_max_rel_error,
            r.steps,
            r.particle_steps_per_s,
            r.mean_rel_error,
            r.max_rel_error
        ));
    }
    write(out, "dem_speed_accuracy.csv", &csv)?;
    write(out, "dem_speed_accuracy.svg", &dem_plot(&runs, &reference))?;
    summary.insert(
        "dem_speed_accuracy".into(),
        json!({"reference": reference, "runs": runs}),
    );

    // --- Time-step blow-up. ---
    let table = blowup::zirconia_table()?;
    let shown = [0.5, 0.9, 1.0, 1.2, 2.0, 3.0, 4.0, 5.0, 8.0];
    let scan: Vec<f64> = if quick {
        vec![0.25, 0.5, 1.0, 2.0, 4.0, 8.0]
    } else {
        vec![
            0.125, 0.25, 0.5, 0.75, 0.9, 1.0, 1.2, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 6.0, 8.0,
        ]
    };
    let mut multiples: Vec<f64> = scan.iter().chain(&shown).cloned().collect();
    multiples.sort_by(f64::total_cmp);
    multiples.dedup();
    let duration = if quick { 0.005 } else { 0.02 };
    let b = bar(multiples.len() as u64, "time-step blow-up");
    let blow: Vec<blowup::BlowUpRun> = multiples
        .iter()
        .map(|&m| {
            let r = blowup::run(table.clone(), m, duration, 200);
            b.inc(1);
            r
        })
        .collect::<Result<_>>()?;
    b.finish_and_clear();
    let dt_est = blow[0].dt / blow[0].multiple;
    let first_stop = blow
        .iter()
        .find(|r| r.stopped.is_some())
        .map(|r| r.multiple);
    let last_conserved = |tol: f64| {
        blow.iter()
            .take_while(|r| r.max_abs_energy_error < tol)
            .last()
            .map(|r| r.multiple)
    };
    let mut csv = String::from("multiple,dt_s,time_s,energy_rel_error\n");
    for r in &blow {
        for (t, e) in &r.series {
            csv.push_str(&format!("{},{:.6e},{t:.6e},{e:.6e}\n", r.multiple, r.dt));
        }
    }
    write(out, "blowup.csv", &csv)?;
    let shown_runs: Vec<&blowup::BlowUpRun> = blow
        .iter()
        .filter(|r| shown.contains(&r.multiple))
        .collect();
    write(out, "blowup_energy.svg", &blowup_plot(&shown_runs, dt_est))?;
    write(
        out,
        "blowup_scaling.svg",
        &blowup_scaling_plot(&blow, dt_est),
    )?;
    report.push_str(&format!(
        "\n## Time-step blow-up (chain of {} zirconia spheres between rigid walls, γ_n = 0, no gravity, {duration} s)\n\nThe engine's estimate dt_est = {dt_est:.3e} s (`World::stable_time_step`, 1/5 of 2/ω at its reference overlap). Energy error E(t)/E(0) − 1, velocities synchronised to the positions.\n\n| dt / dt_est | dt (s) | steps | max abs. energy error | final energy error | stopped |\n|---|---|---|---|---|---|\n",
        blowup::N_SPHERES
    ));
    for r in &blow {
        report.push_str(&format!(
            "| {} | {:.3e} | {} | {:.2e} | {:.2e} | {} |\n",
            r.multiple,
            r.dt,
            r.steps,
            r.max_abs_energy_error,
            r.final_energy_error,
            r.stopped.as_deref().unwrap_or("")
        ));
    }
    let fmt = |o: Option<f64>| o.map_or("none".to_string(), |v| format!("{v}"));
    report.push_str(&format!(
        "\nLargest multiple conserving energy to 1e-3: {}; to 1e-2: {}; first multiple at which the run diverges and the engine stops it: {}.\n",
        fmt(last_conserved(1e-3)),
        fmt(last_conserved(1e-2)),
        fmt(first_stop)
    ));
    summary.insert(
        "blowup".into(),
        json!({"dt_est_s": dt_est, "duration_s": duration, "runs": blow,
               "largest_multiple_within_1e-3": last_conserved(1e-3),
               "largest_multiple_within_1e-2": last_conserved(1e-2),
               "first_diverging_multiple": first_stop}),
    );

    summary.insert("quick".into(), json!(quick));
    summary.insert("hemisphere_grid".into(), json!([na, nm]));
    write(
        out,
        "summary.json",
        &serde_json::to_string_pretty(&Value::Object(summary))?,
    )?;
    write(out, "report.md", &report)?;
    eprintln!(
        "validation written to {} in {:.1} s",
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(std::process::ExitCode::SUCCESS)
}

/// Mean (solid), min and max (dashed) force in mN of the three laws against `x` (Figs 6, 8).
fn stats_plot(title: &str, x_label: &str, x: &[f64], st: &[HemisphereStudy]) -> String {
    type Pick = fn(&HemisphereStudy) -> LawStats;
    let laws: [(&str, Pick); 3] = [
        ("exact", |s| s.exact),
        ("truncated", |s| s.truncated),
        ("ad hoc", |s| s.adhoc),
    ];
    let mut ys: Vec<(String, Vec<f64>, Mark, &str)> = vec![];
    for (k, (name, f)) in laws.iter().enumerate() {
        ys.push((
            format!("{name}: mean"),
            st.iter().map(|s| 1e3 * f(s).mean_force).collect(),
            Mark::LinePoints,
            LAW_COLOUR[k],
        ));
        ys.push((
            format!("{name}: min, max"),
            st.iter().map(|s| 1e3 * f(s).min_force).collect(),
            Mark::Dashed,
            LAW_COLOUR[k],
        ));
        ys.push((
            String::new(),
            st.iter().map(|s| 1e3 * f(s).max_force).collect(),
            Mark::Dashed,
            LAW_COLOUR[k],
        ));
    }
    Plot {
        title: title.into(),
        x_label: x_label.into(),
        y_label: "normal force F (mN)".into(),
        series: ys
            .iter()
            .map(|(l, y, mk, c)| Series::new(l.clone(), x, y, *mk).colour(*c))
            .collect(),
        ..Default::default()
    }
    .render()
}

/// Short names for the speed chart.
fn short(method: &str) -> String {
    method
        .replace("truncated, table cube cubic 48, batched", "T 48 batch")
        .replace("truncated, table ", "T ")
        .replace("ad hoc, table ", "A ")
        .replace("truncated, direct", "T direct")
        .replace("ad hoc, direct", "A direct")
        .replace("isotropic Hertz, Voigt-Reuss-Hill modulus", "VRH Hertz")
        .replace(" (default)", "")
        .replace(" (paper)", "")
        .replace("lat-long bilinear ", "lat-long ")
}

/// ns per evaluation against the mean and max relative error, log–log.
fn speed_plot(sa: &[Value]) -> String {
    let rows: Vec<(String, f64, f64, f64)> = sa
        .iter()
        .map(|r| {
            (
                r["method"].as_str().unwrap_or("").to_string(),
                r["ns_per_eval"].as_f64().unwrap_or(f64::NAN),
                r["mean_rel_error"].as_f64().unwrap_or(f64::NAN),
                r["max_rel_error"].as_f64().unwrap_or(f64::NAN),
            )
        })
        .filter(|r| r.2 > 0.0)
        .collect();
    let (def, rest): (Vec<_>, Vec<_>) = rows.iter().partition(|r| r.0.contains("(default)"));
    let col = |v: &[&(String, f64, f64, f64)], k: usize| -> Vec<f64> {
        v.iter()
            .map(|r| match k {
                1 => r.1,
                2 => r.2,
                _ => r.3,
            })
            .collect()
    };
    let (rx, rmean, rmax) = (col(&rest, 1), col(&rest, 2), col(&rest, 3));
    let interp: Vec<(f64, f64, String)> = sa
        .iter()
        .filter_map(|r| {
            Some((
                r["ns_per_eval"].as_f64()?,
                r["max_rel_error_vs_direct_law"].as_f64()?,
                short(r["method"].as_str()?),
            ))
        })
        .collect();
    let ix: Vec<f64> = interp.iter().map(|r| r.0).collect();
    let iy: Vec<f64> = interp.iter().map(|r| r.1).collect();
    let mut interp_s = Series::new(
        "tables: max error vs their direct law",
        &ix,
        &iy,
        Mark::Points,
    )
    .colour("#9467bd");
    interp_s.point_labels = interp.iter().map(|r| r.2.clone()).collect();
    let (dx, dmean, dmax) = (col(&def, 1), col(&def, 2), col(&def, 3));
    let mut mean_s =
        Series::new("mean relative error", &rx, &rmean, Mark::Points).colour("#1f77b4");
    mean_s.point_labels = rest.iter().map(|r| short(&r.0)).collect();
    let mut def_s = Series::new(
        "default: cube cubic 48, truncated (mean)",
        &dx,
        &dmean,
        Mark::Points,
    )
    .colour("#2ca02c");
    def_s.point_labels = vec!["default".into()];
    let exact_ns = sa
        .iter()
        .find(|r| r["method"].as_str().is_some_and(|m| m.starts_with("exact")))
        .and_then(|r| r["ns_per_eval"].as_f64())
        .unwrap_or(f64::NAN);
    Plot {
        title: "Speed against accuracy: one contact evaluation, zirconia spheres on a flat".into(),
        x_label: "cost per evaluation (ns, single thread, this run)".into(),
        y_label: "relative error of F (against the exact law unless noted)".into(),
        series: vec![
            mean_s,
            Series::new("max relative error", &rx, &rmax, Mark::Points).colour("#ff7f0e"),
            def_s,
            Series::new("default (max)", &dx, &dmax, Mark::Points).colour("#98df8a"),
            interp_s,
        ],
        log_x: true,
        log_y: true,
        // Below the tables' smallest interpolation error (1.4e-6), so that its labels are drawn.
        y_include: Some(3e-7),
        notes: vec![
            format!("Not drawn: the exact law (the reference, error 0) at {exact_ns:.0} ns. T = truncated, A = ad hoc."),
            "Default = cube cubic 48 for the truncated law (error 1.7e-6; 64 for the ad hoc law), docs/tables.md:".into(),
            "its error against the exact law is the truncated law's own, at ~1/250 of the direct truncated cost.".into(),
        ],
        ..Default::default()
    }
    .render()
}

/// Particle-steps per second against the floor-reaction error of the pyramid.
fn dem_plot(runs: &[dem_speed::DemRun], reference: &dem_speed::DemRun) -> String {
    let x: Vec<f64> = runs.iter().map(|r| r.mean_rel_error).collect();
    let xm: Vec<f64> = runs.iter().map(|r| r.max_rel_error).collect();
    let xt: Vec<f64> = runs.iter().map(|r| r.table_max_rel_error).collect();
    let y: Vec<f64> = runs.iter().map(|r| r.particle_steps_per_s).collect();
    let mut s =
        Series::new("floor reactions: mean rel. error", &x, &y, Mark::Points).colour("#1f77b4");
    s.point_labels = runs
        .iter()
        .map(|r| {
            if r.table == dem_speed::grid_name(Law::Truncated.default_grid()) {
                format!("{} (default)", r.table)
            } else {
                r.table.clone()
            }
        })
        .collect();
    Plot {
        title: format!(
            "DEM speed against accuracy: zirconia pyramid (b), {} spheres",
            reference.particles
        ),
        x_label: "relative error against the reference run".into(),
        y_label: "particle-steps per second".into(),
        series: vec![
            s,
            Series::new("floor reactions: max rel. error", &xm, &y, Mark::Points).colour("#ff7f0e"),
            Series::new("table vs direct truncated law: max", &xt, &y, Mark::Points)
                .colour("#aaaaaa"),
        ],
        log_x: true,
        notes: vec![format!(
            "Reference: {} ({:.3e} particle-steps/s). Wall clock on a shared 2-core machine.",
            reference.table, reference.particle_steps_per_s
        )],
        ..Default::default()
    }
    .render()
}

fn blowup_plot(runs: &[&blowup::BlowUpRun], dt_est: f64) -> String {
    let data: Vec<(String, Vec<f64>, Vec<f64>)> = runs
        .iter()
        .map(|r| {
            (
                format!(
                    "dt = {} dt_est{}",
                    r.multiple,
                    if r.stopped.is_some() {
                        " (stopped)"
                    } else {
                        ""
                    }
                ),
                r.series.iter().map(|p| 1e3 * p.0).collect(),
                r.series
                    .iter()
                    .scan(0.0_f64, |m, p| {
                        *m = m.max(p.1.abs());
                        Some(*m)
                    })
                    .collect(),
            )
        })
        .collect();
    Plot {
        title: "Energy error against time, damping-free chain, dt in multiples of the engine's estimate".into(),
        x_label: "time (ms)".into(),
        y_label: "largest |E/E(0) − 1| up to t".into(),
        series: data
            .iter()
            .map(|(l, x, y)| Series::new(l.clone(), x, y, Mark::Line))
            .collect(),
        hlines: vec![(1e-3, "1e-3".into()), (1e-2, "1e-2".into())],
        log_y: true,
        y_min: Some(1e-8),
        notes: vec![format!(
            "dt_est = {dt_est:.3e} s = 1/5 of 2/ω at the engine's reference overlap; a stopped run diverged (overlap > 20% of the radius)."
        )],
        ..Default::default()
    }
    .render()
}

fn blowup_scaling_plot(runs: &[blowup::BlowUpRun], dt_est: f64) -> String {
    let (ok, bad): (Vec<_>, Vec<_>) = runs.iter().partition(|r| r.stopped.is_none());
    let x: Vec<f64> = ok.iter().map(|r| r.multiple).collect();
    let y: Vec<f64> = ok.iter().map(|r| r.max_abs_energy_error).collect();
    let xb: Vec<f64> = bad.iter().map(|r| r.multiple).collect();
    let yb: Vec<f64> = bad.iter().map(|_| 10.0).collect();
    // Second order: the error of the synchronised read-out goes as dt².
    let x2: Vec<f64> = vec![x.first().copied().unwrap_or(0.1), 2.0];
    let y2: Vec<f64> = x2.iter().map(|m| y[0] * (m / x2[0]).powi(2)).collect();
    Plot {
        title: "Largest energy error over the run against dt / dt_est".into(),
        x_label: format!("dt / dt_est (dt_est = {dt_est:.3e} s)"),
        y_label: "max |E(t)/E(0) − 1|".into(),
        series: vec![
            Series::new("completed runs", &x, &y, Mark::LinePoints),
            Series::new(
                "diverged, stopped by the engine (drawn at 10)",
                &xb,
                &yb,
                Mark::Points,
            )
            .colour("#d62728"),
            Series::new("∝ dt² (from the smallest step)", &x2, &y2, Mark::Dashed).colour("#999999"),
        ],
        hlines: vec![(1e-3, "1e-3".into()), (1e-2, "1e-2".into())],
        log_x: true,
        log_y: true,
        ..Default::default()
    }
    .render()
}

/// Speed against accuracy for zirconia spheres (e_g = 0) over the `na` × `nm` hemisphere: rows
/// `{method, ns_per_eval, mean_rel_error, max_rel_error}`; the report's table is appended.
fn speed_accuracy(na: usize, nm: usize, report: &mut String) -> Result<Vec<Value>> {
    let zr = Material::builtin("zirconia").expect("built-in");
    let hs = HalfSpace::new(&zr.stiffness);
    let body = Body::new(&zr.stiffness);
    let gap = Gap::new(1e6, 1e6)?;
    let delta = 1e-7;
    let nodes = gauss_legendre01(nm);
    let mut dirs = vec![];
    for i in 0..na {
        let alpha = std::f64::consts::TAU * (i as f64 + 0.5) / na as f64;
        for &(mu, w) in &nodes {
            let beta = mu.acos();
            dirs.push((
                DVec3::new(alpha.cos() * beta.sin(), alpha.sin() * beta.sin(), mu),
                polar_axes(alpha, beta).0,
                w / na as f64,
            ));
        }
    }
    let exact: Vec<f64> = dirs
        .par_iter()
        .map(|(n, x, _)| {
            exact_law(
                &[ContactBody {
                    half_space: &hs,
                    basis: ContactBasis::new(*n, *x).expect("valid"),
                }],
                gap,
                delta,
                ExactSettings::default(),
            )
            .map(|e| e.contact.force)
        })
        .collect::<Result<_, _>>()?;
    let r_eff = 0.5 / gap.m;
    // Eq 41 as the fast law and the DEM evaluate it (one square root, no `powf`).
    let hertz = |e: f64| contact_table::law::sphere_force(e, r_eff, delta).0;
    let table = |law, grid| ModulusTable::generate(&zr, law, grid, Quadrature::DEFAULT, &|_, _| {});
    let t_default = table(Law::Truncated, Law::Truncated.default_grid())?;
    let t_c32 = table(
        Law::Truncated,
        Grid::CubeMap {
            cells: 32,
            interp: Interp::Cubic,
        },
    )?;
    let t_b64 = table(
        Law::Truncated,
        Grid::CubeMap {
            cells: 64,
            interp: Interp::Bilinear,
        },
    )?;
    let t_ll = table(
        Law::Truncated,
        Grid::LatLong {
            n_alpha: 100,
            n_beta: 50,
        },
    )?;
    let t_adhoc = table(Law::AdHoc, Law::AdHoc.default_grid())?;
    let e_vrh = vrh_plane_strain_modulus(&zr.stiffness);
    // Each method fills the forces of every direction: one evaluation at a time (`each`), or a
    // table's batched lookups (four f64 or eight f32 directions per AVX2 register).
    type Forces<'a> = Box<dyn Fn(&mut [f64]) + Sync + 'a>;
    type Method<'a> = (&'a str, Forces<'a>);
    fn each<'a>(f: impl Fn(usize) -> f64 + Sync + 'a) -> Forces<'a> {
        Box::new(move |out: &mut [f64]| {
            for (k, o) in out.iter_mut().enumerate() {
                *o = std::hint::black_box(f(std::hint::black_box(k)));
            }
        })
    }
    let normals: Vec<DVec3> = dirs.iter().map(|d| d.0).collect();
    let normals_f32: Vec<[f32; 4]> = normals
        .iter()
        .map(|n| [n.x as f32, n.y as f32, n.z as f32, 0.0])
        .collect();
    let methods: Vec<Method> = vec![
        (
            "exact law (direct; the reference)",
            each(|k| {
                let (n, x, _) = dirs[k];
                exact_law(
                    &[ContactBody {
                        half_space: &hs,
                        basis: ContactBasis::new(n, x).expect("valid"),
                    }],
                    gap,
                    delta,
                    ExactSettings::default(),
                )
                .map_or(f64::NAN, |e| e.contact.force)
            }),
        ),
        (
            "truncated, direct",
            each(|k| {
                hertz(
                    body.truncated_modulus(dirs[k].0, Quadrature::DEFAULT)
                        .unwrap_or(f64::NAN),
                )
            }),
        ),
        (
            "truncated, table cube cubic 48 (default)",
            each(|k| hertz(t_default.lookup(dirs[k].0))),
        ),
        (
            "truncated, table cube cubic 48, batched",
            Box::new(|out: &mut [f64]| {
                t_default.lookup_many(std::hint::black_box(&normals), out);
                // The force per direction as in `each` (the same opaque steps around it).
                for e in out.iter_mut() {
                    *e = std::hint::black_box(hertz(std::hint::black_box(*e)));
                }
            }),
        ),
        (
            "truncated, table cube cubic 48, batched f32",
            Box::new(|out: &mut [f64]| {
                let mut e = vec![0.0f32; out.len()];
                t_default.lookup_many_f32(std::hint::black_box(&normals_f32), &mut e);
                for (o, &e) in out.iter_mut().zip(&e) {
                    *o = std::hint::black_box(hertz(std::hint::black_box(e.into())));
                }
            }),
        ),
        (
            "truncated, table cube cubic 32",
            each(|k| hertz(t_c32.lookup(dirs[k].0))),
        ),
        (
            "truncated, table cube bilinear 64",
            each(|k| hertz(t_b64.lookup(dirs[k].0))),
        ),
        (
            "truncated, table lat-long bilinear 100x50 (paper)",
            each(|k| hertz(t_ll.lookup(dirs[k].0))),
        ),
        (
            "ad hoc, direct",
            each(|k| hertz(body.adhoc(dirs[k].0).map_or(f64::NAN, |a| a.e_star))),
        ),
        (
            "ad hoc, table cube cubic 64 (its default)",
            each(|k| hertz(t_adhoc.lookup(dirs[k].0))),
        ),
        (
            "isotropic Hertz, Voigt-Reuss-Hill modulus",
            each(|_| hertz(e_vrh)),
        ),
    ];
    // The direct truncated and ad hoc forces, the references of the tables' interpolation error.
    let direct_forces: Vec<Vec<f64>> = ["truncated, direct", "ad hoc, direct"]
        .iter()
        .map(|name| {
            let f = &methods.iter().find(|m| m.0 == *name).expect("listed").1;
            let mut forces = vec![0.0; dirs.len()];
            f(&mut forces);
            forces
        })
        .collect();
    let mut sa = vec![];
    report.push_str("\n## Speed against accuracy (zirconia spheres, one body on a rigid flat)\n\n| method | ns per evaluation | mean rel. error | max rel. error | table vs direct law, max rel. |\n|---|---|---|---|---|\n");
    for (name, f) in &methods {
        let reps =
            if name.starts_with("exact") || name.contains("direct") && name.starts_with("trunc") {
                1
            } else {
                200
            };
        let mut times = vec![];
        let mut forces = vec![0.0; dirs.len()];
        for _ in 0..5 {
            let t = Instant::now();
            for _ in 0..reps {
                f(&mut forces);
            }
            times.push(t.elapsed().as_secs_f64() * 1e9 / (reps * dirs.len()) as f64);
        }
        let ns = median(times);
        let (mut mean, mut max) = (0.0, 0.0_f64);
        for (k, fk) in forces.iter().enumerate() {
            let err = ((fk - exact[k]) / exact[k]).abs();
            mean += dirs[k].2 * err;
            max = max.max(err);
        }
        // Interpolation error: a table against the direct law it tabulates.
        let direct = if !name.contains("table") {
            None
        } else if name.starts_with("truncated") {
            Some(&direct_forces[0])
        } else {
            Some(&direct_forces[1])
        };
        let vs_direct = direct.map(|d| {
            forces
                .iter()
                .zip(d.iter())
                .map(|(f, g)| ((f - g) / g).abs())
                .fold(0.0, f64::max)
        });
        let vs = vs_direct.map_or("".to_string(), |v| format!("{v:.1e}"));
        report.push_str(&format!(
            "| {name} | {ns:.1} | {mean:.2e} | {max:.2e} | {vs} |\n"
        ));
        sa.push(json!({"method": name, "ns_per_eval": ns, "mean_rel_error": mean, "max_rel_error": max, "max_rel_error_vs_direct_law": vs_direct}));
    }
    report.push_str("\nTimes are single-thread medians of 5 passes over the same directions, taken in this run (noisy on a shared machine; criterion medians are in docs/tables.md). The default table of the truncated law (cube map, cubic, 48 cells; 64 for the ad hoc law, which needs them to stay below 1e-5) keeps its interpolation error at 1.7e-6 (docs/tables.md); against the exact law every table is indistinguishable from the direct truncated law, whose own error (about 2e-3 for zirconia spheres) dominates, at 250 times less cost. The isotropic Voigt–Reuss–Hill baseline is as wrong as the ad hoc law.\n");
    Ok(sa)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vrh_of_an_isotropic_solid_is_its_plane_strain_modulus() {
        let (e, nu) = (120e9, 0.27);
        let got = vrh_plane_strain_modulus(&Stiffness::isotropic(e, nu).unwrap());
        assert!((got / (e / (1.0 - nu * nu)) - 1.0).abs() < 1e-12);
        // For a cubic crystal the Voigt and Reuss bounds differ and Hill lies between the
        // extreme directional moduli.
        let iron = Material::builtin("iron").unwrap().stiffness;
        let b = Body::new(&iron);
        let hill = vrh_plane_strain_modulus(&iron);
        let lo = b.truncated_modulus(DVec3::X, Quadrature::DEFAULT).unwrap();
        let hi = b
            .truncated_modulus(DVec3::ONE, Quadrature::DEFAULT)
            .unwrap();
        assert!(lo < hill && hill < hi, "{lo} < {hill} < {hi}");
    }
}
