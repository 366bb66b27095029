//! How the phases of a step are shared between threads.
//!
//! Each phase of a step (integration, pair pass, particle pass) is a set of independent blocks.
//! Single steps ([`crate::World::advance`]) and small scenes run the blocks as rayon tasks. Inside
//! [`crate::World::run`] on a pool of T > 1 threads, T − 1 of them stay in a spinning [`Team`]
//! for the whole run: a phase is published with one atomic store and its blocks are claimed with
//! compare-and-swap, so every thread starts on it within a microsecond. With plain rayon tasks the
//! idle workers went to sleep between phases (about five times per step on the benchmark scene)
//! and waking one can take about 100 µs on a virtual machine, against a step of about 1 ms
//! (docs/dem.md).
//!
//! Each thread first runs its own share of a phase's blocks (the same share in every phase, so
//! what it wrote in one phase is in its cache for the next), then takes over blocks the others
//! have not started. Any thread may run any block and the publishing thread runs whatever is
//! left, so a helper that never starts (its worker busy elsewhere) costs speed, never progress.
//! Results do not depend on who runs a block.

use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicPtr, AtomicU64, AtomicUsize, Ordering};

use rayon::prelude::*;

/// A phase's work: `f(b)` for every block b.
type Phase<'a> = dyn Fn(usize) + Sync + 'a;

/// Where the blocks of a phase run.
#[derive(Clone, Copy)]
pub(crate) enum Exec<'t> {
    /// As rayon tasks on the current pool.
    Rayon,
    /// On a spinning team (inside [`crate::World::run`]).
    Team(&'t Team),
}

impl Exec<'_> {
    /// Runs `f(b)` for every b in 0..blocks, each exactly once, and returns when all are done.
    pub fn for_each_block(&self, blocks: usize, f: &Phase) {
        match self {
            Exec::Rayon => (0..blocks).into_par_iter().for_each(f),
            Exec::Team(t) => t.run_phase(blocks, f),
        }
    }

    /// How many blocks to cut `items` into: a few per thread on a team (claimed dynamically, so
    /// an unlucky block does not hold the others up), about `grain` items each for rayon.
    pub fn blocks(&self, items: usize, grain: usize) -> usize {
        let want = match self {
            Exec::Rayon => items.div_ceil(grain.max(1)),
            Exec::Team(t) => 4 * t.threads,
        };
        want.clamp(1, items.max(1)).min(MAX_BLOCKS)
    }
}

/// At most this many blocks per phase.
pub(crate) const MAX_BLOCKS: usize = 4096;

/// The bit of a block's [`Team::open`] entry that says it was claimed. Epochs stay below it: a
/// run would need 2⁶³ phases, some 3 · 10⁵ years at one phase per microsecond.
const CLAIMED: u64 = 1 << 63;

/// The state a team's threads share.
pub(crate) struct Team {
    threads: usize,
    /// The epoch of the current phase: one more for every phase published, in 64 bits so that
    /// it never wraps (a 32-bit epoch would wrap after 2³² phases, 1.4e9 steps of one run, and
    /// the team would then wait forever for blocks nobody can claim).
    ticket: AtomicU64,
    /// The number of blocks of the current phase (stored before its epoch is published).
    blocks: AtomicUsize,
    /// Per block, the epoch of the phase in which it is open to be claimed, with [`CLAIMED`] set
    /// once a thread has claimed it. Claiming is a compare-and-swap from the current epoch, so
    /// a thread still on an older phase (or that read a later phase's block count) claims
    /// nothing: every epoch is published once, and an entry holds the current epoch only while
    /// its block is open in the current phase.
    open: Vec<AtomicU64>,
    /// The current phase's closure (valid while the phase has unfinished blocks).
    job: AtomicPtr<Job>,
    /// Claimed or unclaimed blocks of the current phase not yet finished.
    remaining: AtomicUsize,
    /// A block of the current phase panicked.
    panicked: AtomicBool,
    stop: AtomicBool,
}

/// A phase's closure behind a thin pointer (so that it fits an `AtomicPtr`), lifetime erased: it
/// lives on the publisher's stack until the phase is done.
struct Job {
    f: *const Phase<'static>,
}

