//! The static variable table: the single source of truth for a model's interface.
//!
//! Both model descriptions (FMI 2.0 and 3.0), the get/set dispatch and the generated documentation
//! are derived from one `&'static [Variable]`. Tables are written with the `const` builders below:
//!
//! ```
//! use prrr_fmi_export::variables::{Causality, Variable};
//! use prrr_fmi_export::units;
//! const GAIN: Variable = Variable::float64(7, "gain", Causality::Parameter, "Loop gain")
//!     .tunable()
//!     .start(2.0)
//!     .range(0.0, 100.0)
//!     .unit(&units::PER_S);
//! assert_eq!(GAIN.name, "gain");
//! ```

use super::units::Unit;

/// Value reference of a variable, as used by both FMI versions.
pub type ValueRef = u32;

/// Value reference the export layer reserves for the independent variable `time`.
pub const TIME_VR: ValueRef = 0;

/// Scalar type of a variable (FMI 2 name / FMI 3 name).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    /// `Real` / `Float64`.
    Float64,
    /// `Integer` / `Int32`.
    Int32,
    /// `Boolean` / `Boolean`.
    Boolean,
}

/// FMI causality, variability and `initial`: the words exporter and importer share.
pub use prrr_fmi_vocabulary::{Causality, Initial, Variability};

/// Start value of a variable; its variant always matches the variable's [`VarType`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    None,
    Float64(f64),
    Int32(i32),
    Boolean(bool),
}

/// One scalar variable of a model.
#[derive(Clone, Copy, Debug)]
pub struct Variable {
    pub vr: ValueRef,
    pub name: &'static str,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    /// `None` means the standard's default for (causality, variability); see [`Variable::initial_or_default`].
    pub initial: Option<Initial>,
    pub start: Start,
    /// SI unit (Float64 only); its display units go into `<UnitDefinitions>`.
    pub unit: Option<&'static Unit>,
    /// Name of the display unit importers should show by default (must belong to `unit`).
    pub display_unit: Option<&'static str>,
    /// Inclusive bounds checked on every set (Float64 and Int32).
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub description: &'static str,
    /// For outputs: the inputs this output depends on *directly* (instantaneously). Outputs that are
    /// functions of internal state only have an empty list.
    pub depends_on: &'static [ValueRef],
}

impl Variable {
    const fn new(vr: ValueRef, name: &'static str, ty: VarType, causality: Causality) -> Self {
        let variability = match (causality, ty) {
            (Causality::Parameter | Causality::CalculatedParameter, _) => Variability::Fixed,
            (_, VarType::Float64) => Variability::Continuous,
            _ => Variability::Discrete,
        };
        Variable {
            vr,
            name,
            ty,
            causality,
            variability,
            initial: None,
            start: Start::None,
            unit: None,
            display_unit: None,
            min: None,
            max: None,
            description: "",
            depends_on: &[],
        }
    }

    /// A Float64 variable; parameters default to `fixed`, others to `continuous`.
    pub const fn float64(
        vr: ValueRef,
        name: &'static str,
        causality: Causality,
        description: &'static str,
    ) -> Self {
        Self::new(vr, name, VarType::Float64, causality).described(description)
    }

    /// An Int32 variable; parameters default to `fixed`, others to `discrete`.
    pub const fn int32(
        vr: ValueRef,
        name: &'static str,
        causality: Causality,
        description: &'static str,
    ) -> Self {
        Self::new(vr, name, VarType::Int32, causality).described(description)
    }

    /// A Boolean variable; parameters default to `fixed`, others to `discrete`.
    pub const fn boolean(
        vr: ValueRef,
        name: &'static str,
        causality: Causality,
        description: &'static str,
    ) -> Self {
        Self::new(vr, name, VarType::Boolean, causality).described(description)
    }

    const fn described(mut self, description: &'static str) -> Self {
        self.description = description;
        self
    }

    /// Float64 start value.
    pub const fn start(mut self, value: f64) -> Self {
        self.start = Start::Float64(value);
        self
    }

    /// Int32 start value.
    pub const fn start_i32(mut self, value: i32) -> Self {
        self.start = Start::Int32(value);
        self
    }

    /// Boolean start value.
    pub const fn start_bool(mut self, value: bool) -> Self {
        self.start = Start::Boolean(value);
        self
    }

    /// Inclusive range checked on every set.
    pub const fn range(mut self, min: f64, max: f64) -> Self {
        self.min = Some(min);
        self.max = Some(max);
        self
    }

    /// Lower bound only.
    pub const fn min(mut self, min: f64) -> Self {
        self.min = Some(min);
        self
    }

    /// SI unit; the unit's first display unit becomes the default display unit.
    pub const fn unit(mut self, unit: &'static Unit) -> Self {
        self.unit = Some(unit);
        self.display_unit = match unit.display.first() {
            Some(d) => Some(d.name),
            None => None,
        };
        self
    }

    /// SI unit without a default display unit.
    pub const fn unit_only(mut self, unit: &'static Unit) -> Self {
        self.unit = Some(unit);
        self.display_unit = None;
        self
    }

    /// Variability `tunable` (parameters that may change in step mode).
    pub const fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    /// Explicit variability.
    pub const fn variability(mut self, variability: Variability) -> Self {
        self.variability = variability;
        self
    }

    /// Explicit `initial` attribute.
    pub const fn initial(mut self, initial: Initial) -> Self {
        self.initial = Some(initial);
        self
    }

    /// Direct (instantaneous) dependencies of an output on inputs.
    pub const fn depends_on(mut self, inputs: &'static [ValueRef]) -> Self {
        self.depends_on = inputs;
        self
    }

