//! `cargo run --release -p scenarios --bin compression [-- --out DIR --seeds 6 --quick]`:
//! uniaxial compression of a randomly oriented quartz assembly with the crystal's anisotropic
//! contact laws and with isotropic Voigt–Reuss–Hill quartz, on the same assemblies (one per
//! seed), through several wall stresses (`scenarios::compression`). Writes into DIR (default
//! `out/compression`): `summary.json` (parameters, every run's records, the comparison per level
//! with means, spreads and paired differences, the checks), `levels.csv`, `pdf.csv`,
//! `curves.csv`, and the figures `pdf.svg` (P(f) at the highest level), `stress_strain.svg`,
//! `coordination.svg`, `strong_fraction.svg`, `force_cv.svg`. Every configuration is checked
//! and DIR made writable before the first step; files are written whole, and `summary.json` says
//! `"complete": false` until the last ([`scenarios::RunRecord`]).

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Parser;
use scenarios::compression::{self, figures, stats, CompressionConfig, Laws, Model, RunOutput};
use serde_json::json;

#[derive(Parser)]
#[command(about = "Uniaxial compression of randomly oriented quartz: anisotropic against VRH")]
struct Args {
    /// Output directory.
    #[arg(long, default_value = "out/compression")]
    out: PathBuf,
    /// Number of seeds (assemblies and orientations 1, 2, …), each run with both models.
    #[arg(long, default_value_t = 6)]
    seeds: u64,
    /// Number of spheres.
    #[arg(long, default_value_t = 2000)]
    particles: usize,
    /// Wall stresses at which the state is recorded (MPa), increasing, comma-separated.
    #[arg(long, default_value = "1,3,10,30")]
    levels_mpa: String,
    /// The cell's side along x and y (periodic), in mean diameters.
    #[arg(long, default_value_t = 12.0)]
    width: f64,
    /// Strain rate of the loading (1/s).
    #[arg(long, default_value_t = 10.0)]
    strain_rate: f64,
    /// Material: a built-in name or a material TOML file. An isotropic material makes the two
    /// models the same (a control).
    #[arg(long, default_value = "quartz")]
    material: String,
    /// Threads of the engine's pool.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// A small study for tests: 300 spheres in a cell 6 diameters wide, 2 seeds, levels 1 and
    /// 3 MPa, strain rate 20/s (explicit --particles, --width, --seeds, --levels-mpa and
    /// --strain-rate are overridden).
    #[arg(long)]
    quick: bool,
}

/// Largest relative mismatch between the Love–Weber σ_zz and the two wall stresses accepted at
/// a record (the quasi-static check; measured mismatches are of order 1e-4).
const STRESS_TOLERANCE: f64 = 0.01;

fn main() -> std::process::ExitCode {
    let a = Args::parse();
    if a.threads == 0 {
        eprintln!("error: --threads 0: give at least one thread");
        return std::process::ExitCode::FAILURE;
    }
    scenarios::exit_with(
        rayon::ThreadPoolBuilder::new()
            .num_threads(a.threads)
            .build()
            .map_err(anyhow::Error::from)
            .and_then(|pool| pool.install(|| run(a))),
    )
}

fn levels(text: &str) -> Result<Vec<f64>> {
    text.split(',')
        .map(|s| {
            let v: f64 = s
                .trim()
                .parse()
                .with_context(|| format!("--levels-mpa: {s:?} is not a number (MPa)"))?;
            Ok(v * 1e6)
        })
        .collect()
}

