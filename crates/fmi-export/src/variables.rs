//! The variable table: the single source of truth for a model's interface.
//!
//! A model declares its variables once, with [`variables!`](crate::variables!): name, type,
//! causality, variability, start, unit, bounds, description and dependencies of each. From that
//! one declaration come the value references (in declaration order), a typed handle per
//! variable ([`Var<f64>`], [`Var<i32>`], [`Var<bool>`]) for the value store, and the
//! `&'static [Variable]` from which both model descriptions, the get/set checks and the saved
//! values of an FMU state are derived.
//!
//! ```
//! use prrr_fmi_export::variables::{Causality::{Input, Output, Parameter}, Decl};
//! use prrr_fmi_export::units;
//! prrr_fmi_export::variables! {
//!     /// The table.
//!     pub const VARIABLES;
//!     /// The handles.
//!     pub mod vr;
//!     /// Commanded position (value reference 1).
//!     REFERENCE: f64 = Decl::float64("reference", Input, "Commanded position").start(0.0);
//!     @ 10
//!     /// Two outputs (value references 10 and 11).
//!     OUT: [f64; 2] = [
//!         Decl::float64("out1", Output, "First output").depends_on(&[vr::REFERENCE.vr()]),
//!         Decl::float64("out2", Output, "Second output"),
//!     ];
//!     /// Loop gain (value reference 12).
//!     GAIN: f64 = Decl::float64("gain", Parameter, "Loop gain")
//!         .tunable()
//!         .start(2.0)
//!         .range(0.0, 100.0)
//!         .unit(&units::PER_S);
//!     /// A switch (value reference 13).
//!     ON: bool = Decl::boolean("on", Parameter, "Enabled").start(true);
//! }
//! assert_eq!([vr::REFERENCE.vr(), vr::OUT[1].vr(), vr::GAIN.vr(), vr::ON.vr()], [1, 11, 12, 13]);
//! assert_eq!(VARIABLES[3].name, "gain");
//! assert_eq!(VARIABLES[3].vr, vr::GAIN.vr());
//! ```
//!
//! A declaration must agree with its handle's type: an Int32 declaration behind a Float64
//! handle does not compile.
//!
//! ```compile_fail
//! use prrr_fmi_export::variables::{Causality::Parameter, Decl};
//! prrr_fmi_export::variables! {
//!     pub const VARIABLES;
//!     pub mod vr;
//!     COUNT: f64 = Decl::int32("count", Parameter, "A count").start(3);
//! }
//! ```

use std::marker::PhantomData;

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
    /// For Float64 inputs: the highest order of time derivative the model takes through
    /// [`Model::set_input_derivative`](crate::Model::set_input_derivative) (FMI 2
    /// `fmi2SetRealInputDerivatives`); 0 = none. Any non-zero makes `canInterpolateInputs` true.
    pub input_derivative_order: u8,
}

impl Variable {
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
    input_derivative_order: 0,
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

mod sealed {
    pub trait Sealed {}
    impl Sealed for f64 {}
    impl Sealed for i32 {}
    impl Sealed for bool {}
}

/// A Rust type that is the value type of an FMI variable: `f64` (Float64 / Real), `i32`
/// (Int32 / Integer) or `bool` (Boolean). Sealed: these three only.
pub trait Scalar: Copy + sealed::Sealed + 'static {
    /// The variable type of this value type.
    const TYPE: VarType;
    #[doc(hidden)]
    fn slots(values: &super::values::Values) -> &[Self];
    #[doc(hidden)]
    fn slots_mut(values: &mut super::values::Values) -> &mut [Self];
}

