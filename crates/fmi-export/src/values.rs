//! The values of one instance's variables, indexed directly by value reference.
//!
//! The export layer owns this store: it fills it with start values, writes what the importer sets
//! (after all checks) and reads what it gets. Models read parameters and inputs from it and write
//! their outputs into it, through the typed handles of their declaration ([`Values::get`],
//! [`Values::set`]). Indexing by value reference keeps model code free of lookups; each type has
//! its own vector, sized to the largest value reference in the table (unused slots stay zero).

use super::state::StateError;
use super::variables::{Scalar, Start, ValueRef, Var, VarType, Variable, TIME_VR};

/// Variable values of one instance.
#[derive(Clone, Debug, PartialEq)]
pub struct Values {
    f64s: Vec<f64>,
    i32s: Vec<i32>,
    bools: Vec<bool>,
}

impl Values {
    /// Start values of `vars` (plus `time` = 0 at value reference 0).
    pub fn from_table(vars: &[Variable]) -> Self {
        let len = vars
            .iter()
            .map(|v| v.vr as usize + 1)
            .max()
            .unwrap_or(1)
            .max(1);
        let mut values = Values {
            f64s: vec![0.0; len],
            i32s: vec![0; len],
            bools: vec![false; len],
        };
        for v in vars {
            match v.start {
                Start::None => {}
                Start::Float64(x) => values.f64s[v.vr as usize] = x,
                Start::Int32(i) => values.i32s[v.vr as usize] = i,
                Start::Boolean(b) => values.bools[v.vr as usize] = b,
            }
        }
        values
    }

    /// Current simulation time (the independent variable).
    pub fn time(&self) -> f64 {
        self.f64s[TIME_VR as usize]
    }

    /// Sets the time (the export layer does; a model's own tests step time by hand).
    pub fn set_time(&mut self, t: f64) {
        self.f64s[TIME_VR as usize] = t;
    }

    /// The value of `var` (typed: a `Var<f64>` reads as `f64` only). Handles come from the
    /// model's own declaration; one of another model's beyond this table's value references
    /// panics (a programming error; the `extern "C"` boundary turns it into an Error).
    #[inline]
    pub fn get<T: Scalar>(&self, var: Var<T>) -> T {
        T::slots(self)[var.vr() as usize]
    }

    /// Writes the value of `var` (typed like [`Values::get`]).
    #[inline]
    pub fn set<T: Scalar>(&mut self, var: Var<T>, x: T) {
        T::slots_mut(self)[var.vr() as usize] = x;
    }

    /// The bits of `v`'s value, read as the type `v` declares (cache keys over a whole table).
    pub fn bits(&self, v: &Variable) -> u64 {
        match v.ty {
            VarType::Float64 => self.f64(v.vr).to_bits(),
            VarType::Int32 => u64::from(self.i32(v.vr) as u32),
            VarType::Boolean => u64::from(self.bool(v.vr)),
        }
    }

    // By value reference, for the export layer, which has checked each value reference's
    // type against the table before it reads or writes.

    pub(crate) fn f64(&self, vr: ValueRef) -> f64 {
        self.f64s[vr as usize]
    }

    pub(crate) fn set_f64(&mut self, vr: ValueRef, x: f64) {
        self.f64s[vr as usize] = x;
    }

    pub(crate) fn i32(&self, vr: ValueRef) -> i32 {
        self.i32s[vr as usize]
    }

    pub(crate) fn set_i32(&mut self, vr: ValueRef, x: i32) {
        self.i32s[vr as usize] = x;
    }

    pub(crate) fn bool(&self, vr: ValueRef) -> bool {
        self.bools[vr as usize]
    }

    pub(crate) fn set_bool(&mut self, vr: ValueRef, x: bool) {
        self.bools[vr as usize] = x;
    }

    /// Appends every value bit-exactly (little endian) to `out`.
    pub(crate) fn write(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&(self.f64s.len() as u32).to_le_bytes());
        for x in &self.f64s {
            out.extend_from_slice(&x.to_bits().to_le_bytes());
        }
        for x in &self.i32s {
            out.extend_from_slice(&x.to_le_bytes());
        }
        out.extend(self.bools.iter().map(|&b| u8::from(b)));
    }

    /// Reads what [`Values::write`] wrote, into a store of the same shape.
    pub(crate) fn read(&mut self, r: &mut super::state::Reader<'_>) -> Result<(), StateError> {
        let len = r.u32()? as usize;
        if len != self.f64s.len() {
            return Err(StateError::ValueSlots {
                found: len,
                expected: self.f64s.len(),
            });
        }
        for x in &mut self.f64s {
            *x = r.f64()?;
        }
        for x in &mut self.i32s {
            *x = r.i32()?;
        }
        for x in &mut self.bools {
            *x = r.bool()?;
        }
        Ok(())
    }
}

impl Scalar for f64 {
    const TYPE: VarType = VarType::Float64;
    fn slots(values: &Values) -> &[f64] {
        &values.f64s
    }
    fn slots_mut(values: &mut Values) -> &mut [f64] {
        &mut values.f64s
    }
}

impl Scalar for i32 {
    const TYPE: VarType = VarType::Int32;
    fn slots(values: &Values) -> &[i32] {
        &values.i32s
    }
    fn slots_mut(values: &mut Values) -> &mut [i32] {
        &mut values.i32s
    }
}

impl Scalar for bool {
    const TYPE: VarType = VarType::Boolean;
    fn slots(values: &Values) -> &[bool] {
        &values.bools
    }
    fn slots_mut(values: &mut Values) -> &mut [bool] {
        &mut values.bools
    }
}
