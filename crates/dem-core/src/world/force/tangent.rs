//! The tangential law of [`crate::world::friction`] inside the force passes: pass 1 adds each
//! touching pair's tangential force to the particles' force sums beside its normal force, and
//! its torques to the particles' torque sums (a second [`Sink`] of the segment's layout); pass 2
//! adds each wall contact's, then completes the torques as it completes the forces. A pair's
//! new history goes to its slot of the new histories, which every pair of a chunk writes
//! (zero when it does not touch), so that a history lives exactly while its contact touches.
//! With friction off none of this runs.

use glam::{DMat3, DVec3};

use super::segments::Sink;
use crate::world::friction::{contact_stiffness, tangential_force, Tangential};

/// What the tangential law reads: the spins, the laws, μ, γ_t, Δt and the committed histories.
pub(super) struct TangentInput<'a> {
    pub(super) angular_velocity: &'a [DVec3],
    pub(super) material: &'a [u16],
    /// Per material.
    pub(super) laws: &'a [Tangential],
    pub(super) mu: f64,
    pub(super) gamma_t: f64,
    pub(super) dt: f64,
    /// By pair index of the list (m).
    pub(super) pair: &'a [DVec3],
    /// By particle and wall (m).
    pub(super) wall: &'a [DVec3],
}

/// Where a segment's pairs put their tangential results: the new histories of the segment's
/// pairs (`next[k − k0]` for pair k) and the torque sums.
pub(super) struct TangentOut<'a> {
    pub(super) next: &'a mut [DVec3],
    pub(super) k0: usize,
    pub(super) torque: Sink<'a>,
}

/// One touching pair's geometry and normal force, as pass 1 found them.
#[derive(Clone, Copy)]
pub(super) struct PairContact {
    /// List index, owner i and partner j.
    pub(super) k: usize,
    pub(super) i: usize,
    pub(super) j: usize,
    /// Unit normal from i to j, overlap (m), composite radius (m), normal force (N).
    pub(super) n: DVec3,
    pub(super) delta: f64,
    pub(super) r_eff: f64,
    pub(super) f_n: f64,
}

impl TangentInput<'_> {
    /// Pair `c`'s tangential force on j (N; −F_t on i), its new history, and the torques on i
    /// and j (module documentation of `friction`). `radius`, `velocity` and `rot` are the
    /// particles' (indices checked by the caller).
    #[inline(always)]
    pub(super) fn pair_force(
        &self,
        c: PairContact,
        radius: &[f64],
        velocity: &[DVec3],
        rot: &[DMat3],
    ) -> (DVec3, DVec3, DVec3, DVec3) {
        let PairContact {
            k,
            i,
            j,
            n,
            delta,
            r_eff,
            f_n,
        } = c;
        let (ri, rj) = (radius[i], radius[j]);
        let (wi, wj) = (self.angular_velocity[i], self.angular_velocity[j]);
        let (li, lj) = (
            &self.laws[self.material[i] as usize],
            &self.laws[self.material[j] as usize],
        );
        let k_t = contact_stiffness(li, &rot[i], Some((lj, &rot[j])), n, delta, r_eff);
        let v = velocity[j] - velocity[i] - (wi * ri + wj * rj).cross(n);
        let cap = self.mu * f_n;
        let (f, x) = tangential_force(n, v, k_t, self.gamma_t, cap, self.dt, self.pair[k]);
        let arm = -n.cross(f);
        (f, x, arm * (ri - 0.5 * delta), arm * (rj - 0.5 * delta))
    }

    /// Particle `i`'s tangential force from wall `wi` (law `wall`: its material's law and
    /// crystal-from-global rotation, None if rigid) at overlap `delta`, normal force `f_n`, the
    /// wall moving at `v_wall`: the force on the particle, its new history and its torque.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn wall_force(
        &self,
        i: usize,
        slot: usize,
        normal: DVec3,
        wall: Option<(&Tangential, &DMat3)>,
        delta: f64,
        f_n: f64,
        v_wall: DVec3,
        (radius, velocity, rot): (f64, DVec3, &DMat3),
    ) -> (DVec3, DVec3, DVec3) {
        // The wall is body 2, the contact normal from the particle to the wall.
        let n = -normal;
        let li = &self.laws[self.material[i] as usize];
        let k_t = contact_stiffness(li, rot, wall, n, delta, radius);
        let v = v_wall - velocity - (self.angular_velocity[i] * radius).cross(n);
        let cap = self.mu * f_n;
        let (f, x) = tangential_force(n, v, k_t, self.gamma_t, cap, self.dt, self.wall[slot]);
        (-f, x, -n.cross(f) * radius)
    }
}
