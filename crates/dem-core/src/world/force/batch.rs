//! Pass 1's law when every particle is of one material, a chunk of [`PAIR_CHUNK`] candidate
//! pairs at a time: the contacts among the candidates found four at a time, their geometry and
//! Hertz's law (eq 58) four contacts per instruction, both bodies' crystal-frame normals looked
//! up together (eq 40 for the composite modulus, with the first-order modulus reuse where it is
//! on), then the damping (eq 59) and the normal force of eq 57, each force added to both particles' sums in the pairs' order.
//! The same operations as the pair-at-a-time law ([`super::pair`]), so the same values.

use contact_table::batch::composite_moduli;
use contact_table::law::sphere_force;
use contact_table::ModulusTable;
use glam::{DMat3, DVec3};

use super::lanes::{matrix_lanes, Lanes, Lanes3};
use super::segments::Sink;
use super::tangent::{tangential_four, tensor_four, StiffnessLanes, TangentInput, TangentOut};
use super::PAIR_CHUNK;
use crate::neighbours::{touching_unchecked, MinimumImage, NeighbourList, Touching};
use crate::prefetch;
use crate::reuse::{lookup_point, Entries, Entry, StickCache};
use crate::team::fast_or_portable;
use crate::world::friction::Tangential;

/// Per-task scratch of the batched pass 1, reused from chunk to chunk (no allocation or
/// zeroing per chunk). Slot q < m describes the q-th contact of the chunk. The contacts' numbers
/// are kept as separate arrays (structure of arrays) so that the square roots and divisions of
/// the contact geometry and of Hertz's law run four contacts per instruction.
pub(in crate::world) struct Batch {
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
    /// keys (one or two per contact: at K k + key), and the gradients of the lookups in `dir`
    /// (crystal frame, as `dir`).
    stale: [u8; PAIR_CHUNK],
    at: [DVec3; 2 * PAIR_CHUNK],
    nq: [[i16; 3]; 2 * PAIR_CHUNK],
    gradient: [DVec3; 2 * PAIR_CHUNK],
    /// With the reuse keyed by crystal-frame normals, contact q's keys (`Entry::keys`) at 2q and
    /// 2q + 1.
    keys: [DVec3; 2 * PAIR_CHUNK],
    /// With friction: each contact's tangential inputs and results ([`Tangents`]), allocated by
    /// the first frictional chunk (a frictionless pass never touches it).
    tangent: Option<Box<Tangents>>,
}

/// The friction's part of [`Batch`]: per contact slot q, the normal force (N), the contact
/// point's relative velocity (m/s), the committed history (m), then the tangential force (N) and
/// new history (m), component by component, for the four-contact law ([`tangential_four`]).
struct Tangents {
    f_n: [f64; PAIR_CHUNK],
    v: [[f64; PAIR_CHUNK]; 3],
    xi: [[f64; PAIR_CHUNK]; 3],
    f: [[f64; PAIR_CHUNK]; 3],
    x: [[f64; PAIR_CHUNK]; 3],
    /// Both bodies' stick compliances (Voigt, crystal frame; body 1 at 2q, body 2 at 2q + 1).
    voigt: [[f64; 6]; 2 * PAIR_CHUNK],
}

impl Default for Tangents {
    fn default() -> Self {
        let v3 = [[0.0; PAIR_CHUNK]; 3];
        Self {
            f_n: [0.0; PAIR_CHUNK],
            v: v3,
            xi: v3,
            f: v3,
            x: v3,
            voigt: [[0.0; 6]; 2 * PAIR_CHUNK],
        }
    }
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
            at: [DVec3::ZERO; 2 * PAIR_CHUNK],
            nq: [[0; 3]; 2 * PAIR_CHUNK],
            gradient: [DVec3::ZERO; 2 * PAIR_CHUNK],
            keys: [DVec3::ZERO; 2 * PAIR_CHUNK],
            tangent: None,
        }
    }
}

