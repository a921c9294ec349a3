//! The pool's threads as one team for a whole `advance`: the thread that runs the advance (the
//! lead) publishes each RK4 step's ranges, every member takes ranges until none is left, and the
//! lead waits for the last one; between the steps the other members spin, then yield, but never
//! sleep. rayon's idle threads sleep after a few dozen yields, and a sleeping thread's wake-up
//! on a shared virtual machine can cost as much as a range's work (docs/performance.md, step
//! 24); the team wakes its members once per advance instead of once per step.
//!
//! The members are rayon jobs on the formation's pool (`rayon::join`, no allocation), so the
//! team needs no threads of its own; a member that never starts (every other pool thread
//! busy) only leaves more ranges to the others: the lead takes ranges too, so a step always
//! ends. The steps' work is a [`TeamJob`], kept on the lead's stack while its step runs (a
//! member reads it only after claiming one of its ranges, which the step cannot finish
//! without). A panic in a member's range is caught, ends the step, and panics on the lead.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};

/// The work of one step: `run(range, member)` for every range, each once, on any member
/// (`member` is the member's number, 0 for the lead).
pub(super) trait TeamJob: Sync {
    fn run(&self, range: usize, member: usize);
}

/// Spins before a waiting member starts yielding its core (about a microsecond each).
const SPINS: u32 = 200;

/// A step's job with its type erased: the job's address and the function that runs a range of
/// a job of that type.
#[derive(Clone, Copy)]
struct JobRef {
    data: *const (),
    run: unsafe fn(*const (), usize, usize),
}

// SAFETY: a `JobRef` is made from a `&J` with `J: TeamJob` (so `J: Sync`) and used only while
// that reference is alive (`Lead::step`).
unsafe impl Send for JobRef {}

/// Runs range `range` of the job at `data`.
///
/// # Safety
/// `data` is a `&J` that is alive.
unsafe fn run_job<J: TeamJob>(data: *const (), range: usize, member: usize) {
    // SAFETY: the caller's promise.
    let job = unsafe { &*data.cast::<J>() };
    job.run(range, member);
}

/// What the members share.
struct Team {
    /// The current step's number (high 32 bits) and its next unclaimed range (low 32 bits).
    claim: AtomicU64,
    /// The current step's number (high 32 bits) and its range count (low 32 bits), published
    /// before its claim word. With the step's number, a member that saw the claim word of one
    /// step and then reads the count the lead has just published for the next one knows it:
    /// taken as its own step's count, a larger count let it claim a range past its step's end,
    /// which the next step then ran a second time (`every_range_of_every_step_runs_once`
    /// caught it, about once in 150 runs). The formation's steps were not exposed: every RK4
    /// step of an advance has the same count. A step has fewer than 2^32 ranges (the claim
    /// word's low half).
    ranges: AtomicU64,
    /// The current step's job.
    job: Mutex<Option<JobRef>>,
    /// The current step's finished ranges.
    done: AtomicUsize,
    /// The advance is over (or the lead unwinds): members return.
    quit: AtomicBool,
    /// A range panicked.
    panicked: AtomicBool,
}

/// The lead's handle: one call of [`Lead::step`] per step.
pub(super) struct Lead<'t> {
    team: &'t Team,
    step: u64,
}

/// Sets `quit` when the lead's part ends, returning or unwinding, so that the members return.
struct QuitOnDrop<'t>(&'t Team);

impl Drop for QuitOnDrop<'_> {
    fn drop(&mut self) {
        self.0.quit.store(true, Ordering::Release);
    }
}

/// Waits (spinning, then yielding) until `ready` holds.
fn wait_until(mut ready: impl FnMut() -> bool) {
    let mut spins = 0;
    while !ready() {
        if spins < SPINS {
            spins += 1;
            std::hint::spin_loop();
        } else {
            std::thread::yield_now();
        }
    }
}

impl Team {
    /// Takes ranges of step `step` (of `ranges`, the job `job`) until none is left.
    fn take_ranges(&self, step: u64, ranges: usize, job: JobRef, member: usize) {
        loop {
            let v = self.claim.load(Ordering::Acquire);
            let range = (v & u64::from(u32::MAX)) as usize;
            if v >> 32 != step || range >= ranges {
                return;
            }
            if self.claim.compare_exchange_weak(v, v + 1, Ordering::AcqRel, Ordering::Acquire).is_err() {
                continue;
            }
            // SAFETY: the range was claimed in this step, so the step (and the job the lead
            // keeps alive until every range of it is done) is not over.
            if catch_unwind(AssertUnwindSafe(|| unsafe { (job.run)(job.data, range, member) })).is_err() {
                self.panicked.store(true, Ordering::Release);
            }
            self.done.fetch_add(1, Ordering::Release);
        }
    }

