//! The DEM world (§6.1, Appendices G–H): particles, materials, walls, gravity, the contact loop
//! (eqs 56–59 with the table-based normal law, eq 58) and the semi-implicit Euler step.
//!
//! Contact loop: one pass over the candidate pairs of the Verlet list, in parallel by segments of
//! particles (`Segments`; in chunks of 64 pairs when every particle is of one material), computes
//! each touching pair's force once and adds it to both particles' running sums in a fixed order
//! (all partners by increasing index); a second pass completes each particle's sum with the
//! spills of earlier segments, walls and gravity. A pair's force does not depend on its chunk,
//! segment or thread, nor on which non-touching pairs the list holds, so results are
//! bit-identical for any number of threads, any skin and across restarts (the first-order modulus
//! reuse keeps an entry per touching pair, carried across list rebuilds and saved in
//! checkpoints). Frictionless spheres feel no torque (footnote 6), so orientations and angular
//! velocities are not integrated unless `Params::rotations` is set.

use std::sync::Arc;

use contact_table::batch::composite_moduli;
use contact_table::law::sphere_force;
use contact_table::ModulusTable;
use glam::{DMat3, DQuat, DVec3};
use rayon::prelude::*;

use crate::error::DemError;
use crate::integrator;
use crate::neighbours::{touching_unchecked, MinimumImage, NeighbourList, SimBox, Touching};
use crate::particles::Particles;
use crate::reuse::ModulusCache;
use crate::team::{block_range, fast_or_portable, Exec, Shared, Team};

/// How a material answers "what is your contact modulus along n".
#[derive(Clone, Debug)]
pub enum MaterialModel {
    /// Isotropic: Ẽ* = E/(1 − ν²) of one body (Pa).
    Isotropic { e_star: f64 },
    /// Anisotropic: a table of Ẽ*_B(n) over the crystal frame (truncated or ad hoc).
    Table(Arc<ModulusTable>),
}

impl MaterialModel {
    /// Largest per-body modulus over all directions (Pa).
    pub fn max_modulus(&self) -> f64 {
        match self {
            MaterialModel::Isotropic { e_star } => *e_star,
            MaterialModel::Table(t) => t.max_value(),
        }
    }

    /// The modulus along n and its gradient on the sphere in the global frame (Pa, Pa/rad).
    fn modulus_and_gradient(&self, crystal_from_global: &DMat3, n: DVec3) -> (f64, DVec3) {
        match self {
            MaterialModel::Isotropic { e_star } => (*e_star, DVec3::ZERO),
            MaterialModel::Table(t) => table_modulus_and_gradient(t, crystal_from_global, n),
        }
    }

    #[inline(always)]
    fn modulus(&self, crystal_from_global: &DMat3, n: DVec3) -> f64 {
        match self {
            MaterialModel::Isotropic { e_star } => *e_star,
            MaterialModel::Table(t) => t.lookup(*crystal_from_global * n),
        }
    }
}

/// A body's modulus along the global normal n from its table, and its gradient on the sphere in
/// the global frame: e(n) = T(R n), so ∇e = Rᵀ ∇T (Pa, Pa/rad).
fn table_modulus_and_gradient(
    t: &ModulusTable,
    crystal_from_global: &DMat3,
    n: DVec3,
) -> (f64, DVec3) {
    let (e, g) = t.lookup_with_gradient(*crystal_from_global * n);
    (e, crystal_from_global.transpose() * g)
}

/// A plane wall {x : (x − point)·normal ≥ 0 is inside}, rigid or of a material and orientation.
#[derive(Clone, Debug)]
pub struct Wall {
    pub point: DVec3,
    /// Unit normal pointing into the domain.
    pub normal: DVec3,
    /// `None`: rigid (zero compliance). Otherwise a material index and the wall's orientation.
    pub material: Option<(u16, DQuat)>,
}

impl Wall {
    pub fn floor(z: f64) -> Self {
        Self {
            point: DVec3::new(0.0, 0.0, z),
            normal: DVec3::Z,
            material: None,
        }
    }
}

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
    /// Integrate orientations (only needed when something exerts torques).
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
    /// for zirconia and θ = 1e-4 rad 4.4e-8 relative, forty times below the default table's
    /// interpolation error.
    /// A pair's entry lives while the pair
    /// touches (it is dropped the first step it does not), survives list rebuilds and is saved in
    /// checkpoints, so the trajectory depends neither on the list nor on restarts. Off (lookups
    /// every step) when `rotations` is set: the reuse follows the normal, not the bodies'
    /// orientations. Orientations set by hand (then `Particles::refresh_orientations`, which the
    /// lookups need anyway) make the world drop its entries at the next step.
    ///
    /// The reuse pays in packings, where normals hardly turn. Where most normals turn past θ
    /// every few steps (fast flows, strong vibration), the refreshes cost more than looking up at
    /// every step: 2.6–2.9× an isotropic step against 2.0–2.1× with 0
    /// (`cargo bench -p dem-core --bench step`, the shaken lattice; docs/dem.md). Use 0 there.
    pub modulus_refresh_angle: f64,
}

impl Params {
    /// The square of the refresh angle the modulus reuse runs with (rad²; 0: lookups every step):
    /// [`Params::modulus_refresh_angle`], but 0 when orientations are integrated, since a body's
    /// modulus along a fixed normal then changes as it turns, which the reuse (keyed by the
    /// global normal) does not follow.
    pub fn reuse_refresh2(&self) -> f64 {
        if self.rotations {
            0.0
        } else {
            self.modulus_refresh_angle.powi(2)
        }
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
        }
    }
}

/// The default [`Params::modulus_refresh_angle`] (rad): its error bound for zirconia, 4.4e-8
/// relative (with the 16-byte reuse entries), is a fortieth of the default table's interpolation
/// error, and it spares the two table lookups of almost every contact of a packing
/// (docs/dem.md).
pub const DEFAULT_REFRESH_ANGLE: f64 = 1e-4;

/// The world.
pub struct World {
    pub particles: Particles,
    pub materials: Vec<MaterialModel>,
    pub walls: Vec<Wall>,
    pub bx: SimBox,
    pub params: Params,
    pub time: f64,
    pub step: u64,
    /// Net force on each particle at the last step (N), including gravity.
    pub force: Vec<DVec3>,
    /// Force each wall received at the last step (N), per wall and particle-summed.
    pub wall_force: Vec<DVec3>,
    /// Σ_j |F_ij| over each particle's contacts (pairs and walls) at the last step (N).
    pub contact_force_sum: Vec<f64>,
    list: NeighbourList,
    wall_rt: Vec<DMat3>,
    /// Pass 1's split of the particles and the list ([`Segments`]), its sums per particle and
    /// its spills.
    segments: Segments,
    own_buf: Vec<Sum4>,
    spill_buf: Vec<Sum4>,
    /// Pass 1's scratch, one per segment (kept, not zeroed, from step to step).
    batches: Vec<Box<Batch>>,
    /// Pairs with a positive force at the last force computation.
    positive_pairs: usize,
    cache_buf: Vec<ModulusCache>,
    /// Per chunk of `PAIR_CHUNK` pairs, which of them had a set cache entry (touched) at the
    /// last force computation (bit l for pair k0 + l); with one material and the cache only.
    touch_buf: Vec<u64>,
    wall_buf: Vec<DVec3>,
    /// The particles that may touch a wall before the next list build ([`near_walls`]), by
    /// increasing index, and the walls (point, normal) they were found for.
    near_wall: Vec<u32>,
    near_wall_of: Vec<(DVec3, DVec3)>,
    /// The composite modulus of each near particle and wall (Pa; `stride` per particle), NaN
    /// until a contact needs it, forgotten at every public call and whenever the orientations are
    /// refreshed (every step when they are integrated): a frictionless sphere does not turn.
    near_wall_e: Vec<f64>,
    near_wall_e_valid: bool,
    /// The particles' `orientation_epoch` the derived caches were made with.
    seen_orientations: u64,
    /// Some pair or wall contact overlapped beyond `max_overlap_fraction` of a radius at the last
    /// force computation (`check_state` then finds and names the particle).
    overlap_excess: bool,
}

