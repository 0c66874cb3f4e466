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
        C::Parameter | C::StructuralParameter | C::Input => {}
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
        Mode::StepMode | Mode::EventMode if v.causality == C::Input => None,
        Mode::StepMode | Mode::EventMode if v.variability == Variability::Tunable => None,
        Mode::StepMode | Mode::EventMode => {
            Some("fixed parameters cannot be set after initialization")
        }
        // FMI 2 §3.2.3, FMI 3 §3.2.3: between events only continuous inputs change.
        Mode::ContinuousTimeMode
            if v.causality == C::Input && v.variability == Variability::Continuous =>
        {
            None
        }
        Mode::ContinuousTimeMode => {
            Some("only continuous inputs can be set in Continuous-Time Mode (others in Event Mode)")
        }
        _ => Some("values cannot be set in this mode"),
    }
}

/// Every mode an instance can be in.
pub const MODES: [Mode; 7] = [
    Mode::Instantiated,
    Mode::InitializationMode,
    Mode::StepMode,
    Mode::Terminated,
    Mode::Fatal,
    Mode::EventMode,
    Mode::ContinuousTimeMode,
];

/// One value reference's entry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Access {
    /// The variable's type; `None` where no variable has this value reference.
    pub ty: Option<VarType>,
    /// The modes in which [`set_refusal`] allows a set.
    pub settable_in: ModeMask,
    /// A set in Step Mode or Event Mode is an event worth logging (a tunable parameter changed).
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
