//! Sharing one call's environments between the calling thread and a few helper threads
//! that sleep between calls. Why not rayon: its caller blocks while its workers do the work,
//! and its idle workers spin (yielding) between calls, which at one call every ~60 us made
//! about a third of a vector step's CPU time. Here the caller works too, helpers join when
//! they wake (the caller never waits for one to start), and an idle helper sleeps on a
//! condition variable.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard, OnceLock};

/// A job as the helpers see it: run it until it finds no more work.
type Job = &'static (dyn Fn() + Sync);

struct State {
    /// The current job, `None` between calls (and once the caller stops taking helpers).
    job: Option<Job>,
    /// Counts jobs, so a helper runs each at most once.
    generation: u64,
    /// Helpers inside the current job.
    running: usize,
}

struct Pool {
    state: Mutex<State>,
    /// Helpers wait here for a job.
    work: Condvar,
    /// The caller waits here for `running` to reach 0.
    idle: Condvar,
    /// Held by the one call that uses the helpers; a concurrent call works alone.
    owner: Mutex<()>,
    helpers: usize,
}

/// The threads a call steps on, the caller included: `RDW_VEC_THREADS` if it is a whole
/// number from 1 (e.g. 1 on a machine shared with a trainer), else the CPUs; at most 16.
fn threads() -> usize {
    std::env::var("RDW_VEC_THREADS")
        .ok()
        .and_then(|v| v.trim().parse::<usize>().ok())
        .filter(|n| *n >= 1)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .min(16)
}

/// The helper threads: one fewer than `threads()` (the caller is the other).
fn pool() -> &'static Pool {
    static POOL: OnceLock<&'static Pool> = OnceLock::new();
    POOL.get_or_init(|| {
        let cpus = threads();
        let pool: &'static Pool = Box::leak(Box::new(Pool {
            state: Mutex::new(State {
                job: None,
                generation: 0,
                running: 0,
            }),
            work: Condvar::new(),
            idle: Condvar::new(),
            owner: Mutex::new(()),
            helpers: cpus - 1,
        }));
        for i in 0..pool.helpers {
            // A helper that cannot start only leaves more work to the caller.
            let _ = std::thread::Builder::new()
                .name(format!("rdw-vec-{i}"))
                .spawn(move || helper(pool));
        }
        pool
    })
}

/// The threads a shared call steps on, the caller included (`RDW_VEC_THREADS`, read once).
pub fn threads_used() -> usize {
    pool().helpers + 1
}

fn lock(m: &Mutex<State>) -> MutexGuard<'_, State> {
    // The state is a few counters, consistent at every unlock: a poisoned lock is usable.
    m.lock().unwrap_or_else(|e| e.into_inner())
}

fn helper(pool: &'static Pool) {
    let mut seen = 0;
    let mut st = lock(&pool.state);
    loop {
        match st.job {
            Some(job) if st.generation != seen => {
                seen = st.generation;
                st.running += 1;
                drop(st);
                // A panic is the job's to report (it catches its own); never lose the count.
                let _ = catch_unwind(AssertUnwindSafe(job));
                st = lock(&pool.state);
                st.running -= 1;
                if st.running == 0 {
                    pool.idle.notify_all();
                }
            }
            _ => st = pool.work.wait(st).unwrap_or_else(|e| e.into_inner()),
        }
    }
}

/// Withdraws the published job and waits for the helpers inside it, also when the caller
/// unwinds: after this, no helper touches the job.
struct Withdraw(&'static Pool);

impl Drop for Withdraw {
    fn drop(&mut self) {
        let mut st = lock(&self.0.state);
        st.job = None;
        while st.running > 0 {
            st = self.0.idle.wait(st).unwrap_or_else(|e| e.into_inner());
        }
    }
}

/// Runs `f(i)` once for every `i` in `0..n`, shared between the calling thread and the
/// helpers that wake in time; returns when every `f(i)` has returned: `Err` if one panicked
/// (the others still ran).
pub fn for_each_index(n: usize, f: &(dyn Fn(usize) + Sync)) -> Result<(), ()> {
    let next = AtomicUsize::new(0);
    let panicked = AtomicBool::new(false);
    let work = || {
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            if i >= n {
                break;
            }
            if catch_unwind(AssertUnwindSafe(|| f(i))).is_err() {
                panicked.store(true, Ordering::Relaxed);
            }
        }
    };
    let pool = pool();
    let owner = pool.owner.try_lock();
    if owner.is_ok() && pool.helpers > 0 {
        let job: &(dyn Fn() + Sync) = &work;
        // SAFETY: the helpers use `job` only between taking it from `state.job` (which
        // counts them in `running`) and decrementing `running`. `Withdraw` removes the job
        // from `state` and waits for `running` to be 0 before this frame ends (also on
        // unwinding), so no helper uses `job`, or what it borrows, after that.
        let job: Job = unsafe { std::mem::transmute::<&(dyn Fn() + Sync), Job>(job) };
        let withdraw = Withdraw(pool);
        {
            let mut st = lock(&pool.state);
            st.job = Some(job);
            st.generation += 1;
        }
        pool.work.notify_all();
        work();
        drop(withdraw);
    } else {
        work(); // no helpers, or another call has them
    }
    drop(owner);
    if panicked.load(Ordering::Relaxed) {
        Err(())
    } else {
        Ok(())
    }
}
