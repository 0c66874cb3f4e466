//! The co-simulated pose error — physical (true joints) and as the encoders see it (measured
//! joints) — next to its bounds, per method: one column per method, the
//! translational error on top and the orientation error below, over time (SVG and PNG).
//!
//! Each curve is drawn through the largest value of each of [`BINS`] equal time bins, so the
//! peaks of the quantisation-driven actual error survive at any resolution.
//!
//! The shape (`file_stem`, `size`, `draw` generic over the backend, text in the embedded
//! DejaVu Sans registered as `sans-serif`, the Okabe–Ito palette) follows the figures of the
//! `plots` branch, so that this figure can become one of them when that lands.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::report::{column, label};
use super::robot::{Scenario, MANIPULATOR};
use super::{SystemError, SystemRun};

/// Time bins per curve.
pub const BINS: usize = 1500;

const SIZE: (u32, u32) = (1600, 1000);
const FAMILY: &str = "sans-serif";
const BLUE: RGBColor = RGBColor(0, 114, 178);
const ORANGE: RGBColor = RGBColor(230, 159, 0);
const VERMILLION: RGBColor = RGBColor(213, 94, 0);
const GREEN: RGBColor = RGBColor(0, 158, 115);
const GRID: RGBColor = RGBColor(235, 235, 235);

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// One curve: legend label, colour and points in display units.
struct Curve {
    name: &'static str,
    colour: RGBColor,
    points: Vec<(f64, f64)>,
}

/// One panel's curves.
struct Panel {
    title: String,
    y_label: &'static str,
    curves: Vec<Curve>,
}

/// The figure of a set of runs (one column each).
pub struct SystemErrorFigure {
    /// Per run: the translational panel and the orientation panel.
    columns: Vec<[Panel; 2]>,
    /// The drives' scenario of the runs (the file name says it unless it is the default).
    scenario: Scenario,
}

/// `(t, value)` reduced to the largest finite value of each of `bins` equal time bins.
pub fn bin_max(times: &[f64], values: &[f64], bins: usize) -> Vec<(f64, f64)> {
    let (Some(&t0), Some(&t1)) = (times.first(), times.last()) else {
        return Vec::new();
    };
    let width = (t1 - t0) / bins as f64;
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(bins);
    let mut current: Option<(usize, f64, f64)> = None;
    for (&t, &v) in times.iter().zip(values) {
        if !v.is_finite() {
            continue;
        }
        let bin = if width > 0.0 {
            (((t - t0) / width) as usize).min(bins - 1)
        } else {
            0
        };
        match current {
            Some((b, tb, vb)) if b == bin => {
                if v > vb {
                    current = Some((b, t, v));
                } else {
                    current = Some((b, tb, vb));
                }
            }
            Some((_, tb, vb)) => {
                out.push((tb, vb));
                current = Some((bin, t, v));
            }
            None => current = Some((bin, t, v)),
        }
    }
    out.extend(current.map(|(_, t, v)| (t, v)));
    out
}

impl SystemErrorFigure {
    /// Collects the curves of `runs` (translational in mm, orientation in degrees).
    pub fn new(runs: &[SystemRun]) -> Result<Self, SystemError> {
        let mut columns = Vec::with_capacity(runs.len());
        for run in runs {
            let times = &run.result.times;
            let curve = |variable: &str, scale: f64| -> Result<Vec<(f64, f64)>, SystemError> {
                let values: Vec<f64> = column(&run.result, MANIPULATOR, variable)?
                    .iter()
                    .map(|v| v.abs() * scale)
                    .collect();
                Ok(bin_max(times, &values, BINS))
            };
            let panel =
                |quantity: &str, y_label, names: [&str; 4], scale| -> Result<Panel, SystemError> {
                    Ok(Panel {
                        title: match run.summary.scenario {
                            Scenario::Default => {
                                format!("{} — {quantity}", label(run.summary.method))
                            }
                            other => format!(
                                "{} — {quantity} ({other} drives)",
                                label(run.summary.method)
                            ),
                        },
                        y_label,
                        curves: [
                            ("linear bound (eq 14)", BLUE),
                            ("nonlinear worst case", ORANGE),
                            ("physical error (true joints)", VERMILLION),
                            ("encoder view (measured joints)", GREEN),
                        ]
                        .into_iter()
                        .zip(names)
                        .map(|((name, colour), variable)| {
                            Ok(Curve {
                                name,
                                colour,
                                points: curve(variable, scale)?,
                            })
                        })
                        .collect::<Result<_, SystemError>>()?,
                    })
                };
            columns.push([
                panel(
                    "translational error",
                    "Δxy [mm]",
                    ["err_xy", "nl_err_xy", "dev_phys_xy", "dev_xy"],
                    1e3,
                )?,
                panel(
                    "orientation error",
                    "|Δφ| [deg]",
                    ["err_phi", "nl_err_phi", "dev_phys_phi", "dev_phi"],
                    180.0 / std::f64::consts::PI,
                )?,
            ]);
        }
        let scenario = runs
            .first()
            .map_or(Scenario::Default, |r| r.summary.scenario);
        Ok(Self { columns, scenario })
    }

