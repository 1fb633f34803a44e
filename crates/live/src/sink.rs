//! Commands out: the [`Sink`] trait, the platform output of a step ([`PlatformOutput`]), its
//! binary form (pose or leg lengths), its text form (an axis template such as
//! `A{l1}B{l2}…`, each value mapped linearly onto an integer range, as FlyPT Mover and SimTools
//! read) and knaufinator's COBS frame ([`CobsPose`]) — the encoder layer [`OutputFormat`] — and
//! the UDP sink; the serial sink, on the same encoder layer, is [`crate::serial`].
//!
//! # The binary output packet (`--output pose` / `--output legs`)
//!
//! One UDP datagram per controller step, little-endian, 72 bytes:
//!
//! | offset | size | type     | field    | meaning                                                     |
//! |-------:|-----:|----------|----------|-------------------------------------------------------------|
//! | 0      | 4    | `u8[4]`  | magic    | `"MCAO"` = `4D 43 41 4F`                                    |
//! | 4      | 2    | `u16`    | version  | 1                                                           |
//! | 6      | 2    | `u16`    | kind     | 1 = pose, 2 = leg lengths                                   |
//! | 8      | 4    | `u32`    | seq      | controller step (wraps)                                     |
//! | 12     | 1    | `u8`     | mode     | 0 idle, 1 ramp, 2 active, 3 returning, 4 stopping ([`Mode`]) |
//! | 13     | 3    | `u8[3]`  | reserved | 0                                                           |
//! | 16     | 8    | `f64`    | t        | loop time of the step (s since the start)                   |
//! | 24     | 48   | `f64[6]` | values   | pose `x, y, z` (m), `φ, θ, ψ` (rad); or legs `l1…l6` (m)   |
//!
//! The pose is the platform's position **at the end of the step** (`t + dt`), the set-point the
//! platform should reach by the next packet, in the axes of docs/model.md §8 (x forward,
//! y right, z down; roll right side down, pitch nose up, yaw nose right), relative to the
//! neutral pose. Today only x and θ move (the longitudinal channel). The leg lengths are those
//! of the hexapod geometry at that pose (absolute, m; the `midsize` geometry of `mca-hexapod`
//! unless configured).
//!
//! # The text form (`--output text`)
//!
//! A template of literal text and placeholders, rendered once per step and sent as one
//! datagram: `{x} {y} {z} {roll} {pitch} {yaw}` (aliases `surge`, `sway`, `heave`) and
//! `{l1}` … `{l6}`. Each value is mapped linearly from its physical range onto the integer range
//! of the placeholder — `{l1:0:1023}` — or of the whole template (`--range`, default
//! `0:65535`), rounded and clamped: the pose axes from `−max` to `+max` of the platform's
//! limits (x, y, z: `±translation_max`; roll, pitch, yaw: `±rotation_max`), the legs from the actuators'
//! shortest to longest length. Escapes `\n`, `\r`, `\t`, `\\`; literal braces `{{` and `}}`.
//!
//! SimTools- and X-Sim-style output strings are accepted as well: SimTools' `<Axis1a>` …
//! `<Axis6a>` and X-Sim's `~a01~` … `~a06~` stand for the legs `{l1}` … `{l6}` (with the
//! template's range, SimTools' "Output – Bit Range": `0:255` for 8 bits, `0:1023` for 10), and
//! X-Sim's `~NNN~` (0–255) is one literal byte, e.g. `~13~` a carriage return. Every value is
//! written as decimal text (SimTools' output type "Decimal"); the binary output types, one or
//! two raw bytes per axis, are not produced. A `<` or `~` that starts no such placeholder is a
//! literal character; `<Axis…>` or `~a…~` naming no leg 1–6 is refused.
//! Parsing is strict ([`TemplateError`]): an unknown placeholder, an unclosed `{`, a stray
//! `}`, a bad range, an unknown escape or a template without any placeholder is refused.
//!
//! ```
//! use mca_live::sink::{Template, TextScale};
//! let t = Template::parse("A{l1}B{l2:0:1023}\\n", (0, 4095))?;
//! let scale = TextScale::default();
//! let mut buf = Vec::new();
//! let legs = [1.05; 6]; // mid-stroke of the midsize hexapod (0.85–1.25 m)
//! t.render(&[0.0; 6], &legs, &scale, &mut buf);
//! assert_eq!(buf, b"A2048B512\n");
//! # Ok::<(), mca_live::sink::TemplateError>(())
//! ```

