//! Moving connected values from outputs to inputs through a table of slots.
//!
//! Every connected output has one slot (an output feeding several inputs has one slot for all).
//! A component *publishes* its connected outputs with one `get` into their slots
//! ([`Links::publish`]) and *applies* its connected inputs from the slots with one `set`
//! ([`Links::apply`]), only if one of them changed: an unchanged input is no new information, and
//! setting it would make the FMU recompute its outputs for nothing.
//!
//! The slots are atomics (read and written `Relaxed`), so the parallel master can share them
//! between threads: its barrier orders the publications of a step before the applications that
//! read them. There are two banks of slots, one per parity of the step, so that a thread can
//! publish step `k + 1` while another still applies step `k`. Each component's slots start on a
//! cache line of their own, so threads publishing different components never write to the same
//! line (false sharing would cost a line transfer per write).

use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::Result;
use crate::instance::FmuInstance;
use crate::system::System;

/// One component's connections: the outputs it publishes and the inputs it applies.
#[derive(Default)]
pub(crate) struct Links {
    outputs: Vec<u32>,
    output_slots: Vec<usize>,
    buffer: Vec<f64>,
    inputs: Vec<u32>,
    input_slots: Vec<usize>,
    pending: Vec<f64>,
    /// The values last set on the FMU (`None` before the first application).
    applied: Option<Vec<f64>>,
    /// The components whose outputs feed this one, in system order.
    sources: Vec<usize>,
    /// Output derivatives published with the outputs: (value reference, order) pairs, each
    /// with a slot of its own after the component's output slots.
    derivative_outputs: Vec<u32>,
    derivative_output_orders: Vec<i32>,
    derivative_output_slots: Vec<usize>,
    derivative_buffer: Vec<f64>,
    /// Input derivatives set before every step (FMI 2 `fmi2SetRealInputDerivatives`), from the
    /// slots of the source's output derivatives.
    derivative_inputs: Vec<u32>,
    derivative_input_orders: Vec<i32>,
    derivative_input_slots: Vec<usize>,
    derivative_pending: Vec<f64>,
    /// Off during initialization (output derivatives are read from step mode on).
    derivatives_on: bool,
    /// `fmi2SetRealInputDerivatives` calls made.
    derivative_sets: u64,
}

/// Slots per cache-line block (128 bytes: adjacent-line prefetch pairs 64-byte lines).
const LINE: usize = 16;

/// One aligned block of slots.
#[repr(align(128))]
struct Line([AtomicU64; LINE]);

/// One bank of slots.
#[derive(Clone, Copy)]
pub(crate) struct Bank<'a> {
    lines: &'a [Line],
}

impl Bank<'_> {
    #[inline]
    fn load(&self, slot: usize) -> f64 {
        f64::from_bits(self.lines[slot / LINE].0[slot % LINE].load(Ordering::Relaxed))
    }

    #[inline]
    fn store(&self, slot: usize, value: f64) {
        self.lines[slot / LINE].0[slot % LINE].store(value.to_bits(), Ordering::Relaxed);
    }
}

impl Links {
    /// Reads the connected outputs of `instance` into their slots of `bank`.
    pub fn publish(&mut self, instance: &mut FmuInstance, bank: Bank<'_>) -> Result<()> {
        if self.outputs.is_empty() {
            return Ok(());
        }
        instance.get_real(&self.outputs, &mut self.buffer)?;
        for (&slot, value) in self.output_slots.iter().zip(&self.buffer) {
            bank.store(slot, *value);
        }
        if self.derivatives_on && !self.derivative_outputs.is_empty() {
            instance.get_output_derivatives(
                &self.derivative_outputs,
                &self.derivative_output_orders,
                &mut self.derivative_buffer,
            )?;
            for (&slot, value) in self
                .derivative_output_slots
                .iter()
                .zip(&self.derivative_buffer)
            {
                bank.store(slot, *value);
            }
        }
        Ok(())
    }

