//! Checkpoints: the state that resumes a run bit-identically (the particles, time, step, the
//! first-order modulus reuse's entries of the touching pairs and its fallback's state), its byte format
//! (`magic | u32 format version | u64 payload length | bincode payload | u64 FNV-1a`), and
//! restarts.

use super::friction::{SavedTangential, SavedWallTangential};
use super::{check_box, check_particles, rotations_of, ReuseFallback, World};
use crate::error::DemError;
use crate::particles::Particles;
use crate::team::Exec;
#[cfg(doc)]
use crate::Params;

impl World {
    /// The state needed to resume a run bit-identically.
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            particles: self.particles.clone(),
            time: self.time,
            step: self.step,
            moduli: self.saved_moduli(),
            crystal_moduli: self.saved_crystal_moduli(),
            fallback: self.fallback,
            tangential: self.saved_tangential(),
            wall_tangential: self.saved_wall_tangential(),
        }
    }

    /// Resumes from a checkpoint (the materials, walls, box and parameters are the caller's),
    /// after checking its contents against this world ([`Checkpoint::check`]: the particles as
    /// [`World::new`] checks them, the time and the reuse's entries) and the periodic box against
    /// its particles; the forces are computed at once. On an error the world is unchanged.
    pub fn restore(&mut self, c: Checkpoint) -> Result<(), DemError> {
        if c.particles.len() != self.particles.len() {
            return Err(DemError::Checkpoint(format!(
                "checkpoint has {} particles, the world {}",
                c.particles.len(),
                self.particles.len()
            )));
        }
        c.check(self.materials.len())?;
        if let Some(e) = c
            .wall_tangential
            .iter()
            .find(|e| e.wall as usize >= self.walls.len())
        {
            return Err(DemError::Checkpoint(format!(
                "wall tangential history of particle {}: wall {} of {}",
                e.particle,
                e.wall,
                self.walls.len()
            )));
        }
        check_box(&self.bx, &c.particles, self.params.skin)
            .map_err(|e| DemError::Checkpoint(format!("particles: {e}")))?;
        self.crystal_from_global = rotations_of(&c.particles.orientation);
        self.particles = c.particles;
        // The checkpoint's reuse entries belong to these orientations: nothing set before the
        // restore may drop them.
        self.changes.orientations = false;
        self.time = c.time;
        self.step = c.step;
        self.rebuild_list_with((&c.moduli, &c.crystal_moduli));
        self.set_tangential(&c.tangential, &c.wall_tangential);
        // The forces as the saved run found them (with its entries, or looking up), then the
        // fallback's choice for the next step.
        self.compute_forces_in(Exec::Rayon, c.fallback.reused_last);
        self.fallback = c.fallback;
        Ok(())
    }
}

/// A saved state.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Checkpoint {
    pub particles: Particles,
    pub time: f64,
    pub step: u64,
    /// The first-order modulus reuse's entries of the touching pairs
    /// ([`Params::modulus_refresh_angle`]; empty without it).
    pub moduli: Vec<SavedModulus>,
    /// The same entries keyed by both bodies' crystal-frame normals, which the reuse keeps
    /// instead while the bodies turn ([`Params::turning`]; empty otherwise).
    pub crystal_moduli: Vec<SavedCrystalModulus>,
    /// Where the reuse's fallback stood ([`ReuseFallback`]).
    pub fallback: ReuseFallback,
    /// The friction's committed tangential histories of touching pairs and wall contacts
    /// ([`crate::Params::friction`]; empty without it).
    pub tangential: Vec<SavedTangential>,
    pub wall_tangential: Vec<SavedWallTangential>,
}

/// The layout of version 4, before [`Checkpoint::crystal_moduli`].
#[derive(serde::Serialize, serde::Deserialize)]
struct CheckpointV4 {
    particles: Particles,
    time: f64,
    step: u64,
    moduli: Vec<SavedModulus>,
    fallback: ReuseFallback,
    tangential: Vec<SavedTangential>,
    wall_tangential: Vec<SavedWallTangential>,
}

