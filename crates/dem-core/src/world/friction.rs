//! Tangential friction and the torques it exerts (the paper's first open avenue, §7): a
//! tangential spring with history, Mindlin's no-slip stiffness, viscous tangential damping and
//! Coulomb's cap, for pairs and walls; then each free sphere's spin (eq 55b with the moment of
//! inertia of a solid sphere, I = 2/5 m r²). Off (`Params::friction = None`) nothing here runs:
//! a frictionless scene keeps the frictionless code path and its results to the bit.
//!
//! Per contact, with n the unit normal from body 1 to body 2, a = √(R* δ) the contact radius and
//! v the velocity of body 2's contact point relative to body 1's,
//! v = v₂ − v₁ − (r₁ ω₁ + r₂ ω₂) × n, its tangential part v_t = v − (v·n) n:
//!
//! - the history ξ (the tangential displacement) is turned into the current tangent plane with
//!   its length kept, then ξ ← ξ + v_t Δt;
//! - K_t = 8 G* a with 1/G* = (2 − ν₁)/G₁ + (2 − ν₂)/G₂ (Mindlin; a rigid wall adds nothing),
//!   each body's (2 − ν)/G given as [`Friction::compliance`];
//! - F_t = −K_t ξ − γ_t v_t, the force on body 2 (−F_t on body 1); if |F_t| > μ F_n it is scaled
//!   to μ F_n and the history set to the displacement that gives it, ξ = −(F_t + γ_t v_t)/K_t;
//! - the torques: −(r₁ − δ/2) n × F_t on body 1 and −(r₂ − δ/2) n × F_t on body 2 (the lever
//!   arms of LAMMPS's `pair granular`); against a wall −r n × F_t (LAMMPS's `fix wall/gran`).
//!
//! This is LAMMPS's `pair granular ... tangential mindlin` with `damping velocity` (its history
//! update and rescaling, its relative velocity with the full radii and its lever arms);
//! with isotropic materials its effective shear modulus is this G*. LAMMPS turns the history into
//! the tangent plane only when its normal component is positive; here it always is.
//!
//! **Determinism.** A force computation reads the histories the last step committed and writes
//! new ones beside them, which the next step commits before it moves the particles; so computing
//! the forces again (a restore, [`World::compute_forces`]) gives the same forces and histories.
//! Pair histories are kept by pair and carried to the new pair indices when the list is rebuilt
//! (as the modulus reuse's entries), wall histories by particle and wall; both live exactly while
//! their contact touches, and checkpoints save the committed ones. The pass runs over the pairs in
//! list order and adds each particle's tangential forces in a buffer of its own before the total,
//! so the sums depend neither on threads nor on the list's non-touching pairs.

use glam::DVec3;

use super::World;
use crate::error::DemError;

/// Tangential friction of every contact.
#[derive(Clone, Debug, PartialEq)]
pub struct Friction {
    /// Coulomb's coefficient μ ≥ 0.
    pub mu: f64,
    /// Tangential viscous damping γ_t ≥ 0 (N s/m), on the tangential slip velocity.
    pub gamma_t: f64,
    /// Per material (by material index): Mindlin's compliance (2 − ν)/G (1/Pa), positive. For an
    /// anisotropic crystal an isotropic estimate, e.g. Voigt–Reuss–Hill's G and ν.
    pub compliance: Vec<f64>,
}

impl Friction {
    /// Errors, naming the field and its value, unless μ and γ_t are finite and non-negative and
    /// there is one positive finite compliance per material.
    pub(crate) fn check(&self, materials: usize) -> Result<(), DemError> {
        let bad = |m: String| Err(DemError::Config(m));
        if !(self.mu.is_finite() && self.mu >= 0.0) {
            return bad(format!(
                "friction coefficient mu = {} must be finite and non-negative",
                self.mu
            ));
        }
        if !(self.gamma_t.is_finite() && self.gamma_t >= 0.0) {
            return bad(format!(
                "tangential damping gamma_t = {} N s/m must be finite and non-negative",
                self.gamma_t
            ));
        }
        if self.compliance.len() != materials {
            return bad(format!(
                "friction has {} tangential compliances (2 - nu)/G but there are {materials} \
                 materials: give one per material",
                self.compliance.len()
            ));
        }
        for (m, c) in self.compliance.iter().enumerate() {
            if !(c.is_finite() && *c > 0.0) {
                return bad(format!(
                    "material {m}: tangential compliance (2 - nu)/G = {c} 1/Pa must be positive \
                     and finite"
                ));
            }
        }
        Ok(())
    }
}

