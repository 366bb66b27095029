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
//! - the no-slip stiffness K_t, per material by [`Tangential`]: Mindlin's K_t = 8 G* a with
//!   1/G* = (2 − ν₁)/G₁ + (2 − ν₂)/G₂ ([`Tangential::Mindlin`], a scalar; a rigid wall adds
//!   nothing), or the anisotropic K_t = 2a E_t ([`Tangential::Anisotropic`], docs/tangential.md):
//!   each body's stick compliance C(n) from its crystal's table, rotated into the global frame,
//!   the two added, and E_t the inverse of the sum's tangential block, a 2 × 2 tensor in the
//!   contact plane (the normal–tangential coupling is neglected, docs/tangential.md);
//! - F_t = −K_t ξ − γ_t v_t, the force on body 2 (−F_t on body 1); if |F_t| > μ F_n it is scaled
//!   to μ F_n and the history set to the displacement that gives it, ξ = −K_t⁻¹ (F_t + γ_t v_t);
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

use std::sync::Arc;

use contact_table::stick::ComplianceTable;
use glam::{DMat3, DVec3};

use super::World;
use crate::error::DemError;

/// Tangential friction of every contact.
#[derive(Clone, Debug, PartialEq)]
pub struct Friction {
    /// Coulomb's coefficient μ ≥ 0.
    pub mu: f64,
    /// Tangential viscous damping γ_t ≥ 0 (N s/m), on the tangential slip velocity.
    pub gamma_t: f64,
    /// Per material (by material index): its no-slip tangential stiffness.
    pub tangential: Vec<Tangential>,
}

/// A material's no-slip tangential stiffness (module documentation).
#[derive(Clone, Debug, PartialEq)]
pub enum Tangential {
    /// Mindlin's isotropic law: the body's compliance (2 − ν)/G (1/Pa), positive. For an
    /// anisotropic crystal an isotropic estimate, e.g. with Voigt–Reuss–Hill's G and ν
    /// (`aniso_elastic::tangential::hill_moduli`).
    Mindlin { compliance: f64 },
    /// The crystal's stick compliance C(n) (`contact_table::stick::ComplianceTable`, of the same
    /// material as the body's modulus table).
    Anisotropic(Arc<ComplianceTable>),
}

impl Tangential {
    /// The body's tangential compliance along the global normal `n`, in the global frame, as a
    /// 3 × 3 matrix whose tangential block is what adds between bodies (1/Pa): Mindlin's
    /// (2 − ν)/(4G) times the identity, or Rᵀ C(R n) R for a crystal (R global → crystal).
    fn global_compliance(&self, crystal_from_global: &DMat3, n: DVec3) -> DMat3 {
        match self {
            Tangential::Mindlin { compliance } => {
                DMat3::from_diagonal(DVec3::splat(0.25 * compliance))
            }
            Tangential::Anisotropic(table) => {
                let c = table.lookup(*crystal_from_global * n).crystal;
                crystal_from_global.transpose() * c * *crystal_from_global
            }
        }
    }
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
        if self.tangential.len() != materials {
            return bad(format!(
                "friction has {} tangential laws but there are {materials} materials: give one \
                 per material",
                self.tangential.len()
            ));
        }
        for (m, t) in self.tangential.iter().enumerate() {
            if let Tangential::Mindlin { compliance: c } = t {
                if !(c.is_finite() && *c > 0.0) {
                    return bad(format!(
                        "material {m}: tangential compliance (2 - nu)/G = {c} 1/Pa must be \
                         positive and finite"
                    ));
                }
            }
        }
        Ok(())
    }
}

/// A contact's no-slip tangential stiffness: Mindlin's scalar (N/m), or a tensor on the contact
/// plane, given with its inverse on the plane (N/m and m/N, 3 × 3 matrices that map the plane to
/// itself and the normal to zero).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Stiffness {
    Scalar(f64),
    Tensor { k: DMat3, k_inv: DMat3 },
}

