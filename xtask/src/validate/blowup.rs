//! Where the time step stops conserving energy: a damping-free chain of zirconia spheres.
//!
//! Scene: `N_SPHERES` zirconia spheres (d = 10 mm, ρ = 5680 kg/m³, each in its own fixed crystal
//! orientation, truncated-law table) on the x axis between two rigid walls, 0.2 mm apart, with
//! speeds of ±0.2–0.5 m/s; no gravity, γ_n = 0, so the only change of energy is the integrator's.
//! They collide with each other and the walls about a hundred times over the run.
//!
//! Energy: E = Σ ½ m |v|² + Σ (8/15) Ẽ* R^½ δ^{5/2}, with the velocity synchronised to the
//! positions, v + F dt/(2m) (semi-implicit Euler stores v half a step behind; this read-out is
//! the energy of the equivalent velocity-Verlet trajectory). The relative error E(t)/E(0) − 1
//! is recorded for each step multiple of the engine's estimate [`World::stable_time_step`]
//! (dt_est, which is 1/5 of 2/ω_max at its reference overlap); a run that the engine stops
//! (an overlap beyond 20% of the radius, or a non-finite state) ends its curve there.

use std::sync::Arc;

use aniso_elastic::Material;
use anyhow::Result;
use contact_table::ModulusTable;
use dem_core::{MaterialModel, Params, Particles, SimBox, Sphere, Wall, World};
use glam::{DQuat, DVec3};

pub const N_SPHERES: usize = 8;
const DIAMETER: f64 = 0.01;
const DENSITY: f64 = 5680.0;
const GAP: f64 = 2e-4;

/// One run at dt = `multiple` × dt_est.
#[derive(Clone, Debug, serde::Serialize)]
pub struct BlowUpRun {
    pub multiple: f64,
    pub dt: f64,
    /// (t, E(t)/E(0) − 1), every `stride` steps.
    #[serde(skip)]
    pub series: Vec<(f64, f64)>,
    pub max_abs_energy_error: f64,
    pub final_energy_error: f64,
    /// Why the run ended early, if it did.
    pub stopped: Option<String>,
    pub steps: u64,
}

fn orientation(i: usize) -> DQuat {
    // Deterministic, well-spread orientations (no crystal axis along x).
    let a = 0.7 + 1.3 * i as f64;
    let axis = DVec3::new(a.cos(), a.sin(), 0.6 + 0.1 * i as f64).normalize();
    DQuat::from_axis_angle(axis, 0.4 + 0.9 * i as f64)
}

/// The chain at time step `dt` (`None`: the engine's estimate); returns the world and dt_est.
pub fn build(table: Arc<ModulusTable>, dt: Option<f64>) -> Result<(World, f64)> {
    let mut p = Particles::default();
    for i in 0..N_SPHERES {
        let x = GAP + 0.5 * DIAMETER + i as f64 * (DIAMETER + GAP);
        let mut s = Sphere::new(DVec3::new(x, 0.0, 0.0), DIAMETER, DENSITY);
        let speed = 0.2 + 0.3 * ((i * 5) % 7) as f64 / 6.0;
        s.velocity = DVec3::new(if i.is_multiple_of(2) { speed } else { -speed }, 0.0, 0.0);
        s.orientation = orientation(i);
        p.push(s);
    }
    let l = N_SPHERES as f64 * (DIAMETER + GAP) + GAP;
    let walls = vec![
        Wall::plane(DVec3::ZERO, DVec3::X),
        Wall::plane(DVec3::new(l, 0.0, 0.0), -DVec3::X),
    ];
    let bx = SimBox {
        lo: DVec3::new(-l, -l, -l),
        hi: DVec3::new(2.0 * l, l, l),
        periodic: [false; 3],
    };
    let params = Params {
        dt: 1e-9,
        gravity: DVec3::ZERO,
        gamma_n: 0.0,
        skin: 0.05 * DIAMETER,
        allow_unstable_dt: true,
        ..Params::default()
    };
    let mut w = World::new(p, vec![MaterialModel::Table(table)], walls, bx, params)?;
    let est = w.stable_time_step();
    let dt = dt.unwrap_or(est);
    w.set_params(Params {
        dt,
        ..w.params().clone()
    })?;
    Ok((w, est))
}

