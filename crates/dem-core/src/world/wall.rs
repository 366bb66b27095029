//! Plane walls: their description and checks, which particles may touch them before the next
//! list build, and the composite modulus of a particle against a wall (eq 40 with the wall as
//! body 2; a rigid wall adds no compliance). The wall contact law itself (eq 58 with R* = R and
//! the damping of eq 59) is pass 2's ([`super::force`]).

use glam::{DMat3, DQuat, DVec3};

use super::material::MaterialModel;
use crate::error::DemError;
use crate::neighbours::SimBox;

/// At most this many walls (a particle's wall reactions are kept in one slot per wall).
pub(super) const MAX_WALLS: usize = 8;

/// A plane wall {x : (x − point)·normal ≥ 0 is inside}, rigid or of a material and orientation.
#[derive(Clone, Debug, PartialEq)]
pub struct Wall {
    pub point: DVec3,
    /// Unit normal pointing into the domain.
    pub normal: DVec3,
    /// `None`: rigid (zero compliance). Otherwise a material index and the wall's orientation.
    pub material: Option<(u16, DQuat)>,
}

impl Wall {
    /// The rigid floor z = `z`, facing up.
    pub fn floor(z: f64) -> Self {
        Self {
            point: DVec3::new(0.0, 0.0, z),
            normal: DVec3::Z,
            material: None,
        }
    }

    /// Errors unless the wall's point is finite, its normal a unit vector and its material one
    /// of the `materials` defined.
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
        Ok(())
    }

    /// The wall's crystal-from-global rotation (the identity for a rigid wall).
    pub(super) fn crystal_from_global(&self) -> DMat3 {
        self.material.map_or(DMat3::IDENTITY, |(_, q)| {
            DMat3::from_quat(q.normalize()).transpose()
        })
    }
}

/// The particles that may touch a wall before the next list build, by increasing index: those
/// whose centre was within r + skin of a wall's plane at the build (`built_at`). Between builds
/// no particle moves more than skin/2 from its build position (`NeighbourList::moved_too_far`),
/// so the others stay more than r + skin/2 from every wall. A wall whose normal has a component
/// along a periodic axis would see particles jump across that seam, so then every particle is
/// near.
pub(super) fn near_walls(
    walls: &[Wall],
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
            walls.iter().any(|w| {
                let d = (built_at[i] - w.point).dot(w.normal);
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