    /// A member other than the lead: every step's ranges until the advance is over.
    fn member(&self, member: usize) {
        let mut seen = 0;
        loop {
            let mut step = seen;
            wait_until(|| {
                step = self.claim.load(Ordering::Acquire) >> 32;
                step != seen || self.quit.load(Ordering::Acquire)
            });
            if self.quit.load(Ordering::Acquire) {
                return;
            }
            seen = step;
            // Published before the step's claim word (release), read after it (acquire): this
            // step's count, or a later step's, and then this step is over.
            let published = self.ranges.load(Ordering::Acquire);
            if published >> 32 != step {
                continue;
            }
            let ranges = (published & u64::from(u32::MAX)) as usize;
            // This step's job, or a later one's if this step is over, whose ranges a claim of
            // this step (its count now known) cannot take.
            let job = *self.job.lock().unwrap_or_else(PoisonError::into_inner);
            if let Some(job) = job {
                self.take_ranges(step, ranges, job, member);
            }
        }
    }

    /// Members `first..first + count`, each a rayon job (the first on this thread).
    fn members(&self, first: usize, count: usize) {
        match count {
            0 => {}
            1 => self.member(first),
            _ => {
                rayon::join(|| self.member(first), || self.members(first + 1, count - 1));
            }
        }
    }
}

impl Lead<'_> {
    /// One step: `ranges` ranges of `job`, taken by every member, the lead included; returns
    /// when all are done. Panics when one of them panicked.
    pub(super) fn step<J: TeamJob>(&mut self, job: &J, ranges: usize) {
        let team = self.team;
        self.step += 1;
        team.done.store(0, Ordering::Relaxed);
        let count = u32::try_from(ranges).unwrap_or(u32::MAX);
        team.ranges.store(self.step << 32 | u64::from(count), Ordering::Relaxed);
        let job_ref = JobRef { data: std::ptr::from_ref(job).cast(), run: run_job::<J> };
        *team.job.lock().unwrap_or_else(PoisonError::into_inner) = Some(job_ref);
        team.claim.store(self.step << 32, Ordering::Release);
        team.take_ranges(self.step, ranges, job_ref, 0);
        wait_until(|| team.done.load(Ordering::Acquire) >= ranges);
        if team.panicked.load(Ordering::Acquire) {
            panic!("a range of the formation's step panicked on a pool thread");
        }
    }
}

