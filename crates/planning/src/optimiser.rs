//! The switching-pattern optimiser (§III-B): one constant δ per segment, found by a dense scan of
//! the whole δ range plus golden-section refinement of the best local minima; then — beyond the
//! paper — every corner switch is checked (the platform holds its pose while δ travels), and where
//! the per-segment optima cannot be joined, the best feasible pattern over the whole trajectory is
//! chosen by dynamic programming over candidate δ values.

use prrr_kinematics::{Geometry, KinematicsError, Pose, PoseEvaluator, WorkingMode};

use super::criterion::{segment_cost, Aggregation, Criterion, Infeasibility};
use super::trajectory::{Sampling, Trajectory, TrajectoryError};

/// Knobs of the optimiser; the defaults reproduce the paper's setting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimiserSettings {
    pub criterion: Criterion,
    pub aggregation: Aggregation,
    pub mode: WorkingMode,
    pub sampling: Sampling,
    /// Grid points of the dense δ scan over the whole range (≥ 3).
    pub scan_points: usize,
    /// How many of the best local minima of the scan are refined.
    pub refined_minima: usize,
    /// Refinement stops when the bracket is narrower than this [m].
    pub tolerance: f64,
    /// Step of the corner-switch check: δ is tested at least this densely between two values [m].
    pub switch_resolution: f64,
}

impl Default for OptimiserSettings {
    fn default() -> Self {
        Self {
            criterion: Criterion::Gain,
            aggregation: Aggregation::Worst,
            mode: WorkingMode::default(),
            sampling: Sampling::default(),
            scan_points: 101,
            refined_minima: 3,
            tolerance: 1e-6,
            switch_resolution: 1e-3,
        }
    }
}

impl OptimiserSettings {
    pub fn with_criterion(criterion: Criterion) -> Self {
        Self {
            criterion,
            ..Self::default()
        }
    }
}

/// A segment's samples, prepared for evaluation at many δ.
pub struct PreparedSegment<'g> {
    pub samples: Vec<PoseEvaluator<'g>>,
}

impl<'g> PreparedSegment<'g> {
    pub fn new(
        geometry: &'g Geometry,
        poses: &[Pose],
        mode: WorkingMode,
    ) -> Result<Self, KinematicsError> {
        Ok(Self {
            samples: poses
                .iter()
                .map(|p| PoseEvaluator::new(geometry, p, mode))
                .collect::<Result<_, _>>()?,
        })
    }

    pub fn cost(&self, delta: f64, settings: &OptimiserSettings) -> Result<f64, Infeasibility> {
        segment_cost(
            &self.samples,
            delta,
            settings.criterion,
            settings.aggregation,
        )
    }
}

/// The outcome of one segment's search.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentOptimum {
    /// The best δ and its cost, or None when no δ in range is feasible.
    pub best: Option<(f64, f64)>,
    /// The scan: (δ, cost), infeasible points with cost +∞.
    pub scan: Vec<(f64, f64)>,
    /// Why the scan's infeasible points failed, counted (unreachable, singular, crossing).
    pub infeasible_reasons: [usize; 3],
}

impl SegmentOptimum {
    /// Feasible candidates for the pattern search: the scan's feasible points and the refined
    /// optimum.
    pub fn candidates(&self) -> Vec<(f64, f64)> {
        let mut c: Vec<(f64, f64)> = self
            .scan
            .iter()
            .copied()
            .filter(|(_, cost)| cost.is_finite())
            .collect();
        if let Some(best) = self.best {
            c.push(best);
        }
        c
    }
}

