//! A list of horizon pairs, `NPxNC,NPxNC,…` (`mca bench --horizons`).

use crate::error::CueingError;

/// What is wrong with one pair of a `--horizons` list ([`CueingError::Horizons`]).
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum HorizonsProblem {
    /// Not of the form `NPxNC`.
    NotAPair,
    /// Np is not a number.
    BadNp(String),
    /// Nc is not a number.
    BadNc(String),
    /// A horizon is 0.
    Zero,
    /// Nc exceeds Np.
    NcAboveNp {
        /// The prediction horizon.
        np: usize,
        /// The control horizon.
        nc: usize,
    },
}

impl HorizonsProblem {
    /// The message about `pair`.
    pub fn message(&self, pair: &str) -> String {
        match self {
            Self::NotAPair => format!("`{pair}` is not of the form NPxNC"),
            Self::BadNp(np) => format!("bad Np `{np}` in `{pair}`"),
            Self::BadNc(nc) => format!("bad Nc `{nc}` in `{pair}`"),
            Self::Zero => format!("`{pair}`: a horizon must be ≥ 1"),
            Self::NcAboveNp { np, nc } => format!(
                "`{pair}`: Nc = {nc} exceeds Np = {np} (the control horizon must not exceed the \
                 prediction horizon)"
            ),
        }
    }
}

/// The pairs `(Np, Nc)` of a comma-separated list `NPxNC,…` (`x` or `X`; blanks around a pair
/// ignored), each horizon ≥ 1 and Nc ≤ Np; the first bad pair is [`CueingError::Horizons`].
pub fn parse_horizons(s: &str) -> Result<Vec<(usize, usize)>, CueingError> {
    s.split(',')
        .map(|h| {
            let h = h.trim();
            let err = |problem| CueingError::Horizons {
                pair: h.to_string(),
                problem,
            };
            let (np, nc) = h
                .split_once(['x', 'X'])
                .ok_or_else(|| err(HorizonsProblem::NotAPair))?;
            let np: usize = np
                .parse()
                .map_err(|_| err(HorizonsProblem::BadNp(np.to_string())))?;
            let nc: usize = nc
                .parse()
                .map_err(|_| err(HorizonsProblem::BadNc(nc.to_string())))?;
            if np == 0 || nc == 0 {
                return Err(err(HorizonsProblem::Zero));
            }
            if nc > np {
                return Err(err(HorizonsProblem::NcAboveNp { np, nc }));
            }
            Ok((np, nc))
        })
        .collect()
}
