//! Switching patterns and accuracy analysis (paper §III-B and §IV), on top of [`prrr_kinematics`].
//!
//! | paper | module |
//! |---|---|
//! | trajectories, segments, sampling (Fig. 3, 6) | [`trajectory`] |
//! | cost functions (eq 19, 20), feasibility | [`criterion`] |
//! | per-segment optimisation, corner switches, pattern | [`optimiser`] |
//! | errors along a trajectory (Fig. 4) | [`profile`] |
//! | 3RRR vs η vs γ | [`method`] |
//! | Table II, Fig. 5, Table III | [`analysis`] |

pub mod analysis;
pub mod criterion;
pub mod method;
pub mod optimiser;
pub mod profile;
pub mod trajectory;
