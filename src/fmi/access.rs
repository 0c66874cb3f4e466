//! What the per-call checks of get and set need to know of each value reference, derived once
//! from the variable table: its type, the modes in which it may be set, its bounds. A get or set
//! of valid values then costs one table read per value; a refused one goes through
//! [`set_refusal`] and the variable itself for its message.

use super::instance::{Mode, ModeMask};
use super::variables::{Causality, Initial, ValueRef, VarType, Variability, Variable};

/// Why `v` cannot be set in `mode`, if it cannot (the rules of the standard's variable tables).
pub fn set_refusal(v: &Variable, mode: Mode) -> Option<&'static str> {
    use Causality as C;
    match v.causality {
        C::Output => return Some("outputs cannot be set"),
        C::CalculatedParameter => return Some("calculated parameters cannot be set"),
        C::Local => return Some("local variables cannot be set"),
        C::Independent => return Some("the independent variable cannot be set"),
        C::Parameter | C::Input => {}
    }
    if v.variability == Variability::Constant {
        return Some("constants cannot be set");
    }
    let initial_known = matches!(
        v.initial_or_default(),
        Some(Initial::Exact | Initial::Approx)
    );
    match mode {
        Mode::Instantiated | Mode::InitializationMode
            if initial_known || v.causality == C::Input =>
        {
            None
        }
        Mode::StepMode if v.causality == C::Input => None,
        Mode::StepMode if v.variability == Variability::Tunable => None,
        Mode::StepMode => Some("fixed parameters cannot be set after initialization"),
        _ => Some("values cannot be set in this mode"),
    }
}

/// Every mode an instance can be in.
const MODES: [Mode; 5] = [
    Mode::Instantiated,
    Mode::InitializationMode,
    Mode::StepMode,
    Mode::Terminated,
    Mode::Fatal,
];

/// One value reference's entry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Access {
    /// The variable's type; `None` where no variable has this value reference.
    pub ty: Option<VarType>,
    /// The modes in which [`set_refusal`] allows a set.
    pub settable_in: ModeMask,
    /// A set in Step Mode is an event worth logging (a tunable parameter changed).
    pub logged_in_step_mode: bool,
    /// Inclusive bounds of a set; ±`f64::MAX` where unbounded, so that ±∞ and NaN fail the
    /// range test exactly when [`Access::admits`] must refuse them as not finite.
    pub min: f64,
    pub max: f64,
}

impl Access {
    const NONE: Access = Access {
        ty: None,
        settable_in: 0,
        logged_in_step_mode: false,
        min: f64::MAX,
        max: -f64::MAX,
    };

    fn of(v: &Variable) -> Self {
        Access {
            ty: Some(v.ty),
            settable_in: MODES
                .into_iter()
                .filter(|&m| set_refusal(v, m).is_none())
                .fold(0, |mask, m| mask | m.bit()),
            logged_in_step_mode: v.causality == Causality::Parameter,
            min: v.min.unwrap_or(-f64::MAX),
            max: v.max.unwrap_or(f64::MAX),
        }
    }

    /// Whether a set of `x` (`None` for a Boolean) of type `ty` in `mode` passes every check:
    /// the type, [`set_refusal`], finiteness and the bounds.
    #[inline]
    pub fn admits(&self, ty: VarType, mode: Mode, x: Option<f64>) -> bool {
        self.ty == Some(ty)
            && self.settable_in & mode.bit() != 0
            && x.is_none_or(|x| self.min <= x && x <= self.max)
    }
}

/// The entries of a whole table, indexed by value reference.
#[derive(Clone, Debug, PartialEq)]
pub struct AccessTable(Vec<Access>);

impl AccessTable {
    pub fn new(variables: &[Variable]) -> Self {
        let len = variables
            .iter()
            .map(|v| v.vr as usize + 1)
            .max()
            .unwrap_or(0);
        let mut entries = vec![Access::NONE; len];
        for v in variables {
            entries[v.vr as usize] = Access::of(v);
        }
        AccessTable(entries)
    }

    /// The entry of `vr` (that of no variable beyond the table).
    #[inline]
    pub fn get(&self, vr: ValueRef) -> &Access {
        self.0.get(vr as usize).unwrap_or(&Access::NONE)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::registry::models;

    /// The table agrees with the checks it stands for, for every variable, mode and a set of
    /// values around each bound.
    #[test]
    fn admits_exactly_what_the_checks_allow() {
        for prepared in models() {
            let table = AccessTable::new(&prepared.variables);
            for v in &prepared.variables {
                let access = table.get(v.vr);
                let mut probes = vec![0.0, 1.0, -1.0, f64::MAX, -f64::MAX, f64::INFINITY];
                probes.extend([f64::NEG_INFINITY, f64::NAN, 1e300, -1e300]);
                for bound in [v.min, v.max].into_iter().flatten() {
                    probes.extend([bound, bound.next_up(), bound.next_down()]);
                }
                for mode in MODES {
                    for ty in [VarType::Float64, VarType::Int32, VarType::Boolean] {
                        let numbers: Vec<Option<f64>> = match ty {
                            VarType::Boolean => vec![None],
                            _ => probes.iter().map(|&x| Some(x)).collect(),
                        };
                        for x in numbers {
                            let allowed = v.ty == ty
                                && set_refusal(v, mode).is_none()
                                && x.is_none_or(|x| {
                                    x.is_finite()
                                        && !v.min.is_some_and(|m| x < m)
                                        && !v.max.is_some_and(|m| x > m)
                                });
                            assert_eq!(
                                access.admits(ty, mode, x),
                                allowed,
                                "{} `{}` set as {ty:?} to {x:?} in {mode:?}",
                                prepared.info().name,
                                v.name
                            );
                        }
                    }
                }
            }
            // Value references no variable has admit nothing.
            let unused = (0..).find(|vr| prepared.variable(*vr).is_none()).unwrap();
            for vr in [unused, u32::MAX] {
                assert_eq!(table.get(vr).ty, None);
                assert!(!table
                    .get(vr)
                    .admits(VarType::Float64, Mode::StepMode, Some(0.0)));
            }
        }
    }
}