impl Team {
    /// A team of `threads` whose last phase had epoch `epoch` (0 for a new run; tests start
    /// elsewhere to cross what would be a wrap of a narrower counter).
    fn starting_at(threads: usize, epoch: u64) -> Self {
        assert!(epoch < CLAIMED - (1 << 32), "epoch {epoch} too large");
        Self {
            threads,
            ticket: AtomicU64::new(epoch),
            blocks: AtomicUsize::new(0),
            // (0 is never an open entry: the first phase published is epoch + 1 ≥ 1.)
            open: (0..MAX_BLOCKS).map(|_| AtomicU64::new(0)).collect(),
            job: AtomicPtr::new(std::ptr::null_mut()),
            remaining: AtomicUsize::new(0),
            panicked: AtomicBool::new(false),
            stop: AtomicBool::new(false),
        }
    }

    /// Publishes a phase, works on it, and returns when every block is done (re-raising a panic
    /// of any block once all have stopped).
    fn run_phase(&self, blocks: usize, f: &Phase) {
        assert!(blocks <= MAX_BLOCKS, "{blocks} blocks in one phase");
        if blocks == 0 {
            return;
        }
        // SAFETY: only the lifetime is erased; `job` is dereferenced only by threads that claimed
        // a block of this phase, and this function returns only after every block is finished.
        let f: *const Phase<'static> = unsafe { std::mem::transmute(f as *const Phase) };
        let job = Job { f };
        self.remaining.store(blocks, Ordering::Relaxed);
        self.job
            .store(&job as *const Job as *mut Job, Ordering::Relaxed);
        let epoch = self.ticket.load(Ordering::Relaxed) + 1;
        self.blocks.store(blocks, Ordering::Relaxed);
        for b in &self.open[..blocks] {
            b.store(epoch, Ordering::Relaxed);
        }
        // Release: the job, the count, the open blocks and the data the previous phases wrote
        // are visible to claimers.
        self.ticket.store(epoch, Ordering::Release);
        self.work(epoch, 0);
        while self.remaining.load(Ordering::Acquire) != 0 {
            std::hint::spin_loop();
        }
        if self.panicked.swap(false, Ordering::Relaxed) {
            resume_unwind(Box::new("a block of a DEM phase panicked"));
        }
    }

    /// Claims and runs blocks of phase `epoch` until none is left unclaimed. Thread `me` of the
    /// team (0 the publisher) starts at block `me · blocks / threads` and goes round: each thread
    /// first runs the blocks of its own share, which in every phase cover the same particles
    /// (pair blocks follow the owners' order), so the records, sums and positions a thread writes
    /// in one phase are in its own cache when it reads them in the next; then it takes over
    /// whatever the others have not started.
    fn work(&self, epoch: u64, me: usize) {
        if self.ticket.load(Ordering::Acquire) != epoch {
            return;
        }
        // This phase's count, or a later one's if the phase has ended meanwhile (then every
        // claim below fails).
        let blocks = self.blocks.load(Ordering::Relaxed);
        let start = me * blocks / self.threads;
        for k in 0..blocks {
            let b = (start + k) % blocks;
            // Claim b for this epoch unless someone has (or the phase is over).
            let claim = self.open[b].compare_exchange(
                epoch,
                epoch | CLAIMED,
                Ordering::AcqRel,
                Ordering::Relaxed,
            );
            if claim.is_err() {
                continue;
            }
            // SAFETY: block `b` of this epoch is claimed and not finished, so the publisher is
            // still waiting in `run_phase` and the job it published for this epoch is alive (a
            // later phase is published only after this one's blocks are all finished).
            let f = unsafe { &*(*self.job.load(Ordering::Acquire)).f };
            if catch_unwind(AssertUnwindSafe(|| f(b))).is_err() {
                self.panicked.store(true, Ordering::Relaxed);
            }
            // Release: this block's writes are visible to whoever sees the count reach zero.
            self.remaining.fetch_sub(1, Ordering::Release);
        }
    }

