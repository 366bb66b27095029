//! Software prefetch for the force kernel's scattered loads.
//!
//! Pass 1 reads each contact's partner j (its velocity, its rotation, its running sum) at an
//! index the Verlet list gives, a cache miss in large scenes: the lines it needs lie a layer of
//! particles ahead of the owners being summed, beyond what the caches keep between two visits.
//! Once a chunk's contacts are found, their partners' lines are requested at once
//! ([`item`]), so that the misses overlap each other and the chunk's geometry instead of
//! stalling its law one after another. So are the pairs' own records, which the list's order
//! scatters over a chunk's range: the modulus reuse's entries and, with friction, the histories.
//!
//! A prefetch is a hint: it reads nothing into the program and cannot fault, so no result
//! depends on it (the determinism invariant of the force kernel holds with or without it).

/// Requests the cache lines of `s[i]` (`size_of::<T>()` bytes, at most two lines) into every
/// cache level. An index out of range requests nothing harmful: the address is only a hint.
#[inline(always)]
pub(crate) fn item<T>(s: &[T], i: usize) {
    let p = s.as_ptr().wrapping_add(i) as *const i8;
    line(p);
    if std::mem::size_of::<T>() > 64 - std::mem::align_of::<T>() {
        // The item may straddle two lines: request its last byte's line too.
        line(p.wrapping_add(std::mem::size_of::<T>() - 1));
    }
}

/// Requests the cache line holding `p` (a no-op where the target has no prefetch instruction).
#[inline(always)]
fn line(p: *const i8) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE, the intrinsic's target feature, is part of x86_64's baseline; the prefetch
    // instruction reads nothing into the program and never faults, whatever the address `p`.
    unsafe {
        std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(p)
    };
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

#[cfg(test)]
mod tests {
    use super::item;

    /// A prefetch at any address is a hint: in range, straddling two lines (72-byte items), past
    /// the end, at the far end of the address space and into an empty slice, none faults (a
    /// load in its place would crash this test).
    #[test]
    fn a_prefetch_never_faults() {
        let s: Vec<[f64; 9]> = (0..4).map(|k| [k as f64; 9]).collect();
        for i in [0, 3, 4, 1 << 40, usize::MAX] {
            item(&s, i);
        }
        item::<u8>(&[], 7);
    }
}
