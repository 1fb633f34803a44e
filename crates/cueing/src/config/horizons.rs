//! A list of horizon pairs, `NPxNC,NPxNC,…` (`mca bench --horizons`, `mca export-qp`).

use crate::error::CueingError;
pub use crate::error::HorizonsFault;

/// The pairs of `--horizons` (`NPxNC`, comma-separated; `x` or `X`; blanks around a pair
/// ignored): each `1 ≤ Nc ≤ Np`, the first pair that is not is [`CueingError::Horizons`].
pub fn parse_horizons(s: &str) -> Result<Vec<(usize, usize)>, CueingError> {
    s.split(',').map(parse_pair).collect()
}

/// One pair of [`parse_horizons`].
fn parse_pair(h: &str) -> Result<(usize, usize), CueingError> {
    let h = h.trim();
    let fault = |fault| CueingError::Horizons {
        pair: h.to_string(),
        fault,
    };
    let (np, nc) = h
        .split_once(['x', 'X'])
        .ok_or_else(|| fault(HorizonsFault::NotAPair))?;
    let np: usize = np.parse().map_err(|_| fault(HorizonsFault::BadNp))?;
    let nc: usize = nc.parse().map_err(|_| fault(HorizonsFault::BadNc))?;
    if np == 0 || nc == 0 {
        return Err(fault(HorizonsFault::Zero));
    }
    if nc > np {
        return Err(fault(HorizonsFault::NcAboveNp { np, nc }));
    }
    Ok((np, nc))
}
