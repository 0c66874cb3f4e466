//! The models this library carries, prepared once per process: their full variable list (`time`
//! first), a value-reference index, both rendered descriptions and their tokens.
//!
//! The [`Catalog`] of a binary lists its models; instantiate picks the entry whose GUID /
//! instantiation token matches. The prepared data is computed on first use and immutable after
//! that (no global mutable state).

use std::sync::OnceLock;

use super::access::AccessTable;
use super::description::{render, FmiVersion, Rendered};
use super::model::{direct_dependencies, ModelEntry, ModelExchange, ModelInfo};
use super::values::Values;
use super::variables::{
    check_table, Causality, TableError, ValueRef, VarType, Variability, Variable, TIME,
};

/// One model, ready to instantiate.
#[derive(Debug)]
pub struct Prepared {
    pub entry: &'static ModelEntry,
    /// `time` followed by the model's table, in model-description order.
    pub variables: Vec<Variable>,
    /// Value reference → position in `variables`.
    by_vr: Vec<Option<u16>>,
    /// Value reference → what get and set check.
    pub access: AccessTable,
    pub fmi2: Rendered,
    pub fmi3: Rendered,
    /// Start values.
    pub start_values: Values,
    /// The Float64 values the model computes (outputs, calculated parameters, locals): the ones
    /// the layer checks for finiteness after every call that computed them.
    pub computed_f64: Vec<ValueRef>,
    /// Per variable (as `variables`), its [`direct_dependencies`].
    dependencies: Vec<Vec<ValueRef>>,
}

impl Prepared {
    /// Checks the table and renders both descriptions.
    pub fn new(entry: &'static ModelEntry) -> Result<Self, TableError> {
        let info = &entry.info;
        check_table(info.model_identifier, info.variables)?;
        if let Some(me) = &info.model_exchange {
            check_model_exchange(info.model_identifier, info.variables, me)?;
        }
        let mut variables = vec![TIME];
        variables.extend_from_slice(info.variables);
        let max_vr = variables.iter().map(|v| v.vr).max().unwrap_or(0) as usize;
        let mut by_vr = vec![None; max_vr + 1];
        for (i, v) in variables.iter().enumerate() {
            by_vr[v.vr as usize] = Some(u16::try_from(i).expect("fewer than 65536 variables"));
        }
        Ok(Prepared {
            entry,
            fmi2: render(info, &variables, FmiVersion::Fmi2),
            fmi3: render(info, &variables, FmiVersion::Fmi3),
            start_values: Values::from_table(&variables),
            access: AccessTable::new(&variables),
            computed_f64: variables
                .iter()
                .filter(|v| {
                    v.ty == VarType::Float64
                        && matches!(
                            v.causality,
                            Causality::Output | Causality::CalculatedParameter | Causality::Local
                        )
                })
                .map(|v| v.vr)
                .collect(),
            dependencies: variables
                .iter()
                .map(|v| direct_dependencies(v, info.model_exchange.as_ref()))
                .collect(),
            variables,
            by_vr,
        })
    }

    pub fn info(&self) -> &'static ModelInfo {
        &self.entry.info
    }

    /// The variable with value reference `vr`, if any.
    pub fn variable(&self, vr: ValueRef) -> Option<&Variable> {
        let i = (*self.by_vr.get(vr as usize)?)?;
        Some(&self.variables[i as usize])
    }

    /// What the variable `vr` depends on directly (empty for non-outputs and unknown references).
    pub fn dependencies(&self, vr: ValueRef) -> &[ValueRef] {
        match self.by_vr.get(vr as usize) {
            Some(Some(i)) => &self.dependencies[*i as usize],
            _ => &[],
        }
    }

    pub fn rendered(&self, version: FmiVersion) -> &Rendered {
        match version {
            FmiVersion::Fmi2 => &self.fmi2,
            FmiVersion::Fmi3 => &self.fmi3,
        }
    }
}

