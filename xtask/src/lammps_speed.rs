//! `cargo xtask lammps-speed`: the cost per step of `pair_style aniso/hertz` against LAMMPS's
//! own frictionless `pair_style granular` Hertz, on the benchmark scene and on the same machine,
//! alternated: each repetition runs, for each rank count, aniso/hertz then granular (then,
//! with `--sphere`, granular on `atom_style sphere`), because a shared machine's speed drifts
//! by tens of percent between minutes. The ratio of a repetition compares its two neighbouring
//! runs; the table gives medians over the repetitions and the spread of the ratios.
//!
//! Both runs are `crates/contact-ffi/lammps/bench/in.speed` on the same data file
//! (`atom_style bpm/sphere`, written by [`crate::scenes::prepare_as`]), with the same neighbour
//! settings, integrator (`fix nve/bpm/sphere`), floor, gravity and steps; only the pair style
//! and the wall fix differ. The plugin comes from [`crate::lammps_plugin::build`]. A JSON summary
//! with every sample is written atomically to `--out`.

use std::path::PathBuf;
use std::process::Command;

use anyhow::{bail, Context, Result};
use serde_json::json;

use crate::compare::loop_time;
use crate::lammps_plugin;
use crate::scenes::{self, AtomStyle, Scene};
use crate::stats::median;

#[derive(clap::Args)]
pub struct Args {
    /// Spheres: 10000, 100000 (the pack tiled 5 × 2) or 1000000 (10 × 10).
    #[arg(long, default_value_t = 100_000)]
    size: usize,
    /// settled (the packing at rest) or shaken (the packing with every velocity component
    /// drawn from ±0.3 m/s, so contacts open, close and turn every step).
    #[arg(long, value_enum, default_value = "settled")]
    scene: Scene,
    /// Repetitions (each runs every configuration once).
    #[arg(long, default_value_t = 5)]
    reps: usize,
    /// Timed steps of every run (after --warmup steps).
    #[arg(long, default_value_t = 500)]
    steps: u64,
    /// Untimed steps before them (the first run of a LAMMPS input, with its set-up).
    #[arg(long, default_value_t = 100)]
    warmup: u64,
    /// MPI rank counts, comma-separated (1 runs `lmp` without `mpirun`).
    #[arg(long, default_value = "1,2", value_delimiter = ',')]
    ranks: Vec<usize>,
    /// The material of aniso/hertz (a built-in name or a table path), in random orientations.
    #[arg(long, default_value = "zirconia")]
    material: String,
    /// Also run granular Hertz on `atom_style sphere` with `fix nve/sphere` (the benchmark's own
    /// `in.bench` set-up), which shows what `bpm/sphere` itself costs.
    #[arg(long)]
    sphere: bool,
    /// The benchmark's inputs (pack10k.data.gz).
    #[arg(long, default_value = "../shared/bench")]
    bench_dir: PathBuf,
    /// The JSON summary (default `<target>/lammps/speed-<scene><k>k.json`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Time this plugin file instead of building one from the sources (the venv must exist).
    #[arg(long)]
    plugin: Option<PathBuf>,
    /// Python for the plugin's virtual environment (as `cargo xtask lammps-plugin`).
    #[arg(long, default_value = "python3")]
    python: String,
}

/// One LAMMPS configuration of `in.speed` (its `pair` variable).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Pair {
    Aniso,
    Granular,
    Sphere,
}

impl Pair {
    fn var(self) -> &'static str {
        match self {
            Pair::Aniso => "aniso",
            Pair::Granular => "granular",
            Pair::Sphere => "sphere",
        }
    }

    fn label(self) -> &'static str {
        match self {
            Pair::Aniso => "aniso/hertz (bpm/sphere)",
            Pair::Granular => "granular Hertz (bpm/sphere)",
            Pair::Sphere => "granular Hertz (sphere)",
        }
    }
}

/// What one run measured, from its log.
#[derive(Clone, Debug, PartialEq)]
struct Sample {
    /// Seconds per timed step (the loop time over the steps).
    step: f64,
    /// Seconds per step in the pair style (the "Pair" row of the timing breakdown, rank average).
    pair: f64,
    /// Seconds per step in communication (the "Comm" row, rank average).
    comm: f64,
    /// The largest per-rank memory LAMMPS reports (MB).
    memory_mb: f64,
    /// Contact pairs at the end (`compute contact/atom`, summed, halved).
    contacts: f64,
}

