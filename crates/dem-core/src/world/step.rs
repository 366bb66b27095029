//! Stepping (Appendix H): the semi-implicit Euler step (velocities from the forces, then
//! positions, and orientations by eqs 52–53 when they are integrated, then the forces at the new
//! state), its stability estimate, runs of many steps (on a spinning team for large scenes), runs
//! that keep a last good state, and the diagnosis that names the particle when a step fails.

use rayon::prelude::*;

use super::World;
use crate::error::DemError;
use crate::integrator;
use crate::team::{Exec, Team};

/// Scenes smaller than this run [`World::run`] without a spinning team (a step takes a few
/// microseconds; small worlds are also run side by side on the pool's threads, as in the chain's
/// sweep).
const TEAM_MIN_PARTICLES: usize = 2048;

impl World {
    /// The stability estimate of the step (s): 2/ω_max · 1/5, with ω_max² = k_max/m_min from the
    /// Hertz stiffness k = 2 Ẽ* (R δ)^½ of the stiffest possible pair at a reference overlap δ_ref:
    /// the largest of the current overlaps, the overlap of a head-on impact at twice the largest
    /// speed (Johnson 1985, eq 11.24; a particle's plus a moving wall's), and the static overlap
    /// under 10⁴ particle weights. The
    /// factor 1/5 covers the stiffening of Hertz contacts as they load; semi-implicit Euler on a
    /// linear spring is stable up to 2/ω. With normal damping γ_n the limit is that of the damped
    /// oscillator, 2/ω · (√(1 + ζ²) − ζ) (`damped_limit`): 2m*/γ_n when overdamped.
    pub fn stable_time_step(&self) -> f64 {
        let p = &self.particles;
        if p.is_empty() {
            return f64::INFINITY;
        }
        let e_body = self
            .materials
            .iter()
            .map(|m| m.max_modulus())
            .fold(0.0, f64::max);
        let e_star = 0.5 * e_body; // two bodies of the stiffest material
        let e_wall = e_body; // a rigid wall
        let r_min = p.radius.iter().cloned().fold(f64::INFINITY, f64::min);
        let m_min = p.mass.iter().cloned().fold(f64::INFINITY, f64::min);
        let v_wall = (self.walls.iter()).fold(0.0, |m: f64, w| m.max(w.motion.max_speed()));
        let v_max = p.velocity.iter().map(|v| v.length()).fold(0.0, f64::max) + v_wall;
        let g = self.params.gravity.length();
        let r_eff = r_min; // wall contact, the stiffest geometry
        let m_eff = m_min;
        let impact = if v_max > 0.0 {
            (15.0 * m_eff * (2.0 * v_max).powi(2) / (16.0 * e_wall * r_eff.sqrt())).powf(0.4)
        } else {
            0.0
        };
        let weight = (3.0 * 1e4 * m_min * g / (4.0 * e_wall * r_eff.sqrt())).powf(2.0 / 3.0);
        let current = self.max_overlap().0;
        let delta_ref = impact.max(weight).max(current).max(1e-9 * r_min);
        let k = 2.0 * e_wall.max(e_star) * (r_eff * delta_ref).sqrt();
        let omega = (k / m_min).sqrt();
        0.2 * damped_limit(omega, self.params.gamma_n, m_min)
    }

    /// Whether friction turns crystals whose orientation enters a force: some material's normal
    /// law is a table or its tangential law the crystal's tensor. (Isotropic spheres' orientations
    /// enter nothing: with friction alone they keep them, as LAMMPS's spheres have none, and
    /// [`crate::Params::rotations`] integrates them all the same.)
    fn crystals_turn(&self) -> bool {
        use super::material::MaterialModel;
        let Some(fr) = &self.params.friction else {
            return false;
        };
        self.materials
            .iter()
            .any(|m| matches!(m, MaterialModel::Table(_)))
            || fr.has_tensor()
    }

    /// Errors if the step exceeds [`World::stable_time_step`], naming both.
    pub fn check_time_step(&self) -> Result<(), DemError> {
        let limit = self.stable_time_step();
        if self.params.dt > limit {
            return Err(DemError::UnstableTimeStep {
                dt: self.params.dt,
                limit,
            });
        }
        Ok(())
    }

