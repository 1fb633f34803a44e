//! A minimal writer of NumPy `.npy` files (format version 1.0, little-endian `float64`,
//! C order), byte for byte what `numpy.save` writes: a 10-byte preamble, the ASCII header dict
//! padded with spaces and a newline to a multiple of 64 bytes, then the raw data.

use crate::error::CueingError;
use std::io::Write;

/// A `float64` array to write as `.npy`: 2-D `rows × cols` (row-major data) or 1-D.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NpyArray<'a> {
    data: &'a [f64],
    rows: usize,
    cols: Option<usize>,
}

impl<'a> NpyArray<'a> {
    /// The array of `data` in shape `rows × cols`, or `(rows,)` with `cols = None`; data that
    /// does not fill the shape exactly is [`CueingError::NpyShape`].
    pub fn new(data: &'a [f64], rows: usize, cols: Option<usize>) -> Result<Self, CueingError> {
        if rows.checked_mul(cols.unwrap_or(1)) != Some(data.len()) {
            return Err(CueingError::NpyShape {
                values: data.len(),
                rows,
                cols,
            });
        }
        Ok(Self { data, rows, cols })
    }

    /// The array's shape: `(rows, Some(cols))` or `(rows, None)`.
    pub fn shape(&self) -> (usize, Option<usize>) {
        (self.rows, self.cols)
    }

    /// The header (the dict, padded, its newline last), as `numpy.save` writes it.
    fn header(&self) -> String {
        let shape = match self.cols {
            Some(c) => format!("({}, {c})", self.rows),
            None => format!("({},)", self.rows),
        };
        let mut header = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': {shape}, }}");
        // magic (6) + version (2) + header length (2) + header + '\n' ≡ 0 (mod 64)
        let unpadded = 10 + header.len() + 1;
        let pad = (64 - unpadded % 64) % 64;
        header.extend(std::iter::repeat_n(' ', pad));
        header.push('\n');
        header
    }

    /// Write the `.npy` file to `w` (the data in one write; the only errors are `w`'s).
    pub fn write_to<W: Write>(&self, mut w: W) -> std::io::Result<()> {
        let header = self.header();
        w.write_all(b"\x93NUMPY\x01\x00")?;
        w.write_all(&(header.len() as u16).to_le_bytes())?;
        w.write_all(header.as_bytes())?;
        let mut buf = Vec::with_capacity(self.data.len() * 8);
        for v in self.data {
            buf.extend_from_slice(&v.to_le_bytes());
        }
        w.write_all(&buf)
    }
}
