//! The formation's threads (the `threads` parameter): a rayon pool of its own per formation
//! (no global pool), started on the first step that asks for more than one thread. It holds no
//! state of the run: a clone (an FMU state) shares it, equality ignores it, it is never
//! serialized (a restored run starts its own on its next step), and a pool that cannot be started
//! leaves the formation on one thread, which gives the same results.

use rayon::{ThreadPool, ThreadPoolBuilder};
use std::sync::Arc;

#[derive(Clone, Debug, Default)]
pub(super) struct Pool {
    /// The thread count asked for when the pool was started, and the pool (`None` on one thread).
    started: Option<(i32, Option<Arc<ThreadPool>>)>,
    /// The members of an advance's team (`team.rs`): the pool's threads, at most one per core
    /// (as many as the machine had when the pool started); 1 without a pool.
    members: usize,
}

impl Pool {
    /// Starts the pool for `threads` (0 = one per core, 1 = none) unless it runs for it already.
    pub(super) fn start(&mut self, threads: i32) {
        if self.started.as_ref().is_some_and(|(asked, _)| *asked == threads) {
            return;
        }
        // Asked once per start: it reads the process's CPU limits (files, allocations).
        let cores = std::thread::available_parallelism().map_or(1, usize::from);
        let count = match threads {
            0 => cores,
            n => usize::try_from(n).unwrap_or(1),
        };
        let pool = (count > 1)
            .then(|| ThreadPoolBuilder::new().num_threads(count).thread_name(|k| format!("uav-formation-{k}")).build())
            .and_then(Result::ok)
            .map(Arc::new);
        self.members = pool.as_ref().map_or(1, |p| p.current_num_threads().min(cores).max(1));
        self.started = Some((threads, pool));
    }

    /// How many threads work in an advance's team: the pool's, at most one per core. A team's
    /// members wait for each other awake (spinning, then yielding); more of them than cores
    /// would take turns on the cores at every RK4 step, slower than one thread (docs/
    /// performance.md step 26), so the pool's other threads sleep through the advance.
    pub(super) fn members(&self) -> usize {
        self.members.max(1)
    }

    /// The pool, when the formation runs on more than one thread.
    pub(super) fn get(&self) -> Option<&ThreadPool> {
        self.started.as_ref().and_then(|(_, pool)| pool.as_deref())
    }

    /// A handle on the pool, to run a whole `advance` inside it: each RK4 step's parallel loop
    /// (and the outputs') then starts from one of its own threads, which stay awake between
    /// them, instead of waking the pool from outside every time.
    pub(super) fn handle(&self) -> Option<Arc<ThreadPool>> {
        self.started.as_ref().and_then(|(_, pool)| pool.clone())
    }
}

impl PartialEq for Pool {
    /// Always equal: the threads are not part of a formation's value.
    fn eq(&self, _: &Self) -> bool {
        true
    }
}