impl Stiffness {
    /// K_t = 2a E_t for the summed global compliance `c` of two bodies at normal `n`, contact
    /// radius `a`: E_t the inverse of c's block on the plane.
    fn from_compliance(c: DMat3, n: DVec3, a: f64) -> Self {
        let (t1, t2) = n.any_orthonormal_pair();
        let m = [
            [t1.dot(c * t1), t1.dot(c * t2)],
            [t2.dot(c * t1), t2.dot(c * t2)],
        ];
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        let e = [
            [m[1][1] / det, -m[0][1] / det],
            [-m[1][0] / det, m[0][0] / det],
        ];
        // Σ_ab x_a y_b t_a t_bᵀ as a matrix.
        let outer = |u: DVec3, w: DVec3| DMat3::from_cols(u * w.x, u * w.y, u * w.z);
        let basis = [t1, t2];
        let (mut k, mut k_inv) = (DMat3::ZERO, DMat3::ZERO);
        for a_ in 0..2 {
            for b_ in 0..2 {
                let o = outer(basis[a_], basis[b_]);
                k += o * (2.0 * a * e[a_][b_]);
                k_inv += o * (m[a_][b_] / (2.0 * a));
            }
        }
        Stiffness::Tensor { k, k_inv }
    }
}

/// One contact's tangential force on body 2 and its new history (module documentation): `n` the
/// unit normal from body 1 to body 2, `v` the contact point's relative velocity, `k_t` the
/// stiffness, `gamma_t` (N s/m), `cap` = μ F_n (N), `dt` (s), `xi` the committed history (m).
#[inline]
pub(crate) fn tangential_force(
    n: DVec3,
    v: DVec3,
    k_t: Stiffness,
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
    let spring = match k_t {
        Stiffness::Scalar(k) => x * k,
        Stiffness::Tensor { k, .. } => k * x,
    };
    let mut f = -spring - vt * gamma_t;
    let magnitude = f.length();
    if magnitude > cap {
        f *= cap / magnitude;
        x = match k_t {
            Stiffness::Scalar(k) => -(f + vt * gamma_t) / k,
            Stiffness::Tensor { k_inv, .. } => -(k_inv * (f + vt * gamma_t)),
        };
    }
    (f, x)
}

