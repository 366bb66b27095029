//! The force kernel: eqs 56–59 with the table-based normal law (eq 58), composite moduli by
//! eq 40, normal damping by eq 59, walls as body 2 and gravity, for every particle.
//!
//! # Determinism
//!
//! The invariant every part of the kernel keeps, stated here once: **a particle's force is the
//! same bits whatever the number of threads, whichever non-touching pairs the Verlet list holds
//! (its skin, when it was rebuilt) and across checkpoint restarts.** How:
//!
//! - Pass 1 ([`segments`]) runs over the candidate pairs in segments of particles that depend on
//!   the number of particles only. Each touching pair's force is computed once and added to both
//!   particles' running sums, every particle receiving its pairs by increasing partner index.
//!   Non-touching pairs add nothing, so the sums do not depend on the list.
//! - A pair's force does not depend on its chunk, segment or thread: the batched law
//!   ([`batch`], one material, chunks of [`PAIR_CHUNK`] pairs) and the pair-at-a-time law
//!   ([`pair`], several materials, and [`World::pair_forces`]) do the same operations, each
//!   one correctly rounded IEEE operation per lane, so the AVX2 + FMA and portable compilations
//!   (`fast_or_portable!`) give the same bits too.
//! - Pass 2 ([`pass2`]) completes each particle's sum with the spills of earlier segments in
//!   segment order, then adds walls and gravity, particle by particle.
//! - The first-order modulus reuse keeps one entry per touching pair, keyed by the pair, carried
//!   across list rebuilds ([`super::rebuild`]) and saved in checkpoints ([`super::checkpoint`]),
//!   so neither rebuilds nor restarts change a modulus.
//!
//! - With friction, each contact's tangential force joins its normal force in the same sums, and
//!   its torques go to torque sums of the same layout ([`tangent`]); the new tangential
//!   histories are written by pair and by particle, so they do not depend on the threads either.
//!
//! Frictionless spheres feel no torque (footnote 6): without friction the kernel computes forces
//! only, by the frictionless code path.

mod batch;
mod lanes;
mod pair;
mod pass2;
mod segments;
mod tangent;

use glam::DVec3;

pub(super) use self::batch::Batch;
use self::batch::{shared_material_block, AtomicTally, ChunkInput, SharedModulus, Tally};
use self::pair::PairLaw;
use self::pass2::{pass2_block, Pass2Input, Pass2Tangent, Pass2TangentOut};
pub(super) use self::segments::Segments;
use self::segments::Sink;
use self::tangent::{PairContact, TangentInput, TangentOut};
use super::fallback::ReuseCounts;
use super::material::MaterialModel;
use super::{Changes, World};
use crate::neighbours::MinimumImage;
use crate::reuse::{CrystalModulusCache, Entries, EntryMut, ModulusCache, StickCache};
use crate::team::{block_range, Exec, Shared};

/// Pairs per chunk of the batched pass 1 (fixed, so results do not depend on the thread count;
/// at most 256, the range of the u8 slot index).
const PAIR_CHUNK: usize = 64;

/// One touching pair's contact at the last force computation ([`World::pair_contacts`]): the
/// force on the partner `j` is `normal * normal_force + tangential` (N; its opposite on the owner
/// `i < j`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairContactForce {
    pub i: usize,
    pub j: usize,
    /// Unit normal from i to j (minimum image).
    pub normal: DVec3,
    /// Overlap (m).
    pub overlap: f64,
    /// The normal force's magnitude (N), with damping, never negative.
    pub normal_force: f64,
    /// The tangential force on j (N; zero without friction).
    pub tangential: DVec3,
}

/// A particle's running sums: the force x, y, z (N), then Σ|F_ij| (N).
pub(super) type Sum4 = [f64; 4];