use crate::error::LiveError;
use crate::formats::wire::{f64_at, u16_at, u32_at};
use crate::safety::Mode;
use mca_cueing::{Limits, MotionCommand};
use mca_hexapod::Geometry;
use std::io::Write;
use std::net::{SocketAddr, UdpSocket};
use thiserror::Error;

/// What the loop sends to the platform for one controller step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlatformOutput {
    /// Controller step since the start.
    pub step: u64,
    /// Loop time of the step (s since the start).
    pub t: f64,
    /// What the loop was doing.
    pub mode: Mode,
    /// The command held over the step (body frame, after the channels' safety envelopes):
    /// accelerations `[a_x, a_y, a_z]` and rates `[ω_φ, ω_θ, ω_ψ]`.
    pub command: MotionCommand,
    /// The pose at the end of the step, `[x, y, z, φ, θ, ψ]` (m, rad; the body axes of docs/model.md §8).
    pub pose: [f64; 6],
    /// The six leg lengths at that pose (m).
    pub legs: [f64; 6],
}

/// Magic number of the binary output packet.
pub const OUTPUT_MAGIC: [u8; 4] = *b"MCAO";
/// Version of the binary output packet.
pub const OUTPUT_VERSION: u16 = 1;
/// Length of the binary output packet.
pub const OUTPUT_LEN: usize = 72;
/// `kind` of a pose packet.
pub const KIND_POSE: u16 = 1;
/// `kind` of a leg-lengths packet.
pub const KIND_LEGS: u16 = 2;

/// A decoded binary output packet (for listeners and tests).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutputPacket {
    /// [`KIND_POSE`] or [`KIND_LEGS`].
    pub kind: u16,
    /// Controller step (wrapped to 32 bits).
    pub seq: u32,
    /// Mode byte ([`Mode`] as `u8`).
    pub mode: u8,
    /// Loop time (s).
    pub t: f64,
    /// Pose or leg lengths.
    pub values: [f64; 6],
}

/// Decode a binary output packet.
pub fn decode_output(p: &[u8]) -> Result<OutputPacket, LiveError> {
    const F: &str = "output";
    if p.len() != OUTPUT_LEN {
        return Err(LiveError::Truncated {
            format: F,
            len: p.len(),
            expected: OUTPUT_LEN,
        });
    }
    if p[..4] != OUTPUT_MAGIC {
        return Err(LiveError::Malformed {
            format: F,
            detail: "magic is not \"MCAO\"".into(),
        });
    }
    let version = u16_at(p, 4);
    if version != OUTPUT_VERSION {
        return Err(LiveError::UnsupportedVersion {
            format: F,
            version: version.into(),
            supported: "1",
        });
    }
    let mut values = [0.0; 6];
    for (i, v) in values.iter_mut().enumerate() {
        *v = f64_at(p, 24 + 8 * i);
    }
    Ok(OutputPacket {
        kind: u16_at(p, 6),
        seq: u32_at(p, 8),
        mode: p[12],
        t: f64_at(p, 16),
        values,
    })
}