    /// One semi-implicit Euler step (Appendix H): velocities from the forces, then positions (and
    /// orientations if enabled) from the new velocities; then the forces at the new state. Errors
    /// (with the particle and step) on a non-finite state or an overlap beyond the sane fraction.
    pub fn advance(&mut self) -> Result<(), DemError> {
        self.advance_with(Exec::Rayon)
    }

    fn advance_with(&mut self, exec: Exec) -> Result<(), DemError> {
        let dt = self.params.dt;
        // The tangential histories the last force computation wrote are this step's.
        self.friction_histories.commit();
        let report = integrator::translate(
            &mut self.particles,
            &self.force,
            dt,
            &self.bx,
            &self.list.built_at,
            exec,
        );
        if self.params.turning() {
            // Spins from the torques with friction; orientations where they matter.
            let torque = self.params.friction.is_some().then_some(&self.torque[..]);
            let orient = self.params.rotations || self.crystals_turn();
            let rot = orient.then_some(&mut self.crystal_from_global[..]);
            integrator::rotate(&mut self.particles, torque, rot, dt, exec);
            self.changes.orientations |= orient;
        }
        self.time += dt;
        self.step += 1;
        if self.list.moved_too_far(report.max_displacement2) {
            self.rebuild_list();
        }
        let counts = self.compute_forces_with(exec);
        if self.params.modulus_reuse_fallback {
            self.fallback = self.fallback.after_step(self.step, counts);
        }
        if report.non_finite || self.overlap_excess {
            return self.diagnose();
        }
        Ok(())
    }

    /// Runs `steps` steps. On a pool of several threads and for scenes of at least
    /// `TEAM_MIN_PARTICLES`, the other threads stay in a spinning team for the whole call instead
    /// of sleeping between the phases of each step (`team`); results are the same either way.
    pub fn run(&mut self, steps: u64) -> Result<(), DemError> {
        if steps < 2
            || self.particles.len() < TEAM_MIN_PARTICLES
            || rayon::current_num_threads() < 2
        {
            for _ in 0..steps {
                self.advance_with(Exec::Rayon)?;
            }
            return Ok(());
        }
        Team::with_team(|exec| {
            for _ in 0..steps {
                self.advance_with(exec)?;
            }
            Ok(())
        })
    }

    /// Runs `steps` steps keeping the state of every `keep_every`-th step in memory; if the run
    /// goes wrong, that last good state is written to `path` as a checkpoint and the error says
    /// where (and at which step it was taken).
    pub fn run_with_recovery(
        &mut self,
        steps: u64,
        keep_every: u64,
        path: &std::path::Path,
    ) -> Result<(), DemError> {
        let mut good = self.checkpoint();
        for k in 0..steps {
            if keep_every > 0 && k.is_multiple_of(keep_every) {
                good = self.checkpoint();
            }
            if let Err(e) = self.advance() {
                std::fs::write(path, good.to_bytes())
                    .map_err(|io| DemError::Checkpoint(format!("{}: {io}", path.display())))?;
                return Err(DemError::Recovered {
                    source: Box::new(e),
                    path: path.display().to_string(),
                    step: good.step,
                });
            }
        }
        Ok(())
    }

    /// The rare path after a step flagged a non-finite state or an excessive overlap: the first
    /// offending particle (by index), named in the error.
    fn diagnose(&self) -> Result<(), DemError> {
        // Largest overlap of each particle over its radius, pairs and walls.
        let p = &self.particles;
        let mut overlap_ratio = vec![0.0_f64; p.len()];
        for i in 0..p.len() {
            for k in self.list.offsets[i]..self.list.offsets[i + 1] {
                let j = self.list.partner[k as usize] as usize;
                let delta = p.radius[i] + p.radius[j]
                    - self.bx.delta(p.position[i], p.position[j]).length();
                if delta > 0.0 {
                    overlap_ratio[i] = overlap_ratio[i].max(delta / p.radius[i]);
                    overlap_ratio[j] = overlap_ratio[j].max(delta / p.radius[j]);
                }
            }
            for w in &self.walls {
                let delta = p.radius[i] - (p.position[i] - w.point_at(self.time)).dot(w.normal);
                overlap_ratio[i] = overlap_ratio[i].max(delta / p.radius[i]);
            }
        }
        let p = &self.particles;
        let frac = self.params.max_overlap_fraction;
        let bad = (0..p.len()).into_par_iter().find_first(|&i| {
            !(p.position[i].is_finite() && p.velocity[i].is_finite()) || overlap_ratio[i] > frac
        });
        if let Some(i) = bad {
            let what = if !(p.position[i].is_finite() && p.velocity[i].is_finite()) {
                "position or velocity is not finite".to_string()
            } else {
                format!(
                    "overlap {:e} m exceeds {frac} of the radius {} m",
                    overlap_ratio[i] * p.radius[i],
                    p.radius[i]
                )
            };
            return Err(DemError::Diverged {
                step: self.step,
                particle: i,
                what,
            });
        }
        Ok(())
    }
}

