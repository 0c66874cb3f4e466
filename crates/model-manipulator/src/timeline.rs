//! Trajectory mode's schedule (§III-B): the platform moves corner to corner at constant φ and
//! stops; at each corner the pose is held while δ travels to the next side's value of the switching
//! pattern. One cycle ends back at the first corner with δ of the first side; the schedule repeats.
//! Every setpoint is a closed-form function of time.

use prrr_kinematics::{Point, Pose};

use super::motion::TrapezoidalMove;

/// The commanded state of the manipulator at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint {
    pub pose: Pose,
    /// (ẋ, ẏ, φ̇) of the desired pose.
    pub velocity: [f64; 3],
    /// (ẍ, ÿ, φ̈) of the desired pose.
    pub acceleration: [f64; 3],
    pub delta: f64,
    pub delta_rate: f64,
    pub delta_acceleration: f64,
    /// 1-based side of the trajectory being travelled, or entered after the current switch.
    pub segment: usize,
    /// δ is travelling while the pose is held.
    pub switching: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    Move {
        segment: usize,
        from: Point,
        to: Point,
        profile: TrapezoidalMove,
    },
    Switch {
        segment: usize,
        at: Point,
        from: f64,
        to: f64,
        profile: TrapezoidalMove,
    },
}

impl Phase {
    fn duration(&self) -> f64 {
        match self {
            Phase::Move { profile, .. } | Phase::Switch { profile, .. } => profile.duration(),
        }
    }
}

/// Limits of the motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionLimits {
    /// Platform path speed [m/s] and acceleration [m/s²].
    pub speed: f64,
    pub acceleration: f64,
    /// Prismatic actuator speed [m/s] and acceleration [m/s²] during a switch.
    pub delta_speed: f64,
    pub delta_acceleration: f64,
}

/// The periodic schedule of one closed trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Timeline {
    phases: Vec<(f64, Phase)>,
    period: f64,
    phi: f64,
}

impl Timeline {
    /// Corners in travel order (closed polygon), one δ per side (`deltas[k]` on corner k → k+1).
    pub fn new(corners: &[Point], phi: f64, deltas: &[f64], limits: &MotionLimits) -> Self {
        let n = corners.len();
        assert_eq!(deltas.len(), n, "one delta per side of a closed polygon");
        let mut phases = Vec::with_capacity(2 * n);
        let mut t = 0.0;
        for k in 0..n {
            let (from, to) = (corners[k], corners[(k + 1) % n]);
            let moving = Phase::Move {
                segment: k + 1,
                from,
                to,
                profile: TrapezoidalMove::new(
                    (to - from).norm(),
                    limits.speed,
                    limits.acceleration,
                ),
            };
            phases.push((t, moving));
            t += moving.duration();
            let next = (k + 1) % n;
            let switch = Phase::Switch {
                segment: next + 1,
                at: to,
                from: deltas[k],
                to: deltas[next],
                profile: TrapezoidalMove::new(
                    deltas[next] - deltas[k],
                    limits.delta_speed,
                    limits.delta_acceleration,
                ),
            };
            phases.push((t, switch));
            t += switch.duration();
        }
        Self {
            phases,
            period: t,
            phi,
        }
    }