/// Typed errors of a text template ([`Template::parse`]). Offsets are in bytes from the
/// template's start.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
#[non_exhaustive]
pub enum TemplateError {
    /// The template is empty.
    #[error("the text template is empty")]
    Empty,
    /// No placeholder at all: the platform would receive the same text every step.
    #[error(
        "the text template has no placeholder ({{l1}}…{{l6}}, {{x}}, {{pitch}}, …, SimTools' \
         <Axis1a>…<Axis6a>, X-Sim's ~a01~…~a06~)"
    )]
    NoPlaceholder,
    /// A SimTools `<Axis…>` or X-Sim `~a…~` placeholder that names no leg 1–6.
    #[error(
        "unknown placeholder `{text}` at offset {at} (SimTools' <Axis1a>…<Axis6a> and X-Sim's \
         ~a01~…~a06~ stand for the legs 1–6)"
    )]
    UnknownAxis {
        /// The placeholder as written.
        text: String,
        /// Offset of its first character.
        at: usize,
    },
    /// An X-Sim literal byte `~NNN~` above 255.
    #[error("literal byte `{text}` at offset {at} is above 255")]
    BadByte {
        /// The byte as written.
        text: String,
        /// Offset of its `~`.
        at: usize,
    },
    /// A `{` without its `}`.
    #[error("unclosed `{{` at offset {at} of the text template")]
    Unclosed {
        /// Offset of the `{`.
        at: usize,
    },
    /// A `}` that closes nothing (write `}}` for a literal brace).
    #[error("stray `}}` at offset {at} of the text template (write `}}}}` for a literal brace)")]
    StrayClose {
        /// Offset of the `}`.
        at: usize,
    },
    /// A placeholder that is not a pose axis or a leg.
    #[error(
        "unknown placeholder `{{{name}}}` at offset {at} (known: x, y, z, roll, pitch, yaw, surge, sway, heave, l1 … l6)"
    )]
    UnknownPlaceholder {
        /// The name inside the braces.
        name: String,
        /// Offset of the `{`.
        at: usize,
    },
    /// An integer range that does not parse or is empty (`lo` must be below `hi`).
    #[error("bad integer range `{text}`{}: {reason}", placeholder.as_ref().map(|p| format!(" of `{{{p}}}`")).unwrap_or_default())]
    BadRange {
        /// The placeholder it belongs to (`None`: the template's default range).
        placeholder: Option<String>,
        /// The range as written.
        text: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A backslash escape other than `\n`, `\r`, `\t`, `\\`.
    #[error(
        "unknown escape `\\{escape}` at offset {at} of the text template (known: \\n, \\r, \\t, \\\\)"
    )]
    BadEscape {
        /// The character after the backslash (`' '` at the end of the template).
        escape: char,
        /// Offset of the backslash.
        at: usize,
    },
}

/// A value a placeholder stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    /// Pose axis 0–5 (`x y z roll pitch yaw`).
    Pose(usize),
    /// Leg 0–5 (`l1` … `l6`).
    Leg(usize),
}

impl Field {
    fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "x" | "surge" => Field::Pose(0),
            "y" | "sway" => Field::Pose(1),
            "z" | "heave" => Field::Pose(2),
            "roll" => Field::Pose(3),
            "pitch" => Field::Pose(4),
            "yaw" => Field::Pose(5),
            "l1" => Field::Leg(0),
            "l2" => Field::Leg(1),
            "l3" => Field::Leg(2),
            "l4" => Field::Leg(3),
            "l5" => Field::Leg(4),
            "l6" => Field::Leg(5),
            _ => return None,
        })
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Part {
    /// Bytes `lit[start..end]`.
    Lit(usize, usize),
    Value {
        field: Field,
        lo: i64,
        hi: i64,
    },
}

/// A parsed, validated text template (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Template {
    lit: Vec<u8>,
    parts: Vec<Part>,
}

/// Parse `LO:HI` (integers, `LO < HI`).
pub fn parse_range(text: &str, placeholder: Option<&str>) -> Result<(i64, i64), TemplateError> {
    let bad = |reason: &str| TemplateError::BadRange {
        placeholder: placeholder.map(str::to_string),
        text: text.to_string(),
        reason: reason.to_string(),
    };
    let (lo, hi) = text
        .split_once(':')
        .ok_or_else(|| bad("expected LO:HI, e.g. 0:4095"))?;
    let lo: i64 = lo.trim().parse().map_err(|_| bad("LO is not an integer"))?;
    let hi: i64 = hi.trim().parse().map_err(|_| bad("HI is not an integer"))?;
    if lo >= hi {
        return Err(bad("LO must be below HI"));
    }
    // Keep `hi − lo` and the rounding exact in f64.
    if lo.unsigned_abs() > 1 << 52 || hi.unsigned_abs() > 1 << 52 {
        return Err(bad("the ends must be within ±2^52"));
    }
    Ok((lo, hi))
}