impl World {
    /// Forces (eqs 56–59) at the current state into [`World::force`], [`World::wall_force`]
    /// and [`World::contact_force_sum`]. A step computes them at its end; call this to see the
    /// forces of a state set by hand ([`World::set_wall`], [`World::set_params`], …) before the
    /// next step. No allocation once the buffers have the list's size.
    pub fn compute_forces(&mut self) {
        self.compute_forces_with(Exec::Rayon);
    }

    /// The forces, with the modulus reuse or without it as the fallback chose
    /// ([`super::fallback`]); returns what the fallback's next decision needs.
    pub(super) fn compute_forces_with(&mut self, exec: Exec) -> ReuseCounts {
        let reuse = self.fallback.reuse_next();
        self.compute_forces_in(exec, reuse)
    }

    /// The forces, using the modulus reuse's entries if `reuse` (and the parameters ask for it).
    pub(super) fn compute_forces_in(&mut self, exec: Exec, reuse: bool) -> ReuseCounts {
        // The changes since the last force computation first: walls set anew, or moved more than
        // skin/2 since the near-wall list was found, need a new one; orientations set anew (by
        // the caller, or every step by integrated rotations) make the reuse's entries and the
        // walls' moduli stale.
        self.move_walls();
        if self.changes.walls || self.walls_moved_too_far() {
            self.refresh_near_walls();
        }
        if self.changes.orientations {
            // (Entries keyed by crystal-frame normals follow the bodies' orientations.)
            if !self.cache_buf.is_empty() {
                self.cache_buf.clear();
                self.touch_buf.clear();
            }
            self.near_wall_e_valid = false;
        }
        self.changes = Changes::default();
        if !self.near_wall_e_valid {
            self.near_wall_e.clear();
            let len = self.near_wall.len() * self.walls.len().max(1);
            self.near_wall_e.resize(len, f64::NAN);
            self.near_wall_e_valid = true;
        }
        if self.segments.first.last() != Some(&self.particles.len()) {
            self.segments = Segments::of(&self.list);
            self.spill_buf.clear();
        }
        let p = &self.particles;
        let list = &self.list;
        // Pass 1's unchecked loads rely on this (the world builds its list for its own
        // particles, whose number never changes; checked once per step all the same).
        assert!(
            list.pairs() == 0 || (list.top as usize) < p.len(),
            "the Verlet list names particle {}, but there are {}",
            list.top,
            p.len()
        );
        let seg = &self.segments;
        let gamma = self.params.gamma_n;
        let mats = &self.materials;
        let n = p.len();
        let nw = self.walls.len();
        let refresh2 = if reuse {
            self.params.reuse_refresh2()
        } else {
            0.0
        };
        // One slot per wall and particle (one unused slot when there are no walls), sized above.
        let stride = nw.max(1);
        let frac = self.params.max_overlap_fraction;
        let excess = std::sync::atomic::AtomicBool::new(false);
        let tally = AtomicTally::default();
        let image = MinimumImage::of(&self.bx);
        // One material for every particle (the common case): pairs in chunks, contacts found four
        // at a time and their crystal-frame normals looked up together.
        let shared = match p.material.first() {
            Some(&m0) if p.material.iter().all(|&m| m == m0) => Some(match &mats[m0 as usize] {
                MaterialModel::Table(t) => SharedModulus::Table(t.as_ref()),
                MaterialModel::Isotropic { e_star } => SharedModulus::Constant(*e_star),
            }),
            _ => None,
        };
        let npairs = list.pairs();
        // The cache, when on, has one entry per pair (carried over at list rebuilds); in the
        // one-material case also a mask per chunk of the pairs whose entries are set.
        let use_cache = refresh2 > 0.0 && !matches!(shared, Some(SharedModulus::Constant(_)));
        let crystal = self.params.turning();
        // With a crystal's tangential tensor, the entries keyed by crystal-frame normals keep the
        // bodies' compliances beside them (entries without them are dropped first).
        let use_stick = use_cache && self.params.reuse_keeps_compliances();
        if use_stick && self.stick_buf.len() != npairs {
            self.crystal_cache_buf.clear();
        }
        let refill = if crystal {
            self.crystal_cache_buf.is_empty()
        } else {
            self.cache_buf.is_empty()
        };
        if refill {
            // (Masks of the other kind's entries, if any, are stale.)
            self.touch_buf.clear();
        }
        self.cache_buf.resize(
            if use_cache && !crystal { npairs } else { 0 },
            ModulusCache::default(),
        );
        self.crystal_cache_buf.resize(
            if use_cache && crystal { npairs } else { 0 },
            CrystalModulusCache::default(),
        );
        self.stick_buf
            .resize(if use_stick { npairs } else { 0 }, StickCache::default());
        let use_masks = use_cache && shared.is_some();
        let chunks = if use_masks {
            seg.chunk0[seg.count()]
        } else {
            0
        };
        if self.touch_buf.len() != chunks {
            self.touch_buf = (0..seg.count())
                .flat_map(|s| {
                    seg.pairs(list, s)
                        .step_by(PAIR_CHUNK)
                        .map(move |k0| (s, k0))
                })
                .map(|(s, k0)| {
                    let r = k0..seg.pairs(list, s).end.min(k0 + PAIR_CHUNK);
                    let set = |l: usize| match crystal {
                        false => self.cache_buf[k0 + l].is_set(),
                        true => self.crystal_cache_buf[k0 + l].is_set(),
                    };
                    r.enumerate().fold(0, |a, (l, _)| a | (set(l) as u64) << l)
                })
                .take(chunks)
                .collect();
        }
        // Pass 1 adds to zeroed sums: pass 2 leaves them zeroed, and a new layout starts zeroed.
        if self.own_buf.len() != n || self.spill_buf.len() != seg.spill0[seg.count()] {
            self.own_buf = vec![[0.0; 4]; n];
            self.spill_buf = vec![[0.0; 4]; seg.spill0[seg.count()]];
        }
        // With friction: the histories' buffers (the committed ones carried over by the list's
        // rebuilds and restores, the new ones written whole by the passes) and the torque sums.
        let friction = self.params.friction.as_ref();
        let h = &mut self.friction_histories;
        if friction.is_some() {
            h.pair.resize(npairs, DVec3::ZERO);
            h.pair_next.resize(npairs, DVec3::ZERO);
            h.wall.resize(n * stride, DVec3::ZERO);
            h.wall_next.resize(n * stride, DVec3::ZERO);
            self.torque.resize(n, DVec3::ZERO);
            if self.torque_own_buf.len() != n
                || self.torque_spill_buf.len() != seg.spill0[seg.count()]
            {
                self.torque_own_buf = vec![[0.0; 4]; n];
                self.torque_spill_buf = vec![[0.0; 4]; seg.spill0[seg.count()]];
            }
        }
        let tangent =
            friction.map(|fr| TangentInput::new(fr, p, self.params.dt, (&h.pair, &h.wall)));
        let (next_out, wall_next_out) =
            (Shared::new(&mut h.pair_next), Shared::new(&mut h.wall_next));
        let (torque_own, torque_spill) = (
            Shared::new(&mut self.torque_own_buf),
            Shared::new(&mut self.torque_spill_buf),
        );
        let (own_out, spill_out) = (
            Shared::new(&mut self.own_buf),
            Shared::new(&mut self.spill_buf),
        );
        let cache = Shared::new(&mut self.cache_buf);
        let crystal_cache = Shared::new(&mut self.crystal_cache_buf);
        let stick_out = Shared::new(&mut self.stick_buf);
        // SAFETY: called only with a segment's pair range, which no other task touches.
        let entries = |r: std::ops::Range<usize>| unsafe {
            if crystal {
                Entries::Crystal(crystal_cache.part(r))
            } else {
                Entries::Global(cache.part(r))
            }
        };
        let masks = Shared::new(&mut self.touch_buf);
        if shared.is_some() && self.batches.len() != seg.count() {
            self.batches = (0..seg.count()).map(|_| Box::default()).collect();
        }
        let batches = Shared::new(&mut self.batches);
        let ctx = ChunkInput {
            position: &p.position,
            radius: &p.radius,
            velocity: &p.velocity,
            crystal_from_global: &self.crystal_from_global,
            list,
            image,
            modulus: shared.unwrap_or(SharedModulus::Constant(0.0)),
            gamma,
            max_overlap: frac,
            refresh2,
            excess: &excess,
        };
        let law = PairLaw {
            p,
            crystal_from_global: &self.crystal_from_global,
            list,
            mats,
            image,
            gamma,
            frac,
            refresh2,
            excess: &excess,
        };
        // Pass 1: each candidate pair once, segment by segment, into the particles' sums. A block
        // runs a run of segments (a segment's result does not depend on its block): on a team one
        // or two segments per block, for rayon about 4096 pairs per task (small scenes need one).
        let pass1_segment = |s: usize| {
            let ks = seg.pairs(list, s);
            let (p0, p1) = (seg.first[s], seg.first[s + 1]);
            // SAFETY: the segments' particle ranges, spills, pair ranges and chunk ranges are
            // disjoint.
            let mut sink = unsafe {
                Sink {
                    own: own_out.part(p0..p1),
                    spill: spill_out.part(seg.spill0[s]..seg.spill0[s + 1]),
                    p0,
                    p1,
                }
            };
            // SAFETY: as above (the torque sums have the layout of the force sums).
            let mut tangent_out = tangent.as_ref().map(|_| unsafe {
                TangentOut {
                    next: next_out.part(ks.clone()),
                    k0: ks.start,
                    stick: use_stick.then(|| stick_out.part(ks.clone())),
                    torque: Sink {
                        own: torque_own.part(p0..p1),
                        spill: torque_spill.part(seg.spill0[s]..seg.spill0[s + 1]),
                        p0,
                        p1,
                    },
                }
            });
            let count = if shared.is_some() {
                // SAFETY: as above.
                let cache = use_cache.then(|| unsafe {
                    (
                        entries(ks.clone()),
                        masks.part(seg.chunk0[s]..seg.chunk0[s + 1]),
                    )
                });
                // SAFETY: as above (one scratch per segment).
                let batch = unsafe { &mut batches.part(s..s + 1)[0] };
                let t = tangent.as_ref().zip(tangent_out.as_mut());
                shared_material_block(&ctx, batch, ks, &mut sink, cache, t)
            } else {
                // SAFETY: as above.
                let mut cache = use_cache.then(|| entries(ks.clone()));
                let mut count = Tally::default();
                if let Some(out) = tangent_out.as_mut() {
                    out.next.fill(DVec3::ZERO);
                }
                for k in ks.clone() {
                    let entry = cache.as_mut().map(|c| c.entry(k - ks.start));
                    if let Some(pf) = law.force(k, entry) {
                        count.add(Tally {
                            positive: (pf.f_n > 0.0) as usize,
                            contacts: 1,
                            refreshed: pf.refreshed as usize,
                        });
                        let (i, j) = (list.owner[k] as usize, list.partner[k] as usize);
                        let mut f = pf.n * pf.f_n;
                        if let (Some(t), Some(out)) = (tangent.as_ref(), tangent_out.as_mut()) {
                            let contact = PairContact {
                                k,
                                i,
                                j,
                                n: pf.n,
                                delta: pf.delta,
                                r_eff: pf.r_eff,
                                f_n: pf.f_n,
                            };
                            let rot = &self.crystal_from_global;
                            let voigt =
                                (out.stick.as_mut()).filter(|_| pf.crystal_entry).map(|st| {
                                    let e = &mut st[k - ks.start];
                                    t.reused_compliance(&contact, rot, pf.refreshed, e)
                                });
                            let (ft, x, ti, tj) =
                                t.pair_force(contact, &p.radius, &p.velocity, rot, voigt);
                            out.next[k - ks.start] = x;
                            f += ft;
                            // SAFETY: k is one of segment s's pairs.
                            unsafe {
                                out.torque.add_each(
                                    i,
                                    j,
                                    [ti.x, ti.y, ti.z, 0.0],
                                    [tj.x, tj.y, tj.z, 0.0],
                                )
                            };
                        }
                        // SAFETY: k is one of segment s's pairs.
                        unsafe { sink.add(i, j, f, pf.f_n) };
                    }
                }
                count
            };
            tally.add(count);
        };
        let groups = exec.blocks(npairs, 4096).min(seg.count());
        exec.for_each_block(groups, &|g| {
            for s in block_range(seg.count(), groups, g, 1) {
                pass1_segment(s);
            }
        });
        // Pass 2: per particle, the spills and sums of pass 1, then walls, then gravity.
        let near_e = Shared::new(&mut self.near_wall_e);
        let input = Pass2Input {
            p,
            crystal_from_global: &self.crystal_from_global,
            segments: seg,
            own: &own_out,
            spill: &spill_out,
            walls: &self.walls,
            wall_point: &self.wall_point,
            wall_velocity: &self.wall_velocity,
            wall_rt: &self.wall_rt,
            near: &self.near_wall,
            mats,
            near_e: &near_e,
            g: self.params.gravity,
            gamma,
            frac,
            stride,
            excess: &excess,
            tangent: tangent.as_ref().map(|input| Pass2Tangent {
                input,
                own: &torque_own,
                spill: &torque_spill,
            }),
        };
        let torque_out = Shared::new(&mut self.torque);
        let (force_out, csum_out, walls_out) = (
            Shared::new(&mut self.force),
            Shared::new(&mut self.contact_force_sum),
            Shared::new(&mut self.wall_buf),
        );
        let particle_blocks = exec.blocks(n, 1024);
        exec.for_each_block(particle_blocks, &|blk| {
            let r = block_range(n, particle_blocks, blk, 1);
            // SAFETY: the blocks' particle ranges are disjoint.
            let (force, csum, on_walls) = unsafe {
                (
                    force_out.part(r.clone()),
                    csum_out.part(r.clone()),
                    walls_out.part(r.start * stride..r.end * stride),
                )
            };
            // SAFETY: as above.
            let t = input.tangent.map(|_| unsafe {
                Pass2TangentOut {
                    torque: torque_out.part(r.clone()),
                    wall_next: wall_next_out.part(r.start * stride..r.end * stride),
                }
            });
            pass2_block(&input, r, force, csum, on_walls, t);
        });
        self.overlap_excess = excess.into_inner();
        let tally = tally.into_inner();
        self.positive_pairs = tally.positive;
        self.fallback.reused_last = use_cache;
        // Wall reactions, summed in particle order (particles far from every wall add nothing).
        for wi in 0..nw {
            self.wall_force[wi] = self
                .near_wall
                .iter()
                .map(|&i| self.wall_buf[i as usize * stride + wi])
                .fold(DVec3::ZERO, |a, b| a + b);
        }
        ReuseCounts {
            reused: use_cache,
            refill,
            contacts: tally.contacts,
            refreshed: tally.refreshed,
        }
    }