/// The typed handle of one variable of type `T`: its value reference, which only the
/// declaration ([`variables!`](crate::variables!)) hands out. The value store reads and writes a
/// `Var<T>` as a `T` only, so a Float64 variable cannot be read or written as Int32 or Boolean:
///
/// ```
/// use prrr_fmi_export::variables::{Causality::Parameter, Decl};
/// use prrr_fmi_export::Values;
/// prrr_fmi_export::variables! {
///     pub const VARIABLES;
///     pub mod vr;
///     SPEED: f64 = Decl::float64("speed", Parameter, "Speed").start(0.1);
/// }
/// fn speed(values: &Values) -> f64 {
///     values.get(vr::SPEED)
/// }
/// ```
///
/// ```compile_fail
/// use prrr_fmi_export::variables::{Causality::Parameter, Decl};
/// use prrr_fmi_export::Values;
/// prrr_fmi_export::variables! {
///     pub const VARIABLES;
///     pub mod vr;
///     SPEED: f64 = Decl::float64("speed", Parameter, "Speed").start(0.1);
/// }
/// fn speed(values: &Values) -> i32 {
///     values.get(vr::SPEED) // a Var<f64> reads as f64 only
/// }
/// ```
///
/// ```compile_fail
/// use prrr_fmi_export::variables::{Causality::Parameter, Decl};
/// use prrr_fmi_export::Values;
/// prrr_fmi_export::variables! {
///     pub const VARIABLES;
///     pub mod vr;
///     SPEED: f64 = Decl::float64("speed", Parameter, "Speed").start(0.1);
/// }
/// fn stop(values: &mut Values) {
///     values.set(vr::SPEED, false); // nor is it written as a Boolean
/// }
/// ```
pub struct Var<T> {
    vr: ValueRef,
    ty: PhantomData<fn() -> T>,
}

impl<T> Var<T> {
    /// The value reference (what an importer passes through the C API).
    pub const fn vr(self) -> ValueRef {
        self.vr
    }

    /// For [`variables!`](crate::variables!) only: the handle of the variable declared at `vr`.
    #[doc(hidden)]
    pub const fn __declared(vr: ValueRef) -> Self {
        Var {
            vr,
            ty: PhantomData,
        }
    }

    /// For [`variables!`](crate::variables!) only: `N` handles from `first` on.
    #[doc(hidden)]
    pub const fn __declared_array<const N: usize>(first: ValueRef) -> [Self; N] {
        let mut out = [Var::__declared(first); N];
        let mut k = 0;
        while k < N {
            out[k] = Var::__declared(first + k as ValueRef);
            k += 1;
        }
        out
    }
}

impl<T> Clone for Var<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Var<T> {}
impl<T> PartialEq for Var<T> {
    fn eq(&self, other: &Self) -> bool {
        self.vr == other.vr
    }
}
impl<T> Eq for Var<T> {}
impl<T> std::hash::Hash for Var<T> {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.vr.hash(state);
    }
}
impl<T> std::fmt::Debug for Var<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Var<{}>({})", std::any::type_name::<T>(), self.vr)
    }
}
/// A handle equals the value reference it stands for (the layer passes value references).
impl<T> PartialEq<ValueRef> for Var<T> {
    fn eq(&self, other: &ValueRef) -> bool {
        self.vr == *other
    }
}
impl<T> PartialEq<Var<T>> for ValueRef {
    fn eq(&self, other: &Var<T>) -> bool {
        *self == other.vr
    }
}
impl<T> From<Var<T>> for ValueRef {
    fn from(v: Var<T>) -> ValueRef {
        v.vr
    }
}

/// The value references of an array of handles (for dependency lists and importers).
pub const fn refs<T, const N: usize>(vars: [Var<T>; N]) -> [ValueRef; N] {
    let mut out = [0; N];
    let mut k = 0;
    while k < N {
        out[k] = vars[k].vr;
        k += 1;
    }
    out
}

/// The declaration of one variable of type `T`, written with `const` builders; the value
/// reference comes from its place in [`variables!`](crate::variables!).
#[derive(Debug)]
pub struct Decl<T> {
    var: Variable,
    ty: PhantomData<fn() -> T>,
}

impl<T> Clone for Decl<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Decl<T> {}

impl<T: Scalar> Decl<T> {
    /// A variable; parameters default to `fixed`, other Float64 to `continuous`, other Int32 and
    /// Boolean to `discrete`.
    const fn new(name: &'static str, causality: Causality, description: &'static str) -> Self {
        let variability = match (causality, T::TYPE) {
            (
                Causality::Parameter
                | Causality::StructuralParameter
                | Causality::CalculatedParameter,
                _,
            ) => Variability::Fixed,
            (_, VarType::Float64) => Variability::Continuous,
            _ => Variability::Discrete,
        };
        Decl {
            var: Variable {
                vr: TIME_VR,
                name,
                ty: T::TYPE,
                causality,
                variability,
                initial: None,
                start: Start::None,
                unit: None,
                display_unit: None,
                min: None,
                max: None,
                description,
                depends_on: &[],
                input_derivative_order: 0,
            },
            ty: PhantomData,
        }
    }

