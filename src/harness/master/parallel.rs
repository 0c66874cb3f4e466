//! Jacobi steps on several threads.
//!
//! With [`Coupling::Jacobi`](super::Coupling::Jacobi) the components' steps of one communication
//! step are independent of one another, and so are their publications and applications (see
//! module `exchange`). The components are split into groups, one thread per group; per step each
//! thread does, for each of its components, `doStep` and publish (into the bank of the step's
//! parity), waits at one barrier, then applies and, at a recorded point, records them. One barrier
//! per step suffices because of the two banks: a thread can publish step `k + 1` only after every
//! thread reached the barrier of step `k + 1`, i.e. finished applying step `k`. Every FMU call on
//! an instance is made by the thread that owns it, one at a time (the FMI rule).
//!
//! The results are bit-identical to the serial Jacobi master for any grouping: the same calls
//! with the same arguments reach every instance in the same order (a test checks it).
//!
//! The groups balance the per-component costs measured over the first steps, which the serial
//! master runs ([`CALIBRATION_STEPS`]): longest cost first, each to the least loaded thread.
//! The barrier spins briefly and then yields, so an oversubscribed machine slows the run down
//! but does not stall it.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Duration;

use crossbeam_utils::{Backoff, CachePadded};

use super::super::backend::StepOutcome;
use super::super::error::{HarnessError, Result};
use super::super::instance::Instance;
use super::super::simulation::{Experiment, Recorder, Schedule};
use super::exchange::{Banks, Links};

/// Steps the serial master runs first, timing each component, before the threads take over.
pub const CALIBRATION_STEPS: u64 = 50;

/// Component indices per thread: each component, costliest first, goes to the thread with the
/// least cost so far (the LPT rule). Empty groups are dropped.
pub(super) fn partition(costs: &[Duration], threads: usize) -> Vec<Vec<usize>> {
    let threads = threads.clamp(1, costs.len().max(1));
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&a, &b| costs[b].cmp(&costs[a]).then(a.cmp(&b)));
    let mut groups = vec![(Duration::ZERO, Vec::new()); threads];
    for c in order {
        let lightest = (0..threads)
            .min_by_key(|&g| (groups[g].0, g))
            .expect("at least one group");
        groups[lightest].0 += costs[c];
        groups[lightest].1.push(c);
    }
    groups
        .into_iter()
        .map(|(_, mut members)| {
            members.sort_unstable();
            members
        })
        .filter(|members| !members.is_empty())
        .collect()
}

/// A barrier for a fixed number of threads that spins, then yields, while it waits. Each thread
/// announces the rounds it has reached in a counter of its own (on its own cache line) and waits
/// until every other counter has reached the same round: one cache-line transfer per pair of
/// threads and round, no read-modify-write. It is abandoned (every wait returns `false`) once a
/// thread leaves the run without waiting.
struct SpinBarrier {
    reached: Box<[CachePadded<AtomicU64>]>,
    abandoned: AtomicBool,
}

impl SpinBarrier {
    fn new(parties: usize) -> Self {
        Self {
            reached: (0..parties)
                .map(|_| CachePadded::new(AtomicU64::new(0)))
                .collect(),
            abandoned: AtomicBool::new(false),
        }
    }

    /// Thread `me` has reached `round` (1, 2, … for its successive waits) and waits for every
    /// other thread to reach it; `false` if the barrier was abandoned.
    fn wait(&self, me: usize, round: u64) -> bool {
        self.reached[me].store(round, Ordering::Release);
        for (other, reached) in self.reached.iter().enumerate() {
            if other == me {
                continue;
            }
            let backoff = Backoff::new();
            while reached.load(Ordering::Acquire) < round {
                if self.abandoned.load(Ordering::Acquire) {
                    return false;
                }
                backoff.snooze();
            }
        }
        !self.abandoned.load(Ordering::Acquire)
    }
}

/// Abandons the barrier when a thread's loop ends by unwinding, so no other thread waits forever.
struct AbandonOnUnwind<'a>(&'a SpinBarrier);

impl Drop for AbandonOnUnwind<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.abandoned.store(true, Ordering::Release);
        }
    }
}

/// What the threads share besides the slots.
struct Control {
    barrier: SpinBarrier,
    /// Set before the barrier by a thread that failed or whose component ended the run; read by
    /// every thread after it, so all leave at the same step.
    stop: AtomicBool,
    failure: Mutex<Option<HarnessError>>,
    terminated_at: Mutex<Option<f64>>,
}

impl Control {
    fn fail(&self, error: HarnessError) {
        let mut failure = self.failure.lock().unwrap_or_else(|p| p.into_inner());
        failure.get_or_insert(error);
        self.stop.store(true, Ordering::Release);
    }

    fn terminate(&self, at: f64) {
        let mut terminated = self.terminated_at.lock().unwrap_or_else(|p| p.into_inner());
        *terminated = Some(terminated.map_or(at, |t: f64| t.min(at)));
        self.stop.store(true, Ordering::Release);
    }
}

/// One component as a thread sees it.
pub(super) struct Member<'a> {
    pub instance: &'a mut Instance,
    pub links: &'a mut Links,
    pub recorder: Option<&'a mut Recorder>,
}

/// The steps to run and where to record.
#[derive(Clone, Copy)]
pub(super) struct Plan {
    pub experiment: Experiment,
    pub schedule: Schedule,
    /// Steps done before the threads start.
    pub first: u64,
    pub record_every: u64,
    /// Columns per recorded row.
    pub width: usize,
}

impl Plan {
    pub fn recorded(&self, done: u64) -> bool {
        done % self.record_every == 0 || done == self.schedule.steps
    }
}

