//! The contact law one pair at a time: eq 40 for the composite modulus (with the first-order
//! modulus reuse where it is on), eq 58 for the elastic force, eq 59 for the damping and eq 57 for their sum, never negative. Used by
//! pass 1 when the particles are of several materials and by [`World::pair_forces`]; it does the
//! batched law's operations ([`super::batch`]), so it gives the same values.

use contact_table::law::sphere_force;
use glam::{DMat3, DVec3};

use crate::neighbours::{MinimumImage, NeighbourList};
use crate::particles::Particles;
use crate::reuse::{CrystalModulusCache, EntryMut, ModulusCache};
use crate::world::material::MaterialModel;
#[cfg(doc)]
use crate::World;

/// The law one pair at a time, for particles of several materials (pass 1) and for
/// [`World::pair_forces`]: the same operations as the batched pass, so the same values.
pub(super) struct PairLaw<'a> {
    pub(super) p: &'a Particles,
    /// Rᵀ of each particle's orientation (global → crystal).
    pub(super) crystal_from_global: &'a [DMat3],
    pub(super) list: &'a NeighbourList,
    pub(super) mats: &'a [MaterialModel],
    pub(super) image: MinimumImage,
    pub(super) gamma: f64,
    /// Largest sane overlap as a fraction of the smaller radius.
    pub(super) frac: f64,
    pub(super) refresh2: f64,
    pub(super) excess: &'a std::sync::atomic::AtomicBool,
}

/// A touching pair's normal force as [`PairLaw::force`] finds it.
pub(super) struct PairForce {
    /// Unit normal from the owner i to the partner j.
    pub(super) n: DVec3,
    /// Overlap and composite radius (m).
    pub(super) delta: f64,
    pub(super) r_eff: f64,
    /// The normal force's magnitude (N): n f_n on j, −n f_n on i.
    pub(super) f_n: f64,
    /// Whether the pair's cache entry was refreshed.
    pub(super) refreshed: bool,
    /// Whether its modulus came from an entry keyed by crystal-frame normals (whose lookup
    /// points the reused stick compliances share, `TangentInput::reused_compliance`).
    pub(super) crystal_entry: bool,
}

impl PairLaw<'_> {
    /// Pair k's normal force, or None when the pair does not touch (its cache entry, if any, is
    /// then zeroed: an entry lives only while its pair touches). Eq 40 for the composite
    /// modulus, eq 58 with damping (eq 59).
    pub(super) fn force(&self, k: usize, cache: Option<EntryMut>) -> Option<PairForce> {
        let (p, mats) = (self.p, self.mats);
        let (i, j) = (self.list.owner[k] as usize, self.list.partner[k] as usize);
        let d = self.image.delta(p.position[i], p.position[j]);
        let dist2 = d.length_squared();
        let rsum = p.radius[i] + p.radius[j];
        if dist2 >= rsum * rsum {
            match cache {
                Some(EntryMut::Global(c)) => *c = ModulusCache::default(),
                Some(EntryMut::Crystal(c)) => *c = CrystalModulusCache::default(),
                None => {}
            }
            return None;
        }
        let dist = dist2.sqrt();
        let delta = rsum - dist;
        if delta > self.frac * p.radius[i].min(p.radius[j]) {
            self.excess
                .store(true, std::sync::atomic::Ordering::Relaxed);
        }
        // As the batched pass: one division, then three products.
        let nrm = d * (1.0 / dist);
        let (m1, m2) = (&mats[p.material[i] as usize], &mats[p.material[j] as usize]);
        let (r1, r2) = (&self.crystal_from_global[i], &self.crystal_from_global[j]);
        // Two isotropic bodies need no reuse (and their modulus is exact without it).
        let isotropic = |m: &MaterialModel| matches!(m, MaterialModel::Isotropic { .. });
        let mut refreshed = false;
        let mut crystal_entry = false;
        let e = match cache.filter(|_| !(isotropic(m1) && isotropic(m2))) {
            None => {
                let (e1, e2) = (m1.modulus(r1, nrm), m2.modulus(r2, nrm));
                e1 * e2 / (e1 + e2)
            }
            Some(EntryMut::Global(c)) => c.reuse([nrm], self.refresh2).unwrap_or_else(|| {
                let value;
                (*c, value) = ModulusCache::fresh(nrm, |at| {
                    (
                        m1.modulus_and_gradient(r1, at),
                        m2.modulus_and_gradient(r2, at),
                    )
                });
                refreshed = true;
                value
            }),
            Some(EntryMut::Crystal(c)) => {
                crystal_entry = true;
                let keys = CrystalModulusCache::keys(nrm, r1, r2);
                c.reuse(keys, self.refresh2).unwrap_or_else(|| {
                    let value;
                    (*c, value) = CrystalModulusCache::fresh(keys, |[a1, a2]| {
                        (
                            m1.crystal_modulus_and_gradient(a1),
                            m2.crystal_modulus_and_gradient(a2),
                        )
                    });
                    refreshed = true;
                    value
                })
            }
        };
        let r_eff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
        let (fe, _) = sphere_force(e, r_eff, delta);
        let delta_dot = -(p.velocity[j] - p.velocity[i]).dot(nrm);
        let f_n = (fe + self.gamma * delta_dot).max(0.0);
        Some(PairForce {
            n: nrm,
            delta,
            r_eff,
            f_n,
            refreshed,
            crystal_entry,
        })
    }
}