fn run(a: Args) -> Result<()> {
    let (particles, width, seeds, levels_text, strain_rate) = if a.quick {
        (300, 6.0, 2, "1,3".to_string(), 20.0)
    } else {
        (
            a.particles,
            a.width,
            a.seeds,
            a.levels_mpa.clone(),
            a.strain_rate,
        )
    };
    if seeds == 0 {
        bail!("--seeds 0: give at least one seed");
    }
    let material = aniso_elastic::Material::resolve(&a.material)
        .with_context(|| format!("--material {:?}", a.material))?;
    let density = material.density_kg_m3.with_context(|| {
        format!(
            "--material {:?}: the material has no density_kg_m3",
            a.material
        )
    })?;
    let base = CompressionConfig {
        particles,
        width_in_diameters: width,
        density,
        strain_rate,
        levels: levels(&levels_text)?,
        ..CompressionConfig::default()
    };
    base.check().context("the compression configuration")?;
    let mut record = scenarios::RunRecord::begin(
        &a.out,
        json!({
            "material": material.name,
            "seeds": seeds,
            "quick": a.quick,
            "threads": a.threads,
            "config": base,
            "stress_tolerance": STRESS_TOLERANCE,
        }),
    )?;
    let t0 = std::time::Instant::now();
    let laws = Laws::new(&material)?;
    let mut summary = serde_json::Map::new();
    summary.insert(
        "vrh".into(),
        json!({
            "shear_modulus_pa": laws.vrh_shear,
            "poisson_ratio": laws.vrh_poisson,
            "e_star_per_body_pa": laws.vrh_e_star,
        }),
    );
    let mut runs: Vec<RunOutput> = vec![];
    let total = 2 * seeds;
    let terminal = std::io::stderr().is_terminal();
    for seed in 1..=seeds {
        for model in [Model::Anisotropic, Model::Vrh] {
            let cfg = CompressionConfig {
                seed,
                ..base.clone()
            };
            let label = format!("[{}/{total}] seed {seed} {}", runs.len() + 1, model.key());
            let bar = indicatif::ProgressBar::new_spinner();
            if terminal {
                bar.set_style(
                    indicatif::ProgressStyle::with_template("{msg} {elapsed}").expect("template"),
                );
            } else {
                bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
            }
            let started = std::time::Instant::now();
            let last = std::cell::Cell::new(0u64);
            let out = compression::run(&cfg, &laws, model, &|stage, step| {
                let every = if terminal { 5_000 } else { 50_000 };
                if step >= last.get() + every {
                    last.set(step);
                    let msg = format!("{label}: {stage:?}, step {step}");
                    if terminal {
                        bar.set_message(msg);
                    } else {
                        eprintln!("{msg}");
                    }
                }
            })?;
            bar.finish_and_clear();
            let worst = out
                .levels
                .iter()
                .map(|l| l.stress_mismatch())
                .fold(0.0, f64::max);
            eprintln!(
                "{label}: {} steps in {:.0} s; σ_zz {} MPa; worst |Love–Weber − wall| {:.1e}",
                out.steps,
                started.elapsed().as_secs_f64(),
                out.levels
                    .iter()
                    .map(|l| format!("{:.2}", l.stress_top_pa / 1e6))
                    .collect::<Vec<_>>()
                    .join(", "),
                worst
            );
            runs.push(out);
            summary.insert("runs".into(), serde_json::to_value(&runs)?);
            record.progress(summary.clone())?;
        }
    }
    let comparison = stats::compare(&runs)?;
    write_tables(&mut record, &runs)?;
    write_figures(&mut record, &runs, &comparison, seeds as usize)?;
    let worst = runs
        .iter()
        .flat_map(|r| &r.levels)
        .map(|l| l.stress_mismatch())
        .fold(0.0, f64::max);
    let max_inertial = runs
        .iter()
        .flat_map(|r| &r.levels)
        .map(|l| l.inertial_number)
        .fold(0.0, f64::max);
    summary.insert("comparison".into(), serde_json::to_value(&comparison)?);
    summary.insert(
        "checks".into(),
        json!({
            "worst_stress_mismatch": worst,
            "stress_tolerance": STRESS_TOLERANCE,
            "max_inertial_number": max_inertial,
        }),
    );
    summary.insert("wall_time_s".into(), json!(t0.elapsed().as_secs_f64()));
    record.finish(summary)?;
    for l in &comparison {
        eprintln!("σ_zz ≈ {:.0} MPa:", l.level_pa / 1e6);
        for (name, c) in &l.observables {
            eprintln!(
                "  {name:20} aniso {:.4e} ± {:.1e}  vrh {:.4e} ± {:.1e}  Δ {:+.2}% {}",
                c.anisotropic.mean,
                c.anisotropic.std,
                c.vrh.mean,
                c.vrh.std,
                100.0 * c.relative_difference,
                if c.resolved { "resolved" } else { "" }
            );
        }
    }
    eprintln!(
        "results in {} ({:.0} s)",
        a.out.display(),
        t0.elapsed().as_secs_f64()
    );
    if worst > STRESS_TOLERANCE {
        bail!(
            "a record's Love–Weber σ_zz differs from the wall stresses by {worst:.2e} (relative), \
             more than {STRESS_TOLERANCE}: that state was not quasi-static"
        );
    }
    Ok(())
}