/// The layout of versions 2 and 3, before [`Checkpoint::fallback`].
#[derive(serde::Deserialize)]
struct CheckpointV3 {
    particles: Particles,
    time: f64,
    step: u64,
    moduli: Vec<SavedModulus>,
}

/// One touching pair's entry of the first-order modulus reuse: the pair (i < j), the normal the
/// entry expands about (its lookups were made along it; it lies on a grid of step 1/32767 and is
/// unit only to 2.6e-5), and the composite modulus Ẽ* (Pa) and its gradient on the sphere
/// (Pa/rad) there, as the world stores them (the `reuse` module's encoding: values off its grid
/// are dropped at restore, and the pair is looked up afresh).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SavedModulus {
    pub i: u32,
    pub j: u32,
    pub normal: [f32; 3],
    pub gradient: [f32; 3],
    pub modulus: f64,
}

/// One touching pair's entry of the first-order modulus reuse while the bodies turn: the pair
/// (i < j), each body's crystal-frame normal the entry expands about (on the grid of
/// [`SavedModulus::normal`]), the composite modulus Ẽ* (Pa) and its gradients with respect to
/// the two normals (Pa/rad), and with a crystal's tangential tensor both bodies' stick
/// compliances reused with it (crystal-frame Voigt components, 1/Pa).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SavedCrystalModulus {
    pub i: u32,
    pub j: u32,
    pub normals: [[f32; 3]; 2],
    pub gradients: [[f32; 3]; 2],
    pub modulus: f64,
    pub compliance: Option<[[f32; 6]; 2]>,
}

const CHECKPOINT_MAGIC: &[u8; 8] = b"ANISOCKP";
/// Version 2 added [`Checkpoint::moduli`]; version 3 (same layout) stores them in the 16-byte
/// encoding of the `reuse` module; version 4 adds [`Checkpoint::fallback`] and the friction's histories. Version 2 files are
/// read with their moduli dropped (their pairs are looked up afresh at the next step, which is
/// exact); version 2 and 3 files with the reuse on (the only mode they knew). Version 5 adds
/// [`Checkpoint::crystal_moduli`] (earlier versions had no reuse while bodies turned).
const CHECKPOINT_VERSION: u32 = 5;