/// What the batched pass 1 reads: the particles' state, the list, and the law's parameters.
pub(super) struct ChunkInput<'a> {
    pub(super) position: &'a [DVec3],
    pub(super) radius: &'a [f64],
    pub(super) velocity: &'a [DVec3],
    pub(super) crystal_from_global: &'a [DMat3],
    pub(super) list: &'a NeighbourList,
    pub(super) image: MinimumImage,
    pub(super) modulus: SharedModulus<'a>,
    pub(super) gamma: f64,
    /// Largest sane overlap as a fraction of the smaller radius.
    pub(super) max_overlap: f64,
    /// Squared refresh angle of the modulus cache (rad²; used only with a cache).
    pub(super) refresh2: f64,
    pub(super) excess: &'a std::sync::atomic::AtomicBool,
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
pub(super) enum SharedModulus<'a> {
    /// Anisotropic: both bodies' moduli from the table, along their crystal-frame normals.
    Table(&'a ModulusTable),
    /// Isotropic: the composite modulus Ẽ*/2 of two bodies of Ẽ* (Pa).
    Constant(f64),
}

fast_or_portable! {
    /// Pass 1 for the pairs `ks` of one segment, chunk by chunk ([`shared_material_chunk`]),
    /// added to the segment's sums; with the modulus cache, the segment's entries and its chunks'
    /// masks of touching pairs. Returns its [`Tally`].
    pub(super) fn shared_material_block(
        c: &ChunkInput,
        b: &mut Batch,
        ks: std::ops::Range<usize>,
        sink: &mut Sink,
        cache: Option<(Entries, &mut [u64])>,
        tangent: Option<(&TangentInput, &mut TangentOut)>,
    ) -> Tally {
        let mut cache = cache;
        let mut tangent = tangent;
        let mut positive = Tally::default();
        for (q, k0) in ks.clone().step_by(PAIR_CHUNK).enumerate() {
            let len = PAIR_CHUNK.min(ks.end - k0);
            let part = cache
                .as_mut()
                .map(|(cc, masks)| (cc.sub(k0 - ks.start..k0 - ks.start + len), &mut masks[q]));
            let t = tangent.as_mut().map(|(input, out)| (*input, &mut **out));
            positive.add(shared_material_chunk(c, b, k0..k0 + len, sink, part, t));
        }
        positive
    }
}

/// Pass 1 for the pairs `ks` (at most `PAIR_CHUNK`) when every particle is of one material: the
/// contacts among the candidates ([`touching`](crate::neighbours::touching), which also gives their separations), their
/// normals and overlaps, for a table both crystal-frame normals looked up together
/// ([`ModulusTable::lookup_many`]), then eq 40 (the two bodies' compliances add) and eq 58 with
/// damping (eq 59), added to both particles' sums in the pairs' order; with friction
/// (`tangent`) each contact's tangential force too, and its torques ([`super::tangent`]). Pairs not
/// in contact add nothing. Returns its [`Tally`].
#[inline(always)]
fn shared_material_chunk(
    c: &ChunkInput,
    b: &mut Batch,
    ks: std::ops::Range<usize>,
    sink: &mut Sink,
    cache: Option<(Entries, &mut u64)>,
    tangent: Option<(&TangentInput, &mut TangentOut)>,
) -> Tally {
    // One specialised loop per case, chosen once per chunk.
    let t = tangent;
    match (c.modulus, cache) {
        (SharedModulus::Constant(e), _) => chunk_with::<CONSTANT, 1>(c, b, ks, sink, None, t, e),
        (SharedModulus::Table(_), None) => chunk_with::<TABLE, 1>(c, b, ks, sink, None, t, 0.0),
        (SharedModulus::Table(_), Some((Entries::Global(cc), mask))) => {
            chunk_with::<CACHED, 1>(c, b, ks, sink, Some((cc, mask)), t, 0.0)
        }
        (SharedModulus::Table(_), Some((Entries::Crystal(cc), mask))) => {
            chunk_with::<CACHED, 2>(c, b, ks, sink, Some((cc, mask)), t, 0.0)
        }
    }
}

