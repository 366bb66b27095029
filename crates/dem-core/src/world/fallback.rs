//! The modulus reuse's fallback (docs/dem.md, "When the reuse steps aside"): where most normals
//! turn past the refresh angle θ every step, refreshing entries (lookups with gradients, a new
//! entry) costs more than looking both moduli up at every step, so the world does that instead
//! for a while, then tries the reuse again.
//!
//! The decision is made after each step from two counts of that step's force computation: the
//! touching pairs and those whose entry was refreshed (stale, or new). Both are functions of the
//! state alone (an entry lives exactly while its pair touches, whatever the list or the threads),
//! so the choice, and with it the trajectory, depends neither on list rebuilds nor on the number
//! of threads; checkpoints keep it, so restarts continue to the same bits. While the world looks
//! up every step it keeps no entries; trying the reuse again starts them afresh, and the decision
//! waits for the step after that refill. Each try that fails doubles the next spell of lookups
//! (from `LOOKUP_SPELL` up to 64 times it), so a scene that keeps turning pays for ever fewer
//! refills; a step that keeps the reuse resets it.

/// The reuse steps aside when more than `REFRESHED_ABOVE.0 / REFRESHED_ABOVE.1` of a step's
/// touching pairs were refreshed. The break-even of the two modes lies above this: docs/dem.md.
const REFRESHED_ABOVE: (usize, usize) = (1, 10);

/// Steps of lookups at every step before the reuse is tried again, the first time.
pub const LOOKUP_SPELL: u64 = 200;

/// The spell doubles after each failed try, at most this many times.
const MAX_DOUBLINGS: u32 = 6;

/// Where the modulus reuse's fallback stands (saved in checkpoints).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ReuseFallback {
    /// The last force computation used the reuse's entries (else it looked both moduli up, and
    /// the world holds no entries).
    pub reused_last: bool,
    /// Look up at every step until this step, then reuse again; None: reuse.
    pub lookups_until: Option<u64>,
    /// Spells of lookups in a row without a step that kept the reuse in between (the next
    /// spell is `LOOKUP_SPELL` times 2 to this power, at most 64 times).
    pub failed_tries: u32,
}

/// What a force computation reports to the fallback.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ReuseCounts {
    /// The computation used the reuse's entries.
    pub(crate) reused: bool,
    /// It started with no entries (a refill: every touching pair was refreshed).
    pub(crate) refill: bool,
    pub(crate) contacts: usize,
    pub(crate) refreshed: usize,
}

impl ReuseFallback {
    /// Whether the next force computation uses the reuse.
    pub(crate) fn reuse_next(&self) -> bool {
        self.lookups_until.is_none()
    }

    /// The state after step `step`, whose force computation reported `c`.
    pub(crate) fn after_step(self, step: u64, c: ReuseCounts) -> Self {
        let mut failed_tries = self.failed_tries;
        let lookups_until = match self.lookups_until {
            Some(until) if step >= until => None,
            Some(until) => Some(until),
            None if c.reused && !c.refill => {
                if c.refreshed * REFRESHED_ABOVE.1 > c.contacts * REFRESHED_ABOVE.0 {
                    let spell = LOOKUP_SPELL << failed_tries.min(MAX_DOUBLINGS);
                    failed_tries = failed_tries.saturating_add(1);
                    Some(step + spell)
                } else {
                    failed_tries = 0;
                    None
                }
            }
            None => None,
        };
        Self {
            reused_last: c.reused,
            lookups_until,
            failed_tries,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn counts(reused: bool, refill: bool, contacts: usize, refreshed: usize) -> ReuseCounts {
        ReuseCounts {
            reused,
            refill,
            contacts,
            refreshed,
        }
    }

    #[test]
    fn the_reuse_steps_aside_for_a_spell_when_a_tenth_of_the_pairs_refresh() {
        let on = ReuseFallback::default();
        // A tenth refreshed: stays; one more: steps aside until step 7 + LOOKUP_SPELL.
        assert_eq!(
            on.after_step(7, counts(true, false, 1000, 100))
                .lookups_until,
            None
        );
        let aside = on.after_step(7, counts(true, false, 1000, 101));
        assert_eq!(aside.lookups_until, Some(7 + LOOKUP_SPELL));
        assert!(aside.reused_last && !aside.reuse_next());
        // A refill (every pair refreshed because there were no entries) decides nothing.
        assert_eq!(
            on.after_step(7, counts(true, true, 100, 100)).lookups_until,
            None
        );
        // During the spell nothing counts; at its end the reuse is tried again.
        let during = aside.after_step(8, counts(false, false, 100, 0));
        assert_eq!(during.lookups_until, aside.lookups_until);
        assert!(!during.reused_last);
        let back = during.after_step(7 + LOOKUP_SPELL, counts(false, false, 100, 0));
        assert!(back.reuse_next());
        // A refill, then a failed try: the spell doubles; a kept step resets it.
        let refilled = back.after_step(208, counts(true, true, 1000, 1000));
        let again = refilled.after_step(209, counts(true, false, 1000, 500));
        assert_eq!(again.lookups_until, Some(209 + 2 * LOOKUP_SPELL));
        let mut s = again;
        for k in 0..10 {
            s = ReuseFallback {
                lookups_until: None,
                ..s
            };
            s = s.after_step(1000 * k, counts(true, false, 1000, 500));
        }
        assert_eq!(
            s.lookups_until,
            Some(9000 + 64 * LOOKUP_SPELL),
            "at most 64 times"
        );
        let kept = ReuseFallback {
            lookups_until: None,
            ..s
        }
        .after_step(20_000, counts(true, false, 1000, 10));
        assert_eq!((kept.lookups_until, kept.failed_tries), (None, 0));
        // No contacts: nothing to decide.
        assert_eq!(
            on.after_step(9, counts(true, false, 0, 0)).lookups_until,
            None
        );
    }
}