/// Scans the δ range and refines the best local minima (golden section within the neighbouring
/// grid cells).
pub fn optimise_segment(
    geometry: &Geometry,
    segment: &PreparedSegment<'_>,
    settings: &OptimiserSettings,
) -> SegmentOptimum {
    let (lo, hi) = geometry.delta_range();
    let n = settings.scan_points.max(3);
    let step = (hi - lo) / (n - 1) as f64;
    let mut reasons = [0; 3];
    let scan: Vec<(f64, f64)> = (0..n)
        .map(|k| {
            let delta = if k == n - 1 { hi } else { lo + step * k as f64 };
            let cost = match segment.cost(delta, settings) {
                Ok(c) => c,
                Err(why) => {
                    reasons[match why {
                        Infeasibility::Unreachable(_) => 0,
                        Infeasibility::Singular => 1,
                        Infeasibility::CrossesSingularity => 2,
                    }] += 1;
                    f64::INFINITY
                }
            };
            (delta, cost)
        })
        .collect();
    let mut minima: Vec<usize> = (0..n)
        .filter(|&k| {
            let c = scan[k].1;
            c.is_finite() && (k == 0 || c <= scan[k - 1].1) && (k == n - 1 || c <= scan[k + 1].1)
        })
        .collect();
    minima.sort_by(|&a, &b| scan[a].1.total_cmp(&scan[b].1));
    minima.truncate(settings.refined_minima.max(1));
    let best = minima
        .iter()
        .map(|&k| {
            let a = scan[k.saturating_sub(1)].0;
            let b = scan[(k + 1).min(n - 1)].0;
            let refined = golden_section(
                |d| segment.cost(d, settings).unwrap_or(f64::INFINITY),
                a,
                b,
                settings.tolerance,
            );
            if refined.1 <= scan[k].1 {
                refined
            } else {
                scan[k]
            }
        })
        .min_by(|x, y| x.1.total_cmp(&y.1));
    SegmentOptimum {
        best,
        scan,
        infeasible_reasons: reasons,
    }
}

