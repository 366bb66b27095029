//! Pass 1's split of the particles and the list into segments, which run in parallel, and
//! where a segment adds its pair forces ([`Sink`]; each particle's sum over its contacts of eq
//! 56's F_ij): its own particles' running sums, and its spill for the later particles its pairs
//! reach. The split depends on the number of particles only (the determinism invariant of
//! [`super`]).

use glam::DVec3;

use super::{Sum4, PAIR_CHUNK};
use crate::neighbours::NeighbourList;

/// Where pass 1 adds a segment's pair forces ([`Segments`]): the running sums of the segment's
/// own particles `p0..p1` and its spill, the sums of later particles `p1..` that its pairs reach.
pub(super) struct Sink<'a> {
    pub(super) own: &'a mut [Sum4],
    pub(super) spill: &'a mut [Sum4],
    pub(super) p0: usize,
    pub(super) p1: usize,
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
    pub(super) unsafe fn add(&mut self, i: usize, j: usize, f: DVec3, mag: f64) {
        // SAFETY: the caller's.
        unsafe { self.add_each(i, j, [-f.x, -f.y, -f.z, mag], [f.x, f.y, f.z, mag]) }
    }

    /// Requests the line of j's sum ([`crate::prefetch`]), which [`Sink::add`] will read, for
    /// a partner j of the segment's pairs.
    #[inline(always)]
    pub(super) fn prefetch(&self, j: usize) {
        if j < self.p1 {
            crate::prefetch::item(self.own, j - self.p0);
        } else {
            crate::prefetch::item(self.spill, j - self.p1);
        }
    }

    /// Adds `on_i` to i's sum and `on_j` to j's, as [`Sink::add`] (which adds a pair's force to
    /// both); also the sink of pairs' torques, whose two parts are not opposite.
    ///
    /// # Safety
    /// (i, j) is a pair of the segment's range of the world's list.
    #[inline(always)]
    pub(super) unsafe fn add_each(&mut self, i: usize, j: usize, on_i: Sum4, on_j: Sum4) {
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
/// own sum: every partial sum runs over the touching pairs in the list's order, and non-touching
/// pairs add nothing (the determinism invariant of [`super`]).
#[derive(Clone, Debug, Default)]
pub(in crate::world) struct Segments {
    pub(super) first: Vec<usize>,
    /// Segment s's mask chunks (its pairs cut into `PAIR_CHUNK`s from its first pair) are
    /// `chunk0[s]..chunk0[s + 1]`.
    pub(super) chunk0: Vec<usize>,
    /// Segment s's spill is `spill0[s]..spill0[s + 1]` of the spill buffer, for the particles
    /// from `first[s + 1]` on.
    pub(super) spill0: Vec<usize>,
    /// The earlier segments whose spills reach segment t: `reach[reach0[t]..reach0[t + 1]]`,
    /// increasing.
    pub(super) reach: Vec<usize>,
    pub(super) reach0: Vec<usize>,
}

impl Segments {
    pub(in crate::world) fn of(list: &NeighbourList) -> Self {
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

    pub(super) fn count(&self) -> usize {
        self.first.len() - 1
    }

    /// The pairs of segment s (list indices).
    pub(super) fn pairs(&self, list: &NeighbourList, s: usize) -> std::ops::Range<usize> {
        list.offsets[self.first[s]] as usize..list.offsets[self.first[s + 1]] as usize
    }
}
