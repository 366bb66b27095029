//! `cargo xtask compare-lammps`: the DEM benchmark side by side with LAMMPS on the same machine,
//! interleaved — each repetition runs LAMMPS on one rank, on two ranks, then `bench-dem` for each
//! thread count and law — because a shared machine's speed drifts by tens of percent between
//! minutes. Prints a Markdown table (million particle-steps per second) and, with `--json`, every
//! sample.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};
use serde_json::json;

use crate::stats::median;

#[derive(clap::Args)]
pub struct Args {
    /// LAMMPS data file of the scene (`atom_style sphere`, gunzipped), e.g. pack10k.data; or
    /// give --scene.
    #[arg(long, required_unless_present = "scene", conflicts_with = "scene")]
    data: Option<PathBuf>,
    /// A benchmark scene made from the benchmark's inputs (--bench-dir) into
    /// target/bench-scenes: settled (the packing), shaken (the packing with velocities of
    /// ±0.3 m/s per component) or pour (the loose state thrown down at 1 m/s).
    #[arg(long, value_enum)]
    scene: Option<crate::scenes::Scene>,
    /// Spheres in the --scene: 10000, 100000 (5 × 2 tiles) or 1000000 (10 × 10).
    #[arg(long, default_value_t = 10_000)]
    size: usize,
    /// The benchmark's inputs (pack10k.data.gz, gen_loose.py).
    #[arg(long, default_value = "../shared/bench")]
    bench_dir: PathBuf,
    /// The LAMMPS input of the same model: by default the benchmark's frictionless Hertz
    /// `pair_style granular`, Hertz floor, gravity, Δt = 1 µs (../shared/bench/in.bench,
    /// outside the repository), or with --friction its frictional variant
    /// (crates/contact-ffi/lammps/bench/in.bench-friction: `tangential mindlin`, history).
    #[arg(long)]
    input: Option<PathBuf>,
    /// Coulomb friction μ in both engines: LAMMPS's `tangential mindlin NULL 1.0 μ` (history,
    /// γ_t = γ_n) against `bench-dem --friction μ` (the same model for the isotropic law; for
    /// the anisotropic one each of --tangential).
    #[arg(long)]
    friction: Option<f64>,
    /// With --friction, the tangential stiffnesses of the anisotropic runs, comma-separated:
    /// anisotropic (the crystal's tensor) and/or mindlin (Voigt–Reuss–Hill scalar).
    #[arg(long, default_value = "anisotropic,mindlin", value_delimiter = ',')]
    tangential: Vec<String>,
    /// Timed steps of every run (after 200 warm-up steps in both engines).
    #[arg(long, default_value_t = 2000)]
    steps: u64,
    /// Repetitions (each one runs every configuration once).
    #[arg(long, default_value_t = 3)]
    reps: usize,
    /// LAMMPS executable.
    #[arg(long, default_value = "lmp")]
    lmp: String,
    /// MPI launcher for the two-rank run ("" to skip it).
    #[arg(long, default_value = "mpirun")]
    mpirun: String,
    /// Thread counts of our runs, comma-separated.
    #[arg(long, default_value = "1,2", value_delimiter = ',')]
    threads: Vec<usize>,
    /// Laws of our runs, comma-separated (isotropic, anisotropic).
    #[arg(long, default_value = "isotropic,anisotropic", value_delimiter = ',')]
    laws: Vec<String>,
    /// Also run the anisotropic law with this modulus reuse angle (rad; the first-order modulus
    /// reuse, `Params::modulus_refresh_angle`, whose default the main runs use; 0 looks the
    /// moduli up at every step).
    #[arg(long)]
    refresh_angle: Option<f64>,
    /// Print every sample as JSON after the table.
    #[arg(long)]
    json: bool,
}

/// The last "Loop time of T on P procs for S steps with N atoms" line of a LAMMPS log.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopTime {
    pub seconds: f64,
    pub procs: u64,
    pub steps: u64,
    pub atoms: u64,
}

/// The last "Loop time" line of a LAMMPS log.
pub fn loop_time(log: &str) -> Result<LoopTime> {
    let line = log
        .lines()
        .rev()
        .find(|l| l.starts_with("Loop time of"))
        .context("no \"Loop time\" line in the LAMMPS log")?;
    let w: Vec<&str> = line.split_whitespace().collect();
    // Loop time of T on P procs for S steps with N atoms
    let field = |i: usize| -> Result<&str> {
        w.get(i)
            .copied()
            .with_context(|| format!("unexpected LAMMPS line {line:?}"))
    };
    let int = |i: usize| -> Result<u64> {
        field(i)?
            .parse()
            .with_context(|| format!("unexpected LAMMPS line {line:?}"))
    };
    Ok(LoopTime {
        seconds: field(3)?
            .parse()
            .with_context(|| format!("unexpected LAMMPS line {line:?}"))?,
        procs: int(5)?,
        steps: int(8)?,
        atoms: int(11)?,
    })
}

