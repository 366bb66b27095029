//! Run parameters ([`Params`]) and their checks: the time step of the semi-implicit Euler
//! step (Appendix H), gravity, the normal damping γ_n of eq 59, the Verlet skin, the overlap
//! limit and the first-order modulus reuse's refresh angle.

use glam::DVec3;

use super::friction::Friction;
use crate::error::DemError;
#[cfg(doc)]
use crate::World;

/// Run parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    /// Time step (s).
    pub dt: f64,
    pub gravity: DVec3,
    /// Normal viscous damping γ_n (N s/m), eq 59.
    pub gamma_n: f64,
    /// Verlet skin (m).
    pub skin: f64,
    /// Integrate orientations: each free sphere turns with its angular velocity (eqs 52–53).
    /// Without friction nothing exerts a torque (frictionless spheres feel none, footnote 6),
    /// so the angular velocities never change: this only spins spheres set spinning. With
    /// friction the orientations are integrated anyway wherever they enter a force (a material
    /// of a table, or the crystal's tangential tensor); this also turns isotropic spheres. With
    /// orientations integrated, the modulus reuse keys its entries by both bodies' crystal-frame
    /// normals ([`Params::modulus_refresh_angle`]) and the walls' moduli are looked up again
    /// every step.
    pub rotations: bool,
    /// Run even if the step exceeds the stability estimate.
    pub allow_unstable_dt: bool,
    /// Largest overlap accepted, as a fraction of the smaller radius, before the run stops.
    pub max_overlap_fraction: f64,
    /// Reuse a pair's composite modulus to first order while its normal has moved less than this
    /// (rad, at most 0.1) since the modulus and its gradient on the sphere were looked up
    /// (`ModulusTable::lookup_with_gradient`): Ẽ*(n) ≈ Ẽ*(n₀) + ∇Ẽ*(n₀)·(n − n₀). 0 looks up
    /// every step; the default is [`DEFAULT_REFRESH_ANGLE`]. The error this admits is at most
    /// ½ (θ + ε)² max|∇² ln Ẽ*| plus θ times the gradient's error plus the stored modulus'
    /// rounding (ε = 2.6e-5 and the roundings are those of the 16-byte entries, docs/dem.md):
    /// for zirconia 1.6e-7 relative at the default θ = 3e-4 rad, ten times below the default
    /// table's interpolation error (4.4e-8 at 1e-4 rad).
    /// A pair's entry lives while the pair
    /// touches (it is dropped the first step it does not), survives list rebuilds and is saved in
    /// checkpoints, so the trajectory depends neither on the list nor on restarts. While the
    /// bodies turn ([`Params::turning`]) an entry is keyed by both bodies' crystal-frame normals
    /// R₁n and R₂n instead of n (32 bytes instead of 16), refreshed when either has turned θ, so
    /// that it follows the bodies' rotations too, with the same bound for each body's part (the
    /// `reuse` module; docs/dem.md). With the crystal's tangential tensor such entries keep its
    /// stick compliances too, used to zeroth order, so they refresh at
    /// [`TENSOR_REFRESH_ANGLE`] if θ is larger ([`Params::reuse_refresh2`]). Orientations set by
    /// hand ([`World::set_orientation`]) make the world drop entries keyed by the global normal
    /// at the next force computation.
    ///
    /// The reuse pays most in packings, where normals hardly turn. Where many turn past θ every
    /// step its refreshes cost more than looking up at every step; the world then looks up at
    /// every step for a while on its own ([`Params::modulus_reuse_fallback`], docs/dem.md).
    pub modulus_refresh_angle: f64,
    /// Let the reuse step aside for lookups at every step while most normals turn past θ every
    /// step (the fallback of docs/dem.md, on by default: no scene needs to set it). Off keeps the
    /// reuse whatever it costs, as the tests of its error bound need.
    pub modulus_reuse_fallback: bool,
    /// Tangential friction with history, Mindlin's stiffness and Coulomb's cap, and the torques
    /// and spins it brings (`friction` module); None: frictionless spheres, whose code path and
    /// results do not change with this field. With friction the spins are integrated, and the
    /// orientations where they enter a force ([`Params::rotations`]).
    pub friction: Option<Friction>,
}

