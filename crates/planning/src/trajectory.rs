//! Trajectories at constant orientation: closed polygons traversed clockwise (the paper's triangles
//! and rectangles) or open polylines, split into straight segments at the corners (§III-B).

use std::fmt;

use thiserror::Error;

use prrr_kinematics::{Point, Pose};

/// Why a trajectory was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TrajectoryError {
    #[error("a trajectory needs at least {min} corners, got {got}")]
    TooFewCorners { min: usize, got: usize },
    #[error("corner {index} is not finite")]
    NotFinite { index: usize },
    #[error("corners {index} and {next} coincide (a segment of zero length)")]
    ZeroLengthSegment { index: usize, next: usize },
    #[error("sampling needs at least 2 samples per segment or a positive spacing")]
    BadSampling,
    #[error("a pattern for {segments} segments needs {segments} delta values, got {deltas}")]
    PatternLength { segments: usize, deltas: usize },
}

/// How a segment is sampled; both corners are always included.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sampling {
    /// This many equally spaced samples per segment (the paper's Table II: 51).
    Count(usize),
    /// Equally spaced samples no further apart than this [m].
    Spacing(f64),
}

impl Default for Sampling {
    fn default() -> Self {
        Sampling::Count(51)
    }
}

/// One straight piece of a trajectory, from one corner to the next.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub start: Point,
    pub end: Point,
    pub phi: f64,
}

impl Segment {
    pub fn length(&self) -> f64 {
        (self.end - self.start).norm()
    }

    /// The pose at fraction `s` ∈ [0, 1] of the segment (exactly the end corner at s = 1).
    pub fn pose_at(&self, s: f64) -> Pose {
        let p = if s >= 1.0 {
            self.end
        } else {
            self.start + (self.end - self.start) * s
        };
        Pose::new(p.x, p.y, self.phi)
    }

    /// The sample poses, both corners included.
    pub fn samples(&self, sampling: Sampling) -> Result<Vec<Pose>, TrajectoryError> {
        let count = match sampling {
            Sampling::Count(n) if n >= 2 => n,
            Sampling::Spacing(h) if h > 0.0 && h.is_finite() => {
                // The tolerance keeps an exact multiple (0.1 m at 10 mm) from gaining a sample.
                ((self.length() / h - 1e-9).ceil() as usize + 1).max(2)
            }
            _ => return Err(TrajectoryError::BadSampling),
        };
        Ok((0..count)
            .map(|k| self.pose_at(k as f64 / (count - 1) as f64))
            .collect())
    }
}

/// A named path at constant orientation φ.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub name: String,
    corners: Vec<Point>,
    /// Platform orientation along the whole path [rad].
    pub phi: f64,
    /// Closed polygon (last corner connects back to the first) or open polyline.
    pub closed: bool,
}

impl Trajectory {
    /// A closed polygon through `corners`, reordered if necessary so that it is traversed
    /// clockwise (as in the paper), starting at the first given corner.
    pub fn polygon(
        name: impl Into<String>,
        corners: Vec<Point>,
        phi: f64,
    ) -> Result<Self, TrajectoryError> {
        let mut t = Self::new(name.into(), corners, phi, true, 3)?;
        if signed_area(&t.corners) > 0.0 {
            t.corners[1..].reverse();
        }
        Ok(t)
    }

    /// An open polyline through `points`, in the given order.
    pub fn polyline(
        name: impl Into<String>,
        points: Vec<Point>,
        phi: f64,
    ) -> Result<Self, TrajectoryError> {
        Self::new(name.into(), points, phi, false, 2)
    }

    fn new(
        name: String,
        corners: Vec<Point>,
        phi: f64,
        closed: bool,
        min: usize,
    ) -> Result<Self, TrajectoryError> {
        if corners.len() < min {
            return Err(TrajectoryError::TooFewCorners {
                min,
                got: corners.len(),
            });
        }
        if let Some(index) = corners
            .iter()
            .position(|c| !(c.x.is_finite() && c.y.is_finite()))
        {
            return Err(TrajectoryError::NotFinite { index });
        }
        if !phi.is_finite() {
            return Err(TrajectoryError::NotFinite { index: usize::MAX });
        }
        let t = Self {
            name,
            corners,
            phi,
            closed,
        };
        for (index, s) in t.segments().iter().enumerate() {
            if s.length() == 0.0 {
                return Err(TrajectoryError::ZeroLengthSegment {
                    index,
                    next: (index + 1) % t.corners.len(),
                });
            }
        }
        Ok(t)
    }

