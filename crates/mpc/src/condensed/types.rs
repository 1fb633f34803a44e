//! The data of a condensed problem: weights, bounds, references, the row layout.

use crate::error::MpcError;
use crate::plant::check_len;

/// Diagonal weights of the cost (paper eq. 10): `Q` on the outputs, `S` on the inputs and `R` on
/// the input increments, one entry per channel, repeated over the horizon.
#[derive(Clone, Debug, PartialEq)]
pub struct Weights {
    /// Output weights, length `ny` (block-diagonal `Q` of eq. 10 repeats it `Np` times).
    pub q: Vec<f64>,
    /// Input weights, length `nu` (`S`, repeated over the `Nc` moves).
    pub s: Vec<f64>,
    /// Input-increment weights, length `nu` (`R`, repeated over the `Nc` moves).
    pub r: Vec<f64>,
}

/// Box bounds of eq. 14, per channel; `±∞` switches a side off; and bounds on the increment of
/// sums of inputs ([`RateSum`]).
///
/// Input-increment and input bounds apply to the `Nc` moves (the input is held afterwards, so the
/// held value is the last move's); output bounds apply at each of the `Np` predicted steps.
#[derive(Clone, Debug, PartialEq)]
pub struct Bounds {
    /// Lower bound on `Δu` (length `nu`).
    pub du_min: Vec<f64>,
    /// Upper bound on `Δu` (length `nu`).
    pub du_max: Vec<f64>,
    /// Lower bound on `u` (length `nu`).
    pub u_min: Vec<f64>,
    /// Upper bound on `u` (length `nu`).
    pub u_max: Vec<f64>,
    /// Lower bound on `y` (length `ny`).
    pub y_min: Vec<f64>,
    /// Upper bound on `y` (length `ny`).
    pub y_max: Vec<f64>,
    /// Bounds on the increment of sums of inputs, `min ≤ Σ_{i ∈ inputs} Δu_i ≤ max` at every move
    /// (empty: none).
    pub du_sums: Vec<RateSum>,
}

/// A bound on the increment of a sum of inputs at every move, `min ≤ Σ_{i ∈ inputs} Δu_{j,i} ≤
/// max` for `j = 0..Nc−1`: one row per move of `A` ([`RowLayout::du_sums`]). For inputs that add
/// up to one physical quantity (e.g. two rotation rates of one axis, whose sum's rate of change
/// is the axis's angular acceleration), where a box on each increment would split the
/// quantity's limit between them.
#[derive(Clone, Debug, PartialEq)]
pub struct RateSum {
    /// The inputs summed (indices `< nu`, distinct, at least one).
    pub inputs: Vec<usize>,
    /// Lower bound on the sum's increment (may be `−∞`).
    pub min: f64,
    /// Upper bound on the sum's increment (may be `+∞`).
    pub max: f64,
}

impl Bounds {
    /// No bounds at all (every side infinite) for `nu` inputs and `ny` outputs.
    pub fn unbounded(nu: usize, ny: usize) -> Self {
        Self {
            du_min: vec![f64::NEG_INFINITY; nu],
            du_max: vec![f64::INFINITY; nu],
            u_min: vec![f64::NEG_INFINITY; nu],
            u_max: vec![f64::INFINITY; nu],
            y_min: vec![f64::NEG_INFINITY; ny],
            y_max: vec![f64::INFINITY; ny],
            du_sums: Vec::new(),
        }
    }
}