    /// Duration of one cycle [s].
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The instants in [0, period) where a phase begins, ascending: the discrete parts of the
    /// setpoint (`segment`, `switching`) change only there (Model Exchange's time events).
    pub fn phase_starts(&self) -> impl Iterator<Item = f64> + '_ {
        self.phases.iter().map(|(start, _)| *start)
    }

    /// The setpoint at time `t` ≥ 0 (periodic with [`Timeline::period`]).
    pub fn at(&self, t: f64) -> Setpoint {
        let local = if self.period > 0.0 {
            t.max(0.0) % self.period
        } else {
            0.0
        };
        let index = self
            .phases
            .partition_point(|(start, _)| *start <= local)
            .saturating_sub(1);
        let (start, phase) = self.phases[index];
        let tau = local - start;
        match phase {
            Phase::Move {
                segment,
                from,
                to,
                profile,
            } => {
                let length = (to - from).norm();
                let (s, v) = profile.at(tau);
                let acc = profile.acceleration_at(tau);
                let dir = if length > 0.0 {
                    (to - from) / length
                } else {
                    Point::zeros()
                };
                let p = from + dir * s;
                let delta = self.delta_of(segment);
                Setpoint {
                    pose: Pose::new(p.x, p.y, self.phi),
                    velocity: [dir.x * v, dir.y * v, 0.0],
                    acceleration: [dir.x * acc, dir.y * acc, 0.0],
                    delta,
                    delta_rate: 0.0,
                    delta_acceleration: 0.0,
                    segment,
                    switching: false,
                }
            }
            Phase::Switch {
                segment,
                at,
                from,
                to,
                profile,
            } => {
                let (s, v) = profile.at(tau);
                let sign = if to >= from { 1.0 } else { -1.0 };
                Setpoint {
                    pose: Pose::new(at.x, at.y, self.phi),
                    velocity: [0.0; 3],
                    acceleration: [0.0; 3],
                    delta: from + sign * s,
                    delta_rate: sign * v,
                    delta_acceleration: sign * profile.acceleration_at(tau),
                    segment,
                    switching: tau < profile.duration(),
                }
            }
        }
    }

    /// The first end of a δ switch strictly after the schedule time `s`, counted over the
    /// repeated cycles (the instants the platform leaves a corner; a switch of zero length ends
    /// when the move before it does). Infinite for an empty schedule.
    pub fn next_switch_end_after(&self, s: f64) -> f64 {
        if self.period <= 0.0 || !s.is_finite() {
            return f64::INFINITY;
        }
        let cycle = (s / self.period).floor().max(0.0);
        for k in [cycle, cycle + 1.0] {
            let end = self
                .phases
                .iter()
                .filter(|(_, p)| matches!(p, Phase::Switch { .. }))
                .map(|(start, p)| k * self.period + start + p.duration())
                .find(|&end| end > s);
            if let Some(end) = end {
                return end;
            }
        }
        f64::INFINITY
    }

    /// δ held while travelling side `segment` (1-based).
    fn delta_of(&self, segment: usize) -> f64 {
        self.phases
            .iter()
            .find_map(|(_, p)| match p {
                Phase::Switch { segment: s, to, .. } if *s == segment => Some(*to),
                _ => None,
            })
            .unwrap_or(0.0)
    }
}

/// The test fixture of the crate's timeline tests: a small triangle of corners at φ = 0 with
/// the δ of each side, and moderate motion limits.
#[cfg(test)]
pub(crate) mod fixture {
    use super::*;

    pub(crate) const CORNERS: [(f64, f64); 3] = [(0.5, 0.5), (0.3, 0.5), (0.4, 0.7)];

    pub(crate) fn limits() -> MotionLimits {
        MotionLimits {
            speed: 0.2,
            acceleration: 1.0,
            delta_speed: 0.1,
            delta_acceleration: 0.5,
        }
    }

    pub(crate) fn corners() -> [Point; 3] {
        CORNERS.map(|(x, y)| Point::new(x, y))
    }

    pub(crate) fn triangle(deltas: &[f64; 3]) -> Timeline {
        Timeline::new(&corners(), 0.0, deltas, &limits())
    }
}

#[cfg(test)]
mod tests {
    use super::fixture::limits;
    use super::*;

    #[test]
    fn cycle_visits_corners_and_switches_with_the_pose_held() {
        let corners = [
            Point::new(0.5, 0.5),
            Point::new(0.3, 0.5),
            Point::new(0.4, 0.7),
        ];
        let deltas = [0.1, -0.2, 0.3];
        let tl = Timeline::new(&corners, 0.0, &deltas, &limits());
        let start = tl.at(0.0);
        assert_eq!(start.pose.position(), corners[0]);
        assert_eq!(start.delta, 0.1);
        assert_eq!(start.segment, 1);
        let end = tl.at(tl.period() - 1e-12);
        assert!((end.pose.position() - corners[0]).norm() < 1e-9);
        assert!((end.delta - 0.1).abs() < 1e-9);
        // Sweep the cycle: while switching the pose is a corner and velocity zero; while moving δ
        // is the side's value.
        let n = 20_000;
        let mut switches = 0;
        let mut was_switching = false;
        for k in 0..n {
            let s = tl.at(tl.period() * k as f64 / n as f64);
            if s.switching {
                assert!(corners
                    .iter()
                    .any(|c| (c - s.pose.position()).norm() < 1e-12));
                assert_eq!(s.velocity, [0.0; 3]);
                if !was_switching {
                    switches += 1;
                }
            } else {
                assert_eq!(s.delta, deltas[s.segment - 1]);
            }
            was_switching = s.switching;
        }
        assert_eq!(switches, 3);
        // Periodic.
        let a = tl.at(1.234);
        let b = tl.at(1.234 + tl.period());
        assert!((a.pose.x - b.pose.x).abs() < 1e-9 && (a.delta - b.delta).abs() < 1e-9);
    }
}