/// The cases of [`shared_material_chunk`]: an isotropic constant, a table, a table with the
/// per-pair modulus cache (keyed by the global normal, K = 1, or by both crystal-frame normals,
/// K = 2: [`Entry`]).
const CONSTANT: u8 = 0;
const TABLE: u8 = 1;
const CACHED: u8 = 2;

#[inline(always)]
fn chunk_with<const MODE: u8, const K: usize>(
    c: &ChunkInput,
    b: &mut Batch,
    ks: std::ops::Range<usize>,
    sink: &mut Sink,
    cache: Option<(&mut [Entry<K>], &mut u64)>,
    tangent: Option<(&TangentInput, &mut TangentOut)>,
    e_body: f64,
) -> Tally {
    let k_first = ks.start;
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
    // The partners' lines the law will read, requested before the geometry: velocities and sums
    // always, rotations where every contact's are read (a lookup at every step, the reuse keyed
    // by crystal-frame normals, or friction's tensor; with the reuse keyed by the global normal
    // only the stale contacts', requested below), with friction the angular velocities and
    // torque sums too.
    // One material: one tangential law for the chunk.
    let law = tangent
        .as_ref()
        .filter(|_| m > 0)
        .map(|(t, _)| &t.laws[t.material[owners[f.slot[0] as usize] as usize] as usize]);
    let tensor = matches!(law, Some(Tangential::Anisotropic(_)));
    let rotations = MODE == TABLE || (MODE == CACHED && K == 2) || tensor;
    // The pairs' own records too (by pair index, scattered over the chunk): the reuse's
    // entries and, with friction, the committed histories and reused compliances.
    for &l in &f.slot[..m] {
        let j = partners[l as usize] as usize;
        prefetch::item(vel, j);
        prefetch::item(rad, j);
        sink.prefetch(j);
        if rotations {
            prefetch::item(rot, j);
        }
        if let Some((cc, _)) = &cache {
            prefetch::item(cc, l as usize);
        }
        if let Some((t, out)) = &tangent {
            prefetch::item(t.angular_velocity, j);
            out.torque.prefetch(j);
            prefetch::item(t.pair, k_first + l as usize);
            if let Some(stick) = &out.stick {
                prefetch::item(stick, k_first - out.k0 + l as usize);
            }
        }
    }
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
    let mut refreshed = 0;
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
            // independent iterations overlap them (whole refreshes one after another do not).
            // The keys: the global normal, or both crystal-frame normals (`Entry`).
            if K == 2 {
                // Both crystal-frame normals of every contact first, in a loop of their own
                // (independent iterations, whose rotations' loads overlap).
                for q in 0..m {
                    // SAFETY: as above.
                    let (r1, r2) = unsafe {
                        let l = at(&f.slot, q) as usize;
                        let (i, j) = (at(owners, l) as usize, at(partners, l) as usize);
                        (rot.get_unchecked(i), rot.get_unchecked(j))
                    };
                    let [m1, m2] = Entry::<2>::keys(normal(b, q), r1, r2);
                    (b.keys[2 * q], b.keys[2 * q + 1]) = (m1, m2);
                }
            }
            let key = |b: &Batch, q: usize| -> [DVec3; K] {
                if K == 1 {
                    [normal(b, q); K]
                } else {
                    std::array::from_fn(|k| b.keys[2 * q + k])
                }
            };
            let mut stale = 0u64;
            for q in 0..m {
                let (value, fresh_enough) =
                    cc[f.slot[q] as usize].first_order(key(b, q), c.refresh2);
                b.composite[q] = value;
                stale |= (!fresh_enough as u64) << q;
            }
            let ns = stale.count_ones() as usize;
            refreshed = ns;
            if ns > 0 {
                let mut k = 0;
                while stale != 0 {
                    let q = stale.trailing_zeros() as usize;
                    b.stale[k] = q as u8;
                    if K == 1 {
                        prefetch::item(rot, partners[f.slot[q] as usize] as usize);
                    }
                    stale &= stale - 1;
                    k += 1;
                }
                for k in 0..ns {
                    let q = b.stale[k] as usize;
                    let l = f.slot[q] as usize;
                    let (i, j) = (owners[l] as usize, partners[l] as usize);
                    let m = key(b, q);
                    for (x, m) in m.into_iter().enumerate() {
                        (b.nq[K * k + x], b.at[K * k + x]) = lookup_point(m);
                    }
                    if K == 1 {
                        // Each body's crystal-frame direction of the global lookup point.
                        b.dir[2 * k] = rot[i] * b.at[k];
                        b.dir[2 * k + 1] = rot[j] * b.at[k];
                    } else {
                        // The lookup points are crystal-frame already.
                        (b.dir[2 * k], b.dir[2 * k + 1]) = (b.at[2 * k], b.at[2 * k + 1]);
                    }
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
                    let (g1, g2) = (b.gradient[2 * k], b.gradient[2 * k + 1]);
                    // As `table_modulus_and_gradient`: the gradients back to the global frame
                    // for the global key; with respect to each crystal-frame key as they are.
                    let (g1, g2) = if K == 1 {
                        (rot[i].transpose() * g1, rot[j].transpose() * g2)
                    } else {
                        (g1, g2)
                    };
                    let lookups = ((b.modulus[2 * k], g1), (b.modulus[2 * k + 1], g2));
                    let nq = std::array::from_fn(|x| b.nq[K * k + x]);
                    let at = std::array::from_fn(|x| b.at[K * k + x]);
                    (cc[l], b.composite[q]) = Entry::from_lookups(key(b, q), nq, at, lookups);
                }
            }
            // An entry lives only while its pair touches: the entries of the pairs that touched
            // at the last step (the chunk's mask) and no longer do are zeroed, and the mask is
            // renewed. The other entries are not read at all.
            const _: () = assert!(PAIR_CHUNK <= 64, "a chunk's contacts as one u64 mask");
            let touching = f.slot[..m].iter().fold(0u64, |a, &l| a | 1 << l);
            let mut ended = *was_touching & !touching;
            while ended != 0 {
                cc[ended.trailing_zeros() as usize] = Entry::default();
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
    let normal_force = |b: &Batch, q: usize| {
        // SAFETY: as above.
        unsafe {
            let l = at(&f.slot, q) as usize;
            let (i, j) = (at(owners, l) as usize, at(partners, l) as usize);
            let nrm = normal(b, q);
            let delta_dot = -(at(vel, j) - at(vel, i)).dot(nrm);
            let fn_ = (at(&b.composite, q) + c.gamma * delta_dot).max(0.0);
            (l, i, j, nrm, fn_)
        }
    };
    match tangent {
        None => {
            for q in 0..m {
                let (_, i, j, nrm, fn_) = normal_force(b, q);
                positive += (fn_ > 0.0) as usize;
                // SAFETY: (i, j) is a pair of the chunk, one of the segment's.
                unsafe { sink.add(i, j, nrm * fn_, fn_) };
            }
        }
        Some((t, out)) => {
            let mut scratch = b.tangent.take().unwrap_or_default();
            // Every pair of the chunk writes its new history: zero unless it touches.
            let first = k_first - out.k0;
            out.next[first..first + owners.len()].fill(DVec3::ZERO);
            // The compliances reused with the modulus entries keyed by crystal-frame normals.
            let reused = if MODE == CACHED && K == 2 {
                out.stick.as_mut()
            } else {
                None
            };
            // Each contact's normal force, relative velocity, history and (for a tensor)
            // stiffness.
            for q in 0..m {
                let (l, i, j, nrm, fn_) = normal_force(b, q);
                positive += (fn_ > 0.0) as usize;
                let tg = &mut *scratch;
                tg.f_n[q] = fn_;
                let (wi, wj) = (t.angular_velocity[i], t.angular_velocity[j]);
                let v = vel[j] - vel[i] - (wi * b.ri[q] + wj * b.rj[q]).cross(nrm);
                let xi = t.pair[k_first + l];
                for c in 0..3 {
                    (tg.v[c][q], tg.xi[c][q]) = (v.to_array()[c], xi.to_array()[c]);
                }
                if tensor && reused.is_none() {
                    // Both bodies' crystal-frame normals, looked up together below.
                    b.dir[2 * q] = rot[i] * nrm;
                    b.dir[2 * q + 1] = rot[j] * nrm;
                }
            }
            if let Some(Tangential::Anisotropic(table)) = law {
                // Both bodies' stick compliances (each contact's tensor stiffness follows four
                // contacts at a time, below).
                let tg = &mut *scratch;
                match reused {
                    None => table.lookup_many_voigt(&b.dir[..2 * m], &mut tg.voigt[..2 * m]),
                    Some(stick) => {
                        // The refreshed contacts' at their entries' lookup points (K = 2:
                        // crystal-frame already), stored as the entries keep them; then every
                        // contact's as stored.
                        let ns = refreshed;
                        table.lookup_many_voigt(&b.at[..2 * ns], &mut tg.voigt[..2 * ns]);
                        for k in 0..ns {
                            let l = f.slot[b.stale[k] as usize] as usize;
                            let voigt = [tg.voigt[2 * k], tg.voigt[2 * k + 1]];
                            stick[first + l] = StickCache::new(voigt);
                        }
                        for q in 0..m {
                            let s = stick[first + f.slot[q] as usize];
                            (tg.voigt[2 * q], tg.voigt[2 * q + 1]) = (s.voigt(0), s.voigt(1));
                        }
                    }
                }
            }
            // The padding lanes: zero velocity, history and normal force (so zero force).
            let tg = &mut *scratch;
            for q in m..m4 {
                tg.f_n[q] = 0.0;
                for c in 0..3 {
                    (tg.v[c][q], tg.xi[c][q]) = (0.0, 0.0);
                }
            }
            // The law four contacts at a time.
            let compliance = match law {
                Some(Tangential::Mindlin { compliance }) => *compliance,
                _ => 0.0,
            };
            // (One loop per law, chosen once per chunk, so that each is compiled for its law.)
            let pairs = (&f.slot, owners, partners);
            match tensor {
                true => tangential_groups::<true>(b, tg, pairs, rot, t, 0.0, m),
                false => tangential_groups::<false>(b, tg, pairs, rot, t, compliance, m),
            }
            // Into the sums, in the pairs' order: the pair's force and torques.
            for q in 0..m {
                let l = f.slot[q] as usize;
                let (i, j) = (owners[l] as usize, partners[l] as usize);
                let nrm = normal(b, q);
                let tg = &*scratch;
                let ft = DVec3::new(tg.f[0][q], tg.f[1][q], tg.f[2][q]);
                out.next[first + l] = DVec3::new(tg.x[0][q], tg.x[1][q], tg.x[2][q]);
                let arm = -nrm.cross(ft);
                let delta = b.overlap[q];
                let (ti, tj) = (arm * (b.ri[q] - 0.5 * delta), arm * (b.rj[q] - 0.5 * delta));
                let w_rel = || t.angular_velocity[i] - t.angular_velocity[j];
                let (ti, tj) = t.with_rolling(ti, tj, b.r_eff[q], tg.f_n[q], nrm, w_rel);
                // SAFETY: (i, j) is a pair of the chunk, one of the segment's.
                unsafe {
                    sink.add(i, j, nrm * tg.f_n[q] + ft, tg.f_n[q]);
                    out.torque
                        .add_each(i, j, [ti.x, ti.y, ti.z, 0.0], [tj.x, tj.y, tj.z, 0.0]);
                }
            }
            b.tangent = Some(scratch);
        }
    }
    Tally {
        positive,
        contacts: m,
        refreshed,
    }
}

/// The tangential law for a chunk's `m` contacts (padded to whole groups of four), four contacts
/// at a time from the friction scratch `tg` and the chunk's geometry `b`, into `tg.f` and
/// `tg.x`: a crystal's tensor stiffness (`TENSOR`, from the rotations `rot` of the contacts'
/// pairs `(slot, owners, partners)` and the compliances in `tg.voigt`) or Mindlin's scalar of
/// the isotropic `compliance`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn tangential_groups<const TENSOR: bool>(
    b: &Batch,
    tg: &mut Tangents,
    (slot, owners, partners): (&[u8; PAIR_CHUNK], &[u32], &[u32]),
    rot: &[DMat3],
    t: &TangentInput,
    compliance: f64,
    m: usize,
) {
    let m4 = m.div_ceil(4) * 4;
    for g in (0..m4).step_by(4) {
        let r = g..g + 4;
        let four = |a: &[f64; PAIR_CHUNK]| -> Lanes { a[r.clone()].try_into().expect("four") };
        let three = |a: &[[f64; PAIR_CHUNK]; 3]| -> Lanes3 { a.each_ref().map(four) };
        let k_t = if TENSOR {
            // The operations of `contact_stiffness`, four contacts at a time; padding
            // lanes (no contact) take identity rotations and compliances, and a zero
            // contact radius (zero overlap), so a zero force.
            let (re, delta) = (four(&b.r_eff), four(&b.overlap));
            let a: Lanes = std::array::from_fn(|l| (re[l] * delta[l]).sqrt());
            let valid = (m - g).min(4);
            let pair = |l: usize| {
                let s = slot[g + l] as usize;
                (owners[s] as usize, partners[s] as usize)
            };
            let rots = [
                matrix_lanes((0..valid).map(|l| &rot[pair(l).0])),
                matrix_lanes((0..valid).map(|l| &rot[pair(l).1])),
            ];
            let mut voigt = [[[0.0; 4]; 6]; 2];
            for l in 0..4 {
                for (body, v) in voigt.iter_mut().enumerate() {
                    // (Padding lanes: the identity.)
                    let c = match l < valid {
                        true => tg.voigt[2 * (g + l) + body],
                        false => [1.0, 1.0, 1.0, 0.0, 0.0, 0.0],
                    };
                    for (e, x) in c.into_iter().enumerate() {
                        v[e][l] = x;
                    }
                }
            }
            tensor_four(&three(&b.normal), &rots, &voigt, &a)
        } else {
            // Mindlin's 8 G* a, as `contact_stiffness` computes it.
            let (re, delta) = (four(&b.r_eff), four(&b.overlap));
            let per_radius = 8.0 / (compliance + compliance);
            StiffnessLanes::Scalar(std::array::from_fn(|l| {
                (re[l] * delta[l]).sqrt() * per_radius
            }))
        };
        let fn4 = four(&tg.f_n);
        let cap: Lanes = std::array::from_fn(|l| t.mu * fn4[l]);
        let (ft, x) = tangential_four(
            &three(&b.normal),
            &three(&tg.v),
            &three(&tg.xi),
            &k_t,
            t.gamma_t,
            cap,
            t.dt,
        );
        for c in 0..3 {
            tg.f[c][r.clone()].copy_from_slice(&ft[c]);
            tg.x[c][r.clone()].copy_from_slice(&x[c]);
        }
    }
}

/// What pass 1 counts over its pairs.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Tally {
    /// Pairs with a positive force.
    pub(super) positive: usize,
    /// Touching pairs.
    pub(super) contacts: usize,
    /// Touching pairs whose modulus-reuse entry was refreshed (stale or unset).
    pub(super) refreshed: usize,
}

impl Tally {
    pub(super) fn add(&mut self, t: Tally) {
        self.positive += t.positive;
        self.contacts += t.contacts;
        self.refreshed += t.refreshed;
    }
}

/// [`Tally`]s summed over the threads of pass 1 (integer sums: the total does not depend on the
/// order).
#[derive(Debug, Default)]
pub(super) struct AtomicTally([std::sync::atomic::AtomicUsize; 3]);

impl AtomicTally {
    pub(super) fn add(&self, t: Tally) {
        let ordering = std::sync::atomic::Ordering::Relaxed;
        for (a, v) in self.0.iter().zip([t.positive, t.contacts, t.refreshed]) {
            a.fetch_add(v, ordering);
        }
    }

    pub(super) fn into_inner(self) -> Tally {
        let [positive, contacts, refreshed] = self.0.map(|a| a.into_inner());
        Tally {
            positive,
            contacts,
            refreshed,
        }
    }
}
