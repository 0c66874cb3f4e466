//! The drive in Model Exchange (docs/drives.md, "Model Exchange"): the importer integrates the
//! continuous states, the FMU keeps the sampled parts.
//!
//! **Continuous states** — `motor_position` p, `velocity` ω and `torque` τ (existing outputs,
//! value references unchanged), with `der(motor_position)` = ω, `der(velocity)` =
//! [`acceleration`] (the function Co-Simulation's integration steps call) and `der(torque)` =
//! (τ_ref − τ)/T_c, the current loop whose Co-Simulation step is its exact solution over h.
//! With T_c = 0 the derivative is 0 and τ is set to τ_ref at each tick.
//!
//! **Discrete states, at time events only** — tick k at `t_0 + k·T_s`, computed from k (never
//! accumulated) and announced as the next event time at every event iteration: the encoder is
//! read there ([`count_of`] at p), and [`Drive::tick`] (the Co-Simulation controller itself)
//! updates the velocity estimate, the integrator, the command and the one-sample delay.
//! `encoder_count`, `position_meas`, `in_position`, `saturated`, `velocity_estimate` and
//! `torque_command` hold between ticks.
//!
//! **Backlash** — massless play, as in Co-Simulation: the joint has no dynamics of its own, so
//! no state; it rests while the gap is open and is pushed along by the motor once it closes.
//! Its contact is a discrete mode switched by two event indicators with the mode as hysteresis:
//! free → pushed up when the gap closes while moving up, pushed up → free when ω turns
//! negative (likewise down). The joint is continuous across each switch (the offset p − joint
//! is kept, not reset to ±backlash/2).

use prrr_fmi_export::model::{ContinuousState, EventUpdate, ModelExchange, StateDependency};
use prrr_fmi_export::variables::ValueRef;
use prrr_fmi_export::{ModelError, Values};

use super::{acceleration, count_of, floor, tanh, vr, Drive, Inputs, Params, INPUTS};

/// What each derivative depends on directly: ṗ on ω; ω̇ on ω, τ and load_torque; τ̇ on τ
/// (its reference is a discrete state).
const DER_P_DEPENDS_ON: &[u32] = &[vr::VELOCITY.vr()];
const DER_W_DEPENDS_ON: &[u32] = &[vr::VELOCITY.vr(), vr::TORQUE.vr(), vr::LOAD_TORQUE.vr()];
const DER_TAU_DEPENDS_ON: &[u32] = &[vr::TORQUE.vr()];

/// The drive's Model Exchange interface.
pub const INTERFACE: ModelExchange = ModelExchange {
    continuous_states: &[
        ContinuousState {
            state: vr::MOTOR_POSITION.vr(),
            derivative: vr::DER_MOTOR_POSITION.vr(),
            nominal: 1.0,
            depends_on: Some(DER_P_DEPENDS_ON),
        },
        ContinuousState {
            state: vr::VELOCITY.vr(),
            derivative: vr::DER_VELOCITY.vr(),
            nominal: 1.0,
            depends_on: Some(DER_W_DEPENDS_ON),
        },
        ContinuousState {
            state: vr::TORQUE.vr(),
            derivative: vr::DER_TORQUE.vr(),
            nominal: 1.0,
            depends_on: Some(DER_TAU_DEPENDS_ON),
        },
    ],
    event_indicators: &[vr::BACKLASH_CLOSING_UP.vr(), vr::BACKLASH_CLOSING_DOWN.vr()],
    // The states are outputs themselves, and the joint behind the backlash follows the motor
    // while in contact; the sampled outputs change only at events.
    output_dependencies: &[
        StateDependency {
            output: vr::MOTOR_POSITION.vr(),
            states: &[vr::MOTOR_POSITION.vr()],
        },
        StateDependency {
            output: vr::POSITION.vr(),
            states: &[vr::MOTOR_POSITION.vr()],
        },
        StateDependency {
            output: vr::VELOCITY.vr(),
            states: &[vr::VELOCITY.vr()],
        },
        StateDependency {
            output: vr::TORQUE.vr(),
            states: &[vr::TORQUE.vr()],
        },
    ],
    needs_completed_integrator_step: false,
};

