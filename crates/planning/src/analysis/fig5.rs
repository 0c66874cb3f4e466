//! Fig. 5 of the paper: the influence of the prismatic joint error Δδ on the pose error along
//! I(0°) with the γ-optimised pattern (§IV-A).

use std::io::Write;

use crate::method::{run_method, Method};
use crate::optimiser::{OptimiserSettings, PatternError};
use crate::profile::{profile, Profile};
use crate::trajectory::{PaperTrajectory, Trajectory};
use prrr_kinematics::{Geometry, JointErrors};

use super::format::TextTable;

/// The paper's Δδ values [m]: 0, 10, 100, 500 µm.
pub const PRISMATIC_ERRORS: [f64; 4] = [0.0, 10e-6, 100e-6, 500e-6];

/// The γ pattern of I(0°) evaluated at each Δδ.
#[derive(Debug, Clone, PartialEq)]
pub struct Fig5 {
    pub deltas: Vec<f64>,
    /// (Δδ [m], profile along the trajectory).
    pub profiles: Vec<(f64, Profile)>,
}

/// Optimises the γ pattern of I(0°) once and evaluates it with each Δδ of `prismatic_errors`.
pub fn fig5(
    geometry: &Geometry,
    settings: &OptimiserSettings,
    errors: &JointErrors,
    prismatic_errors: &[f64],
) -> Result<Fig5, PatternError> {
    let trajectory = Trajectory::paper(PaperTrajectory::I, 0.0);
    let run = run_method(
        geometry,
        geometry,
        &trajectory,
        Method::Gain,
        settings,
        errors,
        false,
    )?;
    let profiles = prismatic_errors
        .iter()
        .map(|&dd| {
            let e = errors.with_prismatic(dd)?;
            let p = profile(
                geometry,
                &trajectory,
                settings.sampling,
                &run.deltas,
                settings.mode,
                &e,
                false,
            )?;
            Ok((dd, p))
        })
        .collect::<Result<_, PatternError>>()?;
    Ok(Fig5 {
        deltas: run.deltas,
        profiles,
    })
}

/// Max errors per Δδ and their growth over Δδ = 0.
pub fn format_table(fig: &Fig5) -> String {
    let mut t = TextTable::new(&["Δδ [µm]", "Δxy max [mm]", "Δφ max [°]", "Δxy vs Δδ=0 [%]"]);
    let base = fig
        .profiles
        .first()
        .map_or(f64::NAN, |p| p.1.summary.dxy_max);
    for (dd, p) in &fig.profiles {
        t.row(vec![
            format!("{:.0}", dd * 1e6),
            format!("{:.3}", p.summary.dxy_max * 1e3),
            format!("{:.3}", p.summary.dphi_max.to_degrees()),
            format!("{:+.1}", 100.0 * (p.summary.dxy_max - base) / base),
        ]);
    }
    t.render()
}

/// Per sample: `ddelta_um,segment,path_m,x,y,delta,err_xy_mm,err_phi_deg`.
pub fn write_csv(fig: &Fig5, out: impl Write) -> Result<(), csv::Error> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record([
        "ddelta_um",
        "segment",
        "path_m",
        "x",
        "y",
        "delta",
        "err_xy_mm",
        "err_phi_deg",
    ])?;
    for (dd, p) in &fig.profiles {
        for pt in &p.points {
            w.write_record([
                (dd * 1e6).to_string(),
                pt.segment.to_string(),
                pt.path.to_string(),
                pt.pose.x.to_string(),
                pt.pose.y.to_string(),
                pt.delta.to_string(),
                (pt.bound.xy * 1e3).to_string(),
                pt.bound.phi.to_degrees().to_string(),
            ])?;
        }
    }
    w.flush()?;
    Ok(())
}
