//! Particle state (§6.1): spheres with diameter, mass, material, position, velocity, orientation
//! (a unit quaternion, eqs 52–53 and Appendix G), angular velocity, and a fixed flag, stored as
//! structure-of-arrays for the hot loops.

use glam::{DQuat, DVec3};

/// All particles of a scene, one entry per particle in each array. A scene is built here
/// ([`Particles::push`]) and handed to [`crate::World::new`], which checks it and owns it from
/// then on: the world's particles are read through [`crate::World::particles`] and changed only
/// by its steps and setters, and the world derives what it needs from them (the rotation
/// matrices of the orientations).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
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
}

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
    }

    /// Moment of inertia of particle i (solid sphere, 2/5 m r²).
    pub fn inertia(&self, i: usize) -> f64 {
        0.4 * self.mass[i] * self.radius[i] * self.radius[i]
    }
}