/// Scenes smaller than this run [`World::run`] without a spinning team (a step takes a few
/// microseconds; small worlds are also run side by side on the pool's threads, as in the chain's
/// sweep).
const TEAM_MIN_PARTICLES: usize = 2048;

/// Pairs per chunk of the batched pass 1 (fixed, so results do not depend on the thread count;
/// at most 256, the range of the u8 slot index).
const PAIR_CHUNK: usize = 64;

/// A particle's running sums: the force x, y, z (N), then Σ|F_ij| (N).
type Sum4 = [f64; 4];

/// Where pass 1 adds a segment's pair forces ([`Segments`]): the running sums of the segment's
/// own particles `p0..p1` and its spill, the sums of later particles `p1..` that its pairs reach.
struct Sink<'a> {
    own: &'a mut [Sum4],
    spill: &'a mut [Sum4],
    p0: usize,
    p1: usize,
}

impl Sink<'_> {
    /// Adds pair (i, j)'s force `f` on j (N; −f on i) and its magnitude `mag` to both particles'
    /// sums; i is one of the segment's particles (pairs belong to their first particle), j > i.
    /// Pairs arrive in the list's order, so each particle receives its pairs by increasing
    /// partner index: the reverse pairs (j, i) by increasing j, then its own.
    ///
    /// Each sum gains one four-lane vector, [−f, |f|] or [f, |f|] (x − y is x + (−y) exactly).
    /// The indices are the world's list's: i in `p0..p1` (its pairs belong to the segment) and j
    /// below `p1` plus the spill's length (the spill reaches the segment's largest partner);
    /// checked in debug builds.
    ///
    /// # Safety
    /// (i, j) is a pair of the segment's range of the world's list.
    #[inline(always)]
    unsafe fn add(&mut self, i: usize, j: usize, f: DVec3, mag: f64) {
        let on_j = [f.x, f.y, f.z, mag];
        let on_i = [-f.x, -f.y, -f.z, mag];
        debug_assert!(i >= self.p0 && i < self.p1 && j > i);
        // SAFETY: the caller's pair; `Segments::of` sizes the spill to the segment's largest
        // partner.
        unsafe {
            let a = self.own.get_unchecked_mut(i - self.p0);
            *a = std::array::from_fn(|k| a[k] + on_i[k]);
            let b = if j < self.p1 {
                self.own.get_unchecked_mut(j - self.p0)
            } else {
                debug_assert!(j - self.p1 < self.spill.len());
                self.spill.get_unchecked_mut(j - self.p1)
            };
            *b = std::array::from_fn(|k| b[k] + on_j[k]);
        }
    }
}

/// Segments run pass 1 with fewer than this many particles only when the world has fewer.
const SEGMENT_MIN: usize = 64;
/// At most this many segments.
const SEGMENTS_MAX: usize = 16;

/// The split of pass 1 into segments, which run in parallel. Segment s owns the particles
/// `first[s]..first[s + 1]` (a split that depends on the number of particles only, never on the
/// threads or the list) and their pairs (i, j), i in the segment; it adds each pair's force to the
/// running sums of i and j ([`Sink`]) where j is its own, and to its spill where j is beyond it.
/// A particle's force is then the sum, in segment order, of the spills that reach it, plus its
/// own sum: every partial sum runs over the touching pairs in the list's order, non-touching pairs
/// add nothing, and so the result depends neither on the threads nor on the list.
#[derive(Clone, Debug, Default)]
struct Segments {
    first: Vec<usize>,
    /// Segment s's mask chunks (its pairs cut into `PAIR_CHUNK`s from its first pair) are
    /// `chunk0[s]..chunk0[s + 1]`.
    chunk0: Vec<usize>,
    /// Segment s's spill is `spill0[s]..spill0[s + 1]` of the spill buffer, for the particles
    /// from `first[s + 1]` on.
    spill0: Vec<usize>,
    /// The earlier segments whose spills reach segment t: `reach[reach0[t]..reach0[t + 1]]`,
    /// increasing.
    reach: Vec<usize>,
    reach0: Vec<usize>,
}

impl Segments {
    fn of(list: &NeighbourList) -> Self {
        let n = list.offsets.len() - 1;
        let count = (n / SEGMENT_MIN).clamp(1, SEGMENTS_MAX);
        let first: Vec<usize> = (0..=count).map(|s| s * n / count).collect();
        let pairs = |s: usize| list.offsets[first[s]] as usize..list.offsets[first[s + 1]] as usize;
        let (mut chunk0, mut spill0) = (vec![0], vec![0]);
        for s in 0..count {
            chunk0.push(chunk0[s] + pairs(s).len().div_ceil(PAIR_CHUNK));
            let reach = list.partner[pairs(s)]
                .iter()
                .map(|&j| (j as usize + 1).saturating_sub(first[s + 1]))
                .max()
                .unwrap_or(0);
            spill0.push(spill0[s] + reach);
        }
        let (mut reach, mut reach0) = (vec![], vec![0]);
        for t in 0..count {
            reach.extend((0..t).filter(|&s| first[s + 1] + (spill0[s + 1] - spill0[s]) > first[t]));
            reach0.push(reach.len());
        }
        Self {
            first,
            chunk0,
            spill0,
            reach,
            reach0,
        }
    }

    fn count(&self) -> usize {
        self.first.len() - 1
    }

    /// The pairs of segment s (list indices).
    fn pairs(&self, list: &NeighbourList, s: usize) -> std::ops::Range<usize> {
        list.offsets[self.first[s]] as usize..list.offsets[self.first[s + 1]] as usize
    }
}

/// Per-task scratch of the batched pass 1, reused from chunk to chunk (no allocation or
/// zeroing per chunk). Slot q < m describes the q-th contact of the chunk. The contacts' numbers
/// are kept as separate arrays (structure of arrays) so that the square roots and divisions of
/// the contact geometry and of Hertz's law run four contacts per instruction.
struct Batch {
    found: Touching<PAIR_CHUNK>,
    /// Squared centre distance (m²).
    dist: [f64; PAIR_CHUNK],
    /// Separation x_j − x_i (m), then the unit normal from i to j.
    normal: [[f64; PAIR_CHUNK]; 3],
    /// Radii of i and j (m).
    ri: [f64; PAIR_CHUNK],
    rj: [f64; PAIR_CHUNK],
    /// Overlap (m).
    overlap: [f64; PAIR_CHUNK],
    /// Composite radius (m).
    r_eff: [f64; PAIR_CHUNK],
    /// Composite modulus of contact q (Pa), then its elastic force (N).
    composite: [f64; PAIR_CHUNK],
    /// The crystal-frame normals of contact q: body 1 at q, body 2 at m + q.
    dir: [DVec3; 2 * PAIR_CHUNK],
    modulus: [f64; 2 * PAIR_CHUNK],
    /// With the modulus reuse, the refreshed contacts (slots q), their lookup points and stored
    /// normals, and the gradients of the lookups in `dir` (crystal frame, as `dir`).
    stale: [u8; PAIR_CHUNK],
    at: [DVec3; PAIR_CHUNK],
    nq: [[i16; 3]; PAIR_CHUNK],
    gradient: [DVec3; 2 * PAIR_CHUNK],
}

impl Default for Batch {
    fn default() -> Self {
        Self {
            found: Touching::default(),
            dist: [0.0; PAIR_CHUNK],
            normal: [[0.0; PAIR_CHUNK]; 3],
            ri: [0.0; PAIR_CHUNK],
            rj: [0.0; PAIR_CHUNK],
            overlap: [0.0; PAIR_CHUNK],
            r_eff: [0.0; PAIR_CHUNK],
            composite: [0.0; PAIR_CHUNK],
            dir: [DVec3::ZERO; 2 * PAIR_CHUNK],
            modulus: [0.0; 2 * PAIR_CHUNK],
            stale: [0; PAIR_CHUNK],
            at: [DVec3::ZERO; PAIR_CHUNK],
            nq: [[0; 3]; PAIR_CHUNK],
            gradient: [DVec3::ZERO; 2 * PAIR_CHUNK],
        }
    }
}