/// A tick is due at the event time `t` if `t ≥ t_0 + k·T_s − TICK_TOLERANCE·T_s`.
const TICK_TOLERANCE: f64 = 1e-6;

/// Relative margin by which the gap counts as closed at a contact event (the importer's root
/// lies within its tolerance of the crossing).
const CONTACT_TOLERANCE: f64 = 1e-9;

impl Drive {
    /// Model Exchange: the continuous states as the importer set them.
    pub(super) fn read_states(&mut self, v: &Values) {
        self.motor_position = v.get(vr::MOTOR_POSITION);
        self.velocity = v.get(vr::VELOCITY);
        self.effort = v.get(vr::TORQUE);
    }

    /// The joint position behind the backlash: Co-Simulation's dragged `joint_position`, or in
    /// Model Exchange the motor's minus the offset while in contact.
    pub(super) fn joint(&self) -> f64 {
        if self.contact != 0 {
            self.motor_position - self.contact_offset
        } else {
            self.joint_position
        }
    }

    /// The parameters in force: those of the last step, or read from `values` before any.
    fn current_params(&self, v: &Values) -> Params {
        self.params.map_or_else(|| Params::read(v), |(p, _)| p)
    }

    /// The derivatives and event indicators at the current state (written in both interfaces;
    /// Co-Simulation's are those of its last grid point), and the tick count.
    pub(super) fn write_exchange(&self, v: &mut Values) {
        let p = &self.current_params(v);
        let load = v.get(vr::LOAD_TORQUE);
        v.set(vr::DER_MOTOR_POSITION, self.velocity);
        v.set(
            vr::DER_VELOCITY,
            acceleration(p, self.velocity, self.effort, load),
        );
        v.set(
            vr::DER_TORQUE,
            (self.effort_ref - self.effort) * p.inv_current_time_constant,
        );
        let (up, down) = self.backlash_indicators(p);
        v.set(vr::BACKLASH_CLOSING_UP, up);
        v.set(vr::BACKLASH_CLOSING_DOWN, down);
        v.set(
            vr::CONTROLLER_TICKS,
            i32::try_from(self.ticks).unwrap_or(i32::MAX),
        );
    }

    /// The two indicators, negative exactly where a contact mode must change:
    /// free: up = max(g − s, −ω) (< 0: gap closed at the top, moving up), down =
    /// max(g + s, ω); pushed up: up = ω; pushed down: down = −ω (s = p − joint, g half the play).
    /// Without backlash (or in Co-Simulation) both are 1.
    fn backlash_indicators(&self, p: &Params) -> (f64, f64) {
        let g = 0.5 * p.backlash;
        if g == 0.0 || !self.exchange {
            return (1.0, 1.0);
        }
        let (s, w) = (self.motor_position - self.joint(), self.velocity);
        let free_up = (g - s).max(-w);
        let free_down = (g + s).max(w);
        match self.contact {
            1 => (w, free_down),
            -1 => (free_up, -w),
            _ => (free_up, free_down),
        }
    }