/// The placeholder `{name}` or `{name:LO:HI}` opening at byte `at` of `text`: its field, its
/// integer range (`range` unless it gives its own) and the byte index of its `}`.
fn placeholder(
    text: &str,
    at: usize,
    range: (i64, i64),
) -> Result<(Field, i64, i64, usize), TemplateError> {
    let b = text.as_bytes();
    let close = text[at + 1..]
        .find(['}', '{'])
        .map(|j| at + 1 + j)
        .filter(|&j| b[j] == b'}')
        .ok_or(TemplateError::Unclosed { at })?;
    let inner = &text[at + 1..close];
    let (name, rng) = match inner.split_once(':') {
        Some((n, r)) => (n.trim(), Some(r)),
        None => (inner.trim(), None),
    };
    let field = Field::parse(name).ok_or_else(|| TemplateError::UnknownPlaceholder {
        name: name.to_string(),
        at,
    })?;
    let (lo, hi) = match rng {
        Some(r) => parse_range(r, Some(name))?,
        None => range,
    };
    Ok((field, lo, hi, close))
}

impl Template {
    /// Parse and validate `text` with the default integer range `range` (`lo < hi`).
    pub fn parse(text: &str, range: (i64, i64)) -> Result<Self, TemplateError> {
        if range.0 >= range.1 {
            return Err(TemplateError::BadRange {
                placeholder: None,
                text: format!("{}:{}", range.0, range.1),
                reason: "LO must be below HI".into(),
            });
        }
        if text.is_empty() {
            return Err(TemplateError::Empty);
        }
        let mut lit = Vec::new();
        let mut parts = Vec::new();
        let mut start = 0;
        let b = text.as_bytes();
        let mut i = 0;
        let flush = |lit: &Vec<u8>, parts: &mut Vec<Part>, start: &mut usize| {
            if lit.len() > *start {
                parts.push(Part::Lit(*start, lit.len()));
            }
            *start = lit.len();
        };
        while i < b.len() {
            match compat(text, i)? {
                Some((Compat::Leg(n), len)) => {
                    flush(&lit, &mut parts, &mut start);
                    parts.push(Part::Value {
                        field: Field::Leg(n),
                        lo: range.0,
                        hi: range.1,
                    });
                    i += len;
                    continue;
                }
                Some((Compat::Byte(v), len)) => {
                    lit.push(v);
                    i += len;
                    continue;
                }
                None => {}
            }
            match b[i] {
                b'{' if b.get(i + 1) == Some(&b'{') => {
                    lit.push(b'{');
                    i += 2;
                }
                b'}' if b.get(i + 1) == Some(&b'}') => {
                    lit.push(b'}');
                    i += 2;
                }
                b'}' => return Err(TemplateError::StrayClose { at: i }),
                b'{' => {
                    let (field, lo, hi, close) = placeholder(text, i, range)?;
                    flush(&lit, &mut parts, &mut start);
                    parts.push(Part::Value { field, lo, hi });
                    i = close + 1;
                }
                b'\\' => {
                    let c = match b.get(i + 1) {
                        Some(b'n') => b'\n',
                        Some(b'r') => b'\r',
                        Some(b't') => b'\t',
                        Some(b'\\') => b'\\',
                        other => {
                            let escape = match other {
                                None => ' ',
                                Some(_) => text[i + 1..].chars().next().unwrap_or(' '),
                            };
                            return Err(TemplateError::BadEscape { escape, at: i });
                        }
                    };
                    lit.push(c);
                    i += 2;
                }
                c => {
                    lit.push(c);
                    i += 1;
                }
            }
        }
        flush(&lit, &mut parts, &mut start);
        if !parts.iter().any(|p| matches!(p, Part::Value { .. })) {
            return Err(TemplateError::NoPlaceholder);
        }
        Ok(Self { lit, parts })
    }