impl Params {
    /// Errors, naming the field and its value, unless every parameter is one a run can use.
    /// (The box and the time step are checked against the scene by the world:
    /// [`World::check_time_step`].)
    pub fn check(&self) -> Result<(), DemError> {
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(DemError::Config(format!(
                "time step dt = {} s must be positive and finite",
                self.dt
            )));
        }
        if !(self.gamma_n.is_finite() && self.gamma_n >= 0.0) {
            return Err(DemError::Config(format!(
                "normal damping gamma_n = {} N s/m must be finite and non-negative (a negative \
                 value feeds energy into every contact)",
                self.gamma_n
            )));
        }
        if !self.gravity.is_finite() {
            return Err(DemError::Config(format!(
                "gravity {:?} m/s² must be finite",
                self.gravity
            )));
        }
        let f = self.max_overlap_fraction;
        if !(f.is_finite() && f > 0.0 && f <= 1.0) {
            return Err(DemError::Config(format!(
                "largest overlap fraction max_overlap_fraction = {f} of the radius must be in \
                 (0, 1]"
            )));
        }
        let angle = self.modulus_refresh_angle;
        if !(angle.is_finite() && (0.0..=0.1).contains(&angle)) {
            return Err(DemError::Config(format!(
                "modulus refresh angle modulus_refresh_angle = {angle} rad must be in [0, 0.1]"
            )));
        }
        if !(self.skin.is_finite() && self.skin > 0.0) {
            return Err(DemError::Config(format!(
                "Verlet skin = {} m must be positive and finite",
                self.skin
            )));
        }
        Ok(())
    }

    /// The square of the refresh angle the modulus reuse runs with (rad²; 0: lookups every
    /// step): [`Params::modulus_refresh_angle`]'s, at most [`TENSOR_REFRESH_ANGLE`]'s when
    /// turning bodies have the crystal's tangential tensor, whose compliances the entries keep
    /// to zeroth order.
    pub fn reuse_refresh2(&self) -> f64 {
        let angle = if self.reuse_keeps_compliances() {
            self.modulus_refresh_angle.min(TENSOR_REFRESH_ANGLE)
        } else {
            self.modulus_refresh_angle
        };
        angle.powi(2)
    }
}

impl Params {
    /// Whether the modulus reuse's entries (keyed by crystal-frame normals, the bodies turning)
    /// keep the crystal's stick compliances: some material has the tangential tensor.
    pub(crate) fn reuse_keeps_compliances(&self) -> bool {
        self.turning() && self.friction.as_ref().is_some_and(|f| f.has_tensor())
    }

    /// Whether orientations are integrated: [`Params::rotations`], or friction, whose torques
    /// turn the spheres.
    pub fn turning(&self) -> bool {
        self.rotations || self.friction.is_some()
    }
}

impl Default for Params {
    fn default() -> Self {
        Self {
            dt: 1e-6,
            gravity: DVec3::new(0.0, 0.0, -9.81),
            gamma_n: 0.0,
            skin: 1e-4,
            rotations: false,
            allow_unstable_dt: false,
            max_overlap_fraction: 0.2,
            modulus_refresh_angle: DEFAULT_REFRESH_ANGLE,
            modulus_reuse_fallback: true,
            friction: None,
        }
    }
}

/// The default [`Params::modulus_refresh_angle`] (rad): its error bound for zirconia, 1.6e-7
/// relative (with the 16-byte reuse entries), is a tenth of the default table's interpolation
/// error; it spares the two table lookups of almost every contact of a packing, and of most
/// contacts where grains fly about (docs/dem.md).
pub const DEFAULT_REFRESH_ANGLE: f64 = 3e-4;

/// The largest refresh angle of entries that keep the crystal's stick compliances (rad): these
/// are reused to zeroth order, and at this angle a contact's tangential force stays within
/// 1.8e-4 of fresh lookups for zirconia (docs/dem.md, *Friction*).
pub const TENSOR_REFRESH_ANGLE: f64 = 1e-4;
