//! Plane walls: their description, motion and checks, which particles may touch them before
//! the next list build, and the composite modulus of a particle against a wall (eq 40 with the
//! wall as body 2; a rigid wall adds no compliance). The wall contact law itself (eq 58 with
//! R* = R and the damping of eq 59) is pass 2's ([`super::force`]).
//!
//! # Moving walls
//!
//! A wall's [`WallMotion`] is a function of the world's time t ([`super::World::time`]), never
//! integrated, so a checkpoint (which restores the time) restarts a moving wall exactly:
//!
//! - [`WallMotion::Fixed`]: point(t) = point₀;
//! - [`WallMotion::Velocity`] v: point(t) = point₀ + v t, velocity v;
//! - [`WallMotion::Oscillate`] with amplitude A and frequency f: point(t) = point₀ + A sin(2π f t),
//!   velocity 2π f A cos(2π f t).
//!
//! The wall stays a plane of fixed normal; only its point moves. The normal damping of a wall
//! contact (eq 59) acts on the relative velocity, δ̇ = (v_i − v_wall(t))·n with n the normal from
//! the particle to the wall, so a sphere carried by a moving wall feels no damping force. The
//! near-wall list (`near_walls`) assumes each wall within skin/2 (along its normal) of where it
//! was when the list was found: the world finds it anew whenever a wall has moved further, as
//! the Verlet list is rebuilt when a particle has moved more than skin/2 (the two margins sum to
//! the skin that the list leaves).

use glam::{DMat3, DQuat, DVec3};

use super::material::MaterialModel;
use crate::error::DemError;
use crate::neighbours::SimBox;

/// At most this many walls (a particle's wall reactions are kept in one slot per wall).
pub(super) const MAX_WALLS: usize = 8;

/// How a wall moves, as a function of the world's time t (s) (module doc).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum WallMotion {
    /// point(t) = point₀.
    #[default]
    Fixed,
    /// point(t) = point₀ + v t (m/s).
    Velocity(DVec3),
    /// point(t) = point₀ + A sin(2π f t): amplitude A (m), frequency f (Hz).
    Oscillate { amplitude: DVec3, frequency_hz: f64 },
}

impl WallMotion {
    /// The displacement from point₀ (m) and the velocity (m/s) at time `t` (s).
    pub fn at(&self, t: f64) -> (DVec3, DVec3) {
        match *self {
            WallMotion::Fixed => (DVec3::ZERO, DVec3::ZERO),
            WallMotion::Velocity(v) => (v * t, v),
            WallMotion::Oscillate {
                amplitude,
                frequency_hz,
            } => {
                let omega = 2.0 * std::f64::consts::PI * frequency_hz;
                let (s, c) = (omega * t).sin_cos();
                (amplitude * s, amplitude * (omega * c))
            }
        }
    }

    /// The largest speed of the motion (m/s): |v|, or 2π f |A|.
    pub fn max_speed(&self) -> f64 {
        match *self {
            WallMotion::Fixed => 0.0,
            WallMotion::Velocity(v) => v.length(),
            WallMotion::Oscillate {
                amplitude,
                frequency_hz,
            } => 2.0 * std::f64::consts::PI * frequency_hz * amplitude.length(),
        }
    }

    /// Errors unless the velocity or amplitude is finite and the frequency finite and
    /// non-negative, naming the value.
    fn check(&self) -> Result<(), DemError> {
        let bad = |m: String| Err(DemError::Config(m));
        match *self {
            WallMotion::Fixed => Ok(()),
            WallMotion::Velocity(v) if !v.is_finite() => {
                bad(format!("wall velocity {v:?} m/s is not finite"))
            }
            WallMotion::Oscillate { amplitude, .. } if !amplitude.is_finite() => bad(format!(
                "wall oscillation amplitude {amplitude:?} m is not finite"
            )),
            WallMotion::Oscillate { frequency_hz, .. }
                if !(frequency_hz.is_finite() && frequency_hz >= 0.0) =>
            {
                bad(format!(
                    "wall oscillation frequency {frequency_hz} Hz is not finite and non-negative"
                ))
            }
            _ => Ok(()),
        }
    }
}

/// A plane wall {x : (x − point(t))·normal ≥ 0 is inside}, rigid or of a material and
/// orientation, fixed or moving ([`WallMotion`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Wall {
    /// The point at time 0 (m), point₀ of the motion.
    pub point: DVec3,
    /// Unit normal pointing into the domain.
    pub normal: DVec3,
    /// `None`: rigid (zero compliance). Otherwise a material index and the wall's orientation.
    pub material: Option<(u16, DQuat)>,
    /// How the point moves with the world's time.
    pub motion: WallMotion,
}