    /// The longest rendering in bytes: the literals and, for each placeholder, the longer of its
    /// range's ends written in decimal (with the sign). Bounds what a serial link must carry.
    pub fn max_len(&self) -> usize {
        let digits = |n: i64| {
            let mut d = usize::from(n < 0) + 1;
            let mut m = n.unsigned_abs();
            while m >= 10 {
                m /= 10;
                d += 1;
            }
            d
        };
        self.parts
            .iter()
            .map(|p| match *p {
                Part::Lit(a, b) => b - a,
                Part::Value { lo, hi, .. } => digits(lo).max(digits(hi)),
            })
            .sum()
    }

    /// Render the pose and leg lengths into `buf` (cleared first; no allocation once `buf` has
    /// grown to the longest rendering).
    pub fn render(&self, pose: &[f64; 6], legs: &[f64; 6], scale: &TextScale, buf: &mut Vec<u8>) {
        buf.clear();
        for p in &self.parts {
            match *p {
                Part::Lit(a, b) => buf.extend_from_slice(&self.lit[a..b]),
                Part::Value { field, lo, hi } => {
                    let (v, (pmin, pmax)) = match field {
                        Field::Pose(i) => (pose[i], scale.pose[i]),
                        Field::Leg(i) => (legs[i], scale.legs),
                    };
                    let n = map_to_int(v, pmin, pmax, lo, hi);
                    // Writing an integer into a Vec cannot fail.
                    let _ = write!(buf, "{n}");
                }
            }
        }
    }
}

/// A SimTools / X-Sim token of a template.
enum Compat {
    /// Leg index 0–5.
    Leg(usize),
    /// A literal byte.
    Byte(u8),
}

/// The SimTools (`<AxisNa>`) or X-Sim (`~aNN~`, `~NNN~`) token at byte `i` of `text`, with its
/// length; `None` where there is none (the character is literal).
fn compat(text: &str, i: usize) -> Result<Option<(Compat, usize)>, TemplateError> {
    let rest = &text.as_bytes()[i..];
    let leg = |digits: &[u8], whole: &[u8]| -> Result<Compat, TemplateError> {
        let n = std::str::from_utf8(digits)
            .ok()
            .and_then(|d| d.parse::<usize>().ok())
            .filter(|n| (1..=6).contains(n));
        n.map(|n| Compat::Leg(n - 1))
            .ok_or_else(|| TemplateError::UnknownAxis {
                text: String::from_utf8_lossy(whole).into_owned(),
                at: i,
            })
    };
    if rest.starts_with(b"<Axis") {
        let Some(close) = rest.iter().position(|&c| c == b'>') else {
            return Ok(None);
        };
        let whole = &rest[..=close];
        let inner = &rest[5..close];
        return match inner.split_last() {
            Some((b'a', digits)) if !digits.is_empty() => {
                Ok(Some((leg(digits, whole)?, close + 1)))
            }
            _ => Err(TemplateError::UnknownAxis {
                text: String::from_utf8_lossy(whole).into_owned(),
                at: i,
            }),
        };
    }
    if rest.first() == Some(&b'~') {
        let Some(close) = rest[1..].iter().position(|&c| c == b'~').map(|j| j + 1) else {
            return Ok(None);
        };
        let inner = &rest[1..close];
        let whole = &rest[..=close];
        if let Some((&first, digits)) = inner.split_first() {
            if matches!(first, b'a' | b'A')
                && !digits.is_empty()
                && digits.len() <= 2
                && digits.iter().all(u8::is_ascii_digit)
            {
                return Ok(Some((leg(digits, whole)?, close + 1)));
            }
        }
        if !inner.is_empty() && inner.len() <= 3 && inner.iter().all(u8::is_ascii_digit) {
            let v: u16 = std::str::from_utf8(inner)
                .ok()
                .and_then(|d| d.parse().ok())
                .unwrap_or(u16::MAX);
            return u8::try_from(v)
                .map(|v| Some((Compat::Byte(v), close + 1)))
                .map_err(|_| TemplateError::BadByte {
                    text: String::from_utf8_lossy(whole).into_owned(),
                    at: i,
                });
        }
    }
    Ok(None)
}

