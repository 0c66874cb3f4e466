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
}