/// The rank average of a row ("Pair", "Comm", ...) of the last "MPI task timing breakdown".
fn breakdown(log: &str, row: &str) -> Result<f64> {
    let start = log
        .rfind("MPI task timing breakdown")
        .context("no \"MPI task timing breakdown\" in the LAMMPS log")?;
    let line = log[start..]
        .lines()
        .find(|l| l.split('|').next().map(str::trim) == Some(row))
        .with_context(|| format!("no {row:?} row in the timing breakdown"))?;
    // Section |  min time  |  avg time  |  max time  |%varavg| %total
    line.split('|')
        .nth(2)
        .and_then(|s| s.trim().parse().ok())
        .with_context(|| format!("unexpected timing row {line:?}"))
}

fn parse_sample(log: &str, atoms: usize, steps: u64) -> Result<Sample> {
    let t = loop_time(log)?;
    if t.steps != steps || t.atoms != atoms as u64 {
        bail!(
            "the last run was {} steps with {} atoms, expected {steps} with {atoms}",
            t.steps,
            t.atoms
        );
    }
    let memory_mb = log
        .lines()
        .filter_map(|l| l.strip_prefix("Per MPI rank memory allocation (min/avg/max) = "))
        .filter_map(|rest| {
            rest.split('|')
                .nth(2)?
                .split_whitespace()
                .next()?
                .parse()
                .ok()
        })
        .fold(0.0, f64::max);
    // The last thermo line: step atoms ke npairs.
    let contacts = log
        .lines()
        .rev()
        .map(|l| l.split_whitespace().collect::<Vec<_>>())
        .find(|w| w.len() == 4 && w[0].parse::<u64>().is_ok() && w[1] == atoms.to_string())
        .and_then(|w| w[3].parse().ok())
        .context("no thermo line (step atoms ke npairs) in the LAMMPS log")?;
    let per = |s: f64| s / steps as f64;
    Ok(Sample {
        step: per(t.seconds),
        pair: per(breakdown(log, "Pair")?),
        comm: per(breakdown(log, "Comm")?),
        memory_mb,
        contacts,
    })
}

/// The last `n` lines of `text`.
fn tail(text: &str, n: usize) -> String {
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}

struct Setup {
    plugin: lammps_plugin::Plugin,
    input: PathBuf,
    bpm: PathBuf,
    sphere: Option<PathBuf>,
    logs: PathBuf,
}