/// What the batched pass 1 reads: the particles' state, the list, and the law's parameters.
struct ChunkInput<'a> {
    position: &'a [DVec3],
    radius: &'a [f64],
    velocity: &'a [DVec3],
    crystal_from_global: &'a [DMat3],
    list: &'a NeighbourList,
    image: MinimumImage,
    modulus: SharedModulus<'a>,
    gamma: f64,
    /// Largest sane overlap as a fraction of the smaller radius.
    max_overlap: f64,
    /// Squared refresh angle of the modulus cache (rad²; used only with a cache).
    refresh2: f64,
    excess: &'a std::sync::atomic::AtomicBool,
}

/// The law one pair at a time, for particles of several materials (pass 1) and for
/// [`World::pair_forces`]: the same operations as the batched pass, so the same values.
struct PairLaw<'a> {
    p: &'a Particles,
    list: &'a NeighbourList,
    mats: &'a [MaterialModel],
    image: MinimumImage,
    gamma: f64,
    /// Largest sane overlap as a fraction of the smaller radius.
    frac: f64,
    refresh2: f64,
    excess: &'a std::sync::atomic::AtomicBool,
}

impl PairLaw<'_> {
    /// Pair k's force on its partner j (N; −f on its owner i) and the force's magnitude, or None
    /// when the pair does not touch (its cache entry, if any, is then zeroed: an entry lives only
    /// while its pair touches). Eq 40 for the composite modulus, eq 58 with damping (eq 59).
    fn force(&self, k: usize, cache: Option<&mut ModulusCache>) -> Option<(DVec3, f64)> {
        let (p, mats) = (self.p, self.mats);
        let (i, j) = (self.list.owner[k] as usize, self.list.partner[k] as usize);
        let d = self.image.delta(p.position[i], p.position[j]);
        let dist2 = d.length_squared();
        let rsum = p.radius[i] + p.radius[j];
        if dist2 >= rsum * rsum {
            if let Some(c) = cache {
                *c = ModulusCache::default();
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
        let (r1, r2) = (&p.crystal_from_global[i], &p.crystal_from_global[j]);
        // Two isotropic bodies need no reuse (and their modulus is exact without it).
        let isotropic = |m: &MaterialModel| matches!(m, MaterialModel::Isotropic { .. });
        let e = match cache.filter(|_| !(isotropic(m1) && isotropic(m2))) {
            None => {
                let (e1, e2) = (m1.modulus(r1, nrm), m2.modulus(r2, nrm));
                e1 * e2 / (e1 + e2)
            }
            Some(c) => c.reuse(nrm, self.refresh2).unwrap_or_else(|| {
                let value;
                (*c, value) = ModulusCache::fresh(nrm, |at| {
                    (
                        m1.modulus_and_gradient(r1, at),
                        m2.modulus_and_gradient(r2, at),
                    )
                });
                value
            }),
        };
        let r_eff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
        let (fe, _) = sphere_force(e, r_eff, delta);
        let delta_dot = -(p.velocity[j] - p.velocity[i]).dot(nrm);
        let f = (fe + self.gamma * delta_dot).max(0.0);
        Some((nrm * f, f))
    }
}

/// `s[i]` without the bounds check, for indices validated once per chunk.
///
/// # Safety
/// `i < s.len()`.
#[inline(always)]
unsafe fn at<T: Copy>(s: &[T], i: usize) -> T {
    debug_assert!(i < s.len());
    *s.get_unchecked(i)
}

/// The one material every particle is made of.
#[derive(Clone, Copy)]
enum SharedModulus<'a> {
    /// Anisotropic: both bodies' moduli from the table, along their crystal-frame normals.
    Table(&'a ModulusTable),
    /// Isotropic: the composite modulus Ẽ*/2 of two bodies of Ẽ* (Pa).
    Constant(f64),
}

fast_or_portable! {
    /// Pass 1 for the pairs `ks` of one segment, chunk by chunk ([`shared_material_chunk`]),
    /// added to the segment's sums; with the modulus cache, the segment's entries and its chunks'
    /// masks of touching pairs. Returns the number of pairs with a positive force.
    fn shared_material_block(
        c: &ChunkInput,
        b: &mut Batch,
        ks: std::ops::Range<usize>,
        sink: &mut Sink,
        cache: Option<(&mut [ModulusCache], &mut [u64])>,
    ) -> usize {
        let mut cache = cache;
        let mut positive = 0;
        for (q, k0) in ks.clone().step_by(PAIR_CHUNK).enumerate() {
            let len = PAIR_CHUNK.min(ks.end - k0);
            let part = cache
                .as_mut()
                .map(|(cc, masks)| (&mut cc[k0 - ks.start..k0 - ks.start + len], &mut masks[q]));
            positive += shared_material_chunk(c, b, k0..k0 + len, sink, part);
        }
        positive
    }
}

/// Pass 1 for the pairs `ks` (at most `PAIR_CHUNK`) when every particle is of one material: the
/// contacts among the candidates ([`touching`], which also gives their separations), their
/// normals and overlaps, for a table both crystal-frame normals looked up together
/// ([`ModulusTable::lookup_many`]), then eq 40 (the two bodies' compliances add) and eq 58 with
/// damping (eq 59), added to both particles' sums in the pairs' order. Pairs not in contact add
/// nothing. Returns the number of pairs with a positive force.
#[inline(always)]
fn shared_material_chunk(
    c: &ChunkInput,
    b: &mut Batch,
    ks: std::ops::Range<usize>,
    sink: &mut Sink,
    cache: Option<(&mut [ModulusCache], &mut u64)>,
) -> usize {
    // One specialised loop per case, chosen once per chunk.
    match (c.modulus, cache) {
        (SharedModulus::Constant(e), _) => chunk_with::<CONSTANT>(c, b, ks, sink, None, e),
        (SharedModulus::Table(_), None) => chunk_with::<TABLE>(c, b, ks, sink, None, 0.0),
        (SharedModulus::Table(_), Some(cc)) => chunk_with::<CACHED>(c, b, ks, sink, Some(cc), 0.0),
    }
}

/// The cases of [`shared_material_chunk`]: an isotropic constant, a table, a table with the
/// per-pair modulus cache.
const CONSTANT: u8 = 0;
const TABLE: u8 = 1;
const CACHED: u8 = 2;

#[inline(always)]
fn chunk_with<const MODE: u8>(
    c: &ChunkInput,
    b: &mut Batch,
    ks: std::ops::Range<usize>,
    sink: &mut Sink,
    cache: Option<(&mut [ModulusCache], &mut u64)>,
    e_body: f64,
) -> usize {
    let (rad, vel, rot) = (c.radius, c.velocity, c.crystal_from_global);
    let n = c.position.len();
    assert!(rad.len() == n && vel.len() == n && rot.len() == n);
    assert!(cache.as_ref().is_none_or(|(cc, _)| cc.len() == ks.len()));
    let (owners, partners) = (&c.list.owner[ks.clone()], &c.list.partner[ks]);
    assert!(owners.len() <= PAIR_CHUNK && c.position.len() == n);
    // SAFETY: the list's indices are below n (`compute_forces_with` checks its largest index
    // against n once per step), which the unchecked loads below rely on too.
    let m =
        unsafe { touching_unchecked(&c.image, c.position, rad, owners, partners, &mut b.found) };
    let f = &b.found;
    // Gather each contact's numbers into the chunk's arrays.
    for q in 0..m {
        // SAFETY: q < m ≤ the chunk's length ≤ PAIR_CHUNK, slots are positions in the chunk, and
        // the list's indices are below n = rad.len() = rot.len() (checked once per step).
        unsafe {
            let l = at(&f.slot, q) as usize;
            let (i, j) = (at(owners, l) as usize, at(partners, l) as usize);
            b.dist[q] = at(&f.len2, l);
            for (d, s) in b.normal.iter_mut().zip(&f.sep) {
                d[q] = at(s, l);
            }
            b.ri[q] = at(rad, i);
            b.rj[q] = at(rad, j);
        }
    }
    // The geometry, four contacts per instruction where the CPU allows (each operation is one
    // correctly rounded IEEE operation per lane, so every compilation gives the same bits), over
    // whole groups of four: the last group is padded with two unit spheres two apart, whose
    // overlap and force are zero.
    let m4 = m.div_ceil(4) * 4;
    for q in m..m4 {
        b.dist[q] = 4.0;
        for d in &mut b.normal {
            d[q] = 0.0;
        }
        (b.ri[q], b.rj[q]) = (1.0, 1.0);
    }
    for g in (0..m4).step_by(4) {
        let r = g..g + 4;
        let four = |a: &[f64; PAIR_CHUNK]| -> [f64; 4] { a[r.clone()].try_into().expect("four") };
        let (ri, rj) = (four(&b.ri), four(&b.rj));
        let dist = four(&b.dist).map(f64::sqrt);
        let overlap: [f64; 4] = std::array::from_fn(|l| ri[l] + rj[l] - dist[l]);
        let r_eff: [f64; 4] = std::array::from_fn(|l| ri[l] * rj[l] / (ri[l] + rj[l]));
        // The unit normal: one division, then three products.
        let inv = dist.map(|d| 1.0 / d);
        for comp in 0..3 {
            let x = four(&b.normal[comp]);
            let unit: [f64; 4] = std::array::from_fn(|l| x[l] * inv[l]);
            b.normal[comp][r.clone()].copy_from_slice(&unit);
        }
        b.overlap[r.clone()].copy_from_slice(&overlap);
        b.r_eff[r].copy_from_slice(&r_eff);
    }
    let mut too_deep = false;
    for ((&o, &ri), &rj) in b.overlap[..m].iter().zip(&b.ri[..m]).zip(&b.rj[..m]) {
        // (Radii are positive and finite, so the plain select is `min`.)
        too_deep |= o > c.max_overlap * if ri < rj { ri } else { rj };
    }
    if too_deep {
        c.excess.store(true, std::sync::atomic::Ordering::Relaxed);
    }
    let table = match c.modulus {
        SharedModulus::Table(t) => Some(t),
        SharedModulus::Constant(_) => None,
    };
    let normal = |b: &Batch, q: usize| DVec3::new(b.normal[0][q], b.normal[1][q], b.normal[2][q]);
    match (MODE, table) {
        (TABLE, Some(t)) => {
            // Both crystal-frame normals, their lookups and eq 40 (the two bodies' compliances
            // add) for the chunk's contacts at once; the single-contact law to the bit.
            let nb = &b.normal;
            let pair = |q: usize| {
                let l = f.slot[q] as usize;
                let (i, j) = (owners[l] as usize, partners[l] as usize);
                (&rot[i], &rot[j], DVec3::new(nb[0][q], nb[1][q], nb[2][q]))
            };
            composite_moduli(t, t, pair, &mut b.composite[..m]);
        }
        (CACHED, Some(t)) => {
            let (cc, was_touching) = cache.expect("a cache in the cached case");
            // Reuse a pair's modulus to first order while its normal has turned less than the
            // refresh angle; look the others up with their gradients. First every contact's
            // first-order value and whether it is stale, without a branch, so that the entries'
            // loads (often cache misses in large scenes) overlap; then the refreshes, which
            // replace the stale values, in stages over all of them: the bodies' rotations and
            // the table's cells are cache misses in large scenes too, and short loops of
            // independent iterations overlap them (one refresh after another did not).
            let mut stale = 0u64;
            for q in 0..m {
                let (value, fresh_enough) =
                    cc[f.slot[q] as usize].first_order(normal(b, q), c.refresh2);
                b.composite[q] = value;
                stale |= (!fresh_enough as u64) << q;
            }
            let ns = stale.count_ones() as usize;
            if ns > 0 {
                let mut k = 0;
                while stale != 0 {
                    b.stale[k] = stale.trailing_zeros() as u8;
                    stale &= stale - 1;
                    k += 1;
                }
                for k in 0..ns {
                    let q = b.stale[k] as usize;
                    let l = f.slot[q] as usize;
                    let (i, j) = (owners[l] as usize, partners[l] as usize);
                    let (nq, at) = ModulusCache::lookup_point(normal(b, q));
                    (b.nq[k], b.at[k]) = (nq, at);
                    b.dir[2 * k] = rot[i] * at;
                    b.dir[2 * k + 1] = rot[j] * at;
                }
                // Four per register: a loop of single lookups does not overlap one with the
                // next (the same bits as `lookup_with_gradient`, which the per-pair path uses).
                t.lookup_many_with_gradient(
                    &b.dir[..2 * ns],
                    &mut b.modulus[..2 * ns],
                    &mut b.gradient[..2 * ns],
                );
                for k in 0..ns {
                    let q = b.stale[k] as usize;
                    let l = f.slot[q] as usize;
                    let (i, j) = (owners[l] as usize, partners[l] as usize);
                    // As `table_modulus_and_gradient`: the gradients back to the global frame.
                    let lookups = (
                        (b.modulus[2 * k], rot[i].transpose() * b.gradient[2 * k]),
                        (
                            b.modulus[2 * k + 1],
                            rot[j].transpose() * b.gradient[2 * k + 1],
                        ),
                    );
                    (cc[l], b.composite[q]) =
                        ModulusCache::from_lookups(normal(b, q), b.nq[k], b.at[k], lookups);
                }
            }
            // An entry lives only while its pair touches: the entries of the pairs that touched
            // at the last step (the chunk's mask) and no longer do are zeroed, and the mask is
            // renewed. The other entries are not read at all.
            const _: () = assert!(PAIR_CHUNK <= 64, "a chunk's contacts as one u64 mask");
            let touching = f.slot[..m].iter().fold(0u64, |a, &l| a | 1 << l);
            let mut ended = *was_touching & !touching;
            while ended != 0 {
                cc[ended.trailing_zeros() as usize] = ModulusCache::default();
                ended &= ended - 1;
            }
            *was_touching = touching;
        }
        // Two bodies of modulus Ẽ* each (computed as the per-pair path does).
        _ => b.composite[..m].fill(e_body * e_body / (e_body + e_body)),
    }
    // Eq 58's elastic force, four contacts per instruction as above (the padding's modulus is 0).
    b.composite[m..m4].fill(0.0);
    for g in (0..m4).step_by(4) {
        let r = g..g + 4;
        let four = |a: &[f64; PAIR_CHUNK]| -> [f64; 4] { a[r.clone()].try_into().expect("four") };
        let (e, re, delta) = (four(&b.composite), four(&b.r_eff), four(&b.overlap));
        let fe: [f64; 4] = std::array::from_fn(|l| sphere_force(e[l], re[l], delta[l]).0);
        b.composite[r].copy_from_slice(&fe);
    }
    let mut positive = 0;
    for q in 0..m {
        // SAFETY: as above.
        unsafe {
            let l = at(&f.slot, q) as usize;
            let (i, j) = (at(owners, l) as usize, at(partners, l) as usize);
            let nrm = normal(b, q);
            let delta_dot = -(at(vel, j) - at(vel, i)).dot(nrm);
            let fn_ = (at(&b.composite, q) + c.gamma * delta_dot).max(0.0);
            positive += (fn_ > 0.0) as usize;
            sink.add(i, j, nrm * fn_, fn_);
        }
    }
    positive
}

/// What pass 2 reads: the state, pass 1's sums and spills, the walls.
struct Pass2Input<'a> {
    p: &'a Particles,
    segments: &'a Segments,
    /// Pass 1's sums and spills, which pass 2 reads once each and leaves zeroed for the next
    /// step (every entry belongs to one particle, so blocks of particles take disjoint entries).
    own: &'a Shared<'a, Sum4>,
    spill: &'a Shared<'a, Sum4>,
    walls: &'a [Wall],
    wall_rt: &'a [DMat3],
    near: &'a [u32],
    mats: &'a [MaterialModel],
    /// The composite modulus of each near particle and wall ([`wall_modulus`]), by near particle
    /// then wall (Pa), or NaN until a contact needs it (each entry belongs to one particle).
    near_e: &'a Shared<'a, f64>,
    g: DVec3,
    gamma: f64,
    frac: f64,
    stride: usize,
    excess: &'a std::sync::atomic::AtomicBool,
}