/// The stability limit of semi-implicit Euler on a damped linear contact: 2/ω · (√(1 + ζ²) − ζ),
/// written as 2/ω / (√(1 + ζ²) + ζ) to avoid cancellation at large ζ. ω = √(k/m) is the stiffest
/// contact's frequency against a wall (particle mass `m`); the damping ratio is taken for the
/// pair of two such particles, whose reduced mass m/2 makes it the larger, ζ = γ_n/(2 (m/2) ω).
/// For γ_n = 0 this is 2/ω; for ζ ≫ 1 it tends to 1/(ζ ω) = m/γ_n, within a factor 2 of the
/// overdamped pair's 2m*/γ_n (conservative: the formula decreases with the stiffness, and the
/// pair's stiffness is below the wall's).
pub(crate) fn damped_limit(omega: f64, gamma_n: f64, m: f64) -> f64 {
    let zeta = gamma_n / (m * omega);
    2.0 / omega / ((1.0 + zeta * zeta).sqrt() + zeta)
}

#[cfg(test)]
mod tests {
    use super::damped_limit;

    /// The spectral radius of semi-implicit Euler's step matrix on m ẍ + γ ẋ + k x = 0
    /// (v ← v + dt (−k x − γ v)/m, then x ← x + dt v), from its 2 × 2 eigenvalues.
    fn amplification(omega: f64, gamma_over_m: f64, dt: f64) -> f64 {
        let (a, b) = (dt * dt * omega * omega, dt * gamma_over_m);
        // [[1 − a, dt (1 − b)], [−a/dt, 1 − b]] for (x, v).
        let (m11, m12, m21, m22) = (1.0 - a, dt * (1.0 - b), -omega * omega * dt, 1.0 - b);
        let (tr, det) = (m11 + m22, m11 * m22 - m12 * m21);
        let disc = tr * tr - 4.0 * det;
        if disc >= 0.0 {
            let s = disc.sqrt();
            ((tr + s) / 2.0).abs().max(((tr - s) / 2.0).abs())
        } else {
            det.sqrt()
        }
    }

    /// The damped limit is where the step matrix's spectral radius crosses 1, for damping ratios
    /// from 0 to deeply overdamped: stable at 0.999 times the limit, unstable at 1.001 times.
    /// The oscillator of mass M has the ratio ζ = γ/(2Mω); `damped_limit` takes m = 2M.
    #[test]
    fn damped_limit_is_where_semi_implicit_euler_becomes_unstable() {
        let omega = 3.0e5;
        let mass = 1e-3;
        for zeta in [0.0, 0.1, 1.0, 3.0, 30.0, 1e3] {
            let gamma = zeta * 2.0 * mass * omega;
            let limit = damped_limit(omega, gamma, 2.0 * mass);
            let r = |f: f64| amplification(omega, gamma / mass, f * limit);
            assert!(
                r(0.999) <= 1.0 + 1e-12,
                "ζ = {zeta}: {} at 0.999 × limit",
                r(0.999)
            );
            assert!(r(1.001) > 1.0, "ζ = {zeta}: {} at 1.001 × limit", r(1.001));
        }
        // The two closed forms: 2/ω undamped, m/γ (= 1/(ζω) for the pair) when overdamped.
        assert_eq!(damped_limit(omega, 0.0, mass), 2.0 / omega);
        let gamma = 1e4 * mass * omega;
        assert!((damped_limit(omega, gamma, mass) * gamma / mass - 1.0).abs() < 1e-7);
    }
}
