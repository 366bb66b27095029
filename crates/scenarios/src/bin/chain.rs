//! `cargo run --release -p scenarios --bin chain [-- --out DIR --psi-over-pi 0.45 --f0 10]`: the
//! tunable granular chain of §6.3. Writes into DIR (default `out/chain`): `summary.json` (ψ/π,
//! F0, mass, κ1–3, analytic and measured pass bands, gap energy fraction), `sweep.json` (the same
//! for ψ/π = 0, 0.05, …, 0.5, run in parallel), `fig12b.svg` (κ against ψ), `fig13.svg`
//! (dispersion), `fig14a.svg`/`psd.csv` (power spectrum with the analytic pass bands shaded) and
//! `band_edges.svg` (analytic against measured band edges over ψ), `fig14b.svg` (the sweep's
//! spectra in log scale with the analytic cut-off frequencies over them). Every configuration is
//! checked before DIR is touched; every file is written whole (a temporary renamed into place),
//! and `summary.json` carries the run's parameters and `"complete": false` until the sweep's last
//! file is written ([`scenarios::RunRecord`]).

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Parser;
use indicatif::ParallelProgressIterator;
use rayon::prelude::*;
use scenarios::chain::{self, ChainConfig};
use serde_json::json;

#[derive(Parser)]
#[command(about = "The tunable granular chain of Mowlavi & Kamrin (2021), §6.3")]
struct Args {
    #[arg(long, default_value = "out/chain")]
    out: PathBuf,
    /// Orientation of the middle particles, ψ/π.
    #[arg(long, default_value_t = 0.45)]
    psi_over_pi: f64,
    /// Precompression force F0 (N); the paper does not give it. Its static overlap must stay
    /// within 5% of the radius (Hertz contact is a small-strain law).
    #[arg(long, default_value_t = 10.0)]
    f0: f64,
    /// Number of DEM steps of Δt = 1 µs (the spectrum's resolution is 1/(steps Δt)); from 1000
    /// to 2^28.
    #[arg(long, default_value_t = 40_000)]
    steps: u64,
}

fn record(
    cfg: &ChainConfig,
    table: &std::sync::Arc<contact_table::ModulusTable>,
    pole: glam::DVec3,
) -> Result<(serde_json::Value, Vec<f64>, Vec<f64>)> {
    let k = chain::kappas(chain::nonlinear_stiffness(table, pole, cfg), cfg.f0);
    let bands = chain::pass_bands(k, cfg.mass());
    let signal = chain::run(cfg, table.clone(), pole)?;
    let (f, p) = chain::psd(&signal, cfg.dt);
    let measured = chain::measured_bands(&f, &p, &bands);
    chain::check_spectrum(&p, &measured)
        .with_context(|| format!("ψ/π = {}", cfg.psi / std::f64::consts::PI))?;
    let v = json!({
        "psi_over_pi": cfg.psi / std::f64::consts::PI,
        "f0_n": cfg.f0,
        "mass_kg": cfg.mass(),
        "kappa_n_per_m": k,
        "analytic_pass_bands_hz": bands,
        "measured_pass_bands_hz": measured,
        "gap_energy_fraction": chain::gap_energy_fraction(&f, &p, &bands),
    });
    Ok((v, f, p))
}

fn main() -> std::process::ExitCode {
    let a = Args::parse();
    scenarios::exit_with(
        rayon::ThreadPoolBuilder::new()
            .build()
            .map_err(anyhow::Error::from)
            .and_then(|pool| pool.install(|| run(a))),
    )
}