fast_or_portable! {
    /// Pass 2 for the particles `r`: their forces, force sums and wall reactions.
    fn pass2_block(
        c: &Pass2Input,
        r: std::ops::Range<usize>,
        force: &mut [DVec3],
        csum: &mut [f64],
        on_walls: &mut [DVec3],
    ) {
        let Pass2Input {
            p,
            segments,
            own,
            spill,
            walls,
            wall_rt,
            near,
            mats,
            near_e,
            g,
            gamma,
            frac,
            stride,
            excess,
        } = *c;
        let n = p.len();
        assert!(r.end <= n && segments.first.last() == Some(&n));
        assert!(force.len() == r.len() && csum.len() == r.len());
        assert!(on_walls.len() == r.len() * stride);
        // The block's particles near a wall (see `near_walls`), in increasing order.
        let mut next = near.partition_point(|&q| (q as usize) < r.start);
        let seg = &segments;
        // Pass 1's sums a run of particles at a time (within one segment, in a scratch that stays
        // in the L1 cache): the spills that reach the run, in segment order, then the run's own
        // sums, each entry left zeroed; then walls and gravity, particle by particle.
        const SUMS: usize = 128;
        let mut sums = [[0.0f64; 4]; SUMS];
        let add_and_clear = |run: &mut [Sum4], src: &mut [Sum4]| {
            for (d, v) in run.iter_mut().zip(src) {
                for (a, b) in d.iter_mut().zip(*v) {
                    *a += b;
                }
                *v = [0.0; 4];
            }
        };
        let mut s0 = r.start;
        while s0 < r.end {
            let t = seg.first.partition_point(|&f| f <= s0) - 1;
            let s1 = r.end.min(seg.first[t + 1]).min(s0 + SUMS);
            let run = &mut sums[..s1 - s0];
            run.fill([0.0; 4]);
            for &sg in &seg.reach[seg.reach0[t]..seg.reach0[t + 1]] {
                let (start, base) = (seg.first[sg + 1], seg.spill0[sg]);
                let len = seg.spill0[sg + 1] - base;
                let (a, b) = (s0.max(start), s1.min(start + len));
                if a < b {
                    // SAFETY: these spill entries are those of the particles a..b, which are in
                    // this block only.
                    let src = unsafe { spill.part(base + a - start..base + b - start) };
                    add_and_clear(&mut run[a - s0..b - s0], src);
                }
            }
            // SAFETY: as above.
            add_and_clear(run, unsafe { own.part(s0..s1) });
            for (q, i) in (s0..s1).enumerate() {
                let o = i - r.start;
                let [fx, fy, fz, mut sum] = run[q];
                let mut f = DVec3::new(fx, fy, fz);
                if near.get(next) == Some(&(i as u32)) {
                    next += 1;
                    let on_walls = &mut on_walls[o * stride..(o + 1) * stride];
                    let mut worst = 0.0_f64;
                    for (wi, w) in walls.iter().enumerate() {
                        let delta = p.radius[i] - (p.position[i] - w.point).dot(w.normal);
                        if delta <= 0.0 {
                            on_walls[wi] = DVec3::ZERO;
                            continue;
                        }
                        worst = worst.max(delta);
                        // Contact normal from the particle (body 1) to the wall (body 2).
                        let nrm = -w.normal;
                        let slot = (next - 1) * stride + wi;
                        // SAFETY: the entry is particle i's, and i is in this block only.
                        let known = unsafe { near_e.part(slot..slot + 1) };
                        if known[0].is_nan() {
                            known[0] = wall_modulus(p, mats, w, &wall_rt[wi], i);
                        }
                        let e = known[0];
                        let (fe, _) = sphere_force(e, p.radius[i], delta);
                        let delta_dot = p.velocity[i].dot(nrm);
                        let fw = (fe + gamma * delta_dot).max(0.0);
                        f += w.normal * fw;
                        sum += fw;
                        on_walls[wi] = -w.normal * fw;
                    }
                    if worst > frac * p.radius[i] {
                        excess.store(true, std::sync::atomic::Ordering::Relaxed);
                    }
                }
                force[o] = f + g * p.mass[i];
                csum[o] = sum;
            }
            s0 = s1;
        }
    }
}