impl Checkpoint {
    /// Errors (naming the field, the particle or entry, and the value) unless the contents are
    /// consistent for a world of `materials` materials: the particles as [`World::new`] checks
    /// them (one entry per particle in every array, finite positions and velocities, finite
    /// positive radii and masses, unit orientations, finite angular velocities, material indices
    /// below `materials`), a finite non-negative time, and reuse entries of distinct pairs
    /// i < j < N with finite values, a positive modulus and a normal of unit length (to 1e-3),
    /// and none if the fallback says the last step looked up every modulus. A checksum guards against damage in transit, not against contents that were wrong when
    /// written; [`World::restore`] calls this first.
    pub fn check(&self, materials: usize) -> Result<(), DemError> {
        let bad = |m: String| Err(DemError::Checkpoint(m));
        check_particles(&self.particles, materials).or_else(|e| match e {
            DemError::Config(m) => bad(format!("particles: {m}")),
            e => Err(e),
        })?;
        if !(self.time.is_finite() && self.time >= 0.0) {
            return bad(format!(
                "time {} s is not finite and non-negative",
                self.time
            ));
        }
        let entries = self.moduli.len() + self.crystal_moduli.len();
        if !self.fallback.reused_last && entries > 0 {
            return bad(format!(
                "{entries} modulus reuse entries, but the fallback says the last step looked up \
                 every modulus (reused_last = false), which keeps none"
            ));
        }
        if !self.moduli.is_empty() && !self.crystal_moduli.is_empty() {
            return bad(format!(
                "{} modulus reuse entries keyed by the normal and {} keyed by crystal-frame \
                 normals: a run keeps one kind",
                self.moduli.len(),
                self.crystal_moduli.len()
            ));
        }
        let n = self.particles.len();
        let mut pairs = std::collections::HashSet::with_capacity(entries);
        let plain = self.moduli.iter().map(|e| {
            let (normal, gradient) = (std::slice::from_ref(&e.normal), &[e.gradient][..]);
            (
                e.i,
                e.j,
                normal.to_vec(),
                gradient.to_vec(),
                e.modulus,
                None,
            )
        });
        let crystal = self.crystal_moduli.iter().map(|e| {
            let (normals, gradients) = (e.normals.to_vec(), e.gradients.to_vec());
            (e.i, e.j, normals, gradients, e.modulus, e.compliance)
        });
        for (k, (i, j, normals, gradients, modulus, compliance)) in plain.chain(crystal).enumerate()
        {
            let at = |what: String| bad(format!("modulus reuse entry {k} (pair {i}, {j}): {what}"));
            if !(i < j && (j as usize) < n) {
                return at(format!("not a pair i < j < {n} of particles"));
            }
            if !pairs.insert((i, j)) {
                return at("a second entry for this pair".into());
            }
            for normal in normals.into_iter().map(glam::Vec3::from_array) {
                if !(normal.is_finite() && (normal.length() - 1.0).abs() <= 1e-3) {
                    return at(format!("normal {normal:?} is not a unit vector"));
                }
            }
            for gradient in gradients {
                if !glam::Vec3::from_array(gradient).is_finite() {
                    return at(format!("gradient {gradient:?} Pa/rad is not finite"));
                }
            }
            if !(modulus.is_finite() && modulus > 0.0) {
                return at(format!("modulus {modulus} Pa is not finite and positive"));
            }
            // A compliance's diagonal (the first three Voigt components) is positive.
            if let Some(c) = compliance
                .iter()
                .flatten()
                .find(|c| !(c.iter().all(|x| x.is_finite()) && c[..3].iter().all(|&x| x > 0.0)))
            {
                return at(format!(
                    "stick compliance {c:?} 1/Pa is not finite with a positive diagonal"
                ));
            }
        }
        for (k, e) in self.tangential.iter().enumerate() {
            if !(e.i < e.j && (e.j as usize) < n) {
                return bad(format!(
                    "tangential history {k} (pair {}, {}): not a pair i < j < {n} of particles",
                    e.i, e.j
                ));
            }
            if !e.displacement.iter().all(|x| x.is_finite()) {
                return bad(format!(
                    "tangential history {k} (pair {}, {}): displacement {:?} m is not finite",
                    e.i, e.j, e.displacement
                ));
            }
        }
        for (k, e) in self.wall_tangential.iter().enumerate() {
            if (e.particle as usize) >= n || !e.displacement.iter().all(|x| x.is_finite()) {
                return bad(format!(
                    "wall tangential history {k} (particle {}, wall {}): not a particle below {n} \
                     with a finite displacement ({:?} m)",
                    e.particle, e.wall, e.displacement
                ));
            }
        }
        Ok(())
    }