/// The stiffness of a contact between bodies of laws `t1` (crystal-from-global rotation `r1`)
/// and `t2` (None: a rigid wall) at normal `n`, overlap `delta`, composite radius `r_eff`.
fn contact_stiffness(
    t1: &Tangential,
    r1: &DMat3,
    t2: Option<(&Tangential, &DMat3)>,
    n: DVec3,
    delta: f64,
    r_eff: f64,
) -> Stiffness {
    let a = (r_eff * delta).sqrt();
    match (t1, t2) {
        (Tangential::Mindlin { compliance: c1 }, None) => Stiffness::Scalar(8.0 * a / c1),
        (
            Tangential::Mindlin { compliance: c1 },
            Some((Tangential::Mindlin { compliance: c2 }, _)),
        ) => Stiffness::Scalar(8.0 * a / (c1 + c2)),
        _ => {
            let mut c = t1.global_compliance(r1, n);
            if let Some((t2, r2)) = t2 {
                c += t2.global_compliance(r2, n);
            }
            Stiffness::from_compliance(c, n, a)
        }
    }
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
        let Some(fr) = self.params.friction.as_ref() else {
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
            let rot = &self.crystal_from_global;
            let (ti, tj) = (
                &fr.tangential[p.material[i] as usize],
                &fr.tangential[p.material[j] as usize],
            );
            let k_t = contact_stiffness(ti, &rot[i], Some((tj, &rot[j])), nrm, delta, r_eff);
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
                let wall = w
                    .material
                    .map(|(m, _)| (&fr.tangential[m as usize], &self.wall_rt[wi]));
                let ti = &fr.tangential[p.material[i] as usize];
                let k_t = contact_stiffness(
                    ti,
                    &self.crystal_from_global[i],
                    wall,
                    nrm,
                    delta,
                    p.radius[i],
                );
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
        let (kk, g, dt) = (1e6, 2.0, 1e-6);
        let k = Stiffness::Scalar(kk);
        let v = DVec3::new(0.1, 0.0, 5.0); // the normal part is ignored
        let (f, x) = tangential_force(n, v, k, g, 10.0, dt, DVec3::new(1e-6, 0.0, 0.0));
        let x_expect = DVec3::new(1e-6 + 0.1 * dt, 0.0, 0.0);
        assert!((x - x_expect).length() < 1e-21, "{x}");
        assert!(
            (f - (-x_expect * kk - DVec3::new(0.2, 0.0, 0.0))).length() < 1e-15,
            "{f}"
        );
        // Capped: |F| = μ F_n and −(F + γ v_t)/k is the history.
        let (f, x) = tangential_force(n, v, k, g, 0.5, dt, DVec3::new(1e-6, 0.0, 0.0));
        assert!((f.length() - 0.5).abs() < 1e-15 && f.x < 0.0, "{f}");
        assert!((x + (f + DVec3::new(0.2, 0.0, 0.0)) / kk).length() < 1e-21);
        // Turned into the plane, length kept.
        let (_, x) = tangential_force(n, DVec3::ZERO, k, g, 10.0, dt, DVec3::new(3e-6, 0.0, 4e-6));
        assert!((x - DVec3::new(5e-6, 0.0, 0.0)).length() < 1e-20, "{x}");
    }

    /// A tensor stiffness built from an isotropic compliance equals the scalar one; built from an
    /// anisotropic one it maps the plane to itself, its inverse undoes it there, and the capped
    /// history reproduces the capped force.
    #[test]
    fn tensor_stiffness_inverts_the_tangential_compliance_on_the_plane() {
        let n = DVec3::new(0.3, -0.5, 0.8).normalize();
        let a = 1e-5;
        let iso = Stiffness::from_compliance(DMat3::from_diagonal(DVec3::splat(2e-12)), n, a);
        let Stiffness::Tensor { k, k_inv } = iso else {
            panic!()
        };
        let (t1, t2) = n.any_orthonormal_pair();
        let scalar = 2.0 * a / 2e-12;
        for t in [t1, t2, (t1 - 2.0 * t2).normalize()] {
            assert!(((k * t) - t * scalar).length() < 1e-9 * scalar);
            assert!(((k_inv * (k * t)) - t).length() < 1e-14);
        }
        assert!((k * n).length() < 1e-9 * scalar && (k_inv * n).length() < 1e-9 / scalar);
        // An anisotropic, symmetric positive definite compliance.
        let c = DMat3::from_cols(
            DVec3::new(3e-12, 0.4e-12, -0.2e-12),
            DVec3::new(0.4e-12, 2e-12, 0.1e-12),
            DVec3::new(-0.2e-12, 0.1e-12, 4e-12),
        );
        let Stiffness::Tensor { k, k_inv } = Stiffness::from_compliance(c, n, a) else {
            panic!()
        };
        // u = (C_tt/2a) f for f in the plane: K maps it back to f.
        for f in [t1, t2, t1 + 3.0 * t2] {
            let u = c * f;
            let u_plane = u - n * u.dot(n);
            assert!(((k * u_plane) * (1.0 / (2.0 * a)) - f).length() < 1e-12 * f.length());
            assert!(((k_inv * f) * (2.0 * a) - u_plane).length() < 1e-12 * u_plane.length());
        }
        let v = t1 * 0.3 + t2 * 0.1;
        let (f, x) = tangential_force(
            n,
            v,
            Stiffness::Tensor { k, k_inv },
            2.0,
            1e-3,
            1e-6,
            t2 * 1e-7,
        );
        assert!((f.length() - 1e-3).abs() < 1e-15);
        let back = -(k * x) - (v - n * v.dot(n)) * 2.0;
        assert!((back - f).length() < 1e-12 * f.length(), "{back} vs {f}");
    }
}