/// Million particle-steps per second of a LAMMPS log (its last "Loop time" line).
fn lammps_rate(log: &str) -> Result<f64> {
    let t = loop_time(log)?;
    Ok(t.atoms as f64 * t.steps as f64 / t.seconds / 1e6)
}

/// One configuration: LAMMPS on some ranks, or ours on (threads, law, refresh angle, tangential
/// stiffness with --friction).
enum Run {
    Lammps(usize),
    Ours(usize, String, f64, String),
}

/// The LAMMPS input: --input, or the benchmark's, frictionless or frictional.
fn lammps_input(a: &Args) -> PathBuf {
    match (&a.input, a.friction) {
        (Some(p), _) => p.clone(),
        (None, None) => PathBuf::from("../shared/bench/in.bench"),
        (None, Some(_)) => PathBuf::from("crates/contact-ffi/lammps/bench/in.bench-friction"),
    }
}

fn run_lammps(a: &Args, data: &Path, ranks: usize) -> Result<f64> {
    let log =
        std::env::temp_dir().join(format!("compare-lammps-{}-{ranks}.log", std::process::id()));
    let mut cmd = if ranks == 1 {
        Command::new(&a.lmp)
    } else {
        let mut c = Command::new(&a.mpirun);
        c.args(["--allow-run-as-root", "-np", &ranks.to_string(), &a.lmp]);
        c
    };
    if let Some(mu) = a.friction {
        cmd.args(["-var", "mu", &mu.to_string()]);
    }
    let status = cmd
        .arg("-in")
        .arg(lammps_input(a))
        .args(["-var", "data"])
        .arg(data)
        .args(["-var", "nsteps", &a.steps.to_string(), "-log"])
        .arg(&log)
        .args(["-screen", "none"])
        .status()
        .with_context(|| format!("running {} (is LAMMPS installed?)", a.lmp))?;
    if !status.success() {
        bail!(
            "LAMMPS on {ranks} rank(s) failed ({status}); see {}",
            log.display()
        );
    }
    lammps_rate(&std::fs::read_to_string(&log)?)
}

fn run_ours(
    a: &Args,
    data: &Path,
    (threads, law, refresh, tangential): (usize, &str, f64, &str),
) -> Result<f64> {
    let exe = std::env::current_exe()?;
    let mut cmd = Command::new(exe);
    cmd.arg("bench-dem");
    if let Some(mu) = a.friction {
        cmd.args(["--friction", &mu.to_string()]);
        if law == "anisotropic" {
            cmd.args(["--tangential", tangential]);
        }
    }
    let out = cmd
        .arg("--data")
        .arg(data)
        .args([
            "--steps",
            &a.steps.to_string(),
            "--threads",
            &threads.to_string(),
        ])
        .args([
            "--law",
            law,
            "--refresh-angle",
            &refresh.to_string(),
            "--json",
        ])
        .output()?;
    if !out.status.success() {
        bail!("bench-dem failed: {}", String::from_utf8_lossy(&out.stderr));
    }
    let v: serde_json::Value = serde_json::from_slice(&out.stdout)?;
    v["particle_steps_per_s"]
        .as_f64()
        .map(|r| r / 1e6)
        .context("bench-dem printed no particle_steps_per_s")
}