    /// The force wall `wall` exerts on each particle at the last step (N), by particle index.
    pub fn wall_contact_forces(&self, wall: usize) -> Vec<DVec3> {
        let stride = self.walls.len().max(1);
        (0..self.particles.len())
            .map(|i| -self.wall_buf[i * stride + wall])
            .collect()
    }

    /// Copies of pair k's reuse entry, of whichever kind the world keeps (None without).
    fn entry_copies(&self, k: usize) -> (Option<ModulusCache>, Option<CrystalModulusCache>) {
        (
            self.cache_buf.get(k).copied(),
            self.crystal_cache_buf.get(k).copied(),
        )
    }

    /// A copy of pair k's reused stick compliances (None without).
    fn stick_copy(&self, k: usize) -> Option<StickCache> {
        self.stick_buf.get(k).copied()
    }

    /// The pair-at-a-time law as the last force computation ran it (its reuse angle included),
    /// for recomputing pair forces from the state; overlaps beyond the limit flag `excess`.
    fn recompute_law<'a>(&'a self, excess: &'a std::sync::atomic::AtomicBool) -> PairLaw<'a> {
        PairLaw {
            p: &self.particles,
            crystal_from_global: &self.crystal_from_global,
            list: &self.list,
            mats: &self.materials,
            image: MinimumImage::of(&self.bx),
            gamma: self.params.gamma_n,
            frac: self.params.max_overlap_fraction,
            refresh2: self.params.reuse_refresh2(),
            excess,
        }
    }