    /// Model Exchange's Jacobian entries: ∂`unknown`/∂`known` for a state derivative as unknown
    /// (w.r.t. states and inputs), or a state as known (outputs w.r.t. states); `None` for the
    /// other pairs. ∂ṗ/∂ω = 1, ∂ω̇/∂ω = −(b + F_c·(1 − tanh²(ω/ω_s))/ω_s)/J, ∂ω̇/∂τ = 1/J,
    /// ∂ω̇/∂τ_load = −1/J, ∂τ̇/∂τ = −1/T_c; the sampled parts hold between events, and the joint
    /// follows the motor only in contact.
    pub(super) fn state_partial(
        &self,
        v: &Values,
        unknown: ValueRef,
        known: ValueRef,
    ) -> Option<f64> {
        let (p_, w, tau, load) = (
            vr::MOTOR_POSITION.vr(),
            vr::VELOCITY.vr(),
            vr::TORQUE.vr(),
            vr::LOAD_TORQUE.vr(),
        );
        let states = INTERFACE.continuous_states;
        let known_state = states.iter().any(|s| s.state == known);
        if states.iter().any(|s| s.derivative == unknown) {
            // W.r.t. parameters: not provided.
            if !(known_state || INPUTS.iter().any(|i| *i == known)) {
                return None;
            }
        } else if !known_state {
            return None;
        }
        let params = self.current_params(v);
        let one = |yes: bool| if yes { 1.0 } else { 0.0 };
        Some(if unknown == vr::DER_MOTOR_POSITION.vr() {
            one(known == w)
        } else if unknown == vr::DER_VELOCITY.vr() {
            if known == w {
                let th = tanh(self.velocity * params.inv_coulomb_velocity);
                let slope = params.coulomb * (1.0 - th * th) * params.inv_coulomb_velocity;
                -(params.viscous + slope) * params.inv_inertia
            } else if known == tau {
                params.inv_inertia
            } else if known == load {
                -params.inv_inertia
            } else {
                0.0
            }
        } else if unknown == vr::DER_TORQUE.vr() {
            if known == tau {
                -params.inv_current_time_constant
            } else {
                0.0
            }
        } else if unknown == known {
            // An output that is the state itself.
            1.0
        } else if unknown == vr::POSITION.vr() && known == p_ {
            one(self.exchange && self.contact != 0)
        } else {
            0.0
        })
    }

    /// The contact mode after an event (see [`Drive::backlash_indicators`]).
    fn update_contact(&mut self, p: &Params) {
        let g = 0.5 * p.backlash;
        let joint = self.joint();
        let (s, w) = (self.motor_position - joint, self.velocity);
        if g == 0.0 {
            // No play: the joint is the motor.
            (self.contact, self.contact_offset) = (1, 0.0);
            return;
        }
        let closed = g * (1.0 - CONTACT_TOLERANCE);
        match self.contact {
            0 if s >= closed && w > 0.0 => (self.contact, self.contact_offset) = (1, s),
            0 if s <= -closed && w < 0.0 => (self.contact, self.contact_offset) = (-1, s),
            1 if w < 0.0 => (self.contact, self.joint_position) = (0, joint),
            -1 if w > 0.0 => (self.contact, self.joint_position) = (0, joint),
            _ => {}
        }
    }

    /// One event iteration at `v.time()`: the tick if one is due, the backlash's contact, the
    /// outputs, and the next tick as the next time event.
    pub(super) fn event_iteration(&mut self, v: &mut Values) -> Result<EventUpdate, ModelError> {
        self.exchange = true;
        let p = self.params(v)?;
        self.read_states(v);
        let t = v.time();
        // The last tick index due at t, from the index (t_0 + k·T_s), not accumulated.
        let due = floor((t - self.start_time) * p.inv_ts + TICK_TOLERANCE);
        let mut states_changed = false;
        if due >= self.ticks as f64 {
            self.count = count_of(self.motor_position, p.quantum, p.inv_quantum);
            let u = Inputs {
                t,
                r: v.get(vr::POSITION_REF),
                vff: v.get(vr::VELOCITY_FF),
                dr: [0.0; 2],
                dvff: [0.0; 2],
                load: v.get(vr::LOAD_TORQUE),
                tff: v.get(vr::TORQUE_FF),
                aff: v.get(vr::ACCELERATION_FF),
            };
            self.tick(&p, u.r, u.vff, &u);
            self.tick_ref = u.r;
            // `due` ≥ 0 here and below 2^53 (t finite, T_s ≥ 1e-6 s).
            self.ticks = due as u64 + 1;
            if p.inv_current_time_constant == 0.0 {
                // An ideal current loop: the effort is the command now in force.
                states_changed = self.effort != self.effort_ref;
                self.effort = self.effort_ref;
            }
        }
        self.update_contact(&p);
        self.check_state()?;
        self.write_outputs(v);
        Ok(EventUpdate {
            values_of_continuous_states_changed: states_changed,
            next_event_time: Some(self.start_time + self.ticks as f64 * p.ts),
            ..EventUpdate::default()
        })
    }
}
