//! The coupling algorithm: which outputs a component sees while it steps.

use std::fmt;
use std::str::FromStr;

/// How the master orders the steps and the data exchange of one communication step
/// (see the [module docs](super) for the exact sequence).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Coupling {
    /// All components step from `t_k` with the inputs exchanged at `t_k`, independently of one
    /// another (libcosim's fixed-step algorithm).
    #[default]
    Jacobi,
    /// Components step one after another in the system's order; before its step a component's
    /// inputs are refreshed from the outputs of the components already stepped to `t_k + h`.
    GaussSeidel,
}

impl Coupling {
    pub const ALL: [Coupling; 2] = [Coupling::Jacobi, Coupling::GaussSeidel];

    /// The name used on the command line and in file names.
    pub fn name(self) -> &'static str {
        match self {
            Coupling::Jacobi => "jacobi",
            Coupling::GaussSeidel => "gauss-seidel",
        }
    }
}

impl fmt::Display for Coupling {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Coupling {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Coupling::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| format!("unknown coupling {s:?} (jacobi or gauss-seidel)"))
    }
}
