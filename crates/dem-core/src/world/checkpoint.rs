//! Checkpoints: the state that resumes a run bit-identically (the particles, time, step and the
//! first-order modulus reuse's entries of the touching pairs), its byte format
//! (`magic | u32 format version | u64 payload length | bincode payload | u64 FNV-1a`), and
//! restarts.

use super::{check_box, check_particles, rotations_of, World};
use crate::error::DemError;
use crate::particles::Particles;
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
        }
    }

    /// Resumes from a checkpoint (the materials, walls, box and parameters are the caller's),
    /// after checking its particles (and the periodic box against them) as [`World::new`] does;
    /// the forces are computed at once.
    pub fn restore(&mut self, c: Checkpoint) -> Result<(), DemError> {
        if c.particles.len() != self.particles.len() {
            return Err(DemError::Checkpoint(format!(
                "checkpoint has {} particles, the world {}",
                c.particles.len(),
                self.particles.len()
            )));
        }
        check_particles(&c.particles, self.materials.len())?;
        check_box(&self.bx, &c.particles, self.params.skin)?;
        self.crystal_from_global = rotations_of(&c.particles.orientation);
        self.particles = c.particles;
        // The checkpoint's reuse entries belong to these orientations: nothing set before the
        // restore may drop them.
        self.changes.orientations = false;
        self.time = c.time;
        self.step = c.step;
        self.rebuild_list_with(&c.moduli);
        self.compute_forces();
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

const CHECKPOINT_MAGIC: &[u8; 8] = b"ANISOCKP";
/// Version 2 added [`Checkpoint::moduli`]; version 3 (same layout) stores them in the 16-byte
/// encoding of the `reuse` module. Version 2 files are read with their moduli dropped (their
/// pairs are looked up afresh at the next step, which is exact).
const CHECKPOINT_VERSION: u32 = 3;

impl Checkpoint {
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
        if version != CHECKPOINT_VERSION && version != 2 {
            return Err(bad(&format!(
                "checkpoint format version {version} is not supported (this build reads versions 2 \
                 and {CHECKPOINT_VERSION}; files written before version 2 carry no version and read as a \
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
        let (mut c, _): (Checkpoint, usize) =
            bincode::serde::decode_from_slice(payload, bincode::config::standard())
                .map_err(|e| bad(&format!("checkpoint cannot be decoded: {e}")))?;
        if version == 2 {
            c.moduli.clear();
        }
        Ok(c)
    }
}
