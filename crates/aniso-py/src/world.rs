//! `aniso_dem.World`: dem-core's engine ([`dem_core::World`]) built from numpy arrays (positions,
//! radii, densities, orientations, velocities, material types), with plane walls and optional
//! friction (the scene files' `[contact] friction`, `gamma_t`, `tangential`), stepped with
//! the GIL released (optionally calling back into Python every N steps, to record or to stop),
//! and read back as numpy arrays; a world built from a scene file of the scene runner
//! ([`scenarios::scene::build`]), and [`run_scene`], the runner itself with its output files.
//! Quaternions are (w, x, y, z), mapping crystal axes to global ones. SI units.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use dem_core::{
    DemError, MaterialModel, Params, Particles, SimBox, Sphere, Wall, WallMotion,
    DEFAULT_REFRESH_ANGLE,
};
use glam::{DQuat, DVec3};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyAny;

use crate::convert::{array1, array2, rows, ArrayArg};
use crate::material::Material;
use crate::table::Table;
use crate::{detached, value_error, SimulationError};

/// A DEM world of spheres, frictionless or with tangential friction.
#[pyclass(module = "aniso_dem")]
pub struct World {
    inner: dem_core::World,
    /// The materials and box the world was built with, to build it again with another wall
    /// (`None` for a scene's world, whose walls are the scene file's).
    setup: Option<(Vec<MaterialModel>, SimBox)>,
    /// The atom id of each particle (a scene's ids; 1, 2, … otherwise).
    ids: Vec<u64>,
}

fn sim_error(e: DemError) -> PyErr {
    SimulationError::new_err(e.to_string())
}

