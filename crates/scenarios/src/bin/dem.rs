//! `cargo run --release -p scenarios --bin dem -- SCENE.toml [--out DIR] [--steps N]
//! [--threads T] [--restart CHECKPOINT]`: runs a user's scene file (docs/scenes.md) and writes
//! `thermo.csv`, VTK snapshots with `.pvd` series, checkpoints, `final.data`,
//! `final_orientations.txt` and `summary.json` into DIR.
//!
//! SIGINT and SIGTERM are caught (the `ctrlc` crate with its `termination` feature: one small
//! portable handler for both) and only set a flag; the run checks it between chunks of steps,
//! writes a checkpoint of the current state and exits non-zero. A second signal exits at once
//! (every file is written whole, by rename, so none is left half-written).

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::Parser;
use scenarios::scene::run::{self, Options};

const ABOUT: &str = "Runs a DEM scene of elastically anisotropic spheres described in a TOML file";

const LONG_ABOUT: &str = "\
Runs a DEM scene of elastically anisotropic, frictionless spheres described in a TOML file
(SI units: m, s, kg, N). The full reference, with an annotated example, is docs/scenes.md.

A scene file has these tables (relative paths are relative to the scene file):
  [particles]    data = \"pack.data\" (LAMMPS atom_style sphere), or generate = \"lattice\" |
                 \"random\" with region = { lo, hi }, spacing and [[particles.type]] type,
                 count, diameter (m, or { min, max }), density; and seed, sort, velocity,
                 velocity_jitter (m/s, added to every particle's velocity)
  [box]          lo, hi (m; with generated particles), periodic = [x, y, z]
  [[material]]   type (LAMMPS atom type), name (built-in or material TOML), orientations =
                 \"random\" | \"identity\" | [w, x, y, z] | \"file\" (id w x y z lines), seed
  [contact]      gamma_n (N s/m), skin (m), max_overlap_fraction, modulus_refresh_angle (rad),
                 friction (μ), gamma_t (N s/m), tangential = \"anisotropic\" | \"mindlin\"
  [[wall]]       point, normal (into the domain), material = \"rigid\" | name, orientation,
                 velocity (m/s) or oscillate = { amplitude (m), frequency (Hz) }
  [run]          dt (s) | \"auto\", dt_safety, steps, gravity (m/s²), threads
  [output]       every (thermo + VTK interval, steps), checkpoint_every (steps), vtk

Outputs in --out: thermo.csv, particles.pvd + particles_*.vtu, contacts.pvd + contacts_*.vtu
(open the .pvd files in ParaView), checkpoint-<step>.bin, final.data, final_orientations.txt,
final_wall_forces.csv, summary.json. --restart checkpoint-<step>.bin continues a run to the
same final state.
SIGINT/SIGTERM write a checkpoint and exit non-zero.";

#[derive(Parser)]
#[command(about = ABOUT, long_about = LONG_ABOUT)]
struct Args {
    /// The scene file (TOML; docs/scenes.md).
    scene: PathBuf,
    /// Output directory.
    #[arg(long, default_value = "out/scene")]
    out: PathBuf,
    /// The step to run to (default: the scene's [run] steps); with --restart, the run continues
    /// from the checkpoint's step up to this one.
    #[arg(long)]
    steps: Option<u64>,
    /// Threads (default: the scene's [run] threads, else all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Continue from a checkpoint written by a run of the same scene.
    #[arg(long)]
    restart: Option<PathBuf>,
}

static STOP: AtomicBool = AtomicBool::new(false);

fn main() -> std::process::ExitCode {
    let a = Args::parse();
    let handler = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::SeqCst) {
            eprintln!("second signal: exiting without a checkpoint");
            std::process::exit(130);
        }
        eprintln!("signal received: stopping after the current chunk of steps");
    });
    scenarios::exit_with(
        handler
            .map_err(anyhow::Error::from)
            .and_then(|()| {
                run::run(
                    &a.scene,
                    &Options {
                        out: a.out.clone(),
                        steps: a.steps,
                        threads: a.threads,
                        restart: a.restart.clone(),
                    },
                    &STOP,
                )
            })
            .map(|f| {
                eprintln!(
                    "{} particles at step {}: results in {}",
                    f.particles,
                    f.final_step,
                    a.out.display()
                );
            }),
    )
}