/// Total energy with velocities synchronised to the positions (J).
pub fn energy(w: &World) -> f64 {
    let p = w.particles();
    let dt = w.params().dt;
    let kin: f64 = (0..p.len())
        .map(|i| {
            let v = p.velocity[i] + w.force()[i] * (0.5 * dt / p.mass[i]);
            0.5 * p.mass[i] * v.length_squared()
        })
        .sum();
    kin + w.elastic_energy()
}

/// Runs the chain for `duration` seconds at dt = `multiple` × dt_est, recording about `points`
/// samples.
pub fn run(
    table: Arc<ModulusTable>,
    multiple: f64,
    duration: f64,
    points: usize,
) -> Result<BlowUpRun> {
    let (_, est) = build(table.clone(), None)?;
    let dt = multiple * est;
    let (mut w, _) = build(table, Some(dt))?;
    let e0 = energy(&w);
    let steps = (duration / dt).ceil() as u64;
    let stride = (steps / points as u64).max(1);
    let mut series = vec![(0.0, 0.0)];
    let mut max_err = 0.0_f64;
    let mut last = 0.0;
    let mut stopped = None;
    for _ in 0..steps {
        if let Err(e) = w.advance() {
            stopped = Some(e.to_string());
            break;
        }
        let err = energy(&w) / e0 - 1.0;
        max_err = max_err.max(err.abs());
        last = err;
        if w.step().is_multiple_of(stride) {
            series.push((w.time(), err));
        }
    }
    if series.last().map(|s| s.0) != Some(w.time()) && stopped.is_none() {
        series.push((w.time(), last));
    }
    Ok(BlowUpRun {
        multiple,
        dt,
        series,
        max_abs_energy_error: if stopped.is_some() {
            f64::INFINITY
        } else {
            max_err
        },
        final_energy_error: last,
        stopped,
        steps: w.step(),
    })
}

/// The zirconia truncated-law table (committed or generated).
pub fn zirconia_table() -> Result<Arc<ModulusTable>> {
    scenarios::truncated_table(&Material::builtin("zirconia").expect("built-in"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Below the estimate the energy error falls as dt² (the synchronised read-out is that of
    /// velocity Verlet, a second-order method); well beyond it the run diverges and the engine
    /// stops it.
    #[test]
    fn energy_is_conserved_below_the_estimate_and_blows_up_beyond_it() {
        let t = zirconia_table().unwrap();
        let run_at = |m: f64| run(t.clone(), m, 0.005, 50).unwrap();
        let (e8, e4, e2) = (run_at(0.125), run_at(0.25), run_at(0.5));
        for r in [&e8, &e4, &e2] {
            assert!(r.stopped.is_none(), "{:?}", r.stopped);
            assert!(r.steps >= 4900, "{}", r.steps);
        }
        assert!(
            e4.max_abs_energy_error < 1e-3,
            "{}",
            e4.max_abs_energy_error
        );
        assert!(
            e2.max_abs_energy_error < 1e-2,
            "{}",
            e2.max_abs_energy_error
        );
        // Quartering dt divides a second-order error by 16; allow 8.
        assert!(
            e8.max_abs_energy_error < e2.max_abs_energy_error / 8.0,
            "{} vs {}",
            e8.max_abs_energy_error,
            e2.max_abs_energy_error
        );
        // Twice the estimate: the error has grown (second order: 64 × that at 0.25).
        let big = run_at(2.0);
        assert!(big.max_abs_energy_error > 16.0 * e4.max_abs_energy_error);
        // Eight times the estimate, 1.6 × the linear limit 2/ω at the reference overlap: the
        // energy explodes and the engine stops the run.
        let blown = run_at(8.0);
        let why = blown.stopped.expect("diverges");
        assert!(why.contains("overlap") || why.contains("finite"), "{why}");
        assert!(blown.final_energy_error.abs() > 1.0);
    }

    #[test]
    fn the_chain_is_isolated_and_starts_apart() {
        let (w, est) = build(zirconia_table().unwrap(), None).unwrap();
        assert_eq!(w.params().gamma_n, 0.0);
        assert_eq!(w.params().gravity, DVec3::ZERO);
        assert_eq!(w.contact_pairs(), 0);
        assert_eq!(w.elastic_energy(), 0.0);
        // No contact at the start: the synchronised energy is the kinetic energy.
        assert!((energy(&w) / w.kinetic_energy() - 1.0).abs() < 1e-15);
        assert!(est > 0.0 && est.is_finite());
    }
}