/// One contact's tangential force on body 2 and its new history (module documentation): `n` the
/// unit normal from body 1 to body 2, `v` the contact point's relative velocity, `k_t` (N/m),
/// `gamma_t` (N s/m), `cap` = μ F_n (N), `dt` (s), `xi` the committed history (m).
#[inline]
pub(crate) fn tangential_force(
    n: DVec3,
    v: DVec3,
    k_t: f64,
    gamma_t: f64,
    cap: f64,
    dt: f64,
    xi: DVec3,
) -> (DVec3, DVec3) {
    let vt = v - n * v.dot(n);
    let mut x = xi - n * xi.dot(n);
    let (before, after) = (xi.length(), x.length());
    if after > 0.0 {
        x *= before / after;
    }
    x += vt * dt;
    let mut f = -(x * k_t) - vt * gamma_t;
    let magnitude = f.length();
    if magnitude > cap {
        f *= cap / magnitude;
        x = -(f + vt * gamma_t) / k_t;
    }
    (f, x)
}

/// The tangential history of the pairs of the list and of each particle's wall contacts, with
/// the committed (read) and the new (written) values side by side.
#[derive(Clone, Debug, Default)]
pub(crate) struct Histories {
    /// By pair index of the list: committed, then new.
    pub(crate) pair: Vec<DVec3>,
    pub(crate) pair_next: Vec<DVec3>,
    /// By particle and wall (`walls` per particle): committed, then new.
    pub(crate) wall: Vec<DVec3>,
    pub(crate) wall_next: Vec<DVec3>,
}

impl Histories {
    /// The new histories become the committed ones (at the start of a step).
    pub(crate) fn commit(&mut self) {
        std::mem::swap(&mut self.pair, &mut self.pair_next);
        std::mem::swap(&mut self.wall, &mut self.wall_next);
    }
}

/// One touching pair's committed tangential history (m), by pair i < j, in checkpoints.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SavedTangential {
    pub i: u32,
    pub j: u32,
    pub displacement: [f64; 3],
}

/// One wall contact's committed tangential history (m), by particle and wall index.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SavedWallTangential {
    pub particle: u32,
    pub wall: u32,
    pub displacement: [f64; 3],
}

impl World {
    /// The committed pair histories that are not zero, by pair.
    pub(super) fn saved_tangential(&self) -> Vec<SavedTangential> {
        let list = &self.list;
        (self.friction_histories.pair.iter().enumerate())
            .filter(|(_, x)| **x != DVec3::ZERO)
            .map(|(k, x)| SavedTangential {
                i: list.owner[k],
                j: list.partner[k],
                displacement: x.to_array(),
            })
            .collect()
    }

    /// The committed wall histories that are not zero.
    pub(super) fn saved_wall_tangential(&self) -> Vec<SavedWallTangential> {
        let stride = self.walls.len().max(1);
        (self.friction_histories.wall.iter().enumerate())
            .filter(|(_, x)| **x != DVec3::ZERO)
            .map(|(s, x)| SavedWallTangential {
                particle: (s / stride) as u32,
                wall: (s % stride) as u32,
                displacement: x.to_array(),
            })
            .collect()
    }

    /// The committed histories set from saved ones, on the current list (pairs not in it are
    /// dropped: they did not touch, so their histories were zero).
    pub(super) fn set_tangential(
        &mut self,
        pairs: &[SavedTangential],
        walls: &[SavedWallTangential],
    ) {
        let h = &mut self.friction_histories;
        h.pair.clear();
        h.wall.clear();
        if self.params.friction.is_none() {
            return;
        }
        let by_pair: std::collections::HashMap<(u32, u32), DVec3> = pairs
            .iter()
            .map(|e| ((e.i, e.j), DVec3::from_array(e.displacement)))
            .collect();
        let list = &self.list;
        h.pair = (0..list.pairs())
            .map(|k| {
                by_pair
                    .get(&(list.owner[k], list.partner[k]))
                    .copied()
                    .unwrap_or_default()
            })
            .collect();
        let stride = self.walls.len().max(1);
        h.wall = vec![DVec3::ZERO; self.particles.len() * stride];
        for e in walls {
            h.wall[e.particle as usize * stride + e.wall as usize] =
                DVec3::from_array(e.displacement);
        }
    }