/// How a parallel run ended.
pub(super) struct Outcome {
    /// Communication steps done in all.
    pub steps_done: u64,
    pub terminated_at: Option<f64>,
    /// Per group, the recorded rows (full width, only that group's columns filled).
    pub rows: Vec<Vec<f64>>,
}

/// Runs `plan` with one thread per group (the calling thread takes the first);
/// `progress(done)` is called by the calling thread after every step.
pub(super) fn run(
    groups: Vec<Vec<Member<'_>>>,
    banks: Banks<'_>,
    plan: Plan,
    mut progress: impl FnMut(u64),
) -> Result<Outcome> {
    let control = Control {
        barrier: SpinBarrier::new(groups.len()),
        stop: AtomicBool::new(false),
        failure: Mutex::new(None),
        terminated_at: Mutex::new(None),
    };
    let mut groups = groups.into_iter();
    let mut first = groups.next().unwrap_or_default();
    let (rows, steps_done) = std::thread::scope(|scope| {
        let workers: Vec<_> = groups
            .enumerate()
            .map(|(worker, mut members)| {
                let control = &control;
                scope.spawn(move || {
                    run_group(worker + 1, &mut members, banks, plan, control, |_| {})
                })
            })
            .collect();
        let (main_rows, steps_done) =
            run_group(0, &mut first, banks, plan, &control, &mut progress);
        let mut rows = vec![main_rows];
        for worker in workers {
            match worker.join() {
                Ok((worker_rows, _)) => rows.push(worker_rows),
                Err(payload) => std::panic::resume_unwind(payload),
            }
        }
        (rows, steps_done)
    });
    if let Some(error) = control
        .failure
        .into_inner()
        .unwrap_or_else(|p| p.into_inner())
    {
        return Err(error);
    }
    Ok(Outcome {
        steps_done,
        terminated_at: control
            .terminated_at
            .into_inner()
            .unwrap_or_else(|p| p.into_inner()),
        rows,
    })
}

/// Thread `me`'s loop over the steps of `plan`; returns its recorded rows and the steps done.
fn run_group(
    me: usize,
    members: &mut [Member<'_>],
    banks: Banks<'_>,
    plan: Plan,
    control: &Control,
    mut progress: impl FnMut(u64),
) -> (Vec<f64>, u64) {
    let _guard = AbandonOnUnwind(&control.barrier);
    let recorded_rows = (plan.schedule.steps - plan.first) / plan.record_every + 1;
    let mut rows = Vec::with_capacity(
        usize::try_from(recorded_rows)
            .unwrap_or(usize::MAX)
            .min(1 << 22)
            .saturating_mul(plan.width),
    );
    let mut done = plan.first;
    while done < plan.schedule.steps {
        let t = plan.experiment.point(done, plan.schedule);
        let h = plan.experiment.point(done + 1, plan.schedule) - t;
        let bank = banks.of(done + 1);
        if !control.stop.load(Ordering::Relaxed) {
            for m in members.iter_mut() {
                match m.instance.do_step(t, h) {
                    Ok(StepOutcome::Terminated { at }) => control.terminate(at),
                    Ok(_) => {
                        if let Err(e) = m.links.publish(m.instance, bank) {
                            control.fail(e);
                        }
                    }
                    Err(e) => control.fail(e),
                }
            }
        }
        let round = done - plan.first + 1;
        if !control.barrier.wait(me, round) || control.stop.load(Ordering::Acquire) {
            break;
        }
        done += 1;
        for m in members.iter_mut() {
            if let Err(e) = m.links.apply(m.instance, bank) {
                control.fail(e);
            }
        }
        if plan.recorded(done) {
            let start = rows.len();
            rows.resize(start + plan.width, 0.0);
            for m in members.iter_mut() {
                if let Some(recorder) = m.recorder.as_deref_mut() {
                    if let Err(e) = recorder.read(m.instance, &mut rows[start..]) {
                        control.fail(e);
                    }
                }
            }
        }
        progress(done);
    }
    (rows, done)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(v: &[u64]) -> Vec<Duration> {
        v.iter().map(|&m| Duration::from_millis(m)).collect()
    }

    #[test]
    fn the_costliest_component_gets_a_thread_of_its_own_when_it_outweighs_the_rest() {
        // The manipulator and four drives.
        assert_eq!(
            partition(&ms(&[40, 10, 10, 10, 10]), 2),
            vec![vec![0], vec![1, 2, 3, 4]]
        );
        assert_eq!(
            partition(&ms(&[10, 10, 10, 10]), 2),
            vec![vec![0, 2], vec![1, 3]]
        );
    }

    #[test]
    fn more_threads_than_components_leave_no_empty_group() {
        assert_eq!(partition(&ms(&[1, 2]), 8), vec![vec![1], vec![0]]);
        assert_eq!(partition(&ms(&[3]), 1), vec![vec![0]]);
    }

    #[test]
    fn the_barrier_holds_every_thread_until_all_arrived_and_reports_abandonment() {
        let barrier = SpinBarrier::new(3);
        let counter = AtomicU64::new(0);
        std::thread::scope(|s| {
            for me in 0..3 {
                let (barrier, counter) = (&barrier, &counter);
                s.spawn(move || {
                    for round in 0..1000 {
                        counter.fetch_add(1, Ordering::SeqCst);
                        assert!(barrier.wait(me, 2 * round + 1));
                        // Nobody has started the next round before everyone finished this one.
                        let seen = counter.load(Ordering::SeqCst);
                        assert!((3 * (round + 1)..3 * (round + 2)).contains(&seen));
                        assert!(barrier.wait(me, 2 * round + 2));
                    }
                });
            }
        });
        let lonely = SpinBarrier::new(2);
        lonely.abandoned.store(true, Ordering::Release);
        assert!(!lonely.wait(0, 1));
    }
}