    /// Sets the connected inputs of `instance` from `bank` if any differs from what it has;
    /// returns whether it set them.
    /// With derivatives on, then sets the input derivatives every time: they hold for the next
    /// `doStep` only.
    pub fn apply(&mut self, instance: &mut FmuInstance, bank: Bank<'_>) -> Result<bool> {
        if self.inputs.is_empty() {
            return Ok(false);
        }
        for (value, &slot) in self.pending.iter_mut().zip(&self.input_slots) {
            *value = bank.load(slot);
        }
        let changed = !self
            .applied
            .as_ref()
            .is_some_and(|a| same_bits(a, &self.pending));
        if changed {
            instance.set_real(&self.inputs, &self.pending)?;
            match &mut self.applied {
                Some(applied) => applied.copy_from_slice(&self.pending),
                None => self.applied = Some(self.pending.clone()),
            }
        }
        if self.derivatives_on && !self.derivative_inputs.is_empty() {
            for (value, &slot) in self
                .derivative_pending
                .iter_mut()
                .zip(&self.derivative_input_slots)
            {
                *value = bank.load(slot);
            }
            instance.set_input_derivatives(
                &self.derivative_inputs,
                &self.derivative_input_orders,
                &self.derivative_pending,
            )?;
            self.derivative_sets += 1;
        }
        Ok(changed)
    }
}

/// The connection plan of a system, with its slots.
pub(crate) struct Exchange {
    links: Vec<Links>,
    lines: Box<[Line]>,
    lines_per_bank: usize,
}

impl Exchange {
    /// The plan for a validated system; `reference(component, variable)` resolves value
    /// references, `derivatives(connection)` says up to which order a connection passes
    /// output derivatives on as input derivatives (0: none).
    pub fn new(
        system: &System,
        reference: impl Fn(usize, &str) -> Result<u32>,
        derivatives: impl Fn(&crate::system::Connection) -> u32,
    ) -> Result<Self> {
        let mut links: Vec<Links> = (0..system.components.len())
            .map(|_| Links::default())
            .collect();
        let mut slot_count = 0;
        for connection in &system.connections {
            let index = |name: &str| {
                system
                    .component_index(name)
                    .expect("the system was validated")
            };
            let (from, to) = (
                index(&connection.from.component),
                index(&connection.to.component),
            );
            let source_vr = reference(from, &connection.from.variable)?;
            let target_vr = reference(to, &connection.to.variable)?;
            let source = &mut links[from];
            let slot = match source.outputs.iter().position(|&vr| vr == source_vr) {
                Some(i) => source.output_slots[i],
                None => {
                    source.outputs.push(source_vr);
                    source.output_slots.push(slot_count);
                    source.buffer.push(0.0);
                    slot_count += 1;
                    slot_count - 1
                }
            };
            let mut derivative_slots = Vec::new();
            for order in 1..=derivatives(connection) as i32 {
                let known = source
                    .derivative_outputs
                    .iter()
                    .zip(&source.derivative_output_orders)
                    .position(|(&vr, &k)| vr == source_vr && k == order);
                let slot = match known {
                    Some(i) => source.derivative_output_slots[i],
                    None => {
                        source.derivative_outputs.push(source_vr);
                        source.derivative_output_orders.push(order);
                        source.derivative_output_slots.push(slot_count);
                        source.derivative_buffer.push(0.0);
                        slot_count += 1;
                        slot_count - 1
                    }
                };
                derivative_slots.push((order, slot));
            }
            let target = &mut links[to];
            target.inputs.push(target_vr);
            target.input_slots.push(slot);
            target.pending.push(0.0);
            for (order, slot) in derivative_slots {
                target.derivative_inputs.push(target_vr);
                target.derivative_input_orders.push(order);
                target.derivative_input_slots.push(slot);
                target.derivative_pending.push(0.0);
            }
            if !target.sources.contains(&from) {
                target.sources.push(from);
                target.sources.sort_unstable();
            }
        }
        // Renumber the slots so that each component's start on a line of their own.
        let mut first = Vec::with_capacity(links.len());
        let mut lines_per_bank = 0;
        for l in &links {
            first.push(lines_per_bank * LINE);
            lines_per_bank += (l.outputs.len() + l.derivative_outputs.len()).div_ceil(LINE);
        }
        let mut renumbered = vec![0; slot_count];
        for (c, l) in links.iter_mut().enumerate() {
            let slots = l
                .output_slots
                .iter_mut()
                .chain(l.derivative_output_slots.iter_mut());
            for (k, slot) in slots.enumerate() {
                renumbered[*slot] = first[c] + k;
                *slot = first[c] + k;
            }
        }
        for l in &mut links {
            for slot in l
                .input_slots
                .iter_mut()
                .chain(l.derivative_input_slots.iter_mut())
            {
                *slot = renumbered[*slot];
            }
        }
        let lines = (0..2 * lines_per_bank)
            .map(|_| Line(std::array::from_fn(|_| AtomicU64::new(0))))
            .collect();
        Ok(Self {
            links,
            lines,
            lines_per_bank,
        })
    }