    /// `magic | u32 format version | u64 payload length | bincode payload | u64 FNV-1a`.
    pub fn to_bytes(&self) -> Vec<u8> {
        let payload =
            bincode::serde::encode_to_vec(self, bincode::config::standard()).expect("encodes");
        let mut out = CHECKPOINT_MAGIC.to_vec();
        out.extend_from_slice(&CHECKPOINT_VERSION.to_le_bytes());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&payload);
        out.extend_from_slice(&contact_table::format::fnv1a(&payload).to_le_bytes());
        out
    }

    pub fn from_bytes(b: &[u8]) -> Result<Self, DemError> {
        let bad = |m: &str| DemError::Checkpoint(m.to_string());
        if b.len() < 20 || &b[..8] != CHECKPOINT_MAGIC {
            return Err(bad("not a checkpoint file (bad magic bytes)"));
        }
        let version = u32::from_le_bytes(b[8..12].try_into().unwrap());
        if !(2..=CHECKPOINT_VERSION).contains(&version) {
            return Err(bad(&format!(
                "checkpoint format version {version} is not supported (this build reads versions 2 \
                 to {CHECKPOINT_VERSION}; files written before version 2 carry no version and read as a \
                 large number)"
            )));
        }
        let len = u64::from_le_bytes(b[12..20].try_into().unwrap()) as usize;
        if b.len().checked_sub(28) != Some(len) {
            return Err(bad(&format!(
                "checkpoint is truncated or padded: {} bytes, expected {}",
                b.len(),
                28 + len
            )));
        }
        let payload = &b[20..20 + len];
        let stored = u64::from_le_bytes(b[20 + len..].try_into().unwrap());
        if contact_table::format::fnv1a(payload) != stored {
            return Err(bad("checkpoint is corrupted (checksum mismatch)"));
        }
        let undecodable =
            |e: bincode::error::DecodeError| bad(&format!("checkpoint cannot be decoded: {e}"));
        if version == CHECKPOINT_VERSION {
            let (c, _): (Checkpoint, usize) =
                bincode::serde::decode_from_slice(payload, bincode::config::standard())
                    .map_err(undecodable)?;
            return Ok(c);
        }
        if version == 4 {
            let (c, _): (CheckpointV4, usize) =
                bincode::serde::decode_from_slice(payload, bincode::config::standard())
                    .map_err(undecodable)?;
            return Ok(Checkpoint {
                particles: c.particles,
                time: c.time,
                step: c.step,
                moduli: c.moduli,
                crystal_moduli: vec![],
                fallback: c.fallback,
                tangential: c.tangential,
                wall_tangential: c.wall_tangential,
            });
        }
        let (c, _): (CheckpointV3, usize) =
            bincode::serde::decode_from_slice(payload, bincode::config::standard())
                .map_err(undecodable)?;
        Ok(Checkpoint {
            particles: c.particles,
            time: c.time,
            step: c.step,
            moduli: if version == 2 { vec![] } else { c.moduli },
            crystal_moduli: vec![],
            fallback: ReuseFallback {
                reused_last: true,
                lookups_until: None,
                failed_tries: 0,
            },
            tangential: vec![],
            wall_tangential: vec![],
        })
    }
}

#[cfg(test)]
mod tests {
    use glam::{DQuat, DVec3};

    use super::*;
    use crate::neighbours::SimBox;
    use crate::particles::Sphere;
    use crate::world::{MaterialModel, Params};

    /// Three spheres in a row, the first two pressed together, in a world of two materials.
    fn world() -> World {
        let mut p = Particles::default();
        for x in [0.0, 0.0099, 0.05] {
            let mut s = Sphere::new(DVec3::new(x, 0.0, 0.0), 0.01, 7850.0);
            s.velocity = DVec3::new(-x, 0.0, 0.0);
            p.push(s);
        }
        let mats = vec![MaterialModel::Isotropic { e_star: 2e8 }; 2];
        let bx = SimBox {
            lo: DVec3::splat(-1.0),
            hi: DVec3::splat(1.0),
            periodic: [false; 3],
        };
        let params = Params {
            gravity: DVec3::ZERO,
            allow_unstable_dt: true,
            ..Params::default()
        };
        World::new(p, mats, vec![], bx, params).unwrap()
    }

    /// An alteration of a decoded checkpoint.
    type Alter = Box<dyn Fn(&mut Checkpoint)>;

    /// A version-4 file (before entries keyed by crystal-frame normals) reads with everything it
    /// holds and no such entries.
    #[test]
    fn version_4_checkpoints_read_without_crystal_entries() {
        let mut w = world();
        w.run(3).unwrap();
        let c = w.checkpoint();
        let v4 = CheckpointV4 {
            particles: c.particles.clone(),
            time: c.time,
            step: c.step,
            moduli: vec![entry(0, 1)],
            fallback: c.fallback,
            tangential: vec![SavedTangential {
                i: 0,
                j: 1,
                displacement: [1e-7, 0.0, 0.0],
            }],
            wall_tangential: vec![],
        };
        let payload =
            bincode::serde::encode_to_vec(&v4, bincode::config::standard()).expect("encodes");
        let mut bytes = CHECKPOINT_MAGIC.to_vec();
        bytes.extend_from_slice(&4u32.to_le_bytes());
        bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        bytes.extend_from_slice(&payload);
        bytes.extend_from_slice(&contact_table::format::fnv1a(&payload).to_le_bytes());
        let read = Checkpoint::from_bytes(&bytes).unwrap();
        let expected = Checkpoint {
            moduli: v4.moduli,
            crystal_moduli: vec![],
            tangential: v4.tangential,
            ..c
        };
        assert_eq!(read, expected);
    }

