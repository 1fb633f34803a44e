//! Little-endian field access for the decoders and encoders.
//!
//! Every reader takes a slice whose length the caller has already checked against the format's
//! layout; the decoders check the datagram length before touching a field, so these never see an
//! offset past the end (the fuzz tests of `tests/live/formats.rs` hold them to it).

use crate::error::LiveError;

/// `N` bytes at `off`.
fn bytes<const N: usize>(b: &[u8], off: usize) -> [u8; N] {
    let mut a = [0u8; N];
    a.copy_from_slice(&b[off..off + N]);
    a
}

pub(crate) fn u16_at(b: &[u8], off: usize) -> u16 {
    u16::from_le_bytes(bytes(b, off))
}

pub(crate) fn i16_at(b: &[u8], off: usize) -> i16 {
    i16::from_le_bytes(bytes(b, off))
}

pub(crate) fn u32_at(b: &[u8], off: usize) -> u32 {
    u32::from_le_bytes(bytes(b, off))
}

pub(crate) fn i32_at(b: &[u8], off: usize) -> i32 {
    i32::from_le_bytes(bytes(b, off))
}

pub(crate) fn u64_at(b: &[u8], off: usize) -> u64 {
    u64::from_le_bytes(bytes(b, off))
}

pub(crate) fn f64_at(b: &[u8], off: usize) -> f64 {
    f64::from_le_bytes(bytes(b, off))
}

/// An `f32` field widened to `f64`, refused if NaN or infinite.
pub(crate) fn finite_f32_at(
    b: &[u8],
    off: usize,
    format: &'static str,
    field: &'static str,
) -> Result<f64, LiveError> {
    let value = f64::from(f32::from_le_bytes(bytes(b, off)));
    if value.is_finite() {
        Ok(value)
    } else {
        Err(LiveError::NonFinite {
            format,
            field,
            value,
        })
    }
}

/// Three consecutive finite `f32` fields (a `Vector` of x, y, z).
pub(crate) fn finite_vec3_at(
    b: &[u8],
    off: usize,
    format: &'static str,
    fields: [&'static str; 3],
) -> Result<[f64; 3], LiveError> {
    Ok([
        finite_f32_at(b, off, format, fields[0])?,
        finite_f32_at(b, off + 4, format, fields[1])?,
        finite_f32_at(b, off + 8, format, fields[2])?,
    ])
}

/// The datagram is shorter than `expected`.
pub(crate) fn truncated(format: &'static str, len: usize, expected: usize) -> LiveError {
    LiveError::Truncated {
        format,
        len,
        expected,
    }
}

/// The datagram is not of the format (allocates its message: error path only).
pub(crate) fn malformed(format: &'static str, detail: impl Into<String>) -> LiveError {
    LiveError::Malformed {
        format,
        detail: detail.into(),
    }
}

/// Appends to an encoder's buffer.
pub(crate) struct Writer<'a>(pub(crate) &'a mut Vec<u8>);

impl Writer<'_> {
    pub(crate) fn bytes(&mut self, b: &[u8]) {
        self.0.extend_from_slice(b);
    }
    pub(crate) fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    pub(crate) fn u16(&mut self, v: u16) {
        self.bytes(&v.to_le_bytes());
    }
    pub(crate) fn i16(&mut self, v: i16) {
        self.bytes(&v.to_le_bytes());
    }
    pub(crate) fn u32(&mut self, v: u32) {
        self.bytes(&v.to_le_bytes());
    }
    pub(crate) fn i32(&mut self, v: i32) {
        self.bytes(&v.to_le_bytes());
    }
    pub(crate) fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }
    /// An `f64` narrowed to the wire's `f32` (a negative zero is sent as +0).
    pub(crate) fn f32(&mut self, v: f64) {
        self.bytes(&((v as f32) + 0.0).to_le_bytes());
    }
    pub(crate) fn zeros(&mut self, n: usize) {
        self.0.resize(self.0.len() + n, 0);
    }
}