fn write_tables(record: &mut scenarios::RunRecord, runs: &[RunOutput]) -> Result<()> {
    let names: Vec<&str> = stats::OBSERVABLES.iter().map(|(n, _)| *n).collect();
    let mut levels = format!(
        "model,seed,level_pa,stress_bottom_pa,love_weber_xx_pa,love_weber_yy_pa,\
         love_weber_zz_pa,kinetic_over_elastic,inertial_number,{}\n",
        names.join(",")
    );
    let mut pdf = String::from("model,seed,level_pa,f_low,f_high,density\n");
    let mut curves = String::from("model,seed,strain,stress_top_pa,stress_bottom_pa\n");
    for r in runs {
        let m = r.model.key();
        for l in &r.levels {
            write!(
                levels,
                "{m},{},{:e},{:.6e},{:.6e},{:.6e},{:.6e},{:.3e},{:.3e}",
                r.seed,
                l.level_pa,
                l.stress_bottom_pa,
                l.love_weber_pa[0],
                l.love_weber_pa[1],
                l.love_weber_pa[2],
                l.kinetic_over_elastic,
                l.inertial_number
            )?;
            for (_, f) in stats::OBSERVABLES {
                write!(levels, ",{:.6e}", f(l))?;
            }
            levels.push('\n');
            let w = l.histogram.bin_width;
            for (k, d) in l.histogram.density.iter().enumerate() {
                writeln!(
                    pdf,
                    "{m},{},{:e},{:.2},{:.2},{d:.6e}",
                    r.seed,
                    l.level_pa,
                    k as f64 * w,
                    (k + 1) as f64 * w
                )?;
            }
        }
        for p in &r.curve {
            writeln!(
                curves,
                "{m},{},{:.6e},{:.6e},{:.6e}",
                r.seed, p.strain, p.stress_top_pa, p.stress_bottom_pa
            )?;
        }
    }
    record.write("levels.csv", levels)?;
    record.write("pdf.csv", pdf)?;
    record.write("curves.csv", curves)
}

fn write_figures(
    record: &mut scenarios::RunRecord,
    runs: &[RunOutput],
    comparison: &[stats::LevelComparison],
    seeds: usize,
) -> Result<()> {
    let last = comparison.last().context("no level recorded")?;
    record.write("pdf.svg", figures::pdf(last, seeds))?;
    record.write("stress_strain.svg", figures::stress_strain(runs))?;
    record.write(
        "coordination.svg",
        figures::against_load(
            comparison,
            "coordination",
            "Coordination number Z (rattlers excluded) against load",
            "Z",
        ),
    )?;
    record.write(
        "strong_fraction.svg",
        figures::against_load(
            comparison,
            "strong_fraction",
            "Fraction of contacts in the strong network (f > 1) against load",
            "fraction of contacts with f > 1",
        ),
    )?;
    record.write(
        "force_cv.svg",
        figures::against_load(
            comparison,
            "force_cv",
            "Heterogeneity of the normal forces, std(F_n)/⟨F_n⟩, against load",
            "std(F_n)/⟨F_n⟩",
        ),
    )
}