    /// File name without extension.
    pub fn file_stem(&self) -> String {
        match self.scenario {
            Scenario::Default => "system_pose_error".into(),
            other => format!("system_pose_error_{}", other.name().replace('-', "_")),
        }
    }

    /// Canvas size [px].
    pub fn size(&self) -> (u32, u32) {
        SIZE
    }

    /// Draws on a white canvas: rows share their y range so the methods compare at a glance.
    pub fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let n = self.columns.len().max(1);
        let cells = root.split_evenly((2, n));
        for row in 0..2 {
            let x_max = self
                .columns
                .iter()
                .flat_map(|c| {
                    c[row]
                        .curves
                        .iter()
                        .flat_map(|c| c.points.iter().map(|q| q.0))
                })
                .fold(0.0, f64::max);
            let y_max = self
                .columns
                .iter()
                .flat_map(|c| {
                    c[row]
                        .curves
                        .iter()
                        .flat_map(|c| c.points.iter().map(|q| q.1))
                })
                .fold(0.0, f64::max)
                * 1.1;
            for (col, panels) in self.columns.iter().enumerate() {
                let panel = &panels[row];
                let area = &cells[row * n + col];
                let mut chart = ChartBuilder::on(area)
                    .caption(&panel.title, (FAMILY, 22).into_font())
                    .margin(14)
                    .x_label_area_size(48)
                    .y_label_area_size(70)
                    .build_cartesian_2d(0.0..x_max.max(1e-9), 0.0..y_max.max(1e-12))?;
                chart
                    .configure_mesh()
                    .light_line_style(GRID)
                    .bold_line_style(GRID.mix(0.0))
                    .x_desc("time [s]")
                    .y_desc(panel.y_label)
                    .label_style((FAMILY, 16).into_font())
                    .axis_desc_style((FAMILY, 18).into_font())
                    .draw()?;
                for Curve {
                    name,
                    colour,
                    points,
                } in &panel.curves
                {
                    let width = if *colour == VERMILLION || *colour == GREEN {
                        1
                    } else {
                        3
                    };
                    chart
                        .draw_series(LineSeries::new(
                            points.iter().copied(),
                            ShapeStyle::from(*colour).stroke_width(width),
                        ))?
                        .label(*name)
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
                        });
                }
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::UpperRight)
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK.mix(0.3))
                    .label_font((FAMILY, 16).into_font())
                    .draw()?;
            }
        }
        Ok(())
    }
}

/// Registers the embedded DejaVu Sans (the `plots` branch's `assets/fonts`) as `sans-serif`
/// for the PNG backend, once per process.
fn register_font() -> Result<(), SystemError> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            for (style, bytes) in [
                (
                    FontStyle::Normal,
                    &include_bytes!("../../assets/fonts/DejaVuSans-subset.ttf")[..],
                ),
                (
                    FontStyle::Bold,
                    &include_bytes!("../../assets/fonts/DejaVuSans-Bold-subset.ttf")[..],
                ),
            ] {
                plotters::style::register_font(FAMILY, style, bytes)
                    .map_err(|_| "the embedded font is not a valid TrueType font".to_string())?;
            }
            Ok(())
        })
        .clone()
        .map_err(SystemError::Plot)
}

/// Writes `figure` as `<stem>.svg` and `<stem>.png` into `out_dir`; returns both paths.
pub fn render(figure: &SystemErrorFigure, out_dir: &Path) -> Result<[PathBuf; 2], SystemError> {
    register_font()?;
    std::fs::create_dir_all(out_dir).map_err(|source| SystemError::Io {
        path: out_dir.to_path_buf(),
        source,
    })?;
    let svg = out_dir.join(format!("{}.svg", figure.file_stem()));
    let png = out_dir.join(format!("{}.png", figure.file_stem()));
    draw_on(figure, SVGBackend::new(&svg, figure.size()))?;
    draw_on(figure, BitMapBackend::new(&png, figure.size()))?;
    Ok([svg, png])
}

fn draw_on<DB: DrawingBackend>(figure: &SystemErrorFigure, backend: DB) -> Result<(), SystemError> {
    let root = backend.into_drawing_area();
    let plot = |e: String| SystemError::Plot(e);
    root.fill(&WHITE).map_err(|e| plot(e.to_string()))?;
    figure.draw(&root).map_err(|e| plot(e.to_string()))?;
    root.present().map_err(|e| plot(e.to_string()))
}
