//! The in-position handshake of trajectory mode: the platform leaves a corner — the
//! end of a δ switch, or the end of the move where the switch has zero length — only once the
//! measured joints are in position, |θ_i,meas − θ_i| ≤ Δθ_i and |δ_meas − δ| ≤ Δδ (the joint
//! errors of eq 14), so that the error model's premise holds when the platform moves.
//!
//! The schedule then runs on its own clock, `t − start − delay`: while it is held at a switch
//! end the clock stands and `delay` grows by the communication steps waited. The decision is
//! taken at the start of each `doStep` from the inputs of that communication point, so the
//! timeline is a deterministic function of the inputs the master hands over, and the whole
//! handshake is part of the saved state. A step that crosses a switch end stops the schedule
//! there (it waits the rest of that step, less than one communication step); a wait longer
//! than `in_position_timeout` is given up with a warning, so a drive that never settles cannot
//! stop the trajectory.
//!
//! In Model Exchange the decisions are taken in Event Mode instead: the switch ends are time
//! events already, a held schedule is re-checked at time events `in_position_poll` apart, and
//! the wait is the time since the hold began ([`Handshake::catch_up`]).

use prrr_fmi_export::persistent;

use super::timeline::Timeline;

/// The handshake's state.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Handshake {
    /// Schedule time lost to waits so far [s]: the schedule runs at `t − start − delay`.
    delay: f64,
    /// The switch end (schedule time) the schedule is held at.
    held: Option<f64>,
    /// The last switch end released: the next one to wait at comes after it.
    released: Option<f64>,
    /// Time waited at the current switch end [s].
    waited_here: f64,
    /// Total time waited [s] (`wait_time`).
    total: f64,
}

persistent!(Handshake {
    delay,
    held,
    released,
    waited_here,
    total,
});

/// What one step of the handshake did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Released {
    /// Nothing released in this step.
    No,
    /// The joints were in position after waiting this long [s].
    InPosition(f64),
    /// The wait was given up after this long [s].
    TimedOut(f64),
}

impl Handshake {
    /// The schedule time at `elapsed` = t − start.
    pub fn clock(&self, elapsed: f64) -> f64 {
        self.held.unwrap_or(elapsed - self.delay)
    }

    /// Total time waited [s].
    pub fn wait_time(&self) -> f64 {
        self.total
    }

    /// The schedule is held at a switch end.
    pub fn waiting(&self) -> bool {
        self.held.is_some()
    }

    /// Model Exchange, at an event at `elapsed`: the wait since the schedule was held is the
    /// time since it reached its switch end, `elapsed − delay − end` (no step sizes involved).
    pub fn catch_up(&mut self, elapsed: f64) {
        if let Some(end) = self.held {
            let waited = (elapsed - self.delay - end).max(self.waited_here);
            self.total += waited - self.waited_here;
            self.waited_here = waited;
        }
    }

    /// One communication step from `elapsed` = t − start over `h`: releases a held schedule
    /// when `in_position` (the inputs at t) or after `timeout`, else waits the step; then holds
    /// the schedule at the next switch end if the step reaches it.
    pub fn step(
        &mut self,
        timeline: &Timeline,
        elapsed: f64,
        h: f64,
        in_position: impl FnOnce() -> bool,
        timeout: f64,
    ) -> Released {
        let mut released = Released::No;
        if let Some(end) = self.held {
            if in_position() {
                released = Released::InPosition(self.waited_here);
            } else if self.waited_here >= timeout {
                released = Released::TimedOut(self.waited_here);
            } else {
                self.waited_here += h;
                self.total += h;
                return Released::No;
            }
            self.held = None;
            self.released = Some(end);
            // The schedule goes on from `end` at this instant.
            self.delay = elapsed - end;
            self.waited_here = 0.0;
        }
        let after = self.released.unwrap_or(f64::NEG_INFINITY);
        let next = timeline.next_switch_end_after(after.max(-1.0));
        let clock = elapsed + h - self.delay;
        if clock >= next {
            self.held = Some(next);
            self.waited_here = clock - next;
            self.total += clock - next;
        }
        released
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn timeline() -> Timeline {
        crate::timeline::fixture::triangle(&[0.1, -0.2, 0.3])
    }

    /// Runs the handshake over `duration` at step `h` with `settle(k)` telling whether the
    /// joints are in position at step k; returns the clocks at the step ends.
    fn run(hs: &mut Handshake, tl: &Timeline, h: f64, n: usize, settle: impl Fn(usize) -> bool) {
        for k in 0..n {
            hs.step(tl, k as f64 * h, h, || settle(k), 1.0);
        }
    }

    #[test]
    fn without_waiting_the_clock_loses_less_than_a_step_per_switch_end() {
        let tl = timeline();
        let h = 1e-3;
        let n = (tl.period() / h) as usize;
        let mut hs = Handshake::default();
        run(&mut hs, &tl, h, n, |_| true);
        // Three switch ends in a cycle, each costing the rest of the step that reaches it.
        assert!(hs.wait_time() < 3.0 * h && hs.wait_time() >= 0.0);
        assert!((hs.clock(n as f64 * h) - (n as f64 * h - hs.wait_time())).abs() < 1e-9);
    }

    #[test]
    fn a_held_schedule_stands_until_the_joints_are_in_position() {
        let tl = timeline();
        let h = 1e-3;
        let first = tl.next_switch_end_after(-1.0);
        let reach = (first / h).ceil() as usize; // the step that reaches the first switch end
        let settle_at = reach + 50;
        let mut hs = Handshake::default();
        run(&mut hs, &tl, h, reach, |_| true);
        assert!(hs.waiting());
        assert_eq!(hs.clock(reach as f64 * h), first);
        run_from(&mut hs, &tl, h, reach, settle_at + 10, settle_at);
        assert!(!hs.waiting());
        // Waited the steps until it settled (and the fraction of the step that reached it).
        let waited = hs.wait_time();
        assert!(
            (waited - (50.0 * h + (reach as f64 * h - first))).abs() < 1e-9,
            "{waited}"
        );
        // The clock went on from the switch end when released.
        let t_end = (settle_at + 10) as f64 * h;
        assert!((hs.clock(t_end) - (first + 10.0 * h)).abs() < 1e-9);
        // A restore continues identically.
        let mut w = prrr_fmi_export::state::Writer::default();
        prrr_fmi_export::state::Persist::save(&hs, &mut w);
        let back: Handshake = prrr_fmi_export::state::Persist::load(
            &mut prrr_fmi_export::state::Reader::new(&w.bytes),
        )
        .unwrap();
        assert_eq!(back, hs);
    }

    fn run_from(hs: &mut Handshake, tl: &Timeline, h: f64, from: usize, to: usize, settle: usize) {
        for k in from..to {
            hs.step(tl, k as f64 * h, h, || k >= settle, 1.0);
        }
    }

    #[test]
    fn a_wait_longer_than_the_timeout_is_given_up() {
        let tl = timeline();
        let h = 1e-2;
        let mut hs = Handshake::default();
        let mut timed_out = None;
        for k in 0..((tl.period() + 5.0) / h) as usize {
            if let Released::TimedOut(w) = hs.step(&tl, k as f64 * h, h, || false, 0.5) {
                timed_out.get_or_insert(w);
            }
        }
        let w = timed_out.expect("given up");
        assert!((0.5..0.5 + 2.0 * h).contains(&w), "{w}");
    }
}
