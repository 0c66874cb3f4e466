//! The sampled geometries of a tolerance study: every base-joint coordinate, platform-joint
//! coordinate and link length of the nominal ξ perturbed independently within ±tolerance (as
//! Table III's mistuning), α within its own tolerance. Case k draws from stream k of a ChaCha8
//! generator seeded with the study's seed, so a case's geometry depends on the seed and k alone —
//! not on the thread count, the shard or the machine.

use std::fmt;
use std::str::FromStr;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use prrr_kinematics::GeometryParams;

/// How one manufacturing error is distributed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Distribution {
    /// Uniform in [−t, t].
    #[default]
    Uniform,
    /// Normal with σ = t/3 (the tolerance is the 3σ band).
    Normal,
}

impl fmt::Display for Distribution {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Distribution::Uniform => "uniform",
            Distribution::Normal => "normal",
        })
    }
}

impl FromStr for Distribution {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "uniform" => Ok(Distribution::Uniform),
            "normal" => Ok(Distribution::Normal),
            _ => Err(format!("unknown distribution '{s}' (uniform or normal)")),
        }
    }
}

/// Seeded geometries around a nominal one.
#[derive(Debug, Clone, PartialEq)]
pub struct Sampler {
    pub nominal: GeometryParams,
    pub cases: usize,
    pub seed: u64,
    /// Tolerance of every coordinate and link length [m].
    pub length_tolerance: f64,
    /// Tolerance of α [rad].
    pub angle_tolerance: f64,
    pub distribution: Distribution,
}

impl Sampler {
    /// Refuses negative or non-finite tolerances, naming the flag.
    pub fn new(
        nominal: GeometryParams,
        cases: usize,
        seed: u64,
        length_tolerance: f64,
        angle_tolerance: f64,
        distribution: Distribution,
    ) -> Result<Self, String> {
        for (name, value) in [
            ("length tolerance", length_tolerance),
            ("angle tolerance", angle_tolerance),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(format!("{name} must be finite and >= 0, got {value}"));
            }
        }
        Ok(Self {
            nominal,
            cases,
            seed,
            length_tolerance,
            angle_tolerance,
            distribution,
        })
    }

    /// The geometry of case `case`. The draws are made in the order of
    /// [`prrr_kinematics::Geometry::mistuned`] (per chain: A_i x, y; B'_i x, y except for
    /// B'_1, which defines the pose point E; l_i1; l_i2), then α; so with a uniform distribution,
    /// case 0 is `mistuned(tolerance, seed)`.
    pub fn params(&self, case: usize) -> GeometryParams {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(case as u64);
        let distribution = self.distribution;
        let mut error = |tolerance: f64| -> f64 {
            if tolerance == 0.0 {
                return 0.0;
            }
            match distribution {
                Distribution::Uniform => rng.random_range(-tolerance..=tolerance),
                Distribution::Normal => {
                    let z: f64 = rng.sample(StandardNormal);
                    z * (tolerance / 3.0)
                }
            }
        };
        let t = self.length_tolerance;
        let mut p = self.nominal;
        for i in 0..3 {
            p.base[i].x += error(t);
            p.base[i].y += error(t);
            if i > 0 {
                p.platform[i].x += error(t);
                p.platform[i].y += error(t);
            }
            p.proximal[i] += error(t);
            p.distal[i] += error(t);
        }
        p.alpha += error(self.angle_tolerance);
        p
    }
}

/// Where a study's cases come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Cases {
    Sampled(Sampler),
    /// Given geometries (e.g. read from a file), case k = row k.
    Given(Vec<GeometryParams>),
}

impl Cases {
    pub fn len(&self) -> usize {
        match self {
            Cases::Sampled(s) => s.cases,
            Cases::Given(g) => g.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The geometry of case `case` (< [`Cases::len`]).
    pub fn params(&self, case: usize) -> GeometryParams {
        match self {
            Cases::Sampled(s) => s.params(case),
            Cases::Given(g) => g[case],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use prrr_kinematics::Geometry;

    fn sampler(distribution: Distribution, angle: f64) -> Sampler {
        Sampler::new(
            GeometryParams::table_i(),
            1000,
            7,
            1e-3,
            angle,
            distribution,
        )
        .unwrap()
    }

    #[test]
    fn case_zero_is_table_3_mistuning_and_cases_differ() {
        let s = sampler(Distribution::Uniform, 0.0);
        let mistuned = Geometry::table_i().mistuned(1e-3, 7).unwrap();
        assert_eq!(&s.params(0), mistuned.params());
        assert_ne!(s.params(1), s.params(0));
        assert_eq!(s.params(1), s.params(1));
    }

    #[test]
    fn errors_stay_in_band_and_have_the_distribution_moments() {
        let nominal = GeometryParams::table_i();
        for distribution in [Distribution::Uniform, Distribution::Normal] {
            let s = sampler(distribution, 0.5f64.to_radians());
            let (mut sum2, mut count, mut widest) = (0.0, 0.0, 0.0f64);
            for case in 0..1000 {
                let p = s.params(case);
                assert_eq!(p.platform[0], nominal.platform[0]);
                assert_eq!(
                    (p.delta_min, p.delta_max),
                    (nominal.delta_min, nominal.delta_max)
                );
                let e = p.distal[1] - nominal.distal[1];
                sum2 += e * e;
                count += 1.0;
                widest = widest.max(e.abs());
                assert!(p.alpha.abs() <= 3.0 * 0.5f64.to_radians());
            }
            let sigma = (sum2 / count).sqrt();
            // Uniform on ±1 mm: σ = 1/√3 mm and never beyond 1 mm; normal: σ = 1/3 mm.
            let (expected, bound) = match distribution {
                Distribution::Uniform => (1e-3 / 3f64.sqrt(), 1e-3),
                Distribution::Normal => (1e-3 / 3.0, 2e-3),
            };
            assert!(
                (sigma / expected - 1.0).abs() < 0.08,
                "{distribution}: σ {sigma}"
            );
            assert!(widest <= bound, "{distribution}: {widest}");
        }
    }

    #[test]
    fn negative_tolerances_are_refused() {
        let p = GeometryParams::table_i();
        let u = Distribution::Uniform;
        assert!(Sampler::new(p, 1, 0, -1e-3, 0.0, u)
            .unwrap_err()
            .contains("length"));
        assert!(Sampler::new(p, 1, 0, 0.0, f64::NAN, u)
            .unwrap_err()
            .contains("angle"));
    }
}