    /// Variability `tunable` (parameters that may change in step mode).
    pub const fn tunable(mut self) -> Self {
        self.var.variability = Variability::Tunable;
        self
    }

    /// Explicit variability.
    pub const fn variability(mut self, variability: Variability) -> Self {
        self.var.variability = variability;
        self
    }

    /// Explicit `initial` attribute.
    pub const fn initial(mut self, initial: Initial) -> Self {
        self.var.initial = Some(initial);
        self
    }

    /// An input whose time derivatives up to `order` the model takes (see
    /// [`Variable::input_derivative_order`]).
    pub const fn interpolated(mut self, order: u8) -> Self {
        self.var.input_derivative_order = order;
        self
    }

    /// Direct (instantaneous) dependencies of an output on inputs.
    pub const fn depends_on(mut self, inputs: &'static [ValueRef]) -> Self {
        self.var.depends_on = inputs;
        self
    }

    /// The variable as the table holds it, at value reference `vr`.
    #[doc(hidden)]
    pub const fn __at(self, handle: Var<T>) -> Variable {
        let mut var = self.var;
        var.vr = handle.vr;
        var
    }

    /// [`Decl::__at`] for an array of declarations.
    #[doc(hidden)]
    pub const fn __at_all<const N: usize>(decls: [Self; N], handles: [Var<T>; N]) -> [Variable; N] {
        let mut out = [TIME; N];
        let mut k = 0;
        while k < N {
            out[k] = decls[k].__at(handles[k]);
            k += 1;
        }
        out
    }
}

impl Decl<f64> {
    /// A Float64 (FMI 2 `Real`) variable.
    pub const fn float64(
        name: &'static str,
        causality: Causality,
        description: &'static str,
    ) -> Self {
        Self::new(name, causality, description)
    }

    /// Start value.
    pub const fn start(mut self, value: f64) -> Self {
        self.var.start = Start::Float64(value);
        self
    }

    /// Inclusive range checked on every set.
    pub const fn range(mut self, min: f64, max: f64) -> Self {
        self.var.min = Some(min);
        self.var.max = Some(max);
        self
    }

    /// Lower bound only.
    pub const fn min(mut self, min: f64) -> Self {
        self.var.min = Some(min);
        self
    }

    /// SI unit; the unit's first display unit becomes the default display unit.
    pub const fn unit(mut self, unit: &'static Unit) -> Self {
        self.var.unit = Some(unit);
        self.var.display_unit = match unit.display.first() {
            Some(d) => Some(d.name),
            None => None,
        };
        self
    }

    /// SI unit without a default display unit.
    pub const fn unit_only(mut self, unit: &'static Unit) -> Self {
        self.var.unit = Some(unit);
        self.var.display_unit = None;
        self
    }
}

impl Decl<i32> {
    /// An Int32 (FMI 2 `Integer`) variable.
    pub const fn int32(
        name: &'static str,
        causality: Causality,
        description: &'static str,
    ) -> Self {
        Self::new(name, causality, description)
    }

    /// Start value.
    pub const fn start(mut self, value: i32) -> Self {
        self.var.start = Start::Int32(value);
        self
    }

    /// Inclusive range checked on every set.
    pub const fn range(mut self, min: i32, max: i32) -> Self {
        self.var.min = Some(min as f64);
        self.var.max = Some(max as f64);
        self
    }
}

impl Decl<bool> {
    /// A Boolean variable.
    pub const fn boolean(
        name: &'static str,
        causality: Causality,
        description: &'static str,
    ) -> Self {
        Self::new(name, causality, description)
    }

    /// Start value.
    pub const fn start(mut self, value: bool) -> Self {
        self.var.start = Start::Boolean(value);
        self
    }
}

/// For [`variables!`](crate::variables!) only: one entry per declared item, its first value
/// reference if the declaration fixes it (`@ n`), and how many variables it declares.
#[doc(hidden)]
pub type LayoutEntry = (Option<ValueRef>, usize);

