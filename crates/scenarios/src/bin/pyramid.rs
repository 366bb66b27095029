//! `cargo run --release -p scenarios --bin pyramid [-- --out DIR --arrangements a,b,c,d]`:
//! settles the zirconia pyramid of §6.2 for each arrangement of Fig 11 and writes, into DIR
//! (default `out/pyramid`): `summary.json`, `base_<k>.csv` and `fig11_<k>.svg` (floor reactions
//! F_z/mg), `fig10b_<k>.csv`/`.svg` (Σ_j |F_ij|/mg of every particle over time), and
//! `final_<k>.vtk` (the settled state for ParaView). Every file is written whole (a temporary
//! renamed into place), and `summary.json` carries the run's parameters and `"complete": false`
//! until the last arrangement is done ([`scenarios::RunRecord`]).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Parser;
use scenarios::pyramid::{self, Arrangement, PyramidConfig};

#[derive(Parser)]
#[command(about = "The zirconia pyramid of Mowlavi & Kamrin (2021), §6.2")]
struct Args {
    /// Output directory.
    #[arg(long, default_value = "out/pyramid")]
    out: PathBuf,
    /// Arrangements to run (Fig 11), comma-separated.
    #[arg(long, default_value = "a,b,c,d")]
    arrangements: String,
    /// Settling criterion: largest net force over weight.
    #[arg(long, default_value_t = 1e-7)]
    force_tolerance: f64,
    /// Normal damping γ_n (N s/m).
    #[arg(long, default_value_t = 200.0)]
    gamma_n: f64,
    /// Time step (s).
    #[arg(long, default_value_t = 1e-6)]
    dt: f64,
}

fn main() -> std::process::ExitCode {
    let a = Args::parse();
    // Run inside the pool: parallel loops called from a worker thread run small jobs inline instead
    // of waking the pool for every one of the engine's parallel passes.
    scenarios::exit_with(
        rayon::ThreadPoolBuilder::new()
            .build()
            .map_err(anyhow::Error::from)
            .and_then(|pool| pool.install(|| run(a))),
    )
}

fn run(a: Args) -> Result<()> {
    let cfg = PyramidConfig {
        force_tolerance: a.force_tolerance,
        gamma_n: a.gamma_n,
        dt: a.dt,
        ..PyramidConfig::default()
    };
    cfg.check()?;
    let arrangements: Vec<Arrangement> = a
        .arrangements
        .split(',')
        .map(|s| {
            Arrangement::parse(s.trim())
                .with_context(|| format!("unknown arrangement {s:?} (a, b, c or d)"))
        })
        .collect::<Result<_>>()?;
    if arrangements.is_empty() {
        bail!("no arrangement given");
    }
    let mut record = scenarios::RunRecord::begin(
        &a.out,
        serde_json::json!({
            "arrangements": arrangements.iter().map(|r| r.key()).collect::<Vec<_>>(),
            "force_tolerance": cfg.force_tolerance,
            "gamma_n_n_s_per_m": cfg.gamma_n,
            "dt_s": cfg.dt,
            "base": cfg.base,
            "diameter_m": cfg.diameter,
            "density_kg_m3": cfg.density,
            "max_steps": cfg.max_steps,
            "record_every": cfg.record_every,
        }),
    )?;
    let zr = aniso_elastic::Material::builtin("zirconia").expect("built-in");
    let table = scenarios::truncated_table(&zr)?;
    let pole = scenarios::orientation::band_pole(&table);
    eprintln!(
        "zirconia stiff band: pole {pole:.4} (crystal frame), mean Ẽ* on the band {:.1} GPa",
        scenarios::orientation::circle_mean(&table, pole) / 1e9
    );
    let mut summary = serde_json::Map::new();
    summary.insert(
        "band_pole_crystal".into(),
        serde_json::json!(pole.to_array()),
    );
    let mut unsettled = vec![];
    for arr in arrangements {
        let bar = indicatif::ProgressBar::new(cfg.max_steps);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "arrangement {msg}: step {pos} (settling…) {elapsed}",
            )
            .expect("template"),
        );
        bar.set_message(arr.key());
        let start = std::time::Instant::now();
        let (r, world) = pyramid::run(&cfg, table.clone(), arr, pole, &|s| bar.set_position(s))?;
        bar.finish_and_clear();
        let k = arr.key();
        let mut vtk = Vec::new();
        dem_core::observe::vtk_snapshot(&mut vtk, &world)?;
        record.write(&format!("final_{k}.vtk"), vtk)?;
        eprintln!(
            "({k}) settled: {} after {} steps ({:.1} ms simulated, {:.1} s wall); floor {:.6} N vs weight {:.6} N",
            r.settled,
            r.steps,
            r.settle_time_s * 1e3,
            start.elapsed().as_secs_f64(),
            r.floor_reaction_sum_n,
            r.weight_n
        );
        let n = cfg.base;
        let mut grid = vec![vec![0.0; n]; n];
        let mut csv = String::from("ix,iy,fz_over_mg\n");
        for b in &r.base {
            grid[b.iy][b.ix] = b.fz_over_mg;
            csv.push_str(&format!("{},{},{:.9}\n", b.ix, b.iy, b.fz_over_mg));
        }
        record.write(&format!("base_{k}.csv"), csv)?;
        let (lo, hi) = r
            .base
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), b| {
                (l.min(b.fz_over_mg), h.max(b.fz_over_mg))
            });
        record.write(
            &format!("fig11_{k}.svg"),
            svg_plot::heat_map(
                &format!("Fig 11({k}): floor reactions F_z/mg"),
                &grid,
                lo,
                hi,
            ),
        )?;
        let times: Vec<f64> = r.force_history.iter().map(|(t, _)| *t).collect();
        let np = r.force_history.first().map_or(0, |(_, v)| v.len());
        let series: Vec<Vec<f64>> = (0..np)
            .map(|i| r.force_history.iter().map(|(_, v)| v[i]).collect())
            .collect();
        record.write(
            &format!("fig10b_{k}.svg"),
            svg_plot::Plot {
                title: format!("Fig 10b({k}): Σ|F_ij|/mg of each particle"),
                x_label: "time (s)".into(),
                y_label: "Σ|F_ij|/mg".into(),
                series: series
                    .iter()
                    .map(|y| svg_plot::Series::new("", &times, y, svg_plot::Mark::Faint))
                    .collect(),
                y_from_zero: true,
                ..Default::default()
            }
            .render(),
        )?;
        let mut f = String::from("time_s");
        for i in 0..np {
            write!(f, ",p{i}")?;
        }
        f.push('\n');
        for (t, v) in &r.force_history {
            write!(f, "{t:.9e}")?;
            for x in v {
                write!(f, ",{x:.6}")?;
            }
            f.push('\n');
        }
        record.write(&format!("fig10b_{k}.csv"), f)?;
        if !r.settled {
            unsettled.push(k);
        }
        summary.insert(k.into(), serde_json::to_value(&r)?);
        record.progress(summary.clone())?;
    }
    record.finish(summary)?;
    eprintln!("results in {}", a.out.display());
    if !unsettled.is_empty() {
        bail!(
            "arrangement(s) {} did not settle to a largest net force of {:e} weights within {} \
             steps; their files hold the last state, not a settled pile",
            unsettled.join(", "),
            cfg.force_tolerance,
            cfg.max_steps
        );
    }
    Ok(())
}
