//! Tangential friction and the torques it exerts (the paper's first open avenue, §7): a
//! tangential spring with history, Mindlin's or the crystal's no-slip stiffness, viscous
//! tangential damping and Coulomb's cap, for pairs and walls; the spins follow from the torques
//! (eq 55b with the moment of inertia of a solid sphere, I = 2/5 m r², `integrator::rotate`).
//! The law is here; the force passes run it (`force::tangent`). Off (`Params::friction = None`)
//! nothing of it runs: a frictionless scene keeps the frictionless code path and its results to
//! the bit.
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
//!   arms of LAMMPS's `pair granular`); against a wall −r n × F_t (LAMMPS's `fix wall/gran`);
//! - with rolling resistance ([`Friction::rolling`]), the torque of [`rolling_torque`] too
//!   (Ai, Chen, Rotter & Ooi 2011, *Assessment of rolling resistance models in discrete element
//!   simulations*, Powder Technol. 206, 269–282, model A).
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
//! their contact touches, and checkpoints save the committed ones. The passes add each pair's
//! tangential force to the particles' sums with its normal force, in the force kernel's fixed
//! order (its determinism invariant, `force`), so the sums depend neither on threads nor on the
//! list's non-touching pairs.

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
    /// Rolling resistance μ_r ≥ 0 (dimensionless), the constant directional torque model: a
    /// torque μ_r R* F_n against each contact's relative rolling (module documentation); None:
    /// none.
    pub rolling: Option<f64>,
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
    /// The tangential block of the body's compliance along the global normal `n`, on the
    /// orthonormal tangent basis (t1, t2) of the plane: [c(t1, t1), c(t1, t2), c(t2, t2)] (1/Pa),
    /// what adds between bodies. Mindlin's (2 − ν)/(4G) on the diagonal, or, for a crystal,
    /// (R t_a)·C(R n)(R t_b) (R global → crystal), with C(R n) looked up or `given` (the
    /// modulus reuse's, `reuse::StickCache`).
    #[inline(always)]
    fn plane_compliance(
        &self,
        crystal_from_global: &DMat3,
        n: DVec3,
        t: [DVec3; 2],
        given: Option<[f64; 6]>,
    ) -> [f64; 3] {
        match self {
            Tangential::Mindlin { compliance } => [0.25 * compliance, 0.0, 0.25 * compliance],
            Tangential::Anisotropic(table) => {
                let r = crystal_from_global;
                let voigt = given.unwrap_or_else(|| table.lookup_voigt(*r * n));
                crystal_plane_block(voigt, r, t)
            }
        }
    }
}

/// The tangential block on the global basis `t` of a crystal's compliance with crystal-frame
/// Voigt components `voigt` (`ComplianceTable::lookup_voigt`), R = `crystal_from_global`:
/// [(R t_a)·C(R t_b)] for (a, b) = (1, 1), (1, 2), (2, 2).
#[inline(always)]
pub(crate) fn crystal_plane_block(voigt: [f64; 6], r: &DMat3, t: [DVec3; 2]) -> [f64; 3] {
    let c = contact_table::stick::from_voigt(voigt);
    let (u1, u2) = (*r * t[0], *r * t[1]);
    let (c1, c2) = (c * u1, c * u2);
    [u1.dot(c1), u1.dot(c2), u2.dot(c2)]
}