fn run(a: Args) -> Result<()> {
    let zr = aniso_elastic::Material::builtin("zirconia").expect("built-in");
    let table = scenarios::truncated_table(&zr)?;
    let pole = chain::pole(&table);
    let pi = std::f64::consts::PI;
    let base = ChainConfig {
        f0: a.f0,
        steps: a.steps,
        ..ChainConfig::default()
    };
    let cfg = ChainConfig {
        psi: a.psi_over_pi * pi,
        ..base.clone()
    };
    let psis: Vec<f64> = (0..=10).map(|i| 0.05 * i as f64).collect();
    let sweep_cfg = |s: f64| ChainConfig {
        psi: s * pi,
        ..base.clone()
    };
    // Every case is checked before the output directory is created or touched.
    for c in std::iter::once(cfg.clone()).chain(psis.iter().map(|&s| sweep_cfg(s))) {
        c.check()?;
        chain::check_overlaps(&table, pole, &c).with_context(|| format!("ψ/π = {}", c.psi / pi))?;
    }
    let mut out = scenarios::RunRecord::begin(
        &a.out,
        json!({
            "psi_over_pi": a.psi_over_pi,
            "f0_n": cfg.f0,
            "steps": cfg.steps,
            "dt_s": cfg.dt,
            "spheres": cfg.spheres,
            "diameter_m": cfg.diameter,
            "density_kg_m3": cfg.density,
            "v0_m_per_s": cfg.v0,
            "sweep_psi_over_pi": psis,
        }),
    )?;
    let t0 = std::time::Instant::now();
    let (summary, f, p) = record(&cfg, &table, pole)?;
    let summary = match summary {
        serde_json::Value::Object(m) => m,
        _ => unreachable!("record returns an object"),
    };
    out.progress(summary.clone())?;
    let bands: Vec<[f64; 2]> = serde_json::from_value(summary["analytic_pass_bands_hz"].clone())?;
    let fmax = 1.3 * bands[3][1];
    let n_show = f.iter().take_while(|x| **x <= fmax).count();
    out.write(
        "fig14a.svg",
        svg_plot::xy_plot(
            &format!(
                "Fig 14a: PSD of the force on the last sphere, ψ/π = {}",
                a.psi_over_pi
            ),
            "f (Hz)",
            "PSD (N²/Hz)",
            &[(&f[..n_show], &p[..n_show])],
            &bands,
            true,
        ),
    )?;
    let mut csv = String::from("f_hz,psd_n2_per_hz\n");
    for (x, v) in f.iter().zip(&p).take(n_show) {
        csv.push_str(&format!("{x:.3},{v:.6e}\n"));
    }
    out.write("psd.csv", csv)?;
    // Fig 13: ω t0 against ka, t0 = √(m/κ3).
    let k: [f64; 3] = serde_json::from_value(summary["kappa_n_per_m"].clone())?;
    let t0s = (cfg.mass() / k[2]).sqrt();
    let kas: Vec<f64> = (0..=200).map(|s| pi * s as f64 / 200.0).collect();
    let branches: Vec<Vec<f64>> = (0..4)
        .map(|b| {
            kas.iter()
                .map(|&ka| (chain::bloch_eigenvalues(k, ka)[b].max(0.0) / cfg.mass()).sqrt() * t0s)
                .collect()
        })
        .collect();
    let lines: Vec<(&[f64], &[f64])> = branches.iter().map(|b| (&kas[..], &b[..])).collect();
    out.write(
        "fig13.svg",
        svg_plot::xy_plot(
            &format!("Fig 13: dispersion, ψ/π = {}", a.psi_over_pi),
            "ka",
            "ω t0",
            &lines,
            &[],
            false,
        ),
    )?;
    eprintln!(
        "ψ/π = {}: {:.1} s; gap energy fraction {:.2e}",
        a.psi_over_pi,
        t0.elapsed().as_secs_f64(),
        summary["gap_energy_fraction"].as_f64().unwrap_or(f64::NAN)
    );
    // The sweep, in parallel.
    let t1 = std::time::Instant::now();
    let bar = indicatif::ProgressBar::new(psis.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "ψ sweep [{bar:30}] {pos}/{len} orientations {elapsed}",
        )
        .expect("template")
        .progress_chars("=> "),
    );
    let runs: Vec<(serde_json::Value, Vec<f64>, Vec<f64>)> = psis
        .par_iter()
        .progress_with(bar.clone())
        .map(|&s| record(&sweep_cfg(s), &table, pole))
        .collect::<Result<_>>()?;
    bar.finish_and_clear();
    let sweep: Vec<serde_json::Value> = runs.iter().map(|r| r.0.clone()).collect();
    // Fig 14b: the spectra of the sweep, frequency bins merged by 4, with the analytic edges.
    let cols: Vec<Vec<f64>> = runs
        .iter()
        .map(|r| {
            r.2[..n_show]
                .chunks(4)
                .map(|c| c.iter().sum::<f64>() / c.len() as f64)
                .collect()
        })
        .collect();
    let fr: Vec<f64> = runs[0].1[..n_show].chunks(4).map(|c| c[0]).collect();
    let mut overlay = vec![];
    for b in 0..4 {
        for e in 0..2 {
            overlay.push(
                sweep
                    .iter()
                    .map(|r| {
                        r["analytic_pass_bands_hz"][b][e]
                            .as_f64()
                            .unwrap_or(f64::NAN)
                    })
                    .collect::<Vec<f64>>(),
            );
        }
    }
    out.write(
        "fig14b.svg",
        svg_plot::colour_map(
            "Fig 14b: PSD of the force on the last sphere against ψ",
            svg_plot::MapLabels {
                x: "ψ/π",
                y: "f (Hz)",
                z: "PSD",
                lines: "analytic band edges",
            },
            &psis,
            &fr,
            &cols,
            &overlay,
        ),
    )?;
    out.write("sweep.json", serde_json::to_string_pretty(&sweep)?)?;
    let kap: Vec<Vec<f64>> = (0..3)
        .map(|i| {
            sweep
                .iter()
                .map(|r| r["kappa_n_per_m"][i].as_f64().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let kl: Vec<(&[f64], &[f64])> = kap.iter().map(|v| (&psis[..], &v[..])).collect();
    out.write(
        "fig12b.svg",
        svg_plot::xy_plot(
            "Fig 12b: κ1, κ2, κ3 (N/m) against ψ/π",
            "ψ/π",
            "κ (N/m)",
            &kl,
            &[],
            false,
        ),
    )?;
    let mut edges = vec![];
    for key in ["analytic_pass_bands_hz", "measured_pass_bands_hz"] {
        for b in 0..4 {
            for e in 0..2 {
                edges.push(
                    sweep
                        .iter()
                        .map(|r| r[key][b][e].as_f64().unwrap_or(f64::NAN))
                        .collect::<Vec<f64>>(),
                );
            }
        }
    }
    let el: Vec<(&[f64], &[f64])> = edges.iter().map(|v| (&psis[..], &v[..])).collect();
    out.write(
        "band_edges.svg",
        svg_plot::xy_plot(
            "Band edges against ψ/π: analytic (first 8 lines) and measured",
            "ψ/π",
            "f (Hz)",
            &el,
            &[],
            false,
        ),
    )?;
    eprintln!(
        "sweep of {} cases: {:.1} s; results in {}",
        psis.len(),
        t1.elapsed().as_secs_f64(),
        a.out.display()
    );
    out.finish(summary)
}
