//! The paper's analyses (§IV): Table II, Fig. 5, Table III; and the tolerance study, Table III's
//! testing scenario over many sampled geometries.

pub mod fig5;
pub mod format;
pub mod nominal_plan;
pub mod table2;
pub mod table3;
pub mod tolerance;
