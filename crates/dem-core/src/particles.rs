//! Particle state (§6.1): spheres with diameter, mass, material, position, velocity, orientation
//! (a unit quaternion, eqs 52–53 and Appendix G), angular velocity, and a fixed flag, stored as
//! structure-of-arrays for the hot loops.

use glam::{DMat3, DQuat, DVec3};

/// All particles of a scene.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Particles {
    pub position: Vec<DVec3>,
    pub velocity: Vec<DVec3>,
    pub radius: Vec<f64>,
    pub mass: Vec<f64>,
    pub material: Vec<u16>,
    /// Orientation: maps crystal-frame components to global ones (v = q v_crystal).
    pub orientation: Vec<DQuat>,
    pub angular_velocity: Vec<DVec3>,
    /// Fixed particles (walls of spheres) do not move.
    pub fixed: Vec<bool>,
    /// Rᵀ of each orientation (global → crystal), derived from `orientation`.
    #[serde(skip)]
    pub(crate) crystal_from_global: Vec<DMat3>,
    /// Which [`Particles::refresh_orientations`] call made `crystal_from_global` (unique across
    /// all particle sets; 0 for none), so the world can tell when orientations were set anew.
    #[serde(skip)]
    pub(crate) orientation_epoch: u64,
}

/// Equal state: the stored fields, not which refresh made the derived matrices.
impl PartialEq for Particles {
    fn eq(&self, o: &Self) -> bool {
        self.position == o.position
            && self.velocity == o.velocity
            && self.radius == o.radius
            && self.mass == o.mass
            && self.material == o.material
            && self.orientation == o.orientation
            && self.angular_velocity == o.angular_velocity
            && self.fixed == o.fixed
            && self.crystal_from_global == o.crystal_from_global
    }
}

/// The source of [`Particles::orientation_epoch`].
static ORIENTATION_EPOCH: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// One particle, for building scenes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    pub position: DVec3,
    pub velocity: DVec3,
    /// Diameter (m).
    pub diameter: f64,
    /// Density (kg/m³).
    pub density: f64,
    pub material: u16,
    pub orientation: DQuat,
    pub fixed: bool,
}

impl Sphere {
    pub fn new(position: DVec3, diameter: f64, density: f64) -> Self {
        Self {
            position,
            velocity: DVec3::ZERO,
            diameter,
            density,
            material: 0,
            orientation: DQuat::IDENTITY,
            fixed: false,
        }
    }
}

impl Particles {
    pub fn len(&self) -> usize {
        self.position.len()
    }

    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Appends a sphere; its mass is ρ π d³/6. The orientation is normalised.
    pub fn push(&mut self, s: Sphere) {
        let r = 0.5 * s.diameter;
        let q = s.orientation.normalize();
        self.position.push(s.position);
        self.velocity.push(s.velocity);
        self.radius.push(r);
        self.mass
            .push(s.density * std::f64::consts::PI * s.diameter.powi(3) / 6.0);
        self.material.push(s.material);
        self.orientation.push(q);
        self.angular_velocity.push(DVec3::ZERO);
        self.fixed.push(s.fixed);
        self.crystal_from_global
            .push(DMat3::from_quat(q).transpose());
    }

    /// Moment of inertia of particle i (solid sphere, 2/5 m r²).
    pub fn inertia(&self, i: usize) -> f64 {
        0.4 * self.mass[i] * self.radius[i] * self.radius[i]
    }

    /// Recomputes the derived rotation matrices (after deserialising or rotating). A world whose
    /// particles' orientations were refreshed since its last step drops what it derived from
    /// them (the modulus reuse's entries and the walls' moduli).
    pub fn refresh_orientations(&mut self) {
        self.crystal_from_global = self
            .orientation
            .iter()
            .map(|q| DMat3::from_quat(*q).transpose())
            .collect();
        self.orientation_epoch =
            ORIENTATION_EPOCH.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
    }
}