fn config_error(e: DemError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The material models of a `materials` list: a `Material` (its isotropic closed form or its
/// truncated-law table, as the scene runner makes them), a `Table`, or a number (an isotropic
/// per-body modulus Ẽ* = E/(1 − ν²), Pa); beside each, its `Material` if it was one (friction's
/// tangential law needs the whole stiffness).
#[allow(clippy::type_complexity)]
fn models(
    materials: &Bound<'_, PyAny>,
) -> PyResult<(Vec<MaterialModel>, Vec<Option<aniso_elastic::Material>>)> {
    let mut out = vec![];
    let mut elastic = vec![];
    for (k, item) in materials.try_iter()?.enumerate() {
        let item = item?;
        let model = if let Ok(m) = item.cast::<Material>() {
            let m = &m.get().inner;
            out.push(
                scenarios::material_model(m)
                    .map_err(|e| PyValueError::new_err(format!("materials[{k}]: {e:#}")))?,
            );
            elastic.push(Some(m.clone()));
            continue;
        } else if let Ok(t) = item.cast::<Table>() {
            MaterialModel::Table(t.get().inner.clone())
        } else if let Ok(e_star) = item.extract::<f64>() {
            if !(e_star.is_finite() && e_star > 0.0) {
                return Err(PyValueError::new_err(format!(
                    "materials[{k}]: the modulus {e_star} Pa is not finite and positive"
                )));
            }
            MaterialModel::Isotropic { e_star }
        } else {
            return Err(PyTypeError::new_err(format!(
                "materials[{k}]: expected a Material, a Table or a modulus in Pa, got {}",
                item.get_type().name()?
            )));
        };
        out.push(model);
        elastic.push(None);
    }
    Ok((out, elastic))
}

/// dem-core's friction from the World's keywords, as a scene file's `[contact] friction`,
/// `gamma_t`, `rolling` and `tangential` give it ([`scenarios::scene::build::friction_of`]): `None`
/// without `friction` (then `gamma_t` must be 0 and `tangential` absent). Each material must be
/// a `Material`: Mindlin's compliance (2 − ν)/G and the stick-compliance table (docs/tangential.md,
/// eq T5) need its stiffness, not only Ẽ*. Errors name the keyword and its value.
fn friction(
    mu: Option<f64>,
    gamma_t: f64,
    rolling: Option<f64>,
    tangential: Option<&str>,
    elastic: &[Option<aniso_elastic::Material>],
) -> PyResult<Option<dem_core::Friction>> {
    use scenarios::scene::build::friction_of;
    use scenarios::scene::format::TangentialSpec;
    if mu.is_none() {
        if let Some(t) = tangential {
            return Err(PyValueError::new_err(format!(
                "tangential = {t:?} is given without friction = μ"
            )));
        }
        return friction_of((None, gamma_t, rolling), TangentialSpec::default(), &[], "")
            .map_err(value_error);
    }
    let spec: TangentialSpec = match tangential {
        None => TangentialSpec::default(),
        Some(t) => t
            .parse()
            .map_err(|e| PyValueError::new_err(format!("tangential = {t:?}: {e}")))?,
    };
    // The numbers first, so that a bad μ or γ_t is named whatever the materials are.
    friction_of((mu, gamma_t, rolling), spec, &[], "").map_err(value_error)?;
    let materials = elastic
        .iter()
        .enumerate()
        .map(|(k, m)| {
            m.clone().ok_or_else(|| {
                PyValueError::new_err(format!(
                    "materials[{k}]: friction needs a Material (its stiffness gives the \
                     tangential law); a Table or a modulus in Pa gives only Ẽ*"
                ))
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    friction_of((mu, gamma_t, rolling), spec, &materials, "").map_err(value_error)
}

/// An (N,) array argument as a vector, checked to have `n` entries.
fn column<'py, T: numpy::Element + Copy>(
    a: &numpy::PyReadonlyArray1<'py, T>,
    name: &str,
    n: usize,
) -> PyResult<Vec<T>> {
    let v = a.as_array().to_vec();
    if v.len() != n {
        return Err(PyValueError::new_err(format!(
            "{name}: {} entries for {n} particles",
            v.len()
        )));
    }
    Ok(v)
}

fn vec3(v: [f64; 3]) -> DVec3 {
    DVec3::from_array(v)
}

#[pymethods]
impl World {
    /// A world of `len(positions)` spheres: centres (N, 3) m, radii (N,) m, densities (N,)
    /// kg/m³, and `materials[types[i]]` as the material of sphere i. Checks everything
    /// (overlaps, the box, the time step against its stability estimate) and computes the forces.
    #[new]
    #[pyo3(signature = (
        positions, radii, densities, materials, *, box_lo, box_hi, quaternions = None,
        velocities = None, types = None, fixed = None, periodic = (false, false, false),
        dt = 1e-6, gravity = [0.0, 0.0, -9.81], gamma_n = 0.0, skin = 1e-4,
        max_overlap_fraction = 0.2, modulus_refresh_angle = DEFAULT_REFRESH_ANGLE,
        rotations = false, allow_unstable_dt = false, friction = None, gamma_t = 0.0,
        tangential = None, rolling = None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new<'py>(
        py: Python<'py>,
        positions: ArrayArg<'py>,
        radii: numpy::PyArrayLike1<'py, f64, numpy::AllowTypeChange>,
        densities: numpy::PyArrayLike1<'py, f64, numpy::AllowTypeChange>,
        materials: &Bound<'py, PyAny>,
        box_lo: [f64; 3],
        box_hi: [f64; 3],
        quaternions: Option<ArrayArg<'py>>,
        velocities: Option<ArrayArg<'py>>,
        types: Option<numpy::PyArrayLike1<'py, i64, numpy::AllowTypeChange>>,
        fixed: Option<numpy::PyArrayLike1<'py, bool, numpy::AllowTypeChange>>,
        periodic: (bool, bool, bool),
        dt: f64,
        gravity: [f64; 3],
        gamma_n: f64,
        skin: f64,
        max_overlap_fraction: f64,
        modulus_refresh_angle: f64,
        rotations: bool,
        allow_unstable_dt: bool,
        friction: Option<f64>,
        gamma_t: f64,
        tangential: Option<String>,
        rolling: Option<f64>,
    ) -> PyResult<Self> {
        let x = rows::<3>(&positions, "positions")?;
        let n = x.len();
        let r = column(&radii, "radii", n)?;
        let rho = column(&densities, "densities", n)?;
        let q = match &quaternions {
            Some(q) => Some(rows::<4>(q, "quaternions")?),
            None => None,
        };
        let v = match &velocities {
            Some(v) => Some(rows::<3>(v, "velocities")?),
            None => None,
        };
        let types = match &types {
            Some(t) => column(t, "types", n)?,
            None => vec![0; n],
        };
        let fixed = match &fixed {
            Some(f) => column(f, "fixed", n)?,
            None => vec![false; n],
        };
        for (name, len) in [
            ("quaternions", q.as_ref().map(|q| q.len())),
            ("velocities", v.as_ref().map(|v| v.len())),
        ] {
            if let Some(len) = len.filter(|&l| l != n) {
                return Err(PyValueError::new_err(format!(
                    "{name}: {len} rows for {n} particles"
                )));
            }
        }
        let (models, elastic) = models(materials)?;
        let mut p = Particles::default();
        for i in 0..n {
            let t = types[i];
            if t < 0 || t as usize >= models.len() {
                return Err(PyValueError::new_err(format!(
                    "types[{i}] = {t}: there are {} materials (types 0 to {})",
                    models.len(),
                    models.len() as i64 - 1
                )));
            }
            if !(r[i].is_finite() && r[i] > 0.0 && rho[i].is_finite() && rho[i] > 0.0) {
                return Err(PyValueError::new_err(format!(
                    "particle {i}: radius {} m and density {} kg/m³ must be finite and positive",
                    r[i], rho[i]
                )));
            }
            let mut s = Sphere::new(vec3(x[i]), 2.0 * r[i], rho[i]);
            s.material = t as u16;
            s.fixed = fixed[i];
            if let Some(v) = &v {
                s.velocity = vec3(v[i]);
            }
            if let Some(q) = &q {
                let [w, a, b, c] = q[i];
                let qi = DQuat::from_xyzw(a, b, c, w);
                if !(qi.is_finite() && qi.length() > 0.0) {
                    return Err(PyValueError::new_err(format!(
                        "quaternions[{i}] = {:?} is not finite and non-zero",
                        q[i]
                    )));
                }
                s.orientation = qi;
            }
            p.push(s);
        }
        let bx = SimBox {
            lo: vec3(box_lo),
            hi: vec3(box_hi),
            periodic: [periodic.0, periodic.1, periodic.2],
        };
        let tangential = tangential.as_deref();
        let friction = detached(py, || {
            self::friction(friction, gamma_t, rolling, tangential, &elastic)
        })?;
        let params = Params {
            dt,
            gravity: vec3(gravity),
            gamma_n,
            skin,
            rotations,
            allow_unstable_dt,
            max_overlap_fraction,
            modulus_refresh_angle,
            modulus_reuse_fallback: true,
            friction,
        };
        let m = models.clone();
        let inner = detached(py, || {
            dem_core::World::new(p, m, vec![], bx, params).map_err(config_error)
        })?;
        Ok(Self {
            inner,
            setup: Some((models, bx)),
            ids: (1..=n as u64).collect(),
        })
    }

    /// The world of a scene file of the scene runner (docs/scenes.md), built as the runner builds
    /// it (particles sorted spatially: `ids` maps them to the file's atom ids). Its walls are the
    /// scene's. The scene's `[run]` and `[output]` are not used: step it with `step` or `run`.
    #[staticmethod]
    fn from_scene(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let built = detached(py, || {
            let scene = scenarios::scene::build::load(&path).map_err(value_error)?;
            let dir = path
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .unwrap_or(Path::new("."));
            scenarios::scene::build::build(&scene, dir)
                .map_err(|e| value_error(e.context(format!("scene file {}", path.display()))))
        })?;
        Ok(Self {
            inner: built.world,
            setup: None,
            ids: built.ids,
        })
    }

    /// Adds a plane wall through `point` with unit `normal` into the domain: rigid
    /// (`material=None`) or of `materials[material]` with `orientation` (w, x, y, z); fixed, or
    /// moving at `velocity` (m/s), or oscillating by `amplitude` (m) at `frequency` (Hz). The
    /// world is built again with it (the state, time and step carry over).
    #[pyo3(signature = (point, normal, material = None, orientation = (1.0, 0.0, 0.0, 0.0), velocity = None, amplitude = None, frequency = None))]
    #[allow(clippy::too_many_arguments)]
    fn add_wall(
        &mut self,
        py: Python<'_>,
        point: [f64; 3],
        normal: [f64; 3],
        material: Option<u16>,
        orientation: (f64, f64, f64, f64),
        velocity: Option<[f64; 3]>,
        amplitude: Option<[f64; 3]>,
        frequency: Option<f64>,
    ) -> PyResult<()> {
        let Some((models, bx)) = &self.setup else {
            return Err(PyValueError::new_err(
                "a scene's walls are those of its scene file: add the wall there",
            ));
        };
        let (w, a, b, c) = orientation;
        let motion = match (velocity, amplitude, frequency) {
            (None, None, None) => WallMotion::Fixed,
            (Some(v), None, None) => WallMotion::Velocity(vec3(v)),
            (None, Some(a), Some(f)) => WallMotion::Oscillate {
                amplitude: vec3(a),
                frequency_hz: f,
            },
            _ => {
                return Err(PyValueError::new_err(
                    "give a velocity, or an amplitude and a frequency, or neither",
                ))
            }
        };
        let wall = Wall {
            point: vec3(point),
            normal: vec3(normal),
            material: material.map(|m| (m, DQuat::from_xyzw(a, b, c, w))),
            motion,
        };
        let mut walls = self.inner.walls().to_vec();
        walls.push(wall);
        let state = self.inner.checkpoint();
        let (models, bx, params) = (models.clone(), *bx, self.inner.params().clone());
        self.inner = detached(py, || {
            let mut world =
                dem_core::World::new(state.particles.clone(), models, walls, bx, params)
                    .map_err(config_error)?;
            world.restore(state).map_err(config_error)?;
            Ok(world)
        })?;
        Ok(())
    }

    /// Takes `n` steps.
    #[pyo3(signature = (n = 1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        let w = &mut self.inner;
        detached(py, || w.run(n).map_err(sim_error))
    }

    /// Takes `steps` steps, calling `callback(world)` after every `every` of them (and checking
    /// for Ctrl-C); a callback that returns True stops the run. Returns the steps taken.
    #[pyo3(signature = (steps, callback = None, every = 1000))]
    fn run(
        slf: &Bound<'_, Self>,
        steps: u64,
        callback: Option<Bound<'_, PyAny>>,
        every: u64,
    ) -> PyResult<u64> {
        if every == 0 {
            return Err(PyValueError::new_err("every: must be at least 1 step"));
        }
        let py = slf.py();
        let mut done = 0;
        while done < steps {
            let k = every.min(steps - done);
            {
                let mut this = slf.borrow_mut();
                let w = &mut this.inner;
                detached(py, || w.run(k).map_err(sim_error))?;
            }
            done += k;
            py.check_signals()?;
            if let Some(cb) = &callback {
                if cb.call1((slf,))?.is_truthy()? {
                    break;
                }
            }
        }
        Ok(done)
    }

    /// Sets the orientations (N, 4) (w, x, y, z; normalised here).
    fn set_orientations(&mut self, quaternions: ArrayArg<'_>) -> PyResult<()> {
        let q = rows::<4>(&quaternions, "quaternions")?;
        let n = self.inner.particles().len();
        if q.len() != n {
            return Err(PyValueError::new_err(format!(
                "quaternions: {} rows for {n} particles",
                q.len()
            )));
        }
        for (i, &[w, a, b, c]) in q.iter().enumerate() {
            self.inner
                .set_orientation(i, DQuat::from_xyzw(a, b, c, w))
                .map_err(config_error)?;
        }
        Ok(())
    }

    /// Centres (N, 3), m.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let p = &self.inner.particles().position;
        array2::<3>(py, p.iter().map(|v| v.to_array()).collect())
    }

    /// Velocities (N, 3), m/s.
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let v = &self.inner.particles().velocity;
        array2::<3>(py, v.iter().map(|v| v.to_array()).collect())
    }

    /// Angular velocities (N, 3), rad/s.
    #[getter]
    fn angular_velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let v = &self.inner.particles().angular_velocity;
        array2::<3>(py, v.iter().map(|v| v.to_array()).collect())
    }

    /// Orientations (N, 4), (w, x, y, z).
    #[getter]
    fn orientations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let q = &self.inner.particles().orientation;
        array2::<4>(py, q.iter().map(|q| [q.w, q.x, q.y, q.z]).collect())
    }

    /// Net force on each sphere at the last force computation (N, 3), N, gravity included.
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let f = self.inner.force();
        array2::<3>(py, f.iter().map(|v| v.to_array()).collect())
    }

    /// Torque on each sphere at the last force computation (N, 3), N m: friction's (zero
    /// without friction).
    #[getter]
    fn torques<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let t = self.inner.torque();
        let rows = if t.is_empty() {
            vec![[0.0; 3]; self.inner.particles().len()]
        } else {
            t.iter().map(|v| v.to_array()).collect()
        };
        array2::<3>(py, rows)
    }

    /// Force each wall received at the last force computation (W, 3), N.
    #[getter]
    fn wall_forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let f = self.inner.wall_force();
        array2::<3>(py, f.iter().map(|v| v.to_array()).collect())
    }

    /// Σ|F| over each sphere's contacts at the last force computation (N,), N.
    #[getter]
    fn contact_force_sums<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.inner.contact_force_sum().to_vec())
    }

    /// Radii (N,), m.
    #[getter]
    fn radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.inner.particles().radius.clone())
    }

    /// Masses (N,), kg.
    #[getter]
    fn masses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.inner.particles().mass.clone())
    }

    /// Material index of each sphere (N,).
    #[getter]
    fn types(&self) -> Vec<u16> {
        self.inner.particles().material.clone()
    }

    /// Atom id of each sphere: a scene's ids, or 1, 2, … in the order given.
    #[getter]
    fn ids(&self) -> Vec<u64> {
        self.ids.clone()
    }

    /// Simulated time, s.
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// Steps taken.
    #[getter]
    fn steps_taken(&self) -> u64 {
        self.inner.step()
    }

    /// The time step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.params().dt
    }

    /// Pairs in contact at the last force computation (walls excluded).
    #[getter]
    fn contact_pairs(&self) -> usize {
        self.inner.contact_pairs()
    }

    /// Kinetic energy (translation and rotation), J.
    fn kinetic_energy(&self) -> f64 {
        self.inner.kinetic_energy()
    }

    /// Elastic energy stored in the contacts, J.
    fn elastic_energy(&self) -> f64 {
        self.inner.elastic_energy()
    }

    /// Gravitational potential energy, J.
    fn potential_energy(&self) -> f64 {
        self.inner.potential_energy()
    }

    /// Total momentum (3,), kg m/s.
    fn momentum(&self) -> (f64, f64, f64) {
        self.inner.momentum().into()
    }

    /// The engine's stability estimate of the time step, s.
    fn stable_time_step(&self) -> f64 {
        self.inner.stable_time_step()
    }

    fn __len__(&self) -> usize {
        self.inner.particles().len()
    }

    fn __repr__(&self) -> String {
        format!(
            "World({} spheres, {} walls, step {}, t = {:e} s)",
            self.inner.particles().len(),
            self.inner.walls().len(),
            self.inner.step(),
            self.inner.time()
        )
    }
}