    /// Every touching pair's force at the last force computation, normal and tangential,
    /// recomputed from the state as [`World::pair_forces`] does (the same operations as the force
    /// passes, on copies of the pair's modulus entry and of the tangential history that
    /// computation read, so the same values), by increasing pair index.
    pub fn pair_contacts(&self) -> Vec<PairContactForce> {
        let excess = std::sync::atomic::AtomicBool::new(false);
        let law = self.recompute_law(&excess);
        let p = &self.particles;
        let h = &self.friction_histories;
        let tangent = (self.params.friction.as_ref())
            .map(|fr| TangentInput::new(fr, p, self.params.dt, (&h.pair, &h.wall)));
        let mut out = vec![];
        for k in 0..self.list.pairs() {
            let (mut global, mut crystal) = self.entry_copies(k);
            let Some(pf) = law.force(k, entry(&mut global, &mut crystal)) else {
                continue;
            };
            let (i, j) = (self.list.owner[k] as usize, self.list.partner[k] as usize);
            let tangential =
                tangent
                    .as_ref()
                    .filter(|t| k < t.pair.len())
                    .map_or(DVec3::ZERO, |t| {
                        let contact = PairContact {
                            k,
                            i,
                            j,
                            n: pf.n,
                            delta: pf.delta,
                            r_eff: pf.r_eff,
                            f_n: pf.f_n,
                        };
                        let rot = &self.crystal_from_global;
                        let voigt =
                            (self.stick_copy(k))
                                .filter(|_| pf.crystal_entry)
                                .map(|mut st| {
                                    t.reused_compliance(&contact, rot, pf.refreshed, &mut st)
                                });
                        t.pair_force(contact, &p.radius, &p.velocity, rot, voigt).0
                    });
            out.push(PairContactForce {
                i,
                j,
                normal: pf.n,
                overlap: pf.delta,
                normal_force: pf.f_n,
                tangential,
            });
        }
        out
    }