    /// The friction pass (module documentation), after pass 2: the tangential forces of every
    /// touching pair and wall contact into [`World::force`], their torques into
    /// [`World::torque`], and the new histories.
    pub(super) fn friction_pass(&mut self) {
        let Some(fr) = self.params.friction.clone() else {
            return;
        };
        let (mu, gamma_t, dt) = (fr.mu, fr.gamma_t, self.params.dt);
        let n = self.particles.len();
        let npairs = self.list.pairs();
        let stride = self.walls.len().max(1);
        let mut h = std::mem::take(&mut self.friction_histories);
        let mut tangential = std::mem::take(&mut self.tangential);
        let mut torque = std::mem::take(&mut self.torque);
        h.pair.resize(npairs, DVec3::ZERO);
        h.pair_next.clear();
        h.pair_next.resize(npairs, DVec3::ZERO);
        h.wall.resize(n * stride, DVec3::ZERO);
        h.wall_next.clear();
        h.wall_next.resize(n * stride, DVec3::ZERO);
        tangential.clear();
        tangential.resize(n, DVec3::ZERO);
        torque.clear();
        torque.resize(n, DVec3::ZERO);
        let p = &self.particles;
        let spin = |i: usize| p.angular_velocity[i] * p.radius[i];
        self.for_each_contact(|k, nrm, delta, f_n| {
            let (i, j) = (self.list.owner[k] as usize, self.list.partner[k] as usize);
            let (ri, rj) = (p.radius[i], p.radius[j]);
            let r_eff = ri * rj / (ri + rj);
            let c = fr.compliance[p.material[i] as usize] + fr.compliance[p.material[j] as usize];
            let k_t = 8.0 * (r_eff * delta).sqrt() / c;
            let v = p.velocity[j] - p.velocity[i] - (spin(i) + spin(j)).cross(nrm);
            let (f, x) = tangential_force(nrm, v, k_t, gamma_t, mu * f_n, dt, h.pair[k]);
            h.pair_next[k] = x;
            tangential[j] += f;
            tangential[i] -= f;
            let arm = -nrm.cross(f);
            torque[i] += arm * (ri - 0.5 * delta);
            torque[j] += arm * (rj - 0.5 * delta);
        });
        for &i in &self.near_wall {
            let i = i as usize;
            for (wi, w) in self.walls.iter().enumerate() {
                let delta = p.radius[i] - (p.position[i] - self.wall_point[wi]).dot(w.normal);
                if delta <= 0.0 {
                    continue;
                }
                // The wall's normal force on the particle, as pass 2 found it.
                let f_n = -self.wall_buf[i * stride + wi].dot(w.normal);
                let nrm = -w.normal;
                let c_wall = w.material.map_or(0.0, |(m, _)| fr.compliance[m as usize]);
                let c = fr.compliance[p.material[i] as usize] + c_wall;
                let k_t = 8.0 * (p.radius[i] * delta).sqrt() / c;
                let v = self.wall_velocity[wi] - p.velocity[i] - spin(i).cross(nrm);
                let slot = i * stride + wi;
                let (f, x) = tangential_force(nrm, v, k_t, gamma_t, mu * f_n, dt, h.wall[slot]);
                h.wall_next[slot] = x;
                tangential[i] -= f;
                torque[i] += -nrm.cross(f) * p.radius[i];
            }
        }
        for (f, t) in self.force.iter_mut().zip(&tangential) {
            *f += *t;
        }
        self.friction_histories = h;
        self.tangential = tangential;
        self.torque = torque;
    }

    /// Each free sphere's spin from its torque: ω ← ω + Δt T / I, I = 2/5 m r² (eq 55b).
    pub(super) fn spin_up(&mut self) {
        let dt = self.params.dt;
        let p = &mut self.particles;
        for (i, t) in self.torque.iter().enumerate() {
            if !p.fixed[i] {
                let inertia = p.inertia(i);
                p.angular_velocity[i] += *t * (dt / inertia);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Below the cap the spring and the damper; above it the cap, with the history that gives it;
    /// a history out of the tangent plane is turned into it with its length kept.
    #[test]
    fn the_tangential_force_is_a_capped_spring_and_damper() {
        let n = DVec3::Z;
        let (k, g, dt) = (1e6, 2.0, 1e-6);
        let v = DVec3::new(0.1, 0.0, 5.0); // the normal part is ignored
        let (f, x) = tangential_force(n, v, k, g, 10.0, dt, DVec3::new(1e-6, 0.0, 0.0));
        let x_expect = DVec3::new(1e-6 + 0.1 * dt, 0.0, 0.0);
        assert!((x - x_expect).length() < 1e-21, "{x}");
        assert!(
            (f - (-x_expect * k - DVec3::new(0.2, 0.0, 0.0))).length() < 1e-15,
            "{f}"
        );
        // Capped: |F| = μ F_n and −(F + γ v_t)/k is the history.
        let (f, x) = tangential_force(n, v, k, g, 0.5, dt, DVec3::new(1e-6, 0.0, 0.0));
        assert!((f.length() - 0.5).abs() < 1e-15 && f.x < 0.0, "{f}");
        assert!((x + (f + DVec3::new(0.2, 0.0, 0.0)) / k).length() < 1e-21);
        // Turned into the plane, length kept.
        let (_, x) = tangential_force(n, DVec3::ZERO, k, g, 10.0, dt, DVec3::new(3e-6, 0.0, 4e-6));
        assert!((x - DVec3::new(5e-6, 0.0, 0.0)).length() < 1e-20, "{x}");
    }
}