/// For [`variables!`](crate::variables!) only: the first value reference of item `index`. Items
/// follow each other from 1 (0 is `time`); `@ n` moves an item to `n`, which must not be below
/// the item before it ends (a compile-time error otherwise), so value references are unique and
/// increase in declaration order.
#[doc(hidden)]
pub const fn __layout_vr(layout: &[LayoutEntry], index: usize) -> ValueRef {
    let mut next: ValueRef = TIME_VR + 1;
    let mut i = 0;
    loop {
        if let Some(base) = layout[i].0 {
            assert!(
                base >= next,
                "variables!: `@ n` must not go back below a value reference already declared"
            );
            next = base;
        }
        if i == index {
            return next;
        }
        next += layout[i].1 as ValueRef;
        i += 1;
    }
}

/// For [`variables!`](crate::variables!) only: the declared groups as one table.
#[doc(hidden)]
pub const fn __flatten<const N: usize>(groups: &[&[Variable]]) -> [Variable; N] {
    let mut out = [TIME; N];
    let (mut g, mut k) = (0, 0);
    while g < groups.len() {
        let mut i = 0;
        while i < groups[g].len() {
            out[k] = groups[g][i];
            k += 1;
            i += 1;
        }
        g += 1;
    }
    assert!(k == N);
    out
}

/// Declares a model's variables once and derives from that declaration the table
/// (`&'static [Variable]`, in declaration order), a module of typed handles ([`Var`]) and the
/// value references: the first item gets 1 (0 is `time`), each next item follows the last
/// value reference of the one before, and `@ n` before an item starts it at `n` (gaps keep
/// groups apart). An item is `NAME: T = decl;` with `T` one of `f64`, `i32`, `bool` and `decl`
/// a [`Decl<T>`], or `NAME: [T; N] = [decl, …];` for `N` consecutive variables. See the
/// [module documentation](crate::variables) for an example.
#[macro_export]
macro_rules! variables {
    (
        $(#[$table_attr:meta])*
        $table_vis:vis const $table:ident;
        $(#[$mod_attr:meta])*
        $mod_vis:vis mod $module:ident;
        $(
            $(@ $base:literal)?
            $(#[$attr:meta])*
            $name:ident : $ty:tt = $decl:expr;
        )*
    ) => {
        $(#[$mod_attr])*
        $mod_vis mod $module {
            #[allow(non_camel_case_types, dead_code, clippy::upper_case_acronyms)]
            #[repr(usize)]
            enum __Item { $($name),* }
            const __LAYOUT: &[$crate::variables::LayoutEntry] = &[
                $( ($crate::__variables_base!($($base)?), $crate::__variables_len!($ty)) ),*
            ];
            $(
                $(#[$attr])*
                pub const $name: $crate::__variables_handle!($ty) = $crate::__variables_handle!(
                    $ty,
                    $crate::variables::__layout_vr(__LAYOUT, __Item::$name as usize)
                );
            )*
        }

        $(#[$table_attr])*
        $table_vis const $table: &[$crate::variables::Variable] = &{
            const N: usize = 0 $( + $crate::__variables_len!($ty) )*;
            $crate::variables::__flatten::<N>(&[
                $( &$crate::__variables_group!($ty, $decl, $module::$name) ),*
            ])
        };
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __variables_base {
    () => {
        ::core::option::Option::None
    };
    ($base:literal) => {
        ::core::option::Option::Some($base)
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __variables_len {
    ([$t:ty; $n:expr]) => {
        $n
    };
    ($t:ty) => {
        1
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __variables_handle {
    ([$t:ty; $n:expr]) => {
        [$crate::variables::Var<$t>; $n]
    };
    ($t:ty) => {
        $crate::variables::Var<$t>
    };
    ([$t:ty; $n:expr], $vr:expr) => {
        $crate::variables::Var::<$t>::__declared_array::<$n>($vr)
    };
    ($t:ty, $vr:expr) => {
        $crate::variables::Var::<$t>::__declared($vr)
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __variables_group {
    ([$t:ty; $n:expr], $decl:expr, $handle:path) => {
        $crate::variables::Decl::<$t>::__at_all::<$n>($decl, $handle)
    };
    ($t:ty, $decl:expr, $handle:path) => {
        [$crate::variables::Decl::<$t>::__at($decl, $handle)]
    };
}