    /// A helper thread: works on each phase as it is published, until [`Team::stop`].
    pub fn helper(&self, me: usize) {
        // Before the first phase the ticket holds the team's starting epoch, whose blocks are
        // none; a helper that starts late joins the current phase.
        let mut seen = None;
        let mut idle = 0u32;
        while !self.stop.load(Ordering::Acquire) {
            let epoch = self.ticket.load(Ordering::Acquire);
            if seen != Some(epoch) {
                seen = Some(epoch);
                self.work(epoch, me);
                idle = 0;
            } else {
                idle = idle.wrapping_add(1);
                // Give the CPU away now and then (an oversubscribed machine, a long serial
                // stretch such as a list rebuild), without ever sleeping.
                if idle.is_multiple_of(1024) {
                    std::thread::yield_now();
                } else {
                    std::hint::spin_loop();
                }
            }
        }
    }

    /// Ends the helpers' loops.
    pub fn stop(&self) {
        self.stop.store(true, Ordering::Release);
    }

    /// Runs `body` with a team of all the current pool's threads (T − 1 helpers spawned as rayon
    /// tasks), stopping the helpers when it returns or unwinds.
    pub fn with_team<R: Send>(body: impl FnOnce(Exec) -> R + Send) -> R {
        Self::with_team_from(0, body)
    }

    /// [`Team::with_team`] with the phases' epochs counted from `epoch`.
    fn with_team_from<R: Send>(epoch: u64, body: impl FnOnce(Exec) -> R + Send) -> R {
        let threads = rayon::current_num_threads();
        let team = Team::starting_at(threads, epoch);
        struct StopOnDrop<'a>(&'a Team);
        impl Drop for StopOnDrop<'_> {
            fn drop(&mut self) {
                self.0.stop();
            }
        }
        rayon::scope(|s| {
            let team = &team;
            for me in 1..threads {
                s.spawn(move |_| team.helper(me));
            }
            let _stop = StopOnDrop(team);
            body(Exec::Team(team))
        })
    }
}

/// A mutable slice that the blocks of a phase write in disjoint parts.
pub(crate) struct Shared<'a, T> {
    ptr: *mut T,
    len: usize,
    _borrow: std::marker::PhantomData<&'a mut [T]>,
}

// SAFETY: `Shared` hands out `&mut` parts only through the unsafe `part`, whose callers guarantee
// that parts in use at the same time are disjoint; sending those across threads needs `T: Send`.
unsafe impl<T: Send> Sync for Shared<'_, T> {}

impl<'a, T> Shared<'a, T> {
    pub fn new(s: &'a mut [T]) -> Self {
        Self {
            ptr: s.as_mut_ptr(),
            len: s.len(),
            _borrow: std::marker::PhantomData,
        }
    }

    /// The elements `r` (panics if out of range).
    ///
    /// # Safety
    /// No other reference to any element of `r` may be alive while the result is (the blocks of
    /// a phase take disjoint parts).
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn part(&self, r: std::ops::Range<usize>) -> &mut [T] {
        assert!(
            r.start <= r.end && r.end <= self.len,
            "part {r:?} of {}",
            self.len
        );
        std::slice::from_raw_parts_mut(self.ptr.add(r.start), r.len())
    }
}

/// The part b of `blocks` equal parts of 0..n, aligned to multiples of `align`.
pub(crate) fn block_range(
    n: usize,
    blocks: usize,
    b: usize,
    align: usize,
) -> std::ops::Range<usize> {
    let units = n.div_ceil(align);
    let cut = |b: usize| ((units as u128 * b as u128 / blocks as u128) as usize * align).min(n);
    cut(b)..cut(b + 1)
}

/// Whether this CPU runs the AVX2 + FMA compilations of the hot loops: the workspace's one
/// switch, [`contact_table::cpu::simd`]. The same source is compiled both ways, and Rust never fuses a multiply
/// and an add on its own, so the two give the same bits; unit tests switch the fast one off
/// (`tests_use_portable`) to check that.
#[inline(always)]
pub(crate) fn fast_cpu() -> bool {
    #[cfg(test)]
    if PORTABLE.load(std::sync::atomic::Ordering::Relaxed) {
        return false;
    }
    contact_table::cpu::simd()
}