/// Golden-section minimisation of `f` on [a, b]; returns (argmin, min).
fn golden_section(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, tolerance: f64) -> (f64, f64) {
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    let mut c = b - ratio * (b - a);
    let mut d = a + ratio * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    while b - a > tolerance {
        if fc <= fd {
            (b, d, fd) = (d, c, fc);
            c = b - ratio * (b - a);
            fc = f(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + ratio * (b - a);
            fd = f(d);
        }
    }
    if fc <= fd {
        (c, fc)
    } else {
        (d, fd)
    }
}

/// Whether δ can travel from `from` to `to` with the platform held at `corner`: every
/// intermediate δ (tested at least every `resolution`) reachable, non-singular, det A of one sign.
pub fn switch_feasible(corner: &PoseEvaluator<'_>, from: f64, to: f64, resolution: f64) -> bool {
    let steps = ((to - from).abs() / resolution).ceil().max(1.0) as usize;
    let mut sign = 0.0;
    (0..=steps).all(|k| {
        let delta = from + (to - from) * k as f64 / steps as f64;
        match corner.jacobians(delta) {
            Ok((_, jac, _)) if !jac.singular() => {
                let s = jac.det_a.signum();
                let same = sign == 0.0 || s == sign;
                sign = s;
                same
            }
            _ => false,
        }
    })
}

/// Connected feasible δ intervals at one corner pose, on a grid: `label[k]` is the interval that
/// grid point k belongs to, None where infeasible.
struct CornerMap {
    lo: f64,
    step: f64,
    label: Vec<Option<u32>>,
}

impl CornerMap {
    fn new(corner: &PoseEvaluator<'_>, geometry: &Geometry, resolution: f64) -> Self {
        let (lo, hi) = geometry.delta_range();
        let n = ((hi - lo) / resolution).ceil() as usize + 1;
        let step = (hi - lo) / (n - 1) as f64;
        let mut label = Vec::with_capacity(n);
        let (mut current, mut previous_sign) = (0u32, None);
        for k in 0..n {
            let delta = (lo + step * k as f64).min(hi);
            let sign = match corner.jacobians(delta) {
                Ok((_, jac, _)) if !jac.singular() => Some(jac.det_a.signum() > 0.0),
                _ => None,
            };
            if sign.is_some() && sign != previous_sign {
                current += 1;
            }
            previous_sign = sign;
            label.push(sign.map(|_| current));
        }
        Self { lo, step, label }
    }

    /// The interval of an arbitrary δ: that of its grid cell when both ends agree (a conservative
    /// answer within one grid step of a boundary).
    fn label_of(&self, delta: f64) -> Option<u32> {
        let x = (delta - self.lo) / self.step;
        let i = (x.floor().max(0.0) as usize).min(self.label.len() - 1);
        let j = (i + 1).min(self.label.len() - 1);
        let (a, b) = (self.label[i], self.label[j]);
        if x == i as f64 || a == b {
            a
        } else {
            None
        }
    }
}

/// A switching pattern and how it was found.
#[derive(Debug, Clone, PartialEq)]
pub struct SwitchingPattern {
    /// One δ per segment; None where the segment has no feasible δ.
    pub deltas: Vec<Option<f64>>,
    /// The criterion's cost per segment (+∞ where infeasible).
    pub costs: Vec<f64>,
    /// The unconstrained per-segment optima had an infeasible corner switch and the pattern was
    /// re-chosen over the whole trajectory.
    pub corner_adjusted: bool,
    /// Largest segment cost of the adjusted pattern over that of the unconstrained optima (1 when
    /// not adjusted).
    pub adjustment_cost_ratio: f64,
    /// Every segment has a δ and every corner switch is feasible.
    pub feasible: bool,
    /// Per segment, why it has no δ (empty when it has one).
    pub segment_notes: Vec<String>,
    /// Per corner switch that stays infeasible even after adjustment: the corner index.
    pub infeasible_corners: Vec<usize>,
}

impl SwitchingPattern {
    /// δ per segment with infeasible segments at `fallback`.
    pub fn deltas_or(&self, fallback: f64) -> Vec<f64> {
        self.deltas.iter().map(|d| d.unwrap_or(fallback)).collect()
    }
}

/// The corners at which δ switches: for a closed path corner k starts segment k (from segment
/// k−1, cyclically); for an open one the inner corners. Returns (corner pose, from-segment,
/// to-segment).
fn switch_points(trajectory: &Trajectory) -> Vec<(Pose, usize, usize)> {
    let n = trajectory.segments().len();
    let corners = trajectory.corners();
    let at = |k: usize| Pose::new(corners[k].x, corners[k].y, trajectory.phi);
    if trajectory.closed {
        (0..n).map(|k| (at(k), (k + n - 1) % n, k)).collect()
    } else {
        (1..n).map(|k| (at(k), k - 1, k)).collect()
    }
}

/// Optimises the switching pattern of `trajectory`: per segment, then corner-feasible.
pub fn optimise_pattern(
    geometry: &Geometry,
    trajectory: &Trajectory,
    settings: &OptimiserSettings,
) -> Result<SwitchingPattern, PatternError> {
    let samples = trajectory.samples(settings.sampling)?;
    let segments: Vec<PreparedSegment> = samples
        .iter()
        .map(|poses| PreparedSegment::new(geometry, poses, settings.mode))
        .collect::<Result<_, _>>()?;
    let optima: Vec<SegmentOptimum> = segments
        .iter()
        .map(|s| optimise_segment(geometry, s, settings))
        .collect();
    let segment_notes: Vec<String> = optima
        .iter()
        .map(|o| match o.best {
            Some(_) => String::new(),
            None => format!(
                "no feasible delta: {} unreachable, {} singular, {} crossing a singularity of {} scanned",
                o.infeasible_reasons[0], o.infeasible_reasons[1], o.infeasible_reasons[2], o.scan.len()
            ),
        })
        .collect();
    let deltas: Vec<Option<f64>> = optima.iter().map(|o| o.best.map(|b| b.0)).collect();
    let costs: Vec<f64> = optima
        .iter()
        .map(|o| o.best.map_or(f64::INFINITY, |b| b.1))
        .collect();
    let switches = switch_points(trajectory);
    let corner_evaluators: Vec<PoseEvaluator> = switches
        .iter()
        .map(|(pose, _, _)| PoseEvaluator::new(geometry, pose, settings.mode))
        .collect::<Result<_, _>>()?;
    let infeasible_corners = |deltas: &[Option<f64>]| -> Vec<usize> {
        switches
            .iter()
            .enumerate()
            .filter(|(c, (_, from, to))| match (deltas[*from], deltas[*to]) {
                (Some(a), Some(b)) => {
                    !switch_feasible(&corner_evaluators[*c], a, b, settings.switch_resolution)
                }
                _ => false,
            })
            .map(|(c, _)| c)
            .collect()
    };
    let bad = infeasible_corners(&deltas);
    let all_segments = deltas.iter().all(Option::is_some);
    let unadjusted = |bad: Vec<usize>| SwitchingPattern {
        feasible: bad.is_empty() && all_segments,
        deltas: deltas.clone(),
        costs: costs.clone(),
        corner_adjusted: false,
        adjustment_cost_ratio: 1.0,
        segment_notes: segment_notes.clone(),
        infeasible_corners: bad,
    };
    if bad.is_empty() || !all_segments {
        return Ok(unadjusted(bad));
    }
    let maps: Vec<CornerMap> = corner_evaluators
        .iter()
        .map(|c| CornerMap::new(c, geometry, settings.switch_resolution))
        .collect();
    let candidates: Vec<Vec<(f64, f64)>> = optima.iter().map(SegmentOptimum::candidates).collect();
    let unconstrained = costs.iter().copied().fold(0.0, f64::max);
    match best_joined_pattern(&candidates, &switches, &maps, trajectory.closed) {
        Some(choice) => {
            let deltas: Vec<Option<f64>> = choice.iter().map(|&(d, _)| Some(d)).collect();
            let costs: Vec<f64> = choice.iter().map(|&(_, c)| c).collect();
            let still_bad = infeasible_corners(&deltas);
            Ok(SwitchingPattern {
                feasible: still_bad.is_empty(),
                adjustment_cost_ratio: costs.iter().copied().fold(0.0, f64::max) / unconstrained,
                deltas,
                costs,
                corner_adjusted: true,
                segment_notes: segment_notes.clone(),
                infeasible_corners: still_bad,
            })
        }
        None => Ok(unadjusted(bad)),
    }
}

/// Dynamic programming over candidates: first the smallest achievable largest segment cost, then,
/// among patterns within it, the smallest sum. Transitions need the two δ in one feasible interval
/// of the corner's map. Closed paths are cycles: each first-segment candidate is tried.
fn best_joined_pattern(
    candidates: &[Vec<(f64, f64)>],
    switches: &[(Pose, usize, usize)],
    maps: &[CornerMap],
    closed: bool,
) -> Option<Vec<(f64, f64)>> {
    let n = candidates.len();
    // The corner entering segment k (k ≥ 1), and for closed paths the one entering segment 0.
    let corner_into = |k: usize| switches.iter().position(|&(_, _, to)| to == k);
    let joinable = |k: usize, a: f64, b: f64| -> bool {
        match corner_into(k) {
            Some(c) => {
                let la = maps[c].label_of(a);
                la.is_some() && la == maps[c].label_of(b)
            }
            None => true,
        }
    };
    // Phase 1 objective: max; phase 2: sum under the phase-1 bound.
    let solve = |bound: f64, use_sum: bool| -> Option<(f64, Vec<usize>)> {
        let starts: Vec<usize> = (0..candidates[0].len())
            .filter(|&i| candidates[0][i].1 <= bound)
            .collect();
        let mut best: Option<(f64, Vec<usize>)> = None;
        let start_sets: Vec<Vec<usize>> = if closed {
            starts.iter().map(|&s| vec![s]).collect()
        } else {
            vec![starts.clone()]
        };
        for start in start_sets {
            let combine = |acc: f64, c: f64| if use_sum { acc + c } else { acc.max(c) };
            // value[i]: best objective ending in candidate i of the current segment.
            let mut value: Vec<f64> = vec![f64::INFINITY; candidates[0].len()];
            for &s in &start {
                value[s] = candidates[0][s].1;
            }
            let mut back: Vec<Vec<usize>> = vec![vec![usize::MAX; candidates[0].len()]];
            for k in 1..n {
                let mut next = vec![f64::INFINITY; candidates[k].len()];
                let mut ptr = vec![usize::MAX; candidates[k].len()];
                for (j, &(b, cb)) in candidates[k].iter().enumerate() {
                    if cb > bound {
                        continue;
                    }
                    for (i, &(a, _)) in candidates[k - 1].iter().enumerate() {
                        if value[i].is_finite() && joinable(k, a, b) {
                            let v = combine(value[i], cb);
                            if v < next[j] {
                                next[j] = v;
                                ptr[j] = i;
                            }
                        }
                    }
                }
                value = next;
                back.push(ptr);
            }
            for (j, &v) in value.iter().enumerate() {
                if !v.is_finite() {
                    continue;
                }
                let mut path = vec![j];
                for k in (1..n).rev() {
                    let prev = back[k][*path.last().unwrap()];
                    path.push(prev);
                }
                path.reverse();
                if closed
                    && !joinable(
                        0,
                        candidates[n - 1][path[n - 1]].0,
                        candidates[0][path[0]].0,
                    )
                {
                    continue;
                }
                if best.as_ref().is_none_or(|(bv, _)| v < *bv) {
                    best = Some((v, path));
                }
            }
        }
        best
    };
    let (bound, _) = solve(f64::INFINITY, false)?;
    let (_, path) = solve(bound * (1.0 + 1e-12), true)?;
    Some(
        path.iter()
            .enumerate()
            .map(|(k, &i)| candidates[k][i])
            .collect(),
    )
}

/// Why a pattern could not be computed at all.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PatternError {
    #[error(transparent)]
    Trajectory(#[from] TrajectoryError),
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
}