impl World {
    /// A world; checks materials, box and time step (see [`World::check_time_step`]).
    pub fn new(
        particles: Particles,
        materials: Vec<MaterialModel>,
        walls: Vec<Wall>,
        bx: SimBox,
        params: Params,
    ) -> Result<Self, DemError> {
        let n = particles.len();
        for (i, &m) in particles.material.iter().enumerate() {
            if m as usize >= materials.len() {
                return Err(DemError::Config(format!(
                    "particle {i} has material {m}, but only {} materials are defined",
                    materials.len()
                )));
            }
        }
        if walls.len() > 8 {
            return Err(DemError::Config(format!(
                "{} walls given; at most 8 are supported",
                walls.len()
            )));
        }
        for w in &walls {
            if let Some((m, _)) = w.material {
                if m as usize >= materials.len() {
                    return Err(DemError::Config(format!(
                        "a wall has material {m}, but only {} materials are defined",
                        materials.len()
                    )));
                }
            }
            if !w.point.is_finite() {
                return Err(DemError::Config(format!(
                    "wall point {:?} m is not finite",
                    w.point
                )));
            }
            if (w.normal.length() - 1.0).abs() > 1e-12 {
                return Err(DemError::Config(format!(
                    "wall normal {:?} is not a unit vector",
                    w.normal
                )));
            }
        }
        for i in 0..n {
            let ok = particles.position[i].is_finite()
                && particles.velocity[i].is_finite()
                && particles.radius[i].is_finite()
                && particles.radius[i] > 0.0
                && particles.mass[i].is_finite()
                && particles.mass[i] > 0.0;
            if !ok {
                return Err(DemError::Config(format!(
                    "particle {i} has a non-finite or non-positive state"
                )));
            }
        }
        if !(params.dt.is_finite() && params.dt > 0.0) {
            return Err(DemError::Config(format!(
                "time step {} s must be positive",
                params.dt
            )));
        }
        if !(params.gamma_n.is_finite() && params.gamma_n >= 0.0) {
            return Err(DemError::Config(format!(
                "normal damping γ_n = {} N s/m must be finite and non-negative (a negative value \
                 feeds energy into every contact)",
                params.gamma_n
            )));
        }
        if !params.gravity.is_finite() {
            return Err(DemError::Config(format!(
                "gravity {:?} m/s² must be finite",
                params.gravity
            )));
        }
        let f = params.max_overlap_fraction;
        if !(f.is_finite() && f > 0.0 && f <= 1.0) {
            return Err(DemError::Config(format!(
                "largest overlap fraction {f} of the radius must be in (0, 1]"
            )));
        }
        let angle = params.modulus_refresh_angle;
        if !(angle.is_finite() && (0.0..=0.1).contains(&angle)) {
            return Err(DemError::Config(format!(
                "modulus refresh angle {angle} rad must be in [0, 0.1]"
            )));
        }
        if !(params.skin.is_finite() && params.skin > 0.0) {
            return Err(DemError::Config(format!(
                "skin {} m must be positive",
                params.skin
            )));
        }
        let r_max = particles.radius.iter().cloned().fold(0.0, f64::max);
        if bx.periodic_xy {
            let l = bx.hi - bx.lo;
            let range = 2.0 * r_max + params.skin;
            if l.x < 2.0 * range || l.y < 2.0 * range {
                return Err(DemError::Config(format!(
                    "periodic box {l:?} m is smaller than twice the interaction range {range} m"
                )));
            }
        }
        let wall_rt = walls
            .iter()
            .map(|w| {
                w.material.map_or(DMat3::IDENTITY, |(_, q)| {
                    DMat3::from_quat(q.normalize()).transpose()
                })
            })
            .collect();
        let mut particles = particles;
        particles.refresh_orientations();
        let list = NeighbourList::build(&bx, &particles.position, &particles.radius, params.skin);
        let mut w = World {
            force: vec![DVec3::ZERO; n],
            contact_force_sum: vec![0.0; n],
            wall_force: vec![DVec3::ZERO; walls.len()],
            segments: Segments::default(),
            own_buf: vec![],
            spill_buf: vec![],
            batches: vec![],
            positive_pairs: 0,
            cache_buf: vec![],
            touch_buf: vec![],
            wall_buf: vec![],
            near_wall: vec![],
            near_wall_of: vec![],
            near_wall_e: vec![],
            near_wall_e_valid: false,
            seen_orientations: 0,
            overlap_excess: false,
            particles,
            materials,
            walls,
            bx,
            params,
            time: 0.0,
            step: 0,
            list,
            wall_rt,
        };
        if !w.params.allow_unstable_dt {
            w.check_time_step()?;
        }
        w.compute_forces();
        Ok(w)
    }