impl Friction {
    /// Whether any material's tangential law is the crystal's tensor.
    pub(crate) fn has_tensor(&self) -> bool {
        (self.tangential.iter()).any(|t| matches!(t, Tangential::Anisotropic(_)))
    }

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
        if let Some(mu_r) = self.rolling {
            if !(mu_r.is_finite() && mu_r >= 0.0) {
                return bad(format!(
                    "rolling resistance coefficient rolling = {mu_r} must be finite and \
                     non-negative"
                ));
            }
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

/// The rolling resistance torque on body 1 of a contact (N m; body 2 feels its opposite): the
/// constant directional torque model (Ai, Chen, Rotter & Ooi 2011, model A),
/// M₁ = −μ_r R* F_n ω_r/|ω_r|, with ω_r = ω₁ − ω₂ less its component along the normal `n` (the
/// relative rolling; twisting is not resisted), R* the composite radius (the particle's radius
/// against a wall, which does not turn) and F_n the normal force. Zero while the bodies do not
/// roll on each other. The torque does not fade as ω_r goes to zero, so a rolling pair stops
/// within a step of rest and then rocks by at most M Δt / I about it (the model's known
/// chatter; the reference's models B–D add a spring for packings at rest).
#[inline(always)]
pub(crate) fn rolling_torque(mu_r: f64, r_eff: f64, f_n: f64, n: DVec3, w_rel: DVec3) -> DVec3 {
    let w = w_rel - n * w_rel.dot(n);
    let len = w.length();
    let scale = if len > 0.0 {
        mu_r * r_eff * f_n / len
    } else {
        0.0
    };
    w * -scale
}

/// A contact's no-slip tangential stiffness: Mindlin's scalar (N/m), or a tensor on the contact
/// plane, held on an orthonormal tangent basis (t1, t2) as the 2 × 2 stiffness 2a E_t (N/m) and
/// its inverse (m/N).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Stiffness {
    Scalar(f64),
    Tensor {
        t: [DVec3; 2],
        k: [[f64; 2]; 2],
        k_inv: [[f64; 2]; 2],
    },
}

impl Stiffness {
    /// K_t = 2a E_t for the summed tangential compliance block `c` = [c11, c12, c22] of two
    /// bodies on the basis `t` (1/Pa), contact radius `a`: E_t the inverse of the block.
    #[inline(always)]
    pub(crate) fn from_compliance(c: [f64; 3], t: [DVec3; 2], a: f64) -> Self {
        let [c11, c12, c22] = c;
        let det = c11 * c22 - c12 * c12;
        let s = 2.0 * a / det;
        let h = 1.0 / (2.0 * a);
        Stiffness::Tensor {
            t,
            k: [[c22 * s, -c12 * s], [-c12 * s, c11 * s]],
            k_inv: [[c11 * h, c12 * h], [c12 * h, c22 * h]],
        }
    }

    /// The stiffness applied to a displacement `x` in the plane (N).
    #[inline(always)]
    pub(crate) fn apply(&self, x: DVec3) -> DVec3 {
        match *self {
            Stiffness::Scalar(k) => x * k,
            Stiffness::Tensor { t, k, .. } => on_basis(t, k, x),
        }
    }

    /// The inverse applied to a force `f` in the plane (m).
    #[inline(always)]
    pub(crate) fn apply_inverse(&self, f: DVec3) -> DVec3 {
        match *self {
            Stiffness::Scalar(k) => f * (1.0 / k),
            Stiffness::Tensor { t, k_inv, .. } => on_basis(t, k_inv, f),
        }
    }
}

/// The 2 × 2 matrix `m` on the basis `t` applied to `x` (its part out of the plane ignored).
#[inline(always)]
fn on_basis(t: [DVec3; 2], m: [[f64; 2]; 2], x: DVec3) -> DVec3 {
    let (x1, x2) = (t[0].dot(x), t[1].dot(x));
    t[0] * (m[0][0] * x1 + m[0][1] * x2) + t[1] * (m[1][0] * x1 + m[1][1] * x2)
}

/// One contact's tangential force on body 2 and its new history (module documentation): `n` the
/// unit normal from body 1 to body 2, `v` the contact point's relative velocity, `k_t` the
/// stiffness, `gamma_t` (N s/m), `cap` = μ F_n (N), `dt` (s), `xi` the committed history (m).
#[inline(always)]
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
    // Turned into the plane with its length kept: |ξ| / |x| as one root.
    let (before2, after2) = (xi.length_squared(), x.length_squared());
    if after2 > 0.0 {
        x *= (before2 / after2).sqrt();
    }
    x += vt * dt;
    let mut f = -k_t.apply(x) - vt * gamma_t;
    let magnitude2 = f.length_squared();
    if magnitude2 > cap * cap {
        f *= cap / magnitude2.sqrt();
        x = -k_t.apply_inverse(f + vt * gamma_t);
    }
    (f, x)
}

