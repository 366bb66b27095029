//! Running a scene: the step loop in chunks (between which it writes the scheduled outputs and
//! checkpoints, shows progress and checks for a stop request), restarts from a checkpoint, and
//! the ends of a run: complete, interrupted by a signal (a checkpoint of the current state), or
//! stopped by a failed step (the engine's diagnostic, naming the atom id, and a checkpoint of
//! the last good state). Every file is written whole, and `summary.json` says `"complete": false`
//! from the start until the last file is in place ([`crate::RunRecord`]).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use dem_core::{Checkpoint, DemError};
use serde_json::json;

use super::build::{self, BuiltScene};
use super::format::Scene;
use super::{output, vtu};
use crate::RunRecord;

/// What the command line adds to the scene.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Output directory.
    pub out: PathBuf,
    /// The step to run to (default: `[run] steps`).
    pub steps: Option<u64>,
    /// Threads (default: `[run] threads`, else all cores).
    pub threads: Option<usize>,
    /// A checkpoint to continue from.
    pub restart: Option<PathBuf>,
}

/// How a run ended without an error.
#[derive(Clone, Debug, PartialEq)]
pub struct Finished {
    pub particles: usize,
    pub final_step: u64,
}

/// Seconds of stepping a chunk aims at, so that a stop request is answered promptly.
const CHUNK_SECONDS: f64 = 0.2;

/// Runs the scene file `scene_path` with `opts`; `stop` set (by a signal handler) ends the run
/// after the current chunk with a checkpoint and an error.
pub fn run(scene_path: &Path, opts: &Options, stop: &AtomicBool) -> Result<Finished> {
    run_observed(scene_path, opts, stop, None)
}

/// An observer of a run: called with the scene every `every` steps (at the steps that are
/// multiples of it); `Ok(true)` ends the run there as if its last step had been reached (the
/// final outputs are written and the summary is complete), an error ends it with that error.
pub type Observer<'a> = (u64, &'a mut (dyn FnMut(&BuiltScene) -> Result<bool> + Send));

/// [`run`] with an optional [`Observer`] (the Python package's callbacks).
pub fn run_observed(
    scene_path: &Path,
    opts: &Options,
    stop: &AtomicBool,
    observer: Option<Observer<'_>>,
) -> Result<Finished> {
    if observer.as_ref().is_some_and(|(every, _)| *every == 0) {
        bail!("an observer needs an interval of at least 1 step");
    }
    // The output directory is checked (and created) only once the scene and any restart have
    // been checked, when the run's record begins ([`RunRecord::begin`]): a refused scene leaves
    // no directory behind.
    let scene = build::load(scene_path)?;
    let threads = opts.threads.or(scene.run.threads).unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("starting the thread pool")?;
    // Inside the pool: parallel loops called from a worker run small jobs inline.
    pool.install(|| run_in_pool(scene_path, &scene, opts, stop, observer))
}