/// `fn name(args) -> ret { body }` defines `name`, which runs `body` compiled for AVX2 + FMA
/// when [`fast_cpu`] says so, and compiled portably otherwise: one source, two compilations, the
/// same bits. (Parameters are plain names; destructure them in the body.)
macro_rules! fast_or_portable {
    ($(#[$doc:meta])* $vis:vis fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? $body:block) => {
        $(#[$doc])*
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            #[inline(always)]
            fn body($($arg: $ty),*) $(-> $ret)? $body
            #[cfg(target_arch = "x86_64")]
            {
                /// `body` compiled for AVX2 + FMA.
                ///
                /// # Safety
                /// The CPU must support AVX2 and FMA.
                #[target_feature(enable = "avx2,fma")]
                unsafe fn fast($($arg: $ty),*) $(-> $ret)? {
                    body($($arg),*)
                }
                if $crate::team::fast_cpu() {
                    // SAFETY: the features were detected just above.
                    return unsafe { fast($($arg),*) };
                }
            }
            body($($arg),*)
        }
    };
}
pub(crate) use fast_or_portable;

#[cfg(test)]
static PORTABLE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Makes [`fast_cpu`] answer false (`true`) or detect again (`false`), for every thread.
#[cfg(test)]
pub(crate) fn tests_use_portable(on: bool) {
    PORTABLE.store(on, std::sync::atomic::Ordering::Relaxed);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every block runs exactly once per phase, on a team and on rayon, phase after phase; the
    /// ranges partition 0..n at the alignment; a panicking block is re-raised after the phase
    /// ends instead of leaving other threads on freed data.
    #[test]
    fn phases_run_every_block_once() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        pool.install(|| {
            for n in [0, 1, 63, 64, 1000] {
                for blocks in [1, 3, 7] {
                    let parts: Vec<_> =
                        (0..blocks).map(|b| block_range(n, blocks, b, 64)).collect();
                    assert_eq!(parts[0].start, 0);
                    assert_eq!(parts[blocks - 1].end, n);
                    for w in parts.windows(2) {
                        assert_eq!(w[0].end, w[1].start);
                        assert!(w[0].end.is_multiple_of(64) || w[0].end == n);
                    }
                }
            }
            let check = |exec: Exec| {
                for phase in 0..200 {
                    let blocks = 1 + phase % 13;
                    let count: Vec<AtomicUsize> =
                        (0..blocks).map(|_| AtomicUsize::new(0)).collect();
                    exec.for_each_block(blocks, &|b| {
                        count[b].fetch_add(1, Ordering::Relaxed);
                    });
                    assert!(count.iter().all(|c| c.load(Ordering::Relaxed) == 1));
                }
            };
            check(Exec::Rayon);
            Team::with_team(check);
            let caught = catch_unwind(AssertUnwindSafe(|| {
                Team::with_team(|exec| {
                    exec.for_each_block(8, &|b| assert!(b != 5, "block 5 fails"));
                })
            }));
            assert!(caught.is_err());
        });
    }

    /// The phase counter does not wrap within a run: a team whose epochs start 100 phases
    /// before 2³² (where a 32-bit counter wraps, after which no block could be claimed and the
    /// team would spin forever) runs 300 phases across it, every block exactly once in each,
    /// with helpers on three threads.
    #[test]
    fn phases_run_across_the_32_bit_wrap() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        pool.install(|| {
            let start = (1u64 << 32) - 100;
            Team::with_team_from(start, |exec| {
                let Exec::Team(team) = exec else {
                    panic!("a team")
                };
                for phase in 0..300 {
                    let blocks = 1 + phase % 13;
                    let count: Vec<AtomicUsize> =
                        (0..blocks).map(|_| AtomicUsize::new(0)).collect();
                    exec.for_each_block(blocks, &|b| {
                        count[b].fetch_add(1, Ordering::Relaxed);
                    });
                    assert!(count.iter().all(|c| c.load(Ordering::Relaxed) == 1));
                }
                assert_eq!(team.ticket.load(Ordering::Relaxed), start + 300);
            });
        });
    }
}