/// The reference `R_ref` of eq. 10 over the prediction horizon.
#[derive(Clone, Copy, Debug)]
pub enum Reference<'a> {
    /// One output vector (length `ny`) held over all `Np` steps (causal use).
    Constant(&'a [f64]),
    /// A trajectory of `Np` rows, row-major (`Np·ny` values): row `i-1` is the reference for
    /// `y(k+i)`, `i = 1..Np` (preview use). Costs `O(Np·Nc·nu·ny)` per step instead of
    /// `O(Nc·nu·ny)`.
    Trajectory(&'a [f64]),
}

/// How the constraint rows of `A` are laid out (all row ranges are contiguous, in this order).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RowLayout {
    /// Input channels with a finite `Δu` bound; one row per move and channel, move-major.
    pub du_channels: Vec<usize>,
    /// Number of [`RateSum`] rows per move (after the `Δu` rows, move-major).
    pub du_sums: usize,
    /// Input channels with a finite `u` bound; one row per move and channel, move-major.
    pub u_channels: Vec<usize>,
    /// Output channels with a finite bound; one row per prediction step `i = 1..Np` and channel,
    /// step-major.
    pub y_channels: Vec<usize>,
}

impl RowLayout {
    /// The rows [`Condensed::new`](super::Condensed::new) builds for `bounds`: one per channel with a finite bound on
    /// either side (`Δu`, `u`, output), per move or prediction step.
    pub fn of(bounds: &Bounds) -> Self {
        RowLayout {
            du_channels: finite_channels(&bounds.du_min, &bounds.du_max),
            du_sums: bounds.du_sums.len(),
            u_channels: finite_channels(&bounds.u_min, &bounds.u_max),
            y_channels: finite_channels(&bounds.y_min, &bounds.y_max),
        }
    }
    /// Rows of `A` at horizons `(Np, Nc)`: `Nc·(Δu channels + rate sums + u channels) +
    /// Np·(output channels)` ([`Condensed::num_constraints`](super::Condensed::num_constraints)
    /// of the problem built with this layout).
    pub fn rows(&self, np: usize, nc: usize) -> usize {
        self.y_start(nc) + np * self.y_channels.len()
    }
    /// Index of the first rate-sum row ([`RateSum`]).
    pub fn sum_start(&self, nc: usize) -> usize {
        nc * self.du_channels.len()
    }
    /// Index of the first input-bound row.
    pub fn u_start(&self, nc: usize) -> usize {
        nc * (self.du_channels.len() + self.du_sums)
    }
    /// Index of the first output-bound row.
    pub fn y_start(&self, nc: usize) -> usize {
        nc * (self.du_channels.len() + self.du_sums + self.u_channels.len())
    }
}

pub(super) fn check_weights(what: &str, w: &[f64], len: usize) -> Result<(), MpcError> {
    check_len(what, w.len(), len)?;
    if let Some((index, &value)) = w
        .iter()
        .enumerate()
        .find(|(_, v)| !v.is_finite() || **v < 0.0)
    {
        return Err(MpcError::InvalidWeight {
            what: what.to_string(),
            index,
            value,
        });
    }
    Ok(())
}

pub(super) fn check_bound_pair(
    what: &str,
    lo: &[f64],
    hi: &[f64],
    len: usize,
) -> Result<(), MpcError> {
    check_len(&format!("{what} lower bound"), lo.len(), len)?;
    check_len(&format!("{what} upper bound"), hi.len(), len)?;
    for (i, (&l, &h)) in lo.iter().zip(hi).enumerate() {
        for (v, side) in [(l, "lower"), (h, "upper")] {
            if v.is_nan() {
                return Err(MpcError::NonFinite {
                    what: format!("{what} {side} bound"),
                    index: i,
                    value: v,
                });
            }
        }
        if l == f64::INFINITY || h == f64::NEG_INFINITY || l > h {
            return Err(MpcError::InvertedBounds {
                what: what.to_string(),
                row: i,
                lo: l,
                hi: h,
            });
        }
    }
    Ok(())
}

fn finite_channels(lo: &[f64], hi: &[f64]) -> Vec<usize> {
    // Zipped: bounds of unequal lengths (refused by `Condensed::new`) cannot index out of range.
    lo.iter()
        .zip(hi)
        .enumerate()
        .filter(|(_, (l, h))| l.is_finite() || h.is_finite())
        .map(|(i, _)| i)
        .collect()
}