pub fn run(mut a: Args) -> Result<std::process::ExitCode> {
    if let Some(scene) = a.scene {
        let dir = PathBuf::from("target/bench-scenes");
        a.data = Some(crate::scenes::prepare(scene, a.size, &a.bench_dir, &dir)?);
    }
    let data = a.data.clone().context("give --data or --scene")?;
    if a.tangential
        .iter()
        .any(|t| t != "anisotropic" && t != "mindlin")
    {
        bail!(
            "--tangential takes anisotropic and/or mindlin, not {:?}",
            a.tangential
        );
    }
    for f in [&data, &lammps_input(&a)] {
        if !f.is_file() {
            bail!("{} is not a file", f.display());
        }
    }
    if a.reps == 0 || a.steps == 0 {
        bail!("--reps and --steps must be positive");
    }
    // The runs, in the order every repetition makes them.
    let plural = |t: usize| if t == 1 { "" } else { "s" };
    let mut configs: Vec<(String, Run)> = vec![("LAMMPS, 1 rank".into(), Run::Lammps(1))];
    if !a.mpirun.is_empty() {
        configs.push(("LAMMPS, 2 ranks".into(), Run::Lammps(2)));
    }
    // With friction, the anisotropic law once per tangential stiffness.
    let tangentials = |law: &str| -> Vec<String> {
        match (a.friction, law) {
            (Some(_), "anisotropic") => a.tangential.clone(),
            _ => vec![String::new()],
        }
    };
    for law in &a.laws {
        for tangential in tangentials(law) {
            for &t in &a.threads {
                let what = if tangential.is_empty() {
                    law.clone()
                } else {
                    format!("{law} ({tangential} tangential)")
                };
                configs.push((
                    format!("ours {what}, {t} thread{}", plural(t)),
                    Run::Ours(
                        t,
                        law.clone(),
                        dem_core::DEFAULT_REFRESH_ANGLE,
                        tangential.clone(),
                    ),
                ));
            }
        }
    }
    if let Some(angle) = a.refresh_angle {
        for &t in &a.threads {
            configs.push((
                format!(
                    "ours anisotropic, refresh {angle:e} rad, {t} thread{}",
                    plural(t)
                ),
                Run::Ours(t, "anisotropic".into(), angle, a.tangential[0].clone()),
            ));
        }
    }
    let mut samples = vec![vec![]; configs.len()];
    for rep in 0..a.reps {
        for (k, (label, run)) in configs.iter().enumerate() {
            let r = match run {
                Run::Lammps(ranks) => run_lammps(&a, &data, *ranks),
                Run::Ours(t, law, angle, tg) => run_ours(&a, &data, (*t, law, *angle, tg)),
            }
            .with_context(|| format!("repetition {}: {label}", rep + 1))?;
            eprintln!("rep {} {label}: {r:.2}", rep + 1);
            samples[k].push(r);
        }
    }
    println!(
        "Million particle-steps per second, {} steps, {}{} ({} interleaved repetitions):\n",
        a.steps,
        a.friction
            .map_or(String::new(), |mu| format!("friction μ = {mu}, ")),
        data.display(),
        a.reps
    );
    let head: Vec<String> = (1..=a.reps).map(|r| format!("rep {r}")).collect();
    println!("| | {} |", head.join(" | "));
    println!("|---|{}", "---|".repeat(a.reps));
    for ((label, _), s) in configs.iter().zip(&samples) {
        let cells: Vec<String> = s.iter().map(|r| format!("{r:.2}")).collect();
        println!("| {label} | {} |", cells.join(" | "));
    }
    // Each of our runs against LAMMPS's best (of one and two ranks) in the same repetition, the
    // machine's drift being mostly common to the runs of one repetition.
    let lammps_best: Vec<f64> = (0..a.reps)
        .map(|rep| {
            (configs.iter().zip(&samples))
                .filter(|((_, run), _)| matches!(run, Run::Lammps(_)))
                .map(|(_, s)| s[rep])
                .fold(0.0, f64::max)
        })
        .collect();
    let ratios: Vec<(String, Vec<f64>)> = (configs.iter().zip(&samples))
        .filter(|((_, run), _)| matches!(run, Run::Ours(..)))
        .map(|((label, _), s)| {
            (
                label.clone(),
                (0..a.reps).map(|r| s[r] / lammps_best[r]).collect(),
            )
        })
        .collect();
    println!("\nOver LAMMPS's best in the same repetition:\n");
    println!("| | {} | median |", head.join(" | "));
    println!("|---|{}---|", "---|".repeat(a.reps));
    for (label, r) in &ratios {
        let cells: Vec<String> = r.iter().map(|x| format!("{x:.2}")).collect();
        println!("| {label} | {} | {:.2} |", cells.join(" | "), median(r));
    }
    if a.json {
        let rows: Vec<_> = configs
            .iter()
            .zip(&samples)
            .map(|((label, _), s)| json!({"run": label, "million_particle_steps_per_s": s}))
            .collect();
        let over: Vec<_> = (ratios.iter())
            .map(|(label, r)| json!({"run": label, "over_lammps_best": r}))
            .collect();
        println!(
            "{}",
            json!({"steps": a.steps, "data": data, "runs": rows, "ratios": over})
        );
    }
    Ok(std::process::ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_lammps_loop_time() {
        let log = "Loop time of 1.0 on 1 procs for 200 steps with 10000 atoms\n\
                   ...\nLoop time of 2.5 on 2 procs for 2000 steps with 10000 atoms\n";
        assert!((lammps_rate(log).unwrap() - 8.0).abs() < 1e-12);
        assert!(lammps_rate("no timing here").is_err());
        assert!(lammps_rate("Loop time of x on 1 procs for 2 steps with 3 atoms").is_err());
    }
}