    /// Starts (or stops) passing derivatives on: the master turns them on once every component
    /// left initialization mode.
    pub fn set_derivatives(&mut self, on: bool) {
        for l in &mut self.links {
            l.derivatives_on = on;
        }
    }

    /// The `fmi2SetRealInputDerivatives` calls made so far, over all components.
    pub fn derivative_sets(&self) -> u64 {
        self.links.iter().map(|l| l.derivative_sets).sum()
    }

    /// The connections that pass derivatives on, as (component, input value reference, order).
    pub fn derivative_inputs(&self) -> Vec<(usize, u32, i32)> {
        self.links
            .iter()
            .enumerate()
            .flat_map(|(c, l)| {
                l.derivative_inputs
                    .iter()
                    .zip(&l.derivative_input_orders)
                    .map(move |(&vr, &k)| (c, vr, k))
            })
            .collect()
    }

    /// Every component's links and the slots, for the parallel master.
    pub fn parts(&mut self) -> (&mut [Links], Banks<'_>) {
        let banks = Banks {
            lines: &self.lines,
            lines_per_bank: self.lines_per_bank,
        };
        (&mut self.links, banks)
    }

    /// Publishes component `c`'s outputs into the bank of `parity`.
    pub fn publish(&mut self, c: usize, instances: &mut [FmuInstance], parity: u64) -> Result<()> {
        let (links, banks) = self.parts();
        links[c].publish(&mut instances[c], banks.of(parity))
    }

    /// Applies component `c`'s inputs from the bank of `parity`.
    pub fn apply(&mut self, c: usize, instances: &mut [FmuInstance], parity: u64) -> Result<bool> {
        let (links, banks) = self.parts();
        links[c].apply(&mut instances[c], banks.of(parity))
    }

    /// Refreshes component `c`'s inputs from the current outputs of its sources (Gauss–Seidel).
    pub fn transfer_into(&mut self, c: usize, instances: &mut [FmuInstance]) -> Result<bool> {
        for k in 0..self.links[c].sources.len() {
            let source = self.links[c].sources[k];
            self.publish(source, instances, 0)?;
        }
        self.apply(c, instances, 0)
    }

    /// Transfers every connection at once: all outputs are read before any input is set, so no
    /// value read depends on another set in the same transfer. Returns whether any input changed.
    pub fn transfer_all(&mut self, instances: &mut [FmuInstance]) -> Result<bool> {
        for c in 0..self.links.len() {
            self.publish(c, instances, 0)?;
        }
        let mut changed = false;
        for c in 0..self.links.len() {
            changed |= self.apply(c, instances, 0)?;
        }
        Ok(changed)
    }
}

/// Both banks of slots, shared by the threads of the parallel master.
#[derive(Clone, Copy)]
pub(crate) struct Banks<'a> {
    lines: &'a [Line],
    lines_per_bank: usize,
}

impl Banks<'static> {
    /// No slots: for steppers that exchange nothing (tests of the parallel master).
    #[cfg(test)]
    pub fn none() -> Self {
        Banks {
            lines: &[],
            lines_per_bank: 0,
        }
    }
}

impl<'a> Banks<'a> {
    /// The bank of step parity `parity` (its lowest bit).
    pub fn of(&self, parity: u64) -> Bank<'a> {
        let start = (parity % 2) as usize * self.lines_per_bank;
        Bank {
            lines: &self.lines[start..start + self.lines_per_bank],
        }
    }
}

/// Equal as bits: a NaN that stays NaN is no change, and −0.0 vs 0.0 is one.
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}