/// The models one binary carries (one per shipped FMU library, several in the tests'
/// in-process ABI), prepared on first use and immutable after that.
///
/// A model crate's FMU library declares it through [`crate::export_fmu!`]; nothing in this crate
/// names a model.
#[derive(Debug)]
pub struct Catalog {
    entries: &'static [ModelEntry],
    prepared: OnceLock<Vec<Prepared>>,
}

impl Catalog {
    pub const fn new(entries: &'static [ModelEntry]) -> Self {
        Catalog {
            entries,
            prepared: OnceLock::new(),
        }
    }

    /// Every model of the catalog, prepared. Panics if a table is illegal — a programming error
    /// that the test suite catches (and that the `extern "C"` boundary turns into NULL + log).
    pub fn models(&'static self) -> &'static [Prepared] {
        self.prepared.get_or_init(|| {
            self.entries
                .iter()
                .map(|e| Prepared::new(e).unwrap_or_else(|err| panic!("{err}")))
                .collect()
        })
    }

    /// The model whose `version` token equals `token`.
    pub fn find(&'static self, version: FmiVersion, token: &str) -> Option<&'static Prepared> {
        self.models()
            .iter()
            .find(|p| p.rendered(version).token == token)
    }

    /// The model with short name `name` (e.g. `drive`).
    pub fn by_name(&'static self, name: &str) -> Option<&'static Prepared> {
        self.models().iter().find(|p| p.info().name == name)
    }
}

/// Checks a Model Exchange declaration against the table: states, derivatives and event
/// indicators are distinct continuous Float64 variables the model computes or integrates
/// (locals or outputs), derivatives and indicators never inputs; derivative dependencies name
/// states or inputs, output dependencies outputs and states; nominals are positive and finite.
pub fn check_model_exchange(
    model: &'static str,
    vars: &[Variable],
    me: &ModelExchange,
) -> Result<(), TableError> {
    let fail = |problem: String| Err(TableError { model, problem });
    let find = |vr: ValueRef| vars.iter().find(|v| v.vr == vr);
    let mut seen: Vec<ValueRef> = Vec::new();
    let declared = me
        .continuous_states
        .iter()
        .flat_map(|s| [("state", s.state), ("derivative", s.derivative)])
        .chain(
            me.event_indicators
                .iter()
                .map(|&vr| ("event indicator", vr)),
        );
    for (role, vr) in declared {
        let Some(v) = find(vr) else {
            return fail(format!("Model Exchange {role} vr {vr} is no variable"));
        };
        let computed = matches!(v.causality, Causality::Local | Causality::Output);
        if v.ty != VarType::Float64 || v.variability != Variability::Continuous || !computed {
            return fail(format!(
                "Model Exchange {role} `{}` must be a continuous Float64 local or output",
                v.name
            ));
        }
        if seen.contains(&vr) {
            return fail(format!("`{}` is declared twice for Model Exchange", v.name));
        }
        seen.push(vr);
    }
    for s in me.continuous_states {
        if !(s.nominal > 0.0 && s.nominal.is_finite()) {
            return fail(format!(
                "state vr {}: nominal {} is not > 0",
                s.state, s.nominal
            ));
        }
        for &d in s.depends_on.unwrap_or(&[]) {
            let state = me.continuous_states.iter().any(|x| x.state == d);
            let input = find(d).is_some_and(|v| v.causality == Causality::Input);
            if !(state || input) {
                return fail(format!(
                    "derivative vr {} depends on vr {d}, which is neither a state nor an input",
                    s.derivative
                ));
            }
        }
    }
    for dep in me.output_dependencies {
        if !find(dep.output).is_some_and(|v| v.causality == Causality::Output) {
            return fail(format!(
                "Model Exchange output dependency: vr {} is no output",
                dep.output
            ));
        }
        if let Some(&d) = dep
            .states
            .iter()
            .find(|&&d| !me.continuous_states.iter().any(|x| x.state == d))
        {
            return fail(format!(
                "output vr {} depends on vr {d}, which is no continuous state",
                dep.output
            ));
        }
    }
    Ok(())
}