fn run_in_pool(
    scene_path: &Path,
    scene: &Scene,
    opts: &Options,
    stop: &AtomicBool,
    mut observer: Option<Observer<'_>>,
) -> Result<Finished> {
    let dir = scene_path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mut s =
        build::build(scene, dir).with_context(|| format!("scene file {}", scene_path.display()))?;
    let mut end = opts.steps.unwrap_or(scene.run.steps);
    if let Some(path) = &opts.restart {
        let bytes = std::fs::read(path)
            .with_context(|| format!("--restart {}: cannot read it", path.display()))?;
        let c = Checkpoint::from_bytes(&bytes)
            .with_context(|| format!("--restart {}", path.display()))?;
        same_particles(&s, &c).with_context(|| {
            format!(
                "--restart {}: the checkpoint was not written by a run of this scene",
                path.display()
            )
        })?;
        s.world
            .restore(c)
            .with_context(|| format!("--restart {}: does not fit this scene", path.display()))?;
        if s.world.step() > end {
            bail!(
                "--restart {}: the checkpoint is at step {}, beyond the run's last step {end} \
                 (give --steps above it)",
                path.display(),
                s.world.step()
            );
        }
    }
    let parameters = json!({
        "scene_file": scene_path.display().to_string(),
        "scene": scene,
        "last_step": end,
        "restart": opts.restart.as_ref().map(|p| p.display().to_string()),
    });
    let mut out = Outputs::open(&opts.out, parameters, scene, &s)?;
    let start_step = s.world.step();
    let every = scene.output.every;
    let ck_every = scene.output.checkpoint_every;
    let scheduled = |step: u64, k: u64| k > 0 && step.is_multiple_of(k);
    if start_step == 0 || scheduled(start_step, every) {
        out.snapshot(&s)?;
    }
    let mut progress = Progress::new(start_step, end);
    let started = Instant::now();
    let mut stepping = 0.0;
    let mut cap: u64 = 1;
    let results = |s: &BuiltScene, stepping: f64, wall: f64| {
        let steps = s.world.step() - start_step;
        let n = s.world.particles().len();
        let v = json!({
            "particles": n,
            "start_step": start_step,
            "final_step": s.world.step(),
            "steps": steps,
            "final_time_s": s.world.time(),
            "dt_s": s.dt,
            "dt_stable_estimate_s": s.dt_estimate,
            "threads": rayon::current_num_threads(),
            "wall_s": wall,
            "stepping_wall_s": stepping,
            "particle_steps_per_s": if stepping > 0.0 { n as f64 * steps as f64 / stepping } else { 0.0 },
            "final_kinetic_energy_j": s.world.kinetic_energy(),
            "final_elastic_energy_j": s.world.elastic_energy(),
            "contact_pairs": s.world.contact_pairs(),
            "list_builds": s.world.list_builds(),
        });
        match v {
            serde_json::Value::Object(m) => m,
            _ => unreachable!("a JSON object"),
        }
    };
    while s.world.step() < end {
        let step = s.world.step();
        if stop.load(Ordering::SeqCst) {
            progress.finish();
            let path = out.checkpoint(&s.world.checkpoint())?;
            out.record
                .progress(results(&s, stepping, started.elapsed().as_secs_f64()))?;
            bail!(
                "interrupted by a signal at step {step}: the state is in {}; continue with \
                 --restart {}",
                path.display(),
                path.display()
            );
        }
        let next_of = |k: u64| step.checked_div(k).map_or(u64::MAX, |q| (q + 1) * k);
        let observe_every = observer.as_ref().map_or(0, |(k, _)| *k);
        let next = end
            .min(next_of(every))
            .min(next_of(observe_every))
            .min(next_of(ck_every))
            .min(step + cap);
        let good = s.world.checkpoint();
        let t0 = Instant::now();
        if let Err(e) = s.world.run(next - step) {
            progress.finish();
            let path = out.checkpoint(&good)?;
            out.record
                .progress(results(&s, stepping, started.elapsed().as_secs_f64()))?;
            let what = match e {
                DemError::Diverged {
                    step,
                    particle,
                    what,
                } => format!(
                    "run stopped at step {step}: atom id {} ({}): {what}",
                    s.ids[particle], s.source
                ),
                e => e.to_string(),
            };
            bail!(
                "{what}; the last good state (step {}) is in {} (try a smaller [run] dt or more \
                 damping)",
                good.step,
                path.display()
            );
        }
        let dt = t0.elapsed().as_secs_f64();
        stepping += dt;
        let done = next - step;
        cap = ((done as f64 * CHUNK_SECONDS / dt.max(1e-9)) as u64).clamp(1, 1_000_000);
        let step = s.world.step();
        if let Some((k, observe)) = observer.as_mut() {
            if scheduled(step, *k) && observe(&s)? {
                end = step;
            }
        }
        if scheduled(step, every) || step == end {
            out.snapshot(&s)?;
        }
        if scheduled(step, ck_every) || step == end {
            out.checkpoint(&s.world.checkpoint())?;
        }
        progress.update(step, stepping);
    }
    progress.finish();
    if start_step == end {
        out.checkpoint(&s.world.checkpoint())?;
    }
    let mut data = Vec::new();
    output::data_file(&mut data, &s)?;
    out.record.write("final.data", &data)?;
    let mut q = Vec::new();
    output::orientation_file(&mut q, &s)?;
    out.record.write("final_orientations.txt", &q)?;
    if !s.world.walls().is_empty() {
        let mut f = Vec::new();
        output::wall_forces_file(&mut f, &s)?;
        out.record.write("final_wall_forces.csv", &f)?;
    }
    let wall = started.elapsed().as_secs_f64();
    out.record.finish(results(&s, stepping, wall))?;
    Ok(Finished {
        particles: s.world.particles().len(),
        final_step: s.world.step(),
    })
}

/// Errors unless the checkpoint holds the scene's particles (count, radii, masses and materials,
/// bit for bit, in the scene's order): a checkpoint of another scene would otherwise be taken
/// whenever its particle count matched.
fn same_particles(s: &BuiltScene, c: &Checkpoint) -> Result<()> {
    let (p, q) = (s.world.particles(), &c.particles);
    if p.len() != q.len() {
        bail!("it has {} particles, the scene {}", q.len(), p.len());
    }
    for i in 0..p.len() {
        if p.radius[i] != q.radius[i] || p.mass[i] != q.mass[i] || p.material[i] != q.material[i] {
            bail!(
                "its particle {i} (atom id {} in the scene) has radius {} m, mass {} kg, \
                 material {}; the scene's has {} m, {} kg, material {}",
                s.ids[i],
                q.radius[i],
                q.mass[i],
                q.material[i],
                p.radius[i],
                p.mass[i],
                p.material[i]
            );
        }
    }
    Ok(())
}