/// The stiffness of a contact between bodies of laws `t1` (crystal-from-global rotation `r1`)
/// and `t2` (None: a rigid wall) at normal `n`, overlap `delta`, composite radius `r_eff`; a
/// crystal's compliance looked up along its crystal-frame normal, or given (`voigt`, body 1's
/// and body 2's, from the modulus reuse).
#[inline(always)]
pub(crate) fn contact_stiffness(
    t1: &Tangential,
    r1: &DMat3,
    t2: Option<(&Tangential, &DMat3)>,
    n: DVec3,
    delta: f64,
    r_eff: f64,
    voigt: Option<[[f64; 6]; 2]>,
) -> Stiffness {
    let a = (r_eff * delta).sqrt();
    match (t1, t2) {
        (Tangential::Mindlin { compliance: c1 }, None) => Stiffness::Scalar(a * (8.0 / c1)),
        (
            Tangential::Mindlin { compliance: c1 },
            Some((Tangential::Mindlin { compliance: c2 }, _)),
        ) => Stiffness::Scalar(a * (8.0 / (c1 + c2))),
        _ => {
            let (t1_, t2_) = n.any_orthonormal_pair();
            let t = [t1_, t2_];
            let mut c = t1.plane_compliance(r1, n, t, voigt.map(|v| v[0]));
            if let Some((t2, r2)) = t2 {
                let c2 = t2.plane_compliance(r2, n, t, voigt.map(|v| v[1]));
                c = std::array::from_fn(|q| c[q] + c2[q]);
            }
            Stiffness::from_compliance(c, t, a)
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
        let (t1, t2) = n.any_orthonormal_pair();
        let basis = [t1, t2];
        let iso = Stiffness::from_compliance([2e-12, 0.0, 2e-12], basis, a);
        let scalar = 2.0 * a / 2e-12;
        for t in [t1, t2, (t1 - 2.0 * t2).normalize()] {
            assert!((iso.apply(t) - t * scalar).length() < 1e-9 * scalar);
            assert!((iso.apply_inverse(iso.apply(t)) - t).length() < 1e-14);
        }
        assert!(
            iso.apply(n).length() < 1e-9 * scalar && iso.apply_inverse(n).length() < 1e-9 / scalar
        );
        // An anisotropic, symmetric positive definite compliance, its block on the plane.
        let c = DMat3::from_cols(
            DVec3::new(3e-12, 0.4e-12, -0.2e-12),
            DVec3::new(0.4e-12, 2e-12, 0.1e-12),
            DVec3::new(-0.2e-12, 0.1e-12, 4e-12),
        );
        let block = [t1.dot(c * t1), t1.dot(c * t2), t2.dot(c * t2)];
        let k = Stiffness::from_compliance(block, basis, a);
        // u = (C_tt/2a) f for f in the plane: K maps it back to f.
        for f in [t1, t2, t1 + 3.0 * t2] {
            let u = c * f;
            let u_plane = u - n * u.dot(n);
            assert!((k.apply(u_plane) * (1.0 / (2.0 * a)) - f).length() < 1e-12 * f.length());
            assert!((k.apply_inverse(f) * (2.0 * a) - u_plane).length() < 1e-12 * u_plane.length());
        }
        let v = t1 * 0.3 + t2 * 0.1;
        let (f, x) = tangential_force(n, v, k, 2.0, 1e-3, 1e-6, t2 * 1e-7);
        assert!((f.length() - 1e-3).abs() < 1e-15);
        let back = -k.apply(x) - (v - n * v.dot(n)) * 2.0;
        assert!((back - f).length() < 1e-12 * f.length(), "{back} vs {f}");
    }
}