/// `v` mapped linearly from `[pmin, pmax]` onto `[lo, hi]`, rounded, clamped (NaN → the middle).
pub fn map_to_int(v: f64, pmin: f64, pmax: f64, lo: i64, hi: i64) -> i64 {
    let frac = (v - pmin) / (pmax - pmin);
    let frac = if frac.is_nan() {
        0.5
    } else {
        frac.clamp(0.0, 1.0)
    };
    let n = (lo as f64 + frac * (hi - lo) as f64).round() as i64;
    n.clamp(lo, hi)
}

/// The physical ranges the text form maps from (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextScale {
    /// `(min, max)` of each pose axis.
    pub pose: [(f64, f64); 6],
    /// `(shortest, longest)` leg length (m).
    pub legs: (f64, f64),
}

impl TextScale {
    /// The ranges of a longitudinal platform's limits (x, y, z: `±translation_max`; roll, pitch, yaw:
    /// `±rotation_max`) and the geometry's actuators.
    pub fn new(limits: &Limits, geometry: &Geometry) -> Self {
        let (x, th) = (limits.translation_max, limits.rotation_max);
        Self::of_box(&[x, x, x, th, th, th], geometry)
    }

    /// The ranges `±half_widths[i]` of each pose axis (order `x, y, z, roll, pitch, yaw`: the
    /// 6-DoF position box, [`mca_cueing::sixdof::ValidatedSixDof::half_widths`]) and the
    /// geometry's actuators.
    pub fn of_box(half_widths: &[f64; 6], geometry: &Geometry) -> Self {
        let a = geometry.actuators();
        Self {
            pose: half_widths.map(|h| (-h, h)),
            legs: (a.min_length, a.max_length),
        }
    }
}

impl Default for TextScale {
    fn default() -> Self {
        Self::new(&Limits::paper(), &Geometry::midsize())
    }
}

/// Channel byte of a COBS pose frame (knaufinator's `COBS_CH_DATA`).
pub const COBS_CHANNEL_POSE: u8 = 0x01;
/// Bytes of a COBS pose frame's payload before encoding: the channel byte and six `u16`.
pub const COBS_PAYLOAD_LEN: usize = 13;
/// Bytes of a COBS pose frame on the wire: the encoded payload (at most one byte more) and the
/// `0x00` delimiter.
pub const COBS_FRAME_MAX: usize = COBS_PAYLOAD_LEN + 2;

/// The binary COBS frame of knaufinator's ESP32 Stewart-platform firmware (its `cobs.h`,
/// channel `COBS_CH_DATA`): the payload `[0x01, v1 … v6]`, each `v` a little-endian `u16` —
/// the pose axes `x, y, z, roll, pitch, yaw` mapped linearly from `±` their half-width
/// ([`TextScale::pose`]) onto `range` (knaufinator's firmware reads `0:4094`), rounded and
/// clamped as the text form's values — COBS-encoded and closed by one `0x00` byte.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CobsPose {
    range: (i64, i64),
    scale: TextScale,
}

impl CobsPose {
    /// A frame mapping onto `range` (`0 ≤ lo < hi ≤ 65535`: the values are `u16`).
    pub fn new(range: (i64, i64), scale: TextScale) -> Result<Self, LiveError> {
        if !(0 <= range.0 && range.0 < range.1 && range.1 <= i64::from(u16::MAX)) {
            return Err(LiveError::InvalidConfig {
                field: "range",
                reason: format!(
                    "the COBS frame's values are 16-bit: the range must be within 0:65535 with \
                     LO below HI, got {}:{}",
                    range.0, range.1
                ),
            });
        }
        Ok(Self { range, scale })
    }