impl Wall {
    /// The rigid, fixed plane through `point` with unit normal `normal` into the domain.
    pub fn plane(point: DVec3, normal: DVec3) -> Self {
        Self {
            point,
            normal,
            material: None,
            motion: WallMotion::Fixed,
        }
    }

    /// The rigid, fixed floor z = `z`, facing up.
    pub fn floor(z: f64) -> Self {
        Self::plane(DVec3::new(0.0, 0.0, z), DVec3::Z)
    }

    /// This wall with `motion`.
    pub fn with_motion(self, motion: WallMotion) -> Self {
        Self { motion, ..self }
    }

    /// The wall's point at time `t` (s) (point₀ itself, to the bit, when fixed).
    pub fn point_at(&self, t: f64) -> DVec3 {
        match self.motion {
            WallMotion::Fixed => self.point,
            motion => self.point + motion.at(t).0,
        }
    }

    /// The wall's velocity at time `t` (m/s).
    pub fn velocity_at(&self, t: f64) -> DVec3 {
        self.motion.at(t).1
    }

    /// Errors unless the wall's point is finite, its normal a unit vector, its material one of
    /// the `materials` defined and its motion finite (a non-negative frequency).
    pub(super) fn check(&self, materials: usize) -> Result<(), DemError> {
        if let Some((m, _)) = self.material {
            if m as usize >= materials {
                return Err(DemError::Config(format!(
                    "a wall has material {m}, but only {materials} materials are defined"
                )));
            }
        }
        if !self.point.is_finite() {
            return Err(DemError::Config(format!(
                "wall point {:?} m is not finite",
                self.point
            )));
        }
        if (self.normal.length() - 1.0).abs() > 1e-12 {
            return Err(DemError::Config(format!(
                "wall normal {:?} is not a unit vector",
                self.normal
            )));
        }
        self.motion.check()
    }

    /// The wall's crystal-from-global rotation (the identity for a rigid wall).
    pub(super) fn crystal_from_global(&self) -> DMat3 {
        self.material.map_or(DMat3::IDENTITY, |(_, q)| {
            DMat3::from_quat(q.normalize()).transpose()
        })
    }
}

/// The particles that may touch a wall before the next list build, by increasing index: those
/// whose centre was within r + skin of a wall's plane (through `points`, the walls' points now)
/// at the build (`built_at`). Between builds no particle moves more than skin/2 from its build
/// position (`NeighbourList::moved_too_far`), and the world finds this list anew whenever a wall
/// moves more than skin/2 along its normal, so the others stay more than r from every wall. A wall whose normal has a component
/// along a periodic axis would see particles jump across that seam, so then every particle is
/// near.
pub(super) fn near_walls(
    walls: &[Wall],
    points: &[DVec3],
    bx: &SimBox,
    built_at: &[DVec3],
    radius: &[f64],
    skin: f64,
) -> Vec<u32> {
    let across_seam = |w: &Wall| (0..3).any(|a| bx.periodic[a] && w.normal[a] != 0.0);
    if walls.iter().any(across_seam) {
        return (0..built_at.len() as u32).collect();
    }
    (0..built_at.len())
        .filter(|&i| {
            let reach = radius[i] + skin;
            walls.iter().zip(points).any(|(w, &point)| {
                let d = (built_at[i] - point).dot(w.normal);
                d < reach || d.is_nan()
            })
        })
        .map(|i| i as u32)
        .collect()
}

/// The composite modulus (eq 40, the wall as body 2; a rigid wall adds no compliance) of a
/// particle of material `material` and crystal-from-global rotation `rotation` against wall `w`
/// (`wall_rt` its crystal-from-global rotation), along the contact normal from the particle to
/// the wall (Pa).
pub(super) fn wall_modulus(
    mats: &[MaterialModel],
    material: u16,
    rotation: &DMat3,
    w: &Wall,
    wall_rt: &DMat3,
) -> f64 {
    let nrm = -w.normal;
    let e1 = mats[material as usize].modulus(rotation, nrm);
    match w.material {
        None => e1,
        Some((m, _)) => {
            let e2 = mats[m as usize].modulus(wall_rt, nrm);
            e1 * e2 / (e1 + e2)
        }
    }
}
