//! Verlet-list rebuilds and what depends on the list: the first-order modulus reuse's entries
//! and the friction's tangential histories (keyed by pair index) carried over to the pairs' new
//! indices, so that a rebuild never changes a modulus or a history (the determinism invariant of
//! `force`), and the particles near the walls.

use glam::DVec3;

use super::checkpoint::{SavedCrystalModulus, SavedModulus};
use super::force::Segments;
use super::wall::near_walls;
use super::World;
use crate::neighbours::NeighbourList;
use crate::reuse::{CrystalModulusCache, ModulusCache, StickCache};

impl World {
    /// A new Verlet list at the current positions, and what depends on it: the modulus cache
    /// (keyed by pair index) carries its entries over to the pairs' new indices, and the
    /// near-wall list is found anew. Counted in [`World::list_builds`].
    pub(super) fn rebuild_list(&mut self) {
        let entries = (self.saved_moduli(), self.saved_crystal_moduli());
        let (pairs, walls) = (self.saved_tangential(), self.saved_wall_tangential());
        let builds = self.list.builds;
        self.rebuild_list_with((&entries.0, &entries.1));
        self.set_tangential(&pairs, &walls);
        self.list.builds = builds + 1;
    }

    /// [`World::rebuild_list`] with the modulus cache set from `entries` (keyed by the global
    /// normal, by the crystal-frame normals; those of pairs that are not in the new list are
    /// dropped: they were not touching, so their entries were zero).
    pub(super) fn rebuild_list_with(
        &mut self,
        (entries, crystal): (&[SavedModulus], &[SavedCrystalModulus]),
    ) {
        self.list = NeighbourList::build(
            &self.bx,
            &self.particles.position,
            &self.particles.radius,
            self.params.skin,
        );
        self.segments = Segments::of(&self.list);
        // (Zeroed sums in the new layout at the next force computation.)
        self.spill_buf.clear();
        self.cache_buf.clear();
        self.crystal_cache_buf.clear();
        // The masks are found anew from the entries at the next force computation.
        self.touch_buf.clear();
        // An entry that does not decode (from another encoding) is dropped: the pair is then
        // looked up afresh, which is exact.
        let widen = |v: [f32; 3]| DVec3::from_array(v.map(f64::from));
        if !entries.is_empty() {
            self.cache_buf = by_pair(
                &self.list,
                entries.iter().map(|e| {
                    let entry = ModulusCache::from_physical(
                        [widen(e.normal)],
                        e.modulus,
                        [widen(e.gradient)],
                    );
                    ((e.i, e.j), entry)
                }),
            );
        }
        self.stick_buf.clear();
        if !crystal.is_empty() {
            // With a crystal's tangential tensor an entry without compliances is dropped too.
            let tensor = self.params.reuse_keeps_compliances();
            self.crystal_cache_buf = by_pair(
                &self.list,
                crystal.iter().map(|e| {
                    let entry = CrystalModulusCache::from_physical(
                        e.normals.map(widen),
                        e.modulus,
                        e.gradients.map(widen),
                    );
                    let entry = entry.filter(|_| !tensor || e.compliance.is_some());
                    ((e.i, e.j), entry)
                }),
            );
            if tensor {
                let sticks = crystal.iter().map(|e| {
                    let stick = e.compliance.map(StickCache::from_saved);
                    ((e.i, e.j), stick)
                });
                self.stick_buf = by_pair(&self.list, sticks);
            }
        }
        self.refresh_near_walls();
    }

    /// The modulus cache's entries keyed by the global normal, by pair (empty without them).
    pub(super) fn saved_moduli(&self) -> Vec<SavedModulus> {
        let list = &self.list;
        (self.cache_buf.iter().enumerate())
            .filter(|(_, c)| c.is_set())
            .map(|(k, c)| {
                let ([normal], modulus, [gradient]) = c.to_physical();
                SavedModulus {
                    i: list.owner[k],
                    j: list.partner[k],
                    normal: normal.as_vec3().to_array(),
                    gradient: gradient.as_vec3().to_array(),
                    modulus,
                }
            })
            .collect()
    }

    /// The modulus cache's entries keyed by the crystal-frame normals, by pair (empty without
    /// them).
    pub(super) fn saved_crystal_moduli(&self) -> Vec<SavedCrystalModulus> {
        let list = &self.list;
        let narrow = |v: DVec3| v.as_vec3().to_array();
        (self.crystal_cache_buf.iter().enumerate())
            .filter(|(_, c)| c.is_set())
            .map(|(k, c)| {
                let (normals, modulus, gradients) = c.to_physical();
                SavedCrystalModulus {
                    i: list.owner[k],
                    j: list.partner[k],
                    normals: normals.map(narrow),
                    gradients: gradients.map(narrow),
                    modulus,
                    compliance: self.stick_buf.get(k).map(|s| s.to_saved()),
                }
            })
            .collect()
    }

    /// The near-wall list for the current walls (where they are at the world's time) and list,
    /// with every wall reaction zeroed (pass 2 writes only those of near particles).
    pub(super) fn refresh_near_walls(&mut self) {
        self.move_walls();
        self.near_wall_point.clone_from(&self.wall_point);
        self.near_wall = near_walls(
            &self.walls,
            &self.wall_point,
            &self.bx,
            &self.list.built_at,
            &self.particles.radius,
            self.list.skin,
        );
        self.near_wall_e_valid = false;
        let stride = self.walls.len().max(1);
        self.wall_buf.clear();
        self.wall_buf
            .resize(self.particles.len() * stride, DVec3::ZERO);
    }
}

/// One value per pair of `list`: the given value of its pair (i, j), or the default (an unset
/// entry).
fn by_pair<T: Copy + Default>(
    list: &NeighbourList,
    entries: impl Iterator<Item = ((u32, u32), Option<T>)>,
) -> Vec<T> {
    let by_pair: std::collections::HashMap<(u32, u32), T> =
        entries.filter_map(|(pair, e)| Some((pair, e?))).collect();
    (0..list.pairs())
        .map(|k| {
            let key = (list.owner[k], list.partner[k]);
            by_pair.get(&key).copied().unwrap_or_default()
        })
        .collect()
}
