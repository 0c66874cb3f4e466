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

use super::exchange::{Bank, Banks, Links};
use crate::backend::StepOutcome;
use crate::error::{HarnessError, Result};
use crate::instance::FmuInstance;
use crate::simulation::{Experiment, Recorder, Schedule};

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
/// threads and round, no read-modify-write. With its round a thread casts a vote (to stop the
/// run), and every thread learns whether anyone voted in that round: a decision all threads take
/// at the same round. It is abandoned (every wait returns `None`) once a thread leaves the run
/// without waiting.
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

    /// Thread `me` has reached `round` (1, 2, … for its successive waits) with `vote` and waits
    /// for every other thread to reach it; whether any thread voted in this round, `None` if
    /// the barrier was abandoned.
    fn wait(&self, me: usize, round: u64, vote: bool) -> Option<bool> {
        self.reached[me].store(round << 1 | u64::from(vote), Ordering::Release);
        let mut any = vote;
        for (other, reached) in self.reached.iter().enumerate() {
            if other == me {
                continue;
            }
            let backoff = Backoff::new();
            let seen = loop {
                let seen = reached.load(Ordering::Acquire);
                if seen >> 1 >= round {
                    break seen;
                }
                if self.abandoned.load(Ordering::Acquire) {
                    return None;
                }
                backoff.snooze();
            };
            // A thread already in the next round did not vote in this one (a vote ends the run).
            any |= seen >> 1 == round && seen & 1 == 1;
        }
        (!self.abandoned.load(Ordering::Acquire)).then_some(any)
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

/// What the threads share besides the slots. A thread that fails or whose component ends the
/// run records why here and votes to stop at the next barrier, so all leave at the same step.
struct Control {
    barrier: SpinBarrier,
    failure: Mutex<Option<HarnessError>>,
    terminated_at: Mutex<Option<f64>>,
}

impl Control {
    fn fail(&self, error: HarnessError) {
        let mut failure = self.failure.lock().unwrap_or_else(|p| p.into_inner());
        failure.get_or_insert(error);
    }

    fn terminate(&self, at: f64) {
        let mut terminated = self.terminated_at.lock().unwrap_or_else(|p| p.into_inner());
        *terminated = Some(terminated.map_or(at, |t: f64| t.min(at)));
    }
}

/// What a thread does with one of its components.
pub(super) trait Stepper {
    /// `doStep(t, h)`, then (unless it ended the run) publish the outputs into `bank`.
    fn step(&mut self, t: f64, h: f64, bank: Bank<'_>) -> Result<StepOutcome>;
    /// Apply the inputs from `bank`.
    fn apply(&mut self, bank: Bank<'_>) -> Result<()>;
    /// Read the recorded variables into their columns of `row`.
    fn record(&mut self, row: &mut [f64]) -> Result<()>;
}

/// One component of the system as a thread sees it.
pub(super) struct Member<'a> {
    pub instance: &'a mut FmuInstance,
    pub links: &'a mut Links,
    pub recorder: Option<&'a mut Recorder>,
}

impl Stepper for Member<'_> {
    fn step(&mut self, t: f64, h: f64, bank: Bank<'_>) -> Result<StepOutcome> {
        let outcome = self.instance.do_step(t, h)?;
        if !matches!(outcome, StepOutcome::Terminated { .. }) {
            self.links.publish(self.instance, bank)?;
        }
        Ok(outcome)
    }

    fn apply(&mut self, bank: Bank<'_>) -> Result<()> {
        self.links.apply(self.instance, bank).map(|_| ())
    }

    fn record(&mut self, row: &mut [f64]) -> Result<()> {
        match self.recorder.as_deref_mut() {
            Some(recorder) => recorder.read(self.instance, row),
            None => Ok(()),
        }
    }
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
pub(super) fn run<S: Stepper + Send>(
    groups: Vec<Vec<S>>,
    banks: Banks<'_>,
    plan: Plan,
    progress: impl FnMut(u64),
) -> Result<Outcome> {
    let control = Control {
        barrier: SpinBarrier::new(groups.len()),
        failure: Mutex::new(None),
        terminated_at: Mutex::new(None),
    };
    let mut groups = groups.into_iter();
    let mut first = groups.next().unwrap_or_default();
    let mut progress = progress;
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
fn run_group<S: Stepper>(
    me: usize,
    members: &mut [S],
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
    // This thread failed after the last barrier (applying or recording).
    let mut failed = false;
    while done < plan.schedule.steps {
        let t = plan.experiment.point(done, plan.schedule);
        let h = plan.experiment.point(done + 1, plan.schedule) - t;
        let bank = banks.of(done + 1);
        let mut stop = failed;
        if !failed {
            for m in members.iter_mut() {
                match m.step(t, h, bank) {
                    Ok(StepOutcome::Terminated { at }) => {
                        control.terminate(at);
                        stop = true;
                    }
                    Ok(_) => {}
                    Err(e) => {
                        control.fail(e);
                        stop = true;
                    }
                }
            }
        }
        let round = done - plan.first + 1;
        match control.barrier.wait(me, round, stop) {
            Some(false) => {}
            Some(true) | None => break,
        }
        done += 1;
        for m in members.iter_mut() {
            if let Err(e) = m.apply(bank) {
                control.fail(e);
                failed = true;
            }
        }
        if plan.recorded(done) {
            let start = rows.len();
            rows.resize(start + plan.width, 0.0);
            for m in members.iter_mut() {
                if let Err(e) = m.record(&mut rows[start..]) {
                    control.fail(e);
                    failed = true;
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
    use std::sync::atomic::AtomicU64 as Counter;

    /// A component that counts its calls, fails or ends the run at a given step, and records
    /// its number into its column.
    struct Fake<'a> {
        column: usize,
        steps: u64,
        fail_at: Option<u64>,
        terminate_at: Option<u64>,
        calls: &'a Counter,
    }

    impl<'a> Fake<'a> {
        fn new(column: usize, calls: &'a Counter) -> Self {
            Self {
                column,
                steps: 0,
                fail_at: None,
                terminate_at: None,
                calls,
            }
        }
    }

    impl Stepper for Fake<'_> {
        fn step(&mut self, t: f64, _h: f64, _bank: Bank<'_>) -> Result<StepOutcome> {
            self.calls.fetch_add(1, Ordering::Relaxed);
            self.steps += 1;
            if self.fail_at == Some(self.steps) {
                return Err(HarnessError::InvalidArgument(format!(
                    "component {} failed",
                    self.column
                )));
            }
            if self.terminate_at == Some(self.steps) {
                return Ok(StepOutcome::Terminated { at: t });
            }
            Ok(StepOutcome::Completed)
        }

        fn apply(&mut self, _bank: Bank<'_>) -> Result<()> {
            Ok(())
        }

        fn record(&mut self, row: &mut [f64]) -> Result<()> {
            row[self.column] = (self.column * 1000) as f64 + self.steps as f64;
            Ok(())
        }
    }

    fn plan(steps: u64, record_every: u64, width: usize) -> Plan {
        Plan {
            experiment: Experiment {
                start: 0.0,
                stop: steps as f64 * 0.5,
                step: 0.5,
                tolerance: None,
            },
            schedule: Schedule {
                steps,
                ends_at_stop: true,
            },
            first: 0,
            record_every,
            width,
        }
    }

    #[test]
    fn every_thread_records_the_same_points_in_its_own_columns() {
        let calls = Counter::new(0);
        let groups = vec![
            vec![Fake::new(0, &calls), Fake::new(2, &calls)],
            vec![Fake::new(1, &calls)],
            vec![Fake::new(3, &calls)],
        ];
        let mut reported = Vec::new();
        let outcome = run(groups, Banks::none(), plan(100, 7, 4), |d| reported.push(d)).unwrap();
        assert_eq!(outcome.steps_done, 100);
        assert_eq!(outcome.terminated_at, None);
        assert_eq!(calls.load(Ordering::Relaxed), 400);
        assert_eq!(reported, (1..=100).collect::<Vec<_>>());
        let recorded: Vec<u64> = (1..=100).filter(|d| d % 7 == 0 || *d == 100).collect();
        let columns = [vec![0, 2], vec![1], vec![3]];
        for (rows, columns) in outcome.rows.iter().zip(columns) {
            assert_eq!(rows.len(), recorded.len() * 4);
            for (row, done) in rows.chunks(4).zip(&recorded) {
                for &c in &columns {
                    assert_eq!(row[c], (c * 1000) as f64 + *done as f64);
                }
            }
        }
    }

    #[test]
    fn a_failure_in_one_thread_stops_every_thread_at_that_step_with_its_error() {
        let calls = Counter::new(0);
        let mut failing = Fake::new(1, &calls);
        failing.fail_at = Some(37);
        let groups = vec![vec![Fake::new(0, &calls)], vec![failing]];
        let error = run(groups, Banks::none(), plan(100, 1, 2), |_| {})
            .err()
            .expect("the failure comes back");
        assert!(error.to_string().contains("component 1 failed"), "{error}");
        // Both stepped 37 times: nobody went on after the failing step.
        assert_eq!(calls.load(Ordering::Relaxed), 74);
    }

    #[test]
    fn a_component_that_ends_the_run_ends_it_for_every_thread() {
        let calls = Counter::new(0);
        let mut ending = Fake::new(0, &calls);
        ending.terminate_at = Some(20);
        let groups = vec![vec![Fake::new(1, &calls)], vec![ending]];
        let outcome = run(groups, Banks::none(), plan(100, 1, 2), |_| {}).unwrap();
        // Step 20 (from t = 9.5) did not complete: 19 steps done, the run ended at 9.5.
        assert_eq!(outcome.steps_done, 19);
        assert_eq!(outcome.terminated_at, Some(9.5));
        assert_eq!(calls.load(Ordering::Relaxed), 40);
        for rows in &outcome.rows {
            assert_eq!(rows.len(), 19 * 2);
        }
    }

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
                        assert_eq!(barrier.wait(me, 2 * round + 1, false), Some(false));
                        // Nobody has started the next round before everyone finished this one.
                        let seen = counter.load(Ordering::SeqCst);
                        assert!((3 * (round + 1)..3 * (round + 2)).contains(&seen));
                        assert_eq!(barrier.wait(me, 2 * round + 2, false), Some(false));
                    }
                    // A vote ends the run: every thread learns of it in the same round.
                    assert_eq!(barrier.wait(me, 2001, me == 2), Some(true));
                });
            }
        });
        let lonely = SpinBarrier::new(2);
        lonely.abandoned.store(true, Ordering::Release);
        assert_eq!(lonely.wait(0, 1, false), None);
    }
}
