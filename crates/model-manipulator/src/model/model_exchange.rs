//! The manipulator in Model Exchange: no continuous states and no event indicators, so every
//! output is the function of time, inputs and parameters that Co-Simulation samples, evaluated
//! at the importer's instants ([`Model::evaluate`](prrr_fmi_export::Model::evaluate) after
//! `setTime`).
//!
//! The discrete outputs (`segment`, `switching`) change only in Event Mode: each event
//! iteration latches their values for the interval up to the next time event and announces that
//! instant — in trajectory mode the next phase boundary of the timeline (a corner reached, the
//! end of a δ switch, the cycle's end), in follow mode the end of the running δ switch. A change
//! of `switch_request` (an Integer input, set in Event Mode) starts a switch at the event's
//! time. Follow mode's rates (`theta*_dot`, `delta_dot`) are backward differences of the
//! commanded configuration since the last accepted integrator step or event, as in
//! Co-Simulation since the last communication point.

use prrr_fmi_export::model::{ContinuousState, EventUpdate, ModelExchange};
use prrr_fmi_export::{Logger, ModelError, Values};

use super::{
    in_position, DeltaSource, Follow, Manipulator, Ready, Schedule, Switch, TrapezoidalMove,
};
use crate::handshake::Released;
use crate::timeline::{MotionLimits, Timeline};
use crate::variables::vr;

/// The manipulator's Model Exchange interface: stateless; `completedIntegratorStep` moves the
/// base of follow mode's backward differences.
pub const INTERFACE: ModelExchange = ModelExchange {
    continuous_states: &[] as &[ContinuousState],
    event_indicators: &[],
    output_dependencies: &[],
    needs_completed_integrator_step: true,
};

/// Relative tolerance within which an event time is taken to be a phase boundary (the
/// importer's time is the announced one up to rounding).
const EVENT_TOLERANCE: f64 = 1e-9;

/// The discrete outputs between two events.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Latched {
    segment: i32,
    switching: bool,
}

prrr_fmi_export::persistent!(Latched { segment, switching });

impl Switch {
    /// When the switch ends.
    fn end(&self, limits: &MotionLimits) -> f64 {
        let m = TrapezoidalMove::new(
            self.to - self.from,
            limits.delta_speed,
            limits.delta_acceleration,
        );
        self.start + m.duration()
    }
}

impl Follow {
    /// After a step (Co-Simulation) or an accepted integrator step or event (Model Exchange) to
    /// `t`: the commanded configuration now becomes the base of the rates' backward difference,
    /// and the rate over the interval since the last base is kept for evaluations at `t`.
    pub(super) fn record_reference(&mut self, v: &Values, t: f64) -> Result<(), ModelError> {
        let reference = [v.get(vr::X), v.get(vr::Y), v.get(vr::PHI), v.get(vr::DELTA)];
        // An interval too short to change the time keeps the last rate.
        if let Some((t0, r0)) = self.previous_reference.filter(|(t0, _)| t > *t0) {
            let dt = t - t0;
            let rate: [f64; 4] = std::array::from_fn(|k| (reference[k] - r0[k]) / dt);
            if let Some(k) = rate.iter().position(|r| !r.is_finite()) {
                let name = ["x_ref", "y_ref", "phi_ref", "delta"][k];
                return Err(ModelError::error(format!(
                    "{name} moved from {:e} to {:e} within {dt:e} s: its rate overflows \
                     (theta*_dot, delta_dot)",
                    r0[k], reference[k]
                )));
            }
            let old = self.reference_rate;
            // A rate that overflows only in its change (a jump of the inputs) gives no
            // acceleration (the loads' backward difference, see `Follow::command`).
            self.reference_acceleration = std::array::from_fn(|k| {
                let a = (rate[k] - old[k]) / dt;
                if a.is_finite() {
                    a
                } else {
                    0.0
                }
            });
            self.reference_rate = rate;
        }
        self.previous_reference = Some((t, reference));
        Ok(())
    }
}

/// Trajectory mode at `t` (relative to the start): the discrete outputs of the phase that runs
/// from `t` on, and the time (relative to the start) at which it ends.
fn trajectory_event(timeline: &Timeline, t: f64) -> (Latched, Option<f64>) {
    let period = timeline.period();
    let latch = |at: f64| {
        let s = timeline.at(at);
        Latched {
            segment: s.segment as i32,
            switching: s.switching,
        }
    };
    if period.is_nan() || period <= 0.0 {
        return (latch(t), None);
    }
    let tol = EVENT_TOLERANCE * t.abs().max(1.0);
    let mut cycle = (t / period).floor();
    let mut local = t - cycle * period;
    if local + tol >= period {
        cycle += 1.0;
        local -= period;
    }
    let mut boundaries: Vec<f64> = timeline.phase_starts().collect();
    boundaries.push(period);
    let next = boundaries
        .iter()
        .copied()
        .find(|&b| b > local + tol)
        .unwrap_or(period);
    let previous = boundaries
        .iter()
        .copied()
        .filter(|&b| b <= local + tol)
        .fold(0.0, f64::max);
    let base = cycle * period;
    // The middle of the phase stands for all of it (its discrete outputs are constant there).
    (latch(base + 0.5 * (previous + next)), Some(base + next))
}

/// Follow mode at `t`: the discrete outputs until the running switch ends, and when it ends.
fn follow_event(follow: &Follow, limits: &MotionLimits, t: f64) -> (Latched, Option<f64>) {
    let tol = EVENT_TOLERANCE * t.abs().max(1.0);
    let end = follow
        .switch
        .map(|s| s.end(limits))
        .filter(|&end| end > t + tol);
    (
        Latched {
            segment: follow.switches_done,
            switching: end.is_some(),
        },
        end,
    )
}