    /// The effective `initial`, applying the standard's defaults (FMI 2 §2.2.7, FMI 3 §2.4.7.4):
    /// parameters → exact, calculated parameters and outputs/locals → calculated, inputs and
    /// independent: none.
    pub fn initial_or_default(&self) -> Option<Initial> {
        if self.initial.is_some() {
            return self.initial;
        }
        match (self.causality, self.variability) {
            (_, Variability::Constant) => Some(Initial::Exact),
            (Causality::Parameter | Causality::StructuralParameter, _) => Some(Initial::Exact),
            (Causality::CalculatedParameter | Causality::Output | Causality::Local, _) => {
                Some(Initial::Calculated)
            }
            (Causality::Input | Causality::Independent, _) => None,
        }
    }

    /// Whether the model description must carry a start value for this variable.
    pub fn needs_start(&self) -> bool {
        self.causality == Causality::Input
            || matches!(
                self.initial_or_default(),
                Some(Initial::Exact | Initial::Approx)
            )
    }
}

/// The independent variable every model gets from the export layer (value reference 0).
pub const TIME: Variable = Variable {
    vr: TIME_VR,
    name: "time",
    ty: VarType::Float64,
    causality: Causality::Independent,
    variability: Variability::Continuous,
    initial: None,
    start: Start::None,
    unit: Some(&super::units::S),
    display_unit: None,
    min: None,
    max: None,
    description: "Simulation time",
    depends_on: &[],
};

/// Why a variable table is not a legal FMI interface.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("variable table of `{model}`: {problem}")]
pub struct TableError {
    pub model: &'static str,
    pub problem: String,
}

/// Checks a model's table: unique names and value references (0 reserved for `time`), legal
/// (causality, variability, initial) triples, start values exactly where required and of the right
/// type, ranges containing the start, units only on Float64, output dependencies naming inputs.
pub fn check_table(model: &'static str, vars: &[Variable]) -> Result<(), TableError> {
    let fail = |problem: String| Err(TableError { model, problem });
    for (i, v) in vars.iter().enumerate() {
        if v.vr == TIME_VR || v.name == "time" {
            return fail(format!(
                "`{}`: value reference 0 and name `time` are reserved",
                v.name
            ));
        }
        if vars[..i].iter().any(|w| w.vr == v.vr || w.name == v.name) {
            return fail(format!("`{}` (vr {}) is not unique", v.name, v.vr));
        }
        if !legal_combination(v.causality, v.variability, v.initial_or_default()) {
            return fail(format!(
                "`{}`: illegal causality/variability/initial",
                v.name
            ));
        }
        if v.causality == Causality::Independent {
            return fail(format!("`{}`: only the layer declares `time`", v.name));
        }
        if v.ty != VarType::Float64 && v.variability == Variability::Continuous {
            return fail(format!("`{}`: only Float64 can be continuous", v.name));
        }
        let typed = matches!(
            (v.ty, v.start),
            (VarType::Float64, Start::Float64(_))
                | (VarType::Int32, Start::Int32(_))
                | (VarType::Boolean, Start::Boolean(_))
        );
        if v.needs_start() != typed {
            return fail(format!(
                "`{}`: start value missing, misplaced or mistyped",
                v.name
            ));
        }
        if v.unit.is_some() && v.ty != VarType::Float64 {
            return fail(format!("`{}`: units only on Float64", v.name));
        }
        if let (Some(d), Some(u)) = (v.display_unit, v.unit) {
            if !u.display.iter().any(|x| x.name == d) {
                return fail(format!(
                    "`{}`: display unit {d} not in unit {}",
                    v.name, u.name
                ));
            }
        }
        if let Some(x) = start_as_f64(v.start) {
            if !x.is_finite() || v.min.is_some_and(|m| x < m) || v.max.is_some_and(|m| x > m) {
                return fail(format!("`{}`: start {x} outside [min, max]", v.name));
            }
        }
        if !v.depends_on.is_empty() && v.causality != Causality::Output {
            return fail(format!("`{}`: only outputs declare dependencies", v.name));
        }
        for d in v.depends_on {
            if !vars
                .iter()
                .any(|w| w.vr == *d && w.causality == Causality::Input)
            {
                return fail(format!("`{}` depends on vr {d}, which is no input", v.name));
            }
        }
    }
    Ok(())
}

/// The start value as a number (Booleans as 0/1), for range checks and documentation.
pub fn start_as_f64(start: Start) -> Option<f64> {
    match start {
        Start::None => None,
        Start::Float64(x) => Some(x),
        Start::Int32(i) => Some(f64::from(i)),
        Start::Boolean(b) => Some(f64::from(u8::from(b))),
    }
}

/// The legal (causality, variability, initial) combinations of FMI 2.0 Table 2.2.7 (the same set
/// FMI 3.0 allows for the causalities used here).
pub fn legal_combination(c: Causality, v: Variability, i: Option<Initial>) -> bool {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    match (c, v) {
        (C::Parameter, V::Fixed | V::Tunable) => i == Some(I::Exact),
        (C::CalculatedParameter, V::Fixed | V::Tunable) => {
            matches!(i, Some(I::Calculated | I::Approx))
        }
        (C::Input, V::Discrete | V::Continuous) => i.is_none(),
        (C::Output, V::Constant) => i == Some(I::Exact),
        (C::Output | C::Local, V::Discrete | V::Continuous) => i.is_some(),
        (C::Local, V::Constant) => i == Some(I::Exact),
        (C::Local, V::Fixed | V::Tunable) => matches!(i, Some(I::Calculated | I::Approx)),
        (C::Independent, V::Continuous) => i.is_none(),
        _ => false,
    }
}