/// The output directory's series: `thermo.csv` and the two `.pvd` collections, kept whole in
/// memory and rewritten (atomically) at each snapshot.
struct Outputs {
    record: RunRecord,
    thermo: String,
    vtk: bool,
    particles: Vec<(f64, String)>,
    contacts: Vec<(f64, String)>,
    last_snapshot: Option<u64>,
}

impl Outputs {
    /// The series of `dir`, carried on from a previous run up to (not including) the world's
    /// current step, when the world was restored; a fresh series otherwise.
    /// `summary.json` says the run has begun, with its `parameters`.
    fn open(
        dir: &Path,
        parameters: serde_json::Value,
        scene: &Scene,
        s: &BuiltScene,
    ) -> Result<Self> {
        let header = output::thermo_header(s.world.walls());
        let step = s.world.step();
        let time = s.world.time();
        let mut thermo = header.clone();
        let (mut particles, mut contacts) = (vec![], vec![]);
        if step > 0 {
            if let Ok(old) = std::fs::read_to_string(dir.join("thermo.csv")) {
                if old.starts_with(&header) {
                    for line in old[header.len()..].lines() {
                        if row_step_before(line, step) {
                            thermo.push_str(line);
                            thermo.push('\n');
                        }
                    }
                }
            }
            let keep = |name: &str| -> Vec<(f64, String)> {
                std::fs::read_to_string(dir.join(name))
                    .map(|t| vtu::read_collection(&t))
                    .unwrap_or_default()
                    .into_iter()
                    .filter(|(t, _)| *t < time)
                    .collect()
            };
            particles = keep("particles.pvd");
            contacts = keep("contacts.pvd");
        }
        Ok(Self {
            record: RunRecord::begin(dir, parameters)?,
            thermo,
            vtk: scene.output.vtk,
            particles,
            contacts,
            last_snapshot: None,
        })
    }

    /// A thermo row and (if asked for) the VTK files of the current state, once per step.
    fn snapshot(&mut self, s: &BuiltScene) -> Result<()> {
        let w = &s.world;
        if self.last_snapshot == Some(w.step()) {
            return Ok(());
        }
        self.last_snapshot = Some(w.step());
        self.thermo.push_str(&output::thermo_row(w));
        self.record.write("thermo.csv", self.thermo.as_bytes())?;
        if self.vtk {
            let p = format!("particles_{:010}.vtu", w.step());
            let mut b = Vec::new();
            vtu::particles(&mut b, w, &s.ids, &s.types)?;
            self.record.write(&p, &b)?;
            let c = format!("contacts_{:010}.vtu", w.step());
            let mut b = Vec::new();
            vtu::contacts(&mut b, w, &s.sim_box, &s.ids)?;
            self.record.write(&c, &b)?;
            self.particles.push((w.time(), p));
            self.contacts.push((w.time(), c));
            for (name, entries) in [
                ("particles.pvd", &self.particles),
                ("contacts.pvd", &self.contacts),
            ] {
                let mut b = Vec::new();
                vtu::collection(&mut b, entries)?;
                self.record.write(name, &b)?;
            }
        }
        Ok(())
    }

    /// Writes `checkpoint-<step>.bin` and returns its path.
    fn checkpoint(&mut self, c: &Checkpoint) -> Result<PathBuf> {
        let name = format!("checkpoint-{}.bin", c.step);
        self.record.write(&name, c.to_bytes())?;
        Ok(self.record.dir().join(name))
    }
}

fn row_step_before(line: &str, step: u64) -> bool {
    output::row_step(line).is_some_and(|k| k < step)
}

/// A progress bar with steps per second and ETA on a terminal; a plain line every few seconds
/// on stderr otherwise.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    start: u64,
    end: u64,
    last_line: Instant,
}

impl Progress {
    fn new(start: u64, end: u64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = indicatif::ProgressBar::new(end);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} step {pos}/{len} {msg} ETA {eta} ({elapsed})",
                )
                .expect("template"),
            );
            b.set_position(start);
            b.reset_eta();
            b
        });
        Self {
            bar,
            start,
            end,
            last_line: Instant::now(),
        }
    }

    fn update(&mut self, step: u64, stepping: f64) {
        let rate = (step - self.start) as f64 / stepping.max(1e-9);
        if let Some(b) = &self.bar {
            b.set_message(format!("{rate:.0} steps/s"));
            b.set_position(step);
            return;
        }
        if self.last_line.elapsed().as_secs_f64() < 5.0 && step < self.end {
            return;
        }
        self.last_line = Instant::now();
        let eta = (self.end - step) as f64 / rate.max(1e-9);
        eprintln!(
            "step {step}/{} ({:.0}%), {rate:.0} steps/s, ETA {eta:.0} s",
            self.end,
            100.0 * step as f64 / self.end.max(1) as f64
        );
    }

    fn finish(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}