    /// Normal force magnitude of each candidate pair at the last force computation (N),
    /// recomputed from the state (the force loop adds pair forces to the particles' sums without
    /// storing them): the same operations as the force loop, on a copy of the pair's modulus
    /// cache entry, so the same values.
    pub fn pair_forces(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        let excess = std::sync::atomic::AtomicBool::new(false);
        let law = self.recompute_law(&excess);
        let forces: Vec<f64> = (0..self.list.pairs())
            .map(|k| {
                let (mut global, mut crystal) = self.entry_copies(k);
                law.force(k, entry(&mut global, &mut crystal))
                    .map_or(0.0, |pf| pf.f_n)
            })
            .collect();
        forces.into_iter().enumerate().map(|(k, f)| {
            (
                self.list.owner[k] as usize,
                self.list.partner[k] as usize,
                f,
            )
        })
    }
}

/// The entry [`World::entry_copies`] found, as the pair law takes it.
fn entry<'a>(
    global: &'a mut Option<ModulusCache>,
    crystal: &'a mut Option<CrystalModulusCache>,
) -> Option<EntryMut<'a>> {
    match (global, crystal) {
        (Some(g), _) => Some(EntryMut::Global(g)),
        (None, Some(c)) => Some(EntryMut::Crystal(c)),
        (None, None) => None,
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use contact_table::ModulusTable;
    use glam::DQuat;

    use super::*;
    use crate::particles::{Particles, Sphere};
    use crate::team::tests_use_portable;
    use crate::{Params, SimBox, Wall};
    use aniso_elastic::{Material, Quadrature};
    use contact_table::{Grid, Interp, Law};

    /// A compressed, jittered lattice of spheres with random orientations on a floor, periodic in
    /// x and y, with gravity and damping: every kind of contact the hot loops handle.
    fn scene(material: MaterialModel) -> World {
        let (d, rho) = (0.01, 5680.0);
        let mut uniform = crate::test_support::uniform(0x853c_49e6_748f_ea9bu64);
        let mut u = move || uniform() - 0.5;
        let mut p = Particles::default();
        let a = 0.995 * d;
        for k in 0..8 {
            for j in 0..7 {
                for i in 0..7 {
                    let x = DVec3::new(i as f64, j as f64, k as f64) * a
                        + DVec3::new(0.5 * d, 0.5 * d, 0.499 * d)
                        + DVec3::new(u(), u(), 0.0) * 1e-4;
                    let mut s = Sphere::new(x, d * (1.0 + 0.02 * u()), rho);
                    s.velocity = DVec3::new(u(), u(), u()) * 0.05;
                    s.orientation = DQuat::from_xyzw(u(), u(), u(), u()).normalize();
                    p.push(s);
                }
            }
        }
        let bx = SimBox {
            lo: DVec3::ZERO,
            hi: DVec3::new(7.0 * a, 7.0 * a, 1.0),
            periodic: [true, true, false],
        };
        let params = Params {
            dt: 2e-7,
            gamma_n: 5.0,
            skin: 2e-4,
            ..Params::default()
        };
        World::new(p, vec![material], vec![Wall::floor(0.0)], bx, params).unwrap()
    }

    /// The hot loops compiled for AVX2 + FMA (where this CPU has them) and compiled portably give
    /// the same bits: positions, velocities, forces, force sums and the wall reaction after steps
    /// that rebuild the list, for a table and for an isotropic material.
    #[test]
    fn fast_and_portable_compilations_agree_to_the_bit() {
        let zr = Material::builtin("zirconia").unwrap();
        let grid = Grid::CubeMap {
            cells: 8,
            interp: Interp::Cubic,
        };
        let table =
            ModulusTable::generate(&zr, Law::Truncated, grid, Quadrature::DEFAULT, &|_, _| {})
                .unwrap();
        for material in [
            MaterialModel::Table(Arc::new(table)),
            MaterialModel::Isotropic { e_star: 2.2e11 },
        ] {
            let run = |portable: bool| {
                tests_use_portable(portable);
                let mut w = scene(material.clone());
                for _ in 0..300 {
                    w.advance().unwrap();
                }
                tests_use_portable(false);
                w
            };
            let (fast, portable) = (run(false), run(true));
            assert!(fast.list_builds() > 1, "the list was rebuilt");
            assert!(
                fast.contact_pairs() > 100,
                "{} contacts",
                fast.contact_pairs()
            );
            let bits = |w: &World| {
                let p = &w.particles;
                let v3 = |v: &[DVec3]| -> Vec<[u64; 3]> {
                    v.iter()
                        .map(|x| [x.x.to_bits(), x.y.to_bits(), x.z.to_bits()])
                        .collect()
                };
                (
                    v3(&p.position),
                    v3(&p.velocity),
                    v3(&w.force),
                    w.contact_force_sum
                        .iter()
                        .map(|x| x.to_bits())
                        .collect::<Vec<_>>(),
                    v3(&w.wall_force),
                )
            };
            assert!(bits(&fast) == bits(&portable));
        }
    }
}