/// Runs `lead` on this thread with `helpers` more members, rayon jobs on the current pool
/// (call it from inside the pool), and returns what `lead` returns.
pub(super) fn with_team<R: Send>(helpers: usize, lead: impl FnOnce(&mut Lead<'_>) -> R + Send) -> R {
    let team = Team {
        claim: AtomicU64::new(0),
        ranges: AtomicU64::new(0),
        job: Mutex::new(None),
        done: AtomicUsize::new(0),
        quit: AtomicBool::new(false),
        panicked: AtomicBool::new(false),
    };
    let (result, ()) = rayon::join(
        || {
            let _quit = QuitOnDrop(&team);
            lead(&mut Lead { team: &team, step: 0 })
        },
        || team.members(1, helpers),
    );
    result
}

#[cfg(test)]
mod tests {
    use super::{TeamJob, with_team};
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::{Mutex, PoisonError};

    /// Counts each range's runs and which members ran any, and checks that a member's number
    /// is one thread's (the members' per-thread buffers rest on it).
    struct Count<'a> {
        runs: Vec<AtomicUsize>,
        members: Vec<AtomicUsize>,
        threads: &'a [Mutex<Option<usize>>],
    }

    impl TeamJob for Count<'_> {
        fn run(&self, range: usize, member: usize) {
            let thread = rayon::current_thread_index();
            let mut owner = self.threads[member].lock().unwrap_or_else(PoisonError::into_inner);
            assert_eq!(
                *owner.get_or_insert(thread.unwrap_or(usize::MAX)),
                thread.unwrap_or(usize::MAX),
                "member {member}"
            );
            drop(owner);
            // A little work, so that the members overlap.
            let mut x = range as f64;
            for _ in 0..2000 {
                x = (x * 1.000_001).sqrt() + 1.0;
            }
            std::hint::black_box(x);
            self.runs[range].fetch_add(1, Ordering::Relaxed);
            self.members[member].fetch_add(1, Ordering::Relaxed);
        }
    }

    /// Every range of every step runs exactly once, whatever the team's size (one member on a
    /// pool of one thread: the lead does it all), over many steps of different sizes; each
    /// member number stays with one thread.
    #[test]
    fn every_range_of_every_step_runs_once() {
        for threads in [1, 2, 4] {
            let Ok(pool) = rayon::ThreadPoolBuilder::new().num_threads(threads).build() else {
                panic!("a pool of {threads}");
            };
            let owners: Vec<Mutex<Option<usize>>> = (0..threads).map(|_| Mutex::new(None)).collect();
            let members = pool.install(|| {
                with_team(threads - 1, |lead| {
                    let seen: Vec<AtomicUsize> = (0..threads).map(|_| AtomicUsize::new(0)).collect();
                    for step in 0..300 {
                        let ranges = 1 + step % 17;
                        let job = Count {
                            runs: (0..ranges).map(|_| AtomicUsize::new(0)).collect(),
                            members: (0..threads).map(|_| AtomicUsize::new(0)).collect(),
                            threads: &owners,
                        };
                        lead.step(&job, ranges);
                        let runs: Vec<usize> = job.runs.iter().map(|r| r.load(Ordering::Relaxed)).collect();
                        assert_eq!(runs, vec![1; ranges], "step {step} on {threads} threads");
                        for (s, m) in seen.iter().zip(&job.members) {
                            s.fetch_add(m.load(Ordering::Relaxed), Ordering::Relaxed);
                        }
                    }
                    seen.iter().map(|s| s.load(Ordering::Relaxed)).collect::<Vec<_>>()
                })
            });
            assert_eq!(members.iter().sum::<usize>(), (0..300).map(|s| 1 + s % 17).sum::<usize>());
        }
    }

    /// Each range waits (up to 10 s) until every member but the lead has a range: one range per
    /// member, each member's number a bit of `seen`.
    struct Rendezvous {
        seen: AtomicUsize,
        others: u32,
    }

    impl TeamJob for Rendezvous {
        fn run(&self, _range: usize, member: usize) {
            if member > 0 {
                self.seen.fetch_or(1 << member, Ordering::AcqRel);
            }
            let start = std::time::Instant::now();
            while self.seen.load(Ordering::Acquire).count_ones() < self.others && start.elapsed().as_secs() < 10 {
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
        }
    }

    /// Every other member takes ranges, each under its own number: with as many ranges as
    /// members, each held until all the others have one (the members start late on a busy
    /// machine, so the ranges wait for them).
    #[test]
    fn every_member_takes_ranges_under_its_own_number() {
        for threads in [2, 4] {
            let Ok(pool) = rayon::ThreadPoolBuilder::new().num_threads(threads).build() else {
                panic!("a pool of {threads}");
            };
            let job = Rendezvous { seen: AtomicUsize::new(0), others: threads as u32 - 1 };
            pool.install(|| with_team(threads - 1, |lead| lead.step(&job, threads)));
            let seen = job.seen.load(Ordering::Relaxed);
            assert_eq!(seen, (1 << threads) - 2, "the members with a range on {threads} threads: {seen:b}");
        }
    }

    /// Panics on any member but the lead, which sleeps in its ranges so that the other member
    /// takes some.
    struct Panics;

    impl TeamJob for Panics {
        fn run(&self, _range: usize, member: usize) {
            if member > 0 {
                panic!("a range on member {member}");
            }
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
    }

    /// A range that panics on a member ends its step, the lead panics, and the team returns (the
    /// member is not left waiting): no hang.
    #[test]
    fn a_panic_on_a_member_reaches_the_lead() {
        let Ok(pool) = rayon::ThreadPoolBuilder::new().num_threads(2).build() else { panic!("a pool of 2") };
        let steps = AtomicUsize::new(0);
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.install(|| {
                with_team(1, |lead| {
                    for _ in 0..1000 {
                        lead.step(&Panics, 8);
                        steps.fetch_add(1, Ordering::Relaxed);
                    }
                })
            })
        }));
        assert!(result.is_err(), "no panic reached the lead in {} steps", steps.load(Ordering::Relaxed));
        assert!(steps.load(Ordering::Relaxed) < 1000);
    }
}
