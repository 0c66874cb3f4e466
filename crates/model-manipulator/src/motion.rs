//! Rest-to-rest motion with a trapezoidal velocity profile: continuous velocity, acceleration
//! limited, a closed-form function of time (so sampled outputs never depend on the step size).

/// A move over `distance` ≥ 0 from rest to rest with speed limit `speed` and acceleration
/// `acceleration` (both > 0). Short moves never reach the speed limit (triangular profile).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrapezoidalMove {
    distance: f64,
    acceleration: f64,
    /// Peak speed actually reached.
    peak: f64,
    /// Duration of the acceleration (and of the deceleration) phase.
    ramp: f64,
    /// Duration of the whole move.
    duration: f64,
}

impl TrapezoidalMove {
    pub fn new(distance: f64, speed: f64, acceleration: f64) -> Self {
        let distance = distance.abs();
        let peak = speed.min((distance * acceleration).sqrt());
        let ramp = if peak > 0.0 { peak / acceleration } else { 0.0 };
        let cruise = if peak > 0.0 {
            (distance - peak * ramp) / peak
        } else {
            0.0
        };
        Self {
            distance,
            acceleration,
            peak,
            ramp,
            duration: 2.0 * ramp + cruise.max(0.0),
        }
    }

    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Acceleration at time `t` after the start: +a while speeding up, 0 cruising, −a braking,
    /// 0 at rest (also at `t` = 0, so a move that has not started commands no acceleration).
    pub fn acceleration_at(&self, t: f64) -> f64 {
        if self.duration == 0.0 || t <= 0.0 || t >= self.duration {
            return 0.0;
        }
        if t < self.ramp {
            self.acceleration
        } else if t <= self.duration - self.ramp {
            0.0
        } else {
            -self.acceleration
        }
    }

    /// Distance covered and speed at time `t` after the start (clamped to [0, duration]).
    pub fn at(&self, t: f64) -> (f64, f64) {
        let a = self.acceleration;
        if self.duration == 0.0 || t <= 0.0 {
            return (0.0, 0.0);
        }
        if t >= self.duration {
            return (self.distance, 0.0);
        }
        if t < self.ramp {
            return (0.5 * a * t * t, a * t);
        }
        let braking_start = self.duration - self.ramp;
        if t <= braking_start {
            return (
                0.5 * self.peak * self.ramp + self.peak * (t - self.ramp),
                self.peak,
            );
        }
        let left = self.duration - t;
        (self.distance - 0.5 * a * left * left, a * left)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_is_continuous_and_reaches_the_distance() {
        for (d, v, a) in [
            (1.0, 0.2, 1.0),
            (0.01, 0.2, 1.0),
            (0.5, 0.1, 0.5),
            (0.0, 0.1, 0.5),
        ] {
            let m = TrapezoidalMove::new(d, v, a);
            let (end, v_end) = m.at(m.duration());
            assert!((end - d).abs() < 1e-12 && v_end == 0.0);
            let n = 10_000;
            let mut last = m.at(0.0);
            for k in 1..=n {
                let t = m.duration() * k as f64 / n as f64;
                let now = m.at(t);
                assert!(now.1 <= v + 1e-12 && now.0 >= last.0 - 1e-15);
                // Velocity is the derivative of the position (midpoint rule) and continuous.
                let dt = m.duration() / n as f64;
                if dt > 0.0 {
                    assert!(((now.0 - last.0) / dt - 0.5 * (now.1 + last.1)).abs() < 1e-6 + a * dt);
                    assert!((now.1 - last.1).abs() <= a * dt * (1.0 + 1e-9));
                }
                last = now;
            }
        }
        let m = TrapezoidalMove::new(1.0, 0.2, 1.0);
        assert!((m.duration() - (1.0 / 0.2 + 0.2 / 1.0)).abs() < 1e-12);
    }

    #[test]
    fn acceleration_is_the_derivative_of_the_speed() {
        for (d, v, a) in [(1.0, 0.2, 1.0), (0.01, 0.2, 1.0)] {
            let m = TrapezoidalMove::new(d, v, a);
            let n = 1000;
            let dt = m.duration() / n as f64;
            for k in 0..n {
                let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
                let mid = 0.5 * (t0 + t1);
                let slope = (m.at(t1).1 - m.at(t0).1) / dt;
                // Away from the switching instants of the profile the central difference is exact.
                let acc = m.acceleration_at(mid);
                if (m.acceleration_at(t0 + 1e-12) - m.acceleration_at(t1 - 1e-12)).abs() == 0.0 {
                    assert!(
                        (slope - acc).abs() < 1e-9 * a,
                        "t = {mid}: {slope} vs {acc}"
                    );
                }
            }
            assert_eq!(m.acceleration_at(0.0), 0.0);
            assert_eq!(m.acceleration_at(m.duration()), 0.0);
        }
    }
}