/// Runs a scene file as the `dem` binary does (`cargo run -p scenarios --bin dem -- SCENE
/// --out OUT`), writing its outputs into `out`, and returns its `summary.json` as a dict.
/// `steps` is the step to run to, `threads` the thread count, `restart` a checkpoint to continue
/// from. `callback(state)` is called at every step that is a multiple of `every`, with a dict of
/// the state (step, time, energies, contact pairs, positions, velocities, orientations, ids); if
/// it returns True the run ends there, with its final outputs. Ctrl-C stops the run with a
/// checkpoint (as a signal stops the binary) and raises KeyboardInterrupt.
#[pyfunction]
#[pyo3(signature = (path, out, steps = None, threads = None, restart = None, callback = None, every = 1000))]
#[allow(clippy::too_many_arguments)]
pub fn run_scene<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: PathBuf,
    steps: Option<u64>,
    threads: Option<usize>,
    restart: Option<PathBuf>,
    callback: Option<Bound<'py, PyAny>>,
    every: u64,
) -> PyResult<Bound<'py, PyAny>> {
    if every == 0 {
        return Err(PyValueError::new_err("every: must be at least 1 step"));
    }
    let callback = callback.map(Bound::unbind);
    // The callback's exception, raised once the run has ended.
    let raised: std::sync::Mutex<Option<PyErr>> = std::sync::Mutex::new(None);
    let opts = scenarios::scene::run::Options {
        out: out.clone(),
        steps,
        threads,
        restart,
    };
    let stop = AtomicBool::new(false);
    let (tx, rx) = mpsc::channel();
    let result = std::thread::scope(|scope| -> PyResult<_> {
        let (stop, opts, path, callback, raised) = (&stop, &opts, &path, &callback, &raised);
        scope.spawn(move || {
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                let mut observe = |s: &scenarios::scene::build::BuiltScene| {
                    Python::attach(|py| {
                        let cb = callback.as_ref().expect("observed only with a callback");
                        let stop = cb
                            .bind(py)
                            .call1((scene_state(py, s)?,))
                            .and_then(|r| r.is_truthy());
                        stop.map_err(|e| {
                            *raised.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
                            anyhow::anyhow!("the callback raised an exception")
                        })
                    })
                };
                let observer = callback.as_ref().map(|_| {
                    (
                        every,
                        &mut observe as &mut (dyn FnMut(&_) -> anyhow::Result<bool> + Send),
                    )
                });
                scenarios::scene::run::run_observed(path, opts, stop, observer)
            }));
            let _ = tx.send(r);
        });
        let mut interrupted = None;
        let mut rx = rx;
        loop {
            // The receiver is moved in and out: it is not `Sync`.
            let (received, back) =
                py.detach(move || (rx.recv_timeout(Duration::from_millis(100)), rx));
            rx = back;
            match received {
                Ok(r) => return Ok((r, interrupted)),
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if interrupted.is_none() {
                        if let Err(e) = py.check_signals() {
                            stop.store(true, Ordering::SeqCst);
                            interrupted = Some(e);
                        }
                    }
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(pyo3::exceptions::PyRuntimeError::new_err(
                        "internal error in aniso_dem: the scene's run ended without a result",
                    ))
                }
            }
        }
    })?;
    let (outcome, interrupted) = result;
    let finished = outcome.map_err(crate::panic_error)?;
    if let Some(e) = interrupted {
        return Err(e);
    }
    if let Some(e) = raised.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    finished.map_err(|e| SimulationError::new_err(format!("{e:#}")))?;
    let summary = out.join("summary.json");
    let text = std::fs::read_to_string(&summary).map_err(|e| {
        PyValueError::new_err(format!("{}: cannot read it ({e})", summary.display()))
    })?;
    // Python's reader, which reads every number back to the bit the runner wrote.
    py.import("json")?.call_method1("loads", (text,))
}