    /// The stability estimate of the step (s): 2/ω_max · 1/5, with ω_max² = k_max/m_min from the
    /// Hertz stiffness k = 2 Ẽ* (R δ)^½ of the stiffest possible pair at a reference overlap δ_ref:
    /// the largest of the current overlaps, the overlap of a head-on impact at twice the largest
    /// speed (Johnson 1985, eq 11.24), and the static overlap under 10⁴ particle weights. The
    /// factor 1/5 covers the stiffening of Hertz contacts as they load; semi-implicit Euler on a
    /// linear spring is stable up to 2/ω.
    pub fn stable_time_step(&self) -> f64 {
        let p = &self.particles;
        if p.is_empty() {
            return f64::INFINITY;
        }
        let e_body = self
            .materials
            .iter()
            .map(|m| m.max_modulus())
            .fold(0.0, f64::max);
        let e_star = 0.5 * e_body; // two bodies of the stiffest material
        let e_wall = e_body; // a rigid wall
        let r_min = p.radius.iter().cloned().fold(f64::INFINITY, f64::min);
        let m_min = p.mass.iter().cloned().fold(f64::INFINITY, f64::min);
        let v_max = p.velocity.iter().map(|v| v.length()).fold(0.0, f64::max);
        let g = self.params.gravity.length();
        let r_eff = r_min; // wall contact, the stiffest geometry
        let m_eff = m_min;
        let impact = if v_max > 0.0 {
            (15.0 * m_eff * (2.0 * v_max).powi(2) / (16.0 * e_wall * r_eff.sqrt())).powf(0.4)
        } else {
            0.0
        };
        let weight = (3.0 * 1e4 * m_min * g / (4.0 * e_wall * r_eff.sqrt())).powf(2.0 / 3.0);
        let current = self.max_overlap().0;
        let delta_ref = impact.max(weight).max(current).max(1e-9 * r_min);
        let k = 2.0 * e_wall.max(e_star) * (r_eff * delta_ref).sqrt();
        0.2 * 2.0 / (k / m_min).sqrt()
    }

    /// Errors if the step exceeds [`World::stable_time_step`], naming both.
    pub fn check_time_step(&self) -> Result<(), DemError> {
        let limit = self.stable_time_step();
        if self.params.dt > limit {
            return Err(DemError::UnstableTimeStep {
                dt: self.params.dt,
                limit,
            });
        }
        Ok(())
    }

    /// Largest overlap over pairs and walls (m) and the particle having it.
    pub fn max_overlap(&self) -> (f64, usize) {
        let p = &self.particles;
        let mut best = (0.0_f64, 0usize);
        for i in 0..p.len() {
            for k in self.list.offsets[i]..self.list.offsets[i + 1] {
                let j = self.list.partner[k as usize] as usize;
                let d = p.radius[i] + p.radius[j]
                    - self.bx.delta(p.position[i], p.position[j]).length();
                if d > best.0 {
                    best = (d, i);
                }
            }
            for w in &self.walls {
                let d = p.radius[i] - (p.position[i] - w.point).dot(w.normal);
                if d > best.0 {
                    best = (d, i);
                }
            }
        }
        best
    }

    /// Number of pairs in contact at the last force computation (walls excluded).
    pub fn contact_pairs(&self) -> usize {
        self.positive_pairs
    }

    /// Number of Verlet-list builds so far.
    pub fn list_builds(&self) -> usize {
        self.list.builds
    }

    /// Forces (eqs 56–59) into `force`, the pair forces, `wall_force`, `contact_force_sum`. No
    /// allocation once the buffers have the list's size.
    pub fn compute_forces(&mut self) {
        self.near_wall_e_valid = false;
        self.compute_forces_with(Exec::Rayon);
    }