    /// One of the paper's triangles I, II, III (corners in `docs/conventions.md`) at orientation `phi`.
    pub fn paper(which: PaperTrajectory, phi: f64) -> Self {
        let corners = match which {
            PaperTrajectory::I => [(0.555, 0.572), (0.185, 0.525), (0.293, 0.821)],
            PaperTrajectory::II => [(1.016, 0.576), (0.728, 0.660), (0.919, 0.812)],
            PaperTrajectory::III => [(0.744, 0.139), (0.513, -0.021), (0.460, 0.370)],
        };
        Self::polygon(
            format!("{which}({:.0}°)", phi.to_degrees()),
            corners.iter().map(|&(x, y)| Point::new(x, y)).collect(),
            phi,
        )
        .expect("the paper's triangles are valid")
    }

    pub fn corners(&self) -> &[Point] {
        &self.corners
    }

    /// The straight segments, corner k to corner k+1 (and back to the first when closed).
    pub fn segments(&self) -> Vec<Segment> {
        let n = self.corners.len();
        let count = if self.closed { n } else { n - 1 };
        (0..count)
            .map(|k| Segment {
                start: self.corners[k],
                end: self.corners[(k + 1) % n],
                phi: self.phi,
            })
            .collect()
    }

    /// The sample poses of every segment.
    pub fn samples(&self, sampling: Sampling) -> Result<Vec<Vec<Pose>>, TrajectoryError> {
        self.segments()
            .iter()
            .map(|s| s.samples(sampling))
            .collect()
    }
}

/// Twice-signed area / 2 of a polygon: positive counter-clockwise.
fn signed_area(corners: &[Point]) -> f64 {
    let n = corners.len();
    0.5 * (0..n)
        .map(|k| corners[k].perp(&corners[(k + 1) % n]))
        .sum::<f64>()
}

/// The three triangles of the paper's Fig. 3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PaperTrajectory {
    I,
    II,
    III,
}

impl PaperTrajectory {
    pub const ALL: [PaperTrajectory; 3] = [Self::I, Self::II, Self::III];
}

impl fmt::Display for PaperTrajectory {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::I => "I",
            Self::II => "II",
            Self::III => "III",
        })
    }
}

impl std::str::FromStr for PaperTrajectory {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "I" | "1" => Ok(Self::I),
            "II" | "2" => Ok(Self::II),
            "III" | "3" => Ok(Self::III),
            _ => Err(format!("unknown trajectory '{s}' (I, II or III)")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_triangles_are_clockwise_and_sampled_with_both_corners() {
        for which in PaperTrajectory::ALL {
            let t = Trajectory::paper(which, 0.0);
            assert!(signed_area(t.corners()) < 0.0);
            let samples = t.samples(Sampling::Count(51)).unwrap();
            assert_eq!(samples.len(), 3);
            for (k, seg) in samples.iter().enumerate() {
                assert_eq!(seg.len(), 51);
                assert_eq!(seg[0].position(), t.corners()[k]);
                assert_eq!(seg[50].position(), t.corners()[(k + 1) % 3]);
            }
        }
    }

    #[test]
    fn counter_clockwise_input_is_reordered() {
        let ccw = vec![
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(0.0, 1.0),
        ];
        let t = Trajectory::polygon("t", ccw, 0.0).unwrap();
        assert_eq!(t.corners()[0], Point::new(0.0, 0.0));
        assert_eq!(t.corners()[1], Point::new(0.0, 1.0));
    }

    #[test]
    fn bad_trajectories_are_refused() {
        let p = Point::new(0.5, 0.5);
        assert!(Trajectory::polygon("t", vec![p, p + Point::new(0.1, 0.0)], 0.0).is_err());
        assert!(matches!(
            Trajectory::polyline("t", vec![p, p], 0.0),
            Err(TrajectoryError::ZeroLengthSegment { .. })
        ));
        let seg = Trajectory::polyline("t", vec![p, p + Point::new(0.1, 0.0)], 0.0).unwrap();
        assert_eq!(seg.segments().len(), 1);
        assert_eq!(seg.samples(Sampling::Spacing(0.01)).unwrap()[0].len(), 11);
        assert!(seg.samples(Sampling::Count(1)).is_err());
    }
}