    /// The integer range the axes are mapped onto.
    pub fn range(&self) -> (i64, i64) {
        self.range
    }

    /// The six values of `pose` as sent (before encoding).
    pub fn values(&self, pose: &[f64; 6]) -> [u16; 6] {
        let (lo, hi) = self.range;
        std::array::from_fn(|i| {
            let (pmin, pmax) = self.scale.pose[i];
            // In [lo, hi] ⊂ [0, 65535] by construction.
            map_to_int(pose[i], pmin, pmax, lo, hi) as u16
        })
    }

    /// Encode the frame of `pose` into `buf` (cleared first; allocation-free once `buf` holds
    /// [`COBS_FRAME_MAX`] bytes).
    pub fn encode(&self, pose: &[f64; 6], buf: &mut Vec<u8>) {
        let mut raw = [0u8; COBS_PAYLOAD_LEN];
        raw[0] = COBS_CHANNEL_POSE;
        for (i, v) in self.values(pose).iter().enumerate() {
            raw[1 + 2 * i..3 + 2 * i].copy_from_slice(&v.to_le_bytes());
        }
        let mut enc = [0u8; COBS_FRAME_MAX];
        // `enc` holds cobs::max_encoding_length(13) = 14 bytes and the delimiter: cannot fail.
        let n = cobs::try_encode(&raw, &mut enc).unwrap_or(0);
        buf.clear();
        buf.extend_from_slice(&enc[..n]);
        buf.push(0);
    }
}

/// What is sent to the platform each step (`mca live --output`): the kind of an
/// [`OutputFormat`] without its settings (the template, the range, the scale).
///
/// Its names (`pose`, `legs`, `text`, `cobs`) are the same in serde and, with feature `clap`,
/// as a `clap::ValueEnum`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum OutputKind {
    /// Binary packet with the pose x, y, z, roll, pitch, yaw (docs/live.md).
    Pose,
    /// Binary packet with the six leg lengths.
    Legs,
    /// Text from --template, each value mapped onto an integer range (FlyPT Mover, SimTools).
    Text,
    /// COBS-framed binary pose (knaufinator's ESP32 firmware): channel 0x01 and x, y, z, roll,
    /// pitch, yaw as u16 in --range (0:4094 for that firmware), closed by 0x00.
    Cobs,
}

impl OutputKind {
    /// Every kind.
    pub const ALL: [OutputKind; 4] = [
        OutputKind::Pose,
        OutputKind::Legs,
        OutputKind::Text,
        OutputKind::Cobs,
    ];

    /// The name: `pose`, `legs`, `text` or `cobs`.
    pub fn as_str(self) -> &'static str {
        match self {
            OutputKind::Pose => "pose",
            OutputKind::Legs => "legs",
            OutputKind::Text => "text",
            OutputKind::Cobs => "cobs",
        }
    }
}

/// How a step is written on the wire (UDP and serial sinks alike).
#[derive(Clone, Debug, PartialEq)]
pub enum OutputFormat {
    /// The binary packet with the pose.
    Pose,
    /// The binary packet with the leg lengths.
    Legs,
    /// A text template.
    Text(Template, TextScale),
    /// The COBS-framed binary pose of knaufinator's firmware.
    Cobs(CobsPose),
}

impl OutputFormat {
    /// Encode one step into `buf` (cleared first; allocation-free once `buf` has grown).
    pub fn encode(&self, out: &PlatformOutput, buf: &mut Vec<u8>) {
        let binary = |kind: u16, values: &[f64; 6], buf: &mut Vec<u8>| {
            buf.clear();
            buf.extend_from_slice(&OUTPUT_MAGIC);
            buf.extend_from_slice(&OUTPUT_VERSION.to_le_bytes());
            buf.extend_from_slice(&kind.to_le_bytes());
            buf.extend_from_slice(&(out.step as u32).to_le_bytes());
            buf.extend_from_slice(&[out.mode as u8, 0, 0, 0]);
            buf.extend_from_slice(&out.t.to_le_bytes());
            for v in values {
                buf.extend_from_slice(&v.to_le_bytes());
            }
        };
        match self {
            OutputFormat::Pose => binary(KIND_POSE, &out.pose, buf),
            OutputFormat::Legs => binary(KIND_LEGS, &out.legs, buf),
            OutputFormat::Text(t, scale) => t.render(&out.pose, &out.legs, scale, buf),
            OutputFormat::Cobs(c) => c.encode(&out.pose, buf),
        }
    }