    fn compute_forces_with(&mut self, exec: Exec) {
        // The walls are public: if they changed since the near-wall list was found, find it anew.
        let walls_moved = self.near_wall_of.len() != self.walls.len()
            || (self.walls.iter().zip(&self.near_wall_of)).any(|(w, k)| (w.point, w.normal) != *k);
        if walls_moved || self.wall_buf.len() != self.particles.len() * self.walls.len().max(1) {
            self.refresh_near_walls();
        }
        // Orientations set anew (by the caller, or by the integrator when rotations are on):
        // the reuse's entries and the walls' moduli were found with the old ones.
        if self.particles.orientation_epoch != self.seen_orientations {
            self.seen_orientations = self.particles.orientation_epoch;
            self.cache_buf.clear();
            self.touch_buf.clear();
            self.near_wall_e_valid = false;
        }
        // (Integrated rotations refresh the orientations, hence the epoch, every step.)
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
        // Pass 1's unchecked loads rely on this (the particles are public; the list is not).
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
        let refresh2 = self.params.reuse_refresh2();
        // One slot per wall and particle (one unused slot when there are no walls), sized above.
        let stride = nw.max(1);
        let frac = self.params.max_overlap_fraction;
        let excess = std::sync::atomic::AtomicBool::new(false);
        let positive = std::sync::atomic::AtomicUsize::new(0);
        let image = MinimumImage::of(&self.bx);
        // One material for every particle (the common case): pairs in chunks, contacts found four
        // at a time and their crystal-frame normals looked up together. A pair's result does not
        // depend on its chunk or thread, so neither does the run.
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
        self.cache_buf
            .resize(if use_cache { npairs } else { 0 }, ModulusCache::default());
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
                    let entries = &self.cache_buf[k0..seg.pairs(list, s).end.min(k0 + PAIR_CHUNK)];
                    (entries.iter().enumerate()).fold(0, |a, (l, e)| a | (e.is_set() as u64) << l)
                })
                .take(chunks)
                .collect();
        }
        // Pass 1 adds to zeroed sums: pass 2 leaves them zeroed, and a new layout starts zeroed.
        if self.own_buf.len() != n || self.spill_buf.len() != seg.spill0[seg.count()] {
            self.own_buf = vec![[0.0; 4]; n];
            self.spill_buf = vec![[0.0; 4]; seg.spill0[seg.count()]];
        }
        let (own_out, spill_out) = (
            Shared::new(&mut self.own_buf),
            Shared::new(&mut self.spill_buf),
        );
        let cache = Shared::new(&mut self.cache_buf);
        let masks = Shared::new(&mut self.touch_buf);
        if shared.is_some() && self.batches.len() != seg.count() {
            self.batches = (0..seg.count()).map(|_| Box::default()).collect();
        }
        let batches = Shared::new(&mut self.batches);
        let ctx = ChunkInput {
            position: &p.position,
            radius: &p.radius,
            velocity: &p.velocity,
            crystal_from_global: &p.crystal_from_global,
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
            let count = if shared.is_some() {
                // SAFETY: as above.
                let cache = use_cache.then(|| unsafe {
                    (
                        cache.part(ks.clone()),
                        masks.part(seg.chunk0[s]..seg.chunk0[s + 1]),
                    )
                });
                // SAFETY: as above (one scratch per segment).
                let batch = unsafe { &mut batches.part(s..s + 1)[0] };
                shared_material_block(&ctx, batch, ks, &mut sink, cache)
            } else {
                // SAFETY: as above.
                let mut cache = use_cache.then(|| unsafe { cache.part(ks.clone()) });
                let mut count = 0;
                for k in ks.clone() {
                    let entry = cache.as_mut().map(|c| &mut c[k - ks.start]);
                    if let Some((f, mag)) = law.force(k, entry) {
                        count += (mag > 0.0) as usize;
                        // SAFETY: k is one of segment s's pairs.
                        unsafe {
                            sink.add(list.owner[k] as usize, list.partner[k] as usize, f, mag)
                        };
                    }
                }
                count
            };
            positive.fetch_add(count, std::sync::atomic::Ordering::Relaxed);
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
            segments: seg,
            own: &own_out,
            spill: &spill_out,
            walls: &self.walls,
            wall_rt: &self.wall_rt,
            near: &self.near_wall,
            mats,
            near_e: &near_e,
            g: self.params.gravity,
            gamma,
            frac,
            stride,
            excess: &excess,
        };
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
            pass2_block(&input, r, force, csum, on_walls);
        });
        self.overlap_excess = excess.into_inner();
        self.positive_pairs = positive.into_inner();
        // Wall reactions, summed in particle order (particles far from every wall add nothing).
        for wi in 0..nw {
            self.wall_force[wi] = self
                .near_wall
                .iter()
                .map(|&i| self.wall_buf[i as usize * stride + wi])
                .fold(DVec3::ZERO, |a, b| a + b);
        }
    }

    /// The force wall `wall` exerts on each particle at the last step (N), by particle index.
    pub fn wall_contact_forces(&self, wall: usize) -> Vec<DVec3> {
        let stride = self.walls.len().max(1);
        (0..self.particles.len())
            .map(|i| -self.wall_buf[i * stride + wall])
            .collect()
    }

    /// Normal force magnitude of each candidate pair at the last force computation (N),
    /// recomputed from the state (the force loop adds pair forces to the particles' sums without
    /// storing them): the same operations as the force loop, on a copy of the pair's modulus
    /// cache entry, so the same values.
    pub fn pair_forces(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        let excess = std::sync::atomic::AtomicBool::new(false);
        let law = PairLaw {
            p: &self.particles,
            list: &self.list,
            mats: &self.materials,
            image: MinimumImage::of(&self.bx),
            gamma: self.params.gamma_n,
            frac: self.params.max_overlap_fraction,
            refresh2: self.params.reuse_refresh2(),
            excess: &excess,
        };
        let forces: Vec<f64> = (0..self.list.pairs())
            .map(|k| {
                let mut entry = self.cache_buf.get(k).copied();
                law.force(k, entry.as_mut()).map_or(0.0, |(_, mag)| mag)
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

    /// One semi-implicit Euler step (Appendix H): velocities from the forces, then positions (and
    /// orientations if enabled) from the new velocities; then the forces at the new state. Errors
    /// (with the particle and step) on a non-finite state or an overlap beyond the sane fraction.
    pub fn advance(&mut self) -> Result<(), DemError> {
        self.near_wall_e_valid = false;
        self.advance_with(Exec::Rayon)
    }

    fn advance_with(&mut self, exec: Exec) -> Result<(), DemError> {
        let dt = self.params.dt;
        let report = integrator::translate(
            &mut self.particles,
            &self.force,
            dt,
            &self.bx,
            &self.list.built_at,
            exec,
        );
        if self.params.rotations {
            integrator::integrate_orientations(&mut self.particles, dt);
        }
        self.time += dt;
        self.step += 1;
        if self.list.moved_too_far(report.max_displacement2) {
            let builds = self.list.builds;
            self.rebuild_list();
            self.list.builds = builds + 1;
        }
        self.compute_forces_with(exec);
        if report.non_finite || self.overlap_excess {
            return self.diagnose();
        }
        Ok(())
    }

    /// Runs `steps` steps.
    /// Runs `steps` steps. On a pool of several threads and for scenes of at least
    /// `TEAM_MIN_PARTICLES`, the other threads stay in a spinning team for the whole call instead
    /// of sleeping between the phases of each step (`team`); results are the same either way.
    pub fn run(&mut self, steps: u64) -> Result<(), DemError> {
        // The caller may have changed orientations, materials or walls since the last call.
        self.near_wall_e_valid = false;
        if steps < 2
            || self.particles.len() < TEAM_MIN_PARTICLES
            || rayon::current_num_threads() < 2
        {
            for _ in 0..steps {
                self.advance_with(Exec::Rayon)?;
            }
            return Ok(());
        }
        Team::with_team(|exec| {
            for _ in 0..steps {
                self.advance_with(exec)?;
            }
            Ok(())
        })
    }

    /// Runs `steps` steps keeping the state of every `keep_every`-th step in memory; if the run
    /// goes wrong, that last good state is written to `path` as a checkpoint and the error says
    /// where (and at which step it was taken).
    pub fn run_with_recovery(
        &mut self,
        steps: u64,
        keep_every: u64,
        path: &std::path::Path,
    ) -> Result<(), DemError> {
        let mut good = self.checkpoint();
        for k in 0..steps {
            if keep_every > 0 && k % keep_every == 0 {
                good = self.checkpoint();
            }
            if let Err(e) = self.advance() {
                std::fs::write(path, good.to_bytes())
                    .map_err(|io| DemError::Checkpoint(format!("{}: {io}", path.display())))?;
                return Err(DemError::Recovered {
                    source: Box::new(e),
                    path: path.display().to_string(),
                    step: good.step,
                });
            }
        }
        Ok(())
    }

    /// The rare path after a step flagged a non-finite state or an excessive overlap: the first
    /// offending particle (by index), named in the error.
    fn diagnose(&self) -> Result<(), DemError> {
        // Largest overlap of each particle over its radius, pairs and walls.
        let p = &self.particles;
        let mut overlap_ratio = vec![0.0_f64; p.len()];
        for i in 0..p.len() {
            for k in self.list.offsets[i]..self.list.offsets[i + 1] {
                let j = self.list.partner[k as usize] as usize;
                let delta = p.radius[i] + p.radius[j]
                    - self.bx.delta(p.position[i], p.position[j]).length();
                if delta > 0.0 {
                    overlap_ratio[i] = overlap_ratio[i].max(delta / p.radius[i]);
                    overlap_ratio[j] = overlap_ratio[j].max(delta / p.radius[j]);
                }
            }
            for w in &self.walls {
                let delta = p.radius[i] - (p.position[i] - w.point).dot(w.normal);
                overlap_ratio[i] = overlap_ratio[i].max(delta / p.radius[i]);
            }
        }
        let p = &self.particles;
        let frac = self.params.max_overlap_fraction;
        let bad = (0..p.len()).into_par_iter().find_first(|&i| {
            !(p.position[i].is_finite() && p.velocity[i].is_finite()) || overlap_ratio[i] > frac
        });
        if let Some(i) = bad {
            let what = if !(p.position[i].is_finite() && p.velocity[i].is_finite()) {
                "position or velocity is not finite".to_string()
            } else {
                format!(
                    "overlap {:e} m exceeds {frac} of the radius {} m",
                    overlap_ratio[i] * p.radius[i],
                    p.radius[i]
                )
            };
            return Err(DemError::Diverged {
                step: self.step,
                particle: i,
                what,
            });
        }
        Ok(())
    }

    /// Kinetic energy (J), translational (plus rotational when rotations are integrated).
    pub fn kinetic_energy(&self) -> f64 {
        let p = &self.particles;
        (0..p.len())
            .map(|i| {
                let mut e = 0.5 * p.mass[i] * p.velocity[i].length_squared();
                if self.params.rotations {
                    e += 0.5 * p.inertia(i) * p.angular_velocity[i].length_squared();
                }
                e
            })
            .sum()
    }

    /// Elastic energy stored in the contacts (J): U = (8/15) Ẽ* R^½ δ^{5/2} per contact.
    pub fn elastic_energy(&self) -> f64 {
        let p = &self.particles;
        let mut u = 0.0;
        for i in 0..p.len() {
            for k in self.list.offsets[i]..self.list.offsets[i + 1] {
                let j = self.list.partner[k as usize] as usize;
                let d = self.bx.delta(p.position[i], p.position[j]);
                let delta = p.radius[i] + p.radius[j] - d.length();
                if delta > 0.0 {
                    let nrm = d.normalize();
                    let e1 = self.materials[p.material[i] as usize]
                        .modulus(&p.crystal_from_global[i], nrm);
                    let e2 = self.materials[p.material[j] as usize]
                        .modulus(&p.crystal_from_global[j], nrm);
                    let r_eff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
                    u += 8.0 / 15.0 * (e1 * e2 / (e1 + e2)) * r_eff.sqrt() * delta.powf(2.5);
                }
            }
            for (wi, w) in self.walls.iter().enumerate() {
                let delta = p.radius[i] - (p.position[i] - w.point).dot(w.normal);
                if delta > 0.0 {
                    let nrm = -w.normal;
                    let e1 = self.materials[p.material[i] as usize]
                        .modulus(&p.crystal_from_global[i], nrm);
                    let e = match w.material {
                        None => e1,
                        Some((m, _)) => {
                            let e2 = self.materials[m as usize].modulus(&self.wall_rt[wi], nrm);
                            e1 * e2 / (e1 + e2)
                        }
                    };
                    u += 8.0 / 15.0 * e * p.radius[i].sqrt() * delta.powf(2.5);
                }
            }
        }
        u
    }

    /// Gravitational potential energy (J) relative to the origin.
    pub fn potential_energy(&self) -> f64 {
        let p = &self.particles;
        (0..p.len())
            .map(|i| -p.mass[i] * self.params.gravity.dot(p.position[i]))
            .sum()
    }

    /// Total linear momentum of the free particles (kg m/s).
    pub fn momentum(&self) -> DVec3 {
        let p = &self.particles;
        (0..p.len())
            .filter(|&i| !p.fixed[i])
            .map(|i| p.velocity[i] * p.mass[i])
            .sum()
    }

    /// A new Verlet list at the current positions, and what depends on it: the modulus cache
    /// (keyed by pair index) carries its entries over to the pairs' new indices, and the
    /// near-wall list is found anew.
    fn rebuild_list(&mut self) {
        let entries = self.saved_moduli();
        self.rebuild_list_with(&entries);
    }

    /// [`World::rebuild_list`] with the modulus cache set from `entries` (those of pairs that are
    /// not in the new list are dropped: they were not touching, so their entries were zero).
    fn rebuild_list_with(&mut self, entries: &[SavedModulus]) {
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
        // The masks are found anew from the entries at the next force computation.
        self.touch_buf.clear();
        if !entries.is_empty() {
            // An entry that does not decode (from another encoding) is dropped: the pair is then
            // looked up afresh, which is exact.
            let widen = |v: [f32; 3]| DVec3::from_array(v.map(f64::from));
            let by_pair: std::collections::HashMap<(u32, u32), ModulusCache> = entries
                .iter()
                .filter_map(|e| {
                    let entry =
                        ModulusCache::from_physical(widen(e.normal), e.modulus, widen(e.gradient))?;
                    Some(((e.i, e.j), entry))
                })
                .collect();
            let list = &self.list;
            self.cache_buf = (0..list.pairs())
                .map(|k| {
                    let key = (list.owner[k], list.partner[k]);
                    by_pair.get(&key).copied().unwrap_or_default()
                })
                .collect();
        }
        self.refresh_near_walls();
    }

    /// The modulus cache's entries, by pair (empty without reuse).
    fn saved_moduli(&self) -> Vec<SavedModulus> {
        let list = &self.list;
        (self.cache_buf.iter().enumerate())
            .filter(|(_, c)| c.is_set())
            .map(|(k, c)| {
                let (normal, modulus, gradient) = c.to_physical();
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

    /// The near-wall list for the current walls and list, with every wall reaction zeroed (pass 2
    /// writes only those of near particles).
    fn refresh_near_walls(&mut self) {
        self.near_wall = near_walls(
            &self.walls,
            &self.bx,
            &self.list.built_at,
            &self.particles.radius,
            self.list.skin,
        );
        self.near_wall_of = self.walls.iter().map(|w| (w.point, w.normal)).collect();
        self.near_wall_e_valid = false;
        let stride = self.walls.len().max(1);
        self.wall_buf.clear();
        self.wall_buf
            .resize(self.particles.len() * stride, DVec3::ZERO);
    }

    /// The state needed to resume a run bit-identically.
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            particles: self.particles.clone(),
            time: self.time,
            step: self.step,
            moduli: self.saved_moduli(),
        }
    }

    /// Resumes from a checkpoint (the materials, walls, box and parameters are the caller's).
    pub fn restore(&mut self, c: Checkpoint) -> Result<(), DemError> {
        if c.particles.len() != self.particles.len() {
            return Err(DemError::Checkpoint(format!(
                "checkpoint has {} particles, the world {}",
                c.particles.len(),
                self.particles.len()
            )));
        }
        self.particles = c.particles;
        self.particles.refresh_orientations();
        // The checkpoint's reuse entries belong to these orientations.
        self.seen_orientations = self.particles.orientation_epoch;
        self.time = c.time;
        self.step = c.step;
        self.rebuild_list_with(&c.moduli);
        self.compute_forces();
        Ok(())
    }
}

/// The particles that may touch a wall before the next list build, by increasing index: those
/// whose centre was within r + skin of a wall's plane at the build (`built_at`). Between builds
/// no particle moves more than skin/2 from its build position (`NeighbourList::moved_too_far`),
/// so the others stay more than r + skin/2 from every wall. A wall whose normal is not along z in
/// a box periodic in x and y would see particles jump across the seam, so then every particle is
/// near.
fn near_walls(
    walls: &[Wall],
    bx: &SimBox,
    built_at: &[DVec3],
    radius: &[f64],
    skin: f64,
) -> Vec<u32> {
    let across_seam = |w: &Wall| bx.periodic_xy && (w.normal.x != 0.0 || w.normal.y != 0.0);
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

/// The composite modulus (eq 40, the wall as body 2; a rigid wall adds no compliance) of particle
/// i against wall `w` (`wall_rt` its crystal-from-global rotation), along the contact normal from
/// the particle to the wall (Pa).
fn wall_modulus(p: &Particles, mats: &[MaterialModel], w: &Wall, wall_rt: &DMat3, i: usize) -> f64 {
    let nrm = -w.normal;
    let e1 = mats[p.material[i] as usize].modulus(&p.crystal_from_global[i], nrm);
    match w.material {
        None => e1,
        Some((m, _)) => {
            let e2 = mats[m as usize].modulus(wall_rt, nrm);
            e1 * e2 / (e1 + e2)
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::Sphere;
    use crate::team::tests_use_portable;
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
            periodic_xy: true,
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