impl Manipulator {
    /// Model Exchange: the latched discrete outputs replace those of the instant (called at the
    /// end of every output update; Co-Simulation never latches).
    pub(super) fn apply_latch(&self, v: &mut Values) {
        if let Some(l) = self.latched {
            v.set(vr::SEGMENT, l.segment);
            v.set(vr::SWITCHING, l.switching);
        }
    }

    /// [`Model::update_discrete_states`](prrr_fmi_export::Model::update_discrete_states): a
    /// switch request (follow mode, `delta_source = 2`) starts a switch now; the discrete
    /// outputs are latched until the next time event, which is announced.
    pub(super) fn event_iteration(
        &mut self,
        v: &mut Values,
        log: &Logger,
    ) -> Result<EventUpdate, ModelError> {
        self.rebuild_after_restore(v);
        let t = v.time();
        let poll = self.handshake_event(v, t, log);
        let Some(Ready { config, schedule }) = &self.ready else {
            return Err(ModelError::error(
                "the manipulator is not configured (its initialization failed)",
            ));
        };
        let (latched, next) = match schedule {
            Schedule::Timeline(timeline) => {
                // On the schedule's clock (which stands while the handshake holds it).
                let clock = self.handshake.clock(t - self.start_time);
                let (latched, next) = trajectory_event(timeline, clock);
                match poll {
                    Some(poll) => (latched, Some(t + poll)),
                    None => (latched, next.map(|n| t + (n - clock))),
                }
            }
            Schedule::Follow => {
                if config.delta_source == DeltaSource::Switched {
                    let optimised = self.follow.handle_switch_request(config, v, t, log);
                    self.optimisations += usize::from(optimised);
                }
                follow_event(&self.follow, &config.limits, t)
            }
        };
        let follow = matches!(schedule, Schedule::Follow);
        self.latched = Some(latched);
        self.update(v, t, Some(log));
        if follow {
            self.follow.record_reference(v, t)?;
        }
        Ok(EventUpdate {
            next_event_time: next.filter(|&n| n > t),
            ..EventUpdate::default()
        })
    }

    /// The in-position handshake in Event Mode (trajectory mode with `use_measured` and
    /// `wait_in_position`): the schedule is held at a switch end reached now, released once
    /// the measured joints are in position (checked at once, then every `in_position_poll`)
    /// or after `in_position_timeout`. Returns the poll interval while it holds.
    fn handshake_event(&mut self, v: &mut Values, t: f64, log: &Logger) -> Option<f64> {
        let waits = matches!(
            &self.ready,
            Some(Ready { config, schedule: Schedule::Timeline(_) }) if config.waits_in_position()
        );
        if !waits {
            return None;
        }
        // The setpoints at t on the current clock: what the joints must reach.
        self.update(v, t, None);
        let Some(Ready {
            config,
            schedule: Schedule::Timeline(timeline),
        }) = &self.ready
        else {
            return None;
        };
        let elapsed = t - self.start_time;
        self.handshake.catch_up(elapsed);
        // A switch end announced as this event is reached now, up to the event time's rounding.
        let reach = EVENT_TOLERANCE * elapsed.abs().max(1.0);
        let timeout = config.in_position_timeout;
        for h in [reach, 0.0] {
            let released =
                self.handshake
                    .step(timeline, elapsed, h, || in_position(config, v), timeout);
            if let Released::TimedOut(waited) = released {
                log.warning(&format!(
                    "t = {t} s: the joints were not in position after waiting {waited} s \
                     (in_position_timeout); the trajectory goes on"
                ));
            }
        }
        self.handshake.waiting().then_some(config.in_position_poll)
    }

    /// [`Model::completed_integrator_step`](prrr_fmi_export::Model::completed_integrator_step):
    /// follow mode's rates now differ from this instant; never asks for an event.
    pub(super) fn accepted_step(&mut self, v: &mut Values) -> Result<bool, ModelError> {
        if matches!(
            self.ready,
            Some(Ready {
                schedule: Schedule::Follow,
                ..
            })
        ) {
            self.follow.record_reference(v, v.time())?;
        }
        Ok(false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn timeline() -> Timeline {
        // The second switch has zero length: its phase lasts no time.
        crate::timeline::fixture::triangle(&[0.1, 0.3, 0.3])
    }

    /// Walking from event to event visits every phase of positive length once per cycle, and
    /// between two events the sampled discrete outputs equal the latched ones.
    #[test]
    fn time_events_are_the_phase_boundaries() {
        let tl = timeline();
        let period = tl.period();
        let mut t = 0.0;
        let mut events = 0;
        while t < 2.0 * period - 1e-9 {
            let (latched, next) = trajectory_event(&tl, t);
            let next = next.expect("a periodic timeline always has a next event");
            assert!(next > t);
            for k in 1..50 {
                let s = tl.at(t + (next - t) * k as f64 / 50.0);
                assert_eq!(
                    (s.segment as i32, s.switching),
                    (latched.segment, latched.switching)
                );
            }
            events += 1;
            t = next;
        }
        // 3 moves and 2 switches of positive length per cycle.
        assert_eq!(events, 2 * 5);
        // An event time off the boundary by rounding still moves on to the next phase.
        let first = trajectory_event(&tl, 0.0).1.unwrap();
        let (_, after) = trajectory_event(&tl, first * (1.0 - 1e-15));
        assert!(after.unwrap() > first);
    }
}