    /// Its kind.
    pub fn kind(&self) -> OutputKind {
        match self {
            OutputFormat::Pose => OutputKind::Pose,
            OutputFormat::Legs => OutputKind::Legs,
            OutputFormat::Text(..) => OutputKind::Text,
            OutputFormat::Cobs(_) => OutputKind::Cobs,
        }
    }

    /// The longest encoding of one step in bytes.
    pub fn max_len(&self) -> usize {
        match self {
            OutputFormat::Pose | OutputFormat::Legs => OUTPUT_LEN,
            OutputFormat::Text(t, _) => t.max_len(),
            OutputFormat::Cobs(_) => COBS_FRAME_MAX,
        }
    }

    /// Whether the encoding delimits itself in a byte stream (a serial line): the COBS frame
    /// (its `0x00`) and a text template; the binary packets need a datagram around them.
    pub fn is_framed(&self) -> bool {
        matches!(self, OutputFormat::Text(..) | OutputFormat::Cobs(_))
    }
}

/// Where the commands go.
pub trait Sink {
    /// Send one step's output. An error is counted by the loop, which carries on.
    fn send(&mut self, out: &PlatformOutput) -> Result<(), LiveError>;
}

/// Sends each step as one UDP datagram in an [`OutputFormat`].
#[derive(Debug)]
pub struct UdpSink {
    socket: UdpSocket,
    to: SocketAddr,
    format: OutputFormat,
    buf: Vec<u8>,
}

impl UdpSink {
    /// A sink sending to `to` from an ephemeral local port. The socket is connected to `to`, so
    /// that an ICMP "port unreachable" for a datagram (nothing listens there) comes back as
    /// "connection refused" on a later send (counted: [`crate::rt::Counters::send_refused`]);
    /// an address that cannot be reached at all (no route) is refused here.
    pub fn new(to: SocketAddr, format: OutputFormat) -> Result<Self, LiveError> {
        let local: SocketAddr = if to.is_ipv4() {
            ([0, 0, 0, 0], 0).into()
        } else {
            (std::net::Ipv6Addr::UNSPECIFIED, 0).into()
        };
        let socket = UdpSocket::bind(local).map_err(|source| LiveError::Io {
            context: format!("cannot open a UDP socket to send to {to}"),
            source,
        })?;
        socket.connect(to).map_err(|source| LiveError::Io {
            context: format!("cannot send to {to} (--to)"),
            source,
        })?;
        Ok(Self {
            socket,
            to,
            format,
            buf: Vec::with_capacity(1024),
        })
    }
}

impl Sink for UdpSink {
    fn send(&mut self, out: &PlatformOutput) -> Result<(), LiveError> {
        self.format.encode(out, &mut self.buf);
        self.socket
            .send(&self.buf)
            .map(|_| ())
            .map_err(|source| LiveError::Send {
                to: self.to,
                source,
            })
    }
}

/// Keeps every output in memory (tests; allocates).
#[derive(Clone, Debug, Default)]
pub struct MemorySink {
    /// The outputs sent, in order.
    pub outputs: Vec<PlatformOutput>,
}

impl Sink for MemorySink {
    fn send(&mut self, out: &PlatformOutput) -> Result<(), LiveError> {
        self.outputs.push(*out);
        Ok(())
    }
}

/// Discards every output.
#[derive(Clone, Copy, Debug, Default)]
pub struct NullSink;

impl Sink for NullSink {
    fn send(&mut self, _: &PlatformOutput) -> Result<(), LiveError> {
        Ok(())
    }
}