fn run_one(a: &Args, s: &Setup, pair: Pair, ranks: usize, rep: usize) -> Result<Sample> {
    let log = s
        .logs
        .join(format!("{}-{ranks}-{}.log", pair.var(), rep + 1));
    let mut cmd = if ranks == 1 {
        Command::new(&s.plugin.lmp)
    } else {
        let mut c = Command::new(&s.plugin.mpirun);
        c.arg("-np").arg(ranks.to_string()).arg(&s.plugin.lmp);
        c
    };
    cmd.current_dir(&s.logs)
        .args(["-nocite", "-screen", "none", "-log"])
        .arg(&log)
        .arg("-in")
        .arg(&s.input)
        .args(["-var", "pair", pair.var(), "-var", "plugin"])
        .arg(&s.plugin.plugin)
        .args(["-var", "data"])
        .arg(&s.bpm)
        .args(["-var", "material", &a.material])
        .args(["-var", "warmup", &a.warmup.to_string()])
        .args(["-var", "nsteps", &a.steps.to_string()]);
    if let Some(sphere) = &s.sphere {
        cmd.args(["-var", "data_sphere"]).arg(sphere);
    }
    let out = cmd
        .output()
        .with_context(|| format!("cannot start {:?}", cmd.get_program()))?;
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    if !out.status.success() {
        bail!(
            "LAMMPS ({} on {ranks} rank(s)) failed with {}; the tail of {}:\n{}\n{}{}",
            pair.var(),
            out.status,
            log.display(),
            tail(&text, 25),
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    parse_sample(&text, a.size, a.steps).with_context(|| {
        format!(
            "reading {} ({} on {ranks} rank(s)); its tail:\n{}",
            log.display(),
            pair.var(),
            tail(&text, 25)
        )
    })
}

fn spread(v: &[f64]) -> (f64, f64) {
    (
        v.iter().copied().fold(f64::INFINITY, f64::min),
        v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    )
}

/// The model name of the first CPU in /proc/cpuinfo and the number of CPUs.
fn cpu() -> (String, usize) {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let model = info
        .lines()
        .find_map(|l| l.strip_prefix("model name")?.split(':').nth(1))
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|| "unknown".into());
    let n = std::thread::available_parallelism().map_or(0, |n| n.get());
    (model, n)
}

pub fn run(a: Args) -> Result<std::process::ExitCode> {
    if a.reps == 0 || a.steps == 0 || a.ranks.is_empty() || a.ranks.contains(&0) {
        bail!("--reps, --steps and every --ranks must be positive");
    }
    if a.scene == Scene::Pour {
        bail!("--scene pour is not a benchmark of this task: use settled or shaken");
    }
    let plugin = match &a.plugin {
        Some(p) => lammps_plugin::existing(p)?,
        None => lammps_plugin::build(&a.python, false).context("building the LAMMPS plugin")?,
    };
    let root = lammps_plugin::workspace_root()?;
    let input = root.join("crates/contact-ffi/lammps/bench/in.speed");
    let target = plugin
        .dir
        .parent()
        .context("the plugin directory has no parent")?
        .to_path_buf();
    let scenes_dir = target.join("bench-scenes");
    let bpm = scenes::prepare_as(
        a.scene,
        a.size,
        &a.bench_dir,
        &scenes_dir,
        AtomStyle::BpmSphere,
    )?;
    let sphere = if a.sphere {
        Some(scenes::prepare_as(
            a.scene,
            a.size,
            &a.bench_dir,
            &scenes_dir,
            AtomStyle::Sphere,
        )?)
    } else {
        None
    };
    let logs = plugin
        .dir
        .join(format!("speed-logs/{:?}{}k", a.scene, a.size / 1000).to_lowercase());
    std::fs::create_dir_all(&logs).with_context(|| format!("creating {}", logs.display()))?;
    let out_path = a.out.clone().unwrap_or_else(|| {
        plugin
            .dir
            .join(format!("speed-{:?}{}k.json", a.scene, a.size / 1000).to_lowercase())
    });
    let setup = Setup {
        plugin,
        input,
        bpm,
        sphere,
        logs,
    };

    let mut pairs = vec![Pair::Aniso, Pair::Granular];
    if a.sphere {
        pairs.push(Pair::Sphere);
    }
    // samples[r][p][rep]
    let mut samples: Vec<Vec<Vec<Sample>>> = vec![vec![vec![]; pairs.len()]; a.ranks.len()];
    for rep in 0..a.reps {
        for (r, &ranks) in a.ranks.iter().enumerate() {
            for (p, &pair) in pairs.iter().enumerate() {
                let s = run_one(&a, &setup, pair, ranks, rep)
                    .with_context(|| format!("repetition {}", rep + 1))?;
                eprintln!(
                    "lammps-speed: rep {} {ranks} rank(s) {}: {:.3} ms/step (pair {:.3} ms)",
                    rep + 1,
                    pair.var(),
                    s.step * 1e3,
                    s.pair * 1e3
                );
                samples[r][p].push(s);
            }
        }
    }

    let (cpu_model, cpus) = cpu();
    println!(
        "{} scene, {} spheres, {} steps per run, {} alternated repetitions; {cpu_model}, {cpus} \
         CPUs; medians (ms per step):\n",
        format!("{:?}", a.scene).to_lowercase(),
        a.size,
        a.steps,
        a.reps
    );
    println!("| ranks | run | step | pair | comm | memory/rank (MB) | contacts |");
    println!("|---|---|---|---|---|---|---|");
    let mut rows = vec![];
    let mut ratio_rows = vec![];
    for (r, &ranks) in a.ranks.iter().enumerate() {
        for (p, &pair) in pairs.iter().enumerate() {
            let s = &samples[r][p];
            let m = |f: fn(&Sample) -> f64| median(&s.iter().map(f).collect::<Vec<_>>());
            println!(
                "| {ranks} | {} | {:.3} | {:.3} | {:.3} | {:.0} | {:.0} |",
                pair.label(),
                m(|x| x.step) * 1e3,
                m(|x| x.pair) * 1e3,
                m(|x| x.comm) * 1e3,
                m(|x| x.memory_mb),
                m(|x| x.contacts)
            );
            rows.push(json!({
                "ranks": ranks,
                "run": pair.var(),
                "label": pair.label(),
                "seconds_per_step": s.iter().map(|x| x.step).collect::<Vec<_>>(),
                "pair_seconds_per_step": s.iter().map(|x| x.pair).collect::<Vec<_>>(),
                "comm_seconds_per_step": s.iter().map(|x| x.comm).collect::<Vec<_>>(),
                "memory_mb_per_rank": s.iter().map(|x| x.memory_mb).collect::<Vec<_>>(),
                "contacts": s.iter().map(|x| x.contacts).collect::<Vec<_>>(),
            }));
        }
    }
    println!(
        "\naniso/hertz over granular Hertz (both bpm/sphere), per repetition, then median \
         [min, max]:\n"
    );
    println!("| ranks | per step | pair only |");
    println!("|---|---|---|");
    for (r, &ranks) in a.ranks.iter().enumerate() {
        let (an, gr) = (&samples[r][0], &samples[r][1]);
        let ratio = |f: fn(&Sample) -> f64| -> Vec<f64> {
            an.iter().zip(gr).map(|(x, y)| f(x) / f(y)).collect()
        };
        let (step, pair) = (ratio(|x| x.step), ratio(|x| x.pair));
        let cell = |v: &[f64]| {
            let (lo, hi) = spread(v);
            format!("{:.3} [{lo:.3}, {hi:.3}]", median(v))
        };
        println!("| {ranks} | {} | {} |", cell(&step), cell(&pair));
        ratio_rows.push(json!({
            "ranks": ranks,
            "step_ratio": step,
            "step_ratio_median": median(&step),
            "pair_ratio": pair,
            "pair_ratio_median": median(&pair),
        }));
    }
    if let (Some(first), true) = (a.ranks.first(), a.ranks.len() > 1) {
        println!("\nSpeed-up over {first} rank(s) (median step times):\n");
        for (r, &ranks) in a.ranks.iter().enumerate().skip(1) {
            let cells: Vec<String> = pairs
                .iter()
                .enumerate()
                .map(|(p, pair)| {
                    let med = |k: usize| {
                        median(&samples[k][p].iter().map(|x| x.step).collect::<Vec<_>>())
                    };
                    format!("{} {:.2}×", pair.var(), med(0) / med(r))
                })
                .collect();
            println!("- {ranks} ranks: {}", cells.join(", "));
        }
    }
    let summary = json!({
        "task": "lammps-speed",
        "scene": format!("{:?}", a.scene).to_lowercase(),
        "spheres": a.size,
        "steps": a.steps,
        "warmup": a.warmup,
        "repetitions": a.reps,
        "material": a.material,
        "lammps_version": setup.plugin.version,
        "input": setup.input,
        "plugin": setup.plugin.plugin,
        "data": setup.bpm,
        "cpu": cpu_model,
        "cpus": cpus,
        "runs": rows,
        "ratios": ratio_rows,
    });
    let text = serde_json::to_string_pretty(&summary)? + "\n";
    scenarios::write_atomic(&out_path, text.as_bytes())?;
    println!("\nSummary: {}", out_path.display());
    Ok(std::process::ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    const LOG: &str = "\
Per MPI rank memory allocation (min/avg/max) = 20.5 | 20.75 | 21 Mbytes
   Step        Atoms        KinEng        v_npairs
       100       10000   0.00098029685  24383
Loop time of 1.2 on 2 procs for 100 steps with 10000 atoms
Per MPI rank memory allocation (min/avg/max) = 20.5 | 20.75 | 21.5 Mbytes
   Step        Atoms        KinEng        v_npairs
       100       10000   0.00098029685  24383
       600       10000   0.00098029685  24380
Loop time of 6.0 on 2 procs for 500 steps with 10000 atoms

MPI task timing breakdown:
Section |  min time  |  avg time  |  max time  |%varavg| %total
---------------------------------------------------------------
Pair    | 4.9        | 5.0        | 5.1        |   0.0 | 82.96
Bond    | 0.00051295 | 0.00051295 | 0.00051295 |   0.0 |  0.00
Comm    | 0.19       | 0.2        | 0.21       |   0.0 |  1.61
";

    #[test]
    fn reads_step_pair_comm_memory_and_contacts() {
        let s = parse_sample(LOG, 10000, 500).unwrap();
        assert_eq!(s.step, 6.0 / 500.0);
        assert_eq!(s.pair, 5.0 / 500.0);
        assert_eq!(s.comm, 0.2 / 500.0);
        assert_eq!(s.memory_mb, 21.5);
        assert_eq!(s.contacts, 24380.0);
        let e = parse_sample(LOG, 10000, 1000).unwrap_err().to_string();
        assert!(e.contains("expected 1000"), "{e}");
        assert!(parse_sample("nothing", 10000, 500).is_err());
    }
}