/// The state a scene's callback receives: `step`, `time` (s), `kinetic_energy`,
/// `elastic_energy` (J), `contact_pairs`, and as new arrays `positions`, `velocities` (N, 3),
/// `orientations` (N, 4, (w, x, y, z)) and `ids` (the atom ids of the rows).
fn scene_state<'py>(
    py: Python<'py>,
    s: &scenarios::scene::build::BuiltScene,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    let w = &s.world;
    let p = w.particles();
    let d = pyo3::types::PyDict::new(py);
    d.set_item("step", w.step())?;
    d.set_item("time", w.time())?;
    d.set_item("kinetic_energy", w.kinetic_energy())?;
    d.set_item("elastic_energy", w.elastic_energy())?;
    d.set_item("contact_pairs", w.contact_pairs())?;
    d.set_item(
        "positions",
        array2::<3>(py, p.position.iter().map(|v| v.to_array()).collect()),
    )?;
    d.set_item(
        "velocities",
        array2::<3>(py, p.velocity.iter().map(|v| v.to_array()).collect()),
    )?;
    d.set_item(
        "orientations",
        array2::<4>(
            py,
            p.orientation.iter().map(|q| [q.w, q.x, q.y, q.z]).collect(),
        ),
    )?;
    d.set_item("ids", s.ids.clone())?;
    Ok(d)
}
