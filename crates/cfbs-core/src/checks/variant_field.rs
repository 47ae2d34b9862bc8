//! The field of one of a loop's variants (its nominal form, a departure channel, a
//! departure's stated worst case) at the trace's rows: from the row the simulation
//! recorded where the variant controls as the loop does ([`Structured::shares_control`]),
//! else evaluated in full.

use crate::sim::trace::Trace;
use crate::system::Structured;

/// A variant of the loop that ran, and whether its field follows from the loop's rows.
pub(crate) struct VariantField<'a, S> {
    variant: &'a S,
    shares: bool,
}

impl<'a, S: Structured> VariantField<'a, S> {
    /// `variant` of the loop `run` (decided once: [`Structured::shares_control`]).
    pub(crate) fn new(run: &S, variant: &'a S) -> Self {
        VariantField {
            variant,
            shares: run.shares_control(variant),
        }
    }

    /// The variant's field at row `k` of `trace` (state `z`, time `t`, mode `mode`) into
    /// `out`: bit for bit [`crate::system::ClosedLoop::field`] of the variant.
    pub(crate) fn at(&self, trace: &Trace, k: usize, mode: &S::Mode, t: f64, z: &[f64], out: &mut [f64]) {
        match (self.shares, trace.field_at(k), trace.readout_at(k)) {
            (true, Some(field), Some(readout)) => self.variant.field_after_readout(mode, t, z, field, readout, out),
            _ => self.variant.field(mode, t, z, out),
        }
    }
}
