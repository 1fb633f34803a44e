//! A list of horizon pairs, `NPxNC,NPxNC,…` (`mca bench --horizons`).

use crate::error::CueingError;
pub use crate::error::HorizonsProblem;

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