    fn crystal_entry(i: u32, j: u32) -> SavedCrystalModulus {
        SavedCrystalModulus {
            i,
            j,
            normals: [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
            gradients: [[0.0, 1e9, 0.0], [0.0; 3]],
            modulus: 1e11,
            compliance: None,
        }
    }

    fn entry(i: u32, j: u32) -> SavedModulus {
        SavedModulus {
            i,
            j,
            normal: [1.0, 0.0, 0.0],
            gradient: [0.0; 3],
            modulus: 1e8,
        }
    }

    /// Each alteration of a good checkpoint, re-encoded with a valid checksum, is refused by
    /// `restore` with a checkpoint error containing the words given (never a panic), and leaves
    /// the world as it was; the good checkpoint restores.
    #[test]
    fn restore_refuses_inconsistent_contents_by_name() {
        let mut w = world();
        w.run(3).unwrap();
        // As a world that used its reuse entries at the last step (these isotropic spheres need
        // none), so that the entries below are checked themselves.
        let mut good = w.checkpoint();
        good.fallback.reused_last = true;
        let mut cases: Vec<(Alter, &[&str])> = vec![
            (
                Box::new(|c| {
                    c.moduli = vec![entry(0, 1)];
                    c.fallback.reused_last = false;
                }),
                &["1 modulus reuse entries", "reused_last = false"],
            ),
            (
                Box::new(|c| {
                    c.particles.radius.pop();
                }),
                &["different lengths", "radius"],
            ),
            (
                Box::new(|c| {
                    c.particles.mass.push(1.0);
                }),
                &["different lengths", "mass"],
            ),
            (
                Box::new(|c| {
                    c.particles.orientation.clear();
                }),
                &["different lengths"],
            ),
            (
                Box::new(|c| c.particles.material[1] = 2),
                &["particle 1", "material 2", "2 materials"],
            ),
            (
                Box::new(|c| c.particles.mass[2] = -1.0),
                &["particle 2", "mass -1 kg"],
            ),
            (
                Box::new(|c| c.particles.mass[0] = f64::INFINITY),
                &["particle 0", "mass inf"],
            ),
            (
                Box::new(|c| c.particles.radius[1] = 0.0),
                &["particle 1", "radius 0 m"],
            ),
            (
                Box::new(|c| c.particles.radius[1] = f64::NAN),
                &["particle 1", "radius NaN"],
            ),
            (
                Box::new(|c| c.particles.position[0].y = f64::NAN),
                &["particle 0", "position"],
            ),
            (
                Box::new(|c| c.particles.velocity[2].z = f64::INFINITY),
                &["particle 2", "velocity"],
            ),
            (
                Box::new(|c| c.particles.orientation[1] = DQuat::from_xyzw(0.0, 0.0, 0.0, 2.0)),
                &["particle 1", "not a unit quaternion"],
            ),
            (
                Box::new(|c| c.particles.angular_velocity[0].x = f64::NAN),
                &["particle 0", "angular velocity"],
            ),
            (Box::new(|c| c.time = f64::NAN), &["time NaN"]),
            (Box::new(|c| c.time = -1.0), &["time -1"]),
            (
                Box::new(|c| c.moduli = vec![entry(1, 0)]),
                &["entry 0", "pair 1, 0", "i < j < 3"],
            ),
            (
                Box::new(|c| c.moduli = vec![entry(0, 3)]),
                &["pair 0, 3", "i < j < 3"],
            ),
            (Box::new(|c| c.moduli = vec![entry(1, 1)]), &["pair 1, 1"]),
            (
                Box::new(|c| c.moduli = vec![entry(0, 1), entry(1, 2), entry(0, 1)]),
                &["entry 2", "second entry"],
            ),
            (
                Box::new(|c| {
                    c.moduli = vec![SavedModulus {
                        modulus: -5.0,
                        ..entry(0, 1)
                    }]
                }),
                &["modulus -5 Pa"],
            ),
            (
                Box::new(|c| {
                    c.moduli = vec![SavedModulus {
                        modulus: f64::NAN,
                        ..entry(0, 1)
                    }]
                }),
                &["modulus NaN"],
            ),
            (
                Box::new(|c| {
                    c.moduli = vec![SavedModulus {
                        normal: [0.5, 0.0, 0.0],
                        ..entry(0, 1)
                    }]
                }),
                &["normal", "not a unit vector"],
            ),
            (
                Box::new(|c| {
                    c.moduli = vec![SavedModulus {
                        normal: [f32::NAN, 0.0, 0.0],
                        ..entry(0, 1)
                    }]
                }),
                &["normal"],
            ),
            (
                Box::new(|c| {
                    c.moduli = vec![SavedModulus {
                        gradient: [0.0, f32::INFINITY, 0.0],
                        ..entry(0, 1)
                    }]
                }),
                &["gradient"],
            ),
            (
                Box::new(|c| {
                    c.moduli = vec![entry(0, 1)];
                    c.crystal_moduli = vec![crystal_entry(1, 2)];
                }),
                &[
                    "1 modulus reuse entries keyed by the normal",
                    "a run keeps one kind",
                ],
            ),
            (
                Box::new(|c| c.crystal_moduli = vec![crystal_entry(0, 1), crystal_entry(0, 1)]),
                &["entry 1", "pair 0, 1", "second entry"],
            ),
            (
                Box::new(|c| {
                    c.crystal_moduli = vec![SavedCrystalModulus {
                        normals: [[1.0, 0.0, 0.0], [0.0, 0.3, 0.0]],
                        ..crystal_entry(0, 2)
                    }]
                }),
                &["pair 0, 2", "normal", "not a unit vector"],
            ),
            (
                Box::new(|c| {
                    c.crystal_moduli = vec![SavedCrystalModulus {
                        gradients: [[0.0; 3], [f32::NAN, 0.0, 0.0]],
                        ..crystal_entry(0, 2)
                    }]
                }),
                &["pair 0, 2", "gradient"],
            ),
            (
                Box::new(|c| {
                    c.crystal_moduli = vec![SavedCrystalModulus {
                        compliance: Some([[1e-12, 1e-12, -1e-12, 0.0, 0.0, 0.0]; 2]),
                        ..crystal_entry(0, 2)
                    }]
                }),
                &["pair 0, 2", "stick compliance", "positive diagonal"],
            ),
        ];
        // A periodic box too narrow for the checkpoint's radii.
        cases.push((
            Box::new(|c| c.particles.radius[0] = 0.6),
            &["particles", "periodic box"],
        ));
        for (k, (alter, words)) in cases.iter().enumerate() {
            let mut c = Checkpoint::from_bytes(&good.to_bytes()).unwrap();
            alter(&mut c);
            let c = Checkpoint::from_bytes(&c.to_bytes()).unwrap();
            let mut target = world();
            if k + 1 == cases.len() {
                target.bx.periodic = [true, true, false];
            }
            let at_start = target.particles().clone();
            let e = (target.restore(c).err()).unwrap_or_else(|| panic!("case {k} restored"));
            let m = e.to_string();
            assert!(matches!(e, DemError::Checkpoint(_)), "case {k}: {m}");
            for word in *words {
                assert!(m.contains(word), "case {k}: {m:?} lacks {word:?}");
            }
            assert_eq!(target.particles(), &at_start, "case {k}");
        }
        // The good one (and valid entries of distinct pairs) restores.
        let mut c = good.clone();
        c.moduli = vec![entry(0, 1), entry(1, 2)];
        let mut target = world();
        target.restore(c).unwrap();
        target.restore(good).unwrap();
        assert_eq!(target.particles(), w.particles());
        assert_ne!(
            target.particles(),
            world().particles(),
            "moved since the start"
        );
    }
}
