//! The CSV reader of [`Recording::from_csv_str`](crate::recording::Recording::from_csv_str):
//! the limits a recording is read under ([`ReadOptions`], [`MAX_SAMPLES`], [`MAX_GAP`]), the
//! column sets ([`ColumnSet`]), the parse, the time checks and the resampling onto
//! `t₀ + k·dt`.

use crate::error::{CueingError, num, num_exact};

/// Default cap on the length of a CSV recording after resampling: 1,000,000 samples (≈ 2.8 h at
/// 100 Hz, 80 MB for its ten columns). Raise it with [`ReadOptions::with_max_samples`]
/// (`mca --max-samples`).
pub const MAX_SAMPLES: usize = 1_000_000;

/// Default largest gap (s) between two consecutive CSV rows; a larger hole is an error
/// ([`CueingError::CsvGap`]) rather than a silent straight line. Raise it with
/// [`ReadOptions::with_max_gap`] (`mca --max-gap`).
pub const MAX_GAP: f64 = 1.0;

/// A gap between rows is reported in [`Recording::warnings`](crate::recording::Recording::warnings) when it exceeds `GAP_WARN_STEPS · dt`
/// (and [`GAP_WARN_MEDIAN`] times the median row step, so that a regular but coarse recording
/// does not warn on every row).
pub const GAP_WARN_STEPS: f64 = 10.0;

/// See [`GAP_WARN_STEPS`].
pub const GAP_WARN_MEDIAN: f64 = 1.5;

/// At most this many gaps are listed one by one in [`Recording::warnings`](crate::recording::Recording::warnings); the rest are
/// summarised in one more message.
pub const MAX_GAP_WARNINGS: usize = 20;

/// Limits and column set of the CSV reader
/// ([`Recording::from_csv_str_with`](crate::recording::Recording::from_csv_str_with),
/// [`Recording::from_csv_path_with`](crate::recording::Recording::from_csv_path_with)).
///
/// The limits bound what a recording can make the reader do: `max_samples` the memory and time
/// of the resampling (checked before anything is allocated), `max_gap` how long a hole in the
/// recording may be bridged by linear interpolation; `columns` says which columns the file may
/// have.
///
/// ```
/// use mca_cueing::recording::{ReadOptions, MAX_GAP, MAX_SAMPLES};
///
/// let d = ReadOptions::default();
/// assert_eq!((d.max_samples, d.max_gap), (MAX_SAMPLES, MAX_GAP));
/// let o = ReadOptions::default().with_max_samples(5_000_000).with_max_gap(f64::INFINITY);
/// assert!(o.validate().is_ok());
/// assert!(ReadOptions::default().with_max_gap(0.0).validate().is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct ReadOptions {
    /// Largest number of samples after resampling (≥ 2). Default [`MAX_SAMPLES`].
    pub max_samples: usize,
    /// Largest accepted gap between consecutive rows (s, > 0; `f64::INFINITY` accepts any).
    /// Default [`MAX_GAP`].
    pub max_gap: f64,
    /// The columns the file may have. Default [`ColumnSet::Motion`].
    pub columns: ColumnSet,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            max_samples: MAX_SAMPLES,
            max_gap: MAX_GAP,
            columns: ColumnSet::Motion,
        }
    }
}

/// The columns a CSV recording may have ([`ReadOptions::columns`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum ColumnSet {
    /// `t` and any non-empty subset of the nine motion columns of [`MOTION_COLUMNS`].
    #[default]
    Motion,
    /// The longitudinal channel's columns only: `t`, `a_x` and `w_pitch` required, `theta`
    /// optional, any other column an error (how a longitudinal command reads a file without
    /// lateral, vertical or yaw columns).
    Longitudinal,
}

impl ReadOptions {
    /// Set [`ReadOptions::max_samples`].
    pub fn with_max_samples(mut self, max_samples: usize) -> Self {
        self.max_samples = max_samples;
        self
    }

    /// Set [`ReadOptions::max_gap`] (s).
    pub fn with_max_gap(mut self, max_gap: f64) -> Self {
        self.max_gap = max_gap;
        self
    }

    /// Set [`ReadOptions::columns`].
    pub fn with_columns(mut self, columns: ColumnSet) -> Self {
        self.columns = columns;
        self
    }

    /// Check the options ([`CueingError::InvalidReadOption`]): `max_samples ≥ 2`,
    /// `max_gap > 0` (not NaN; infinity allowed).
    pub fn validate(&self) -> Result<(), CueingError> {
        if self.max_samples < 2 {
            return Err(CueingError::InvalidReadOption {
                field: "max_samples",
                value: self.max_samples.to_string(),
                reason: "a scenario needs at least 2 samples".into(),
            });
        }
        if self.max_gap.is_nan() || self.max_gap <= 0.0 {
            return Err(CueingError::InvalidReadOption {
                field: "max_gap",
                value: num(self.max_gap),
                reason: "must be > 0 s (inf accepts any gap)".into(),
            });
        }
        Ok(())
    }
}

/// The column set of a [`ColumnSet`]: the names in the reader's order (`t` first) and which are
/// required.
struct Columns {
    names: &'static [&'static str],
    /// The first `required` names must be present.
    required: usize,
    /// At least one name after `t` must be present ([`ColumnSet::Motion`]).
    need_motion: bool,
    /// The header the reader expects, for the message about a file without one.
    expected: &'static str,
    /// The allowed names, for the unknown-column message.
    allowed: &'static str,
}

/// The columns of [`ColumnSet::Longitudinal`].
const LONGITUDINAL: Columns = Columns {
    names: &["t", "a_x", "w_pitch", "theta"],
    required: 3,
    need_motion: false,
    expected: "a header `t,a_x,w_pitch[,theta]`",
    allowed: "t, a_x, w_pitch, theta",
};

/// The columns of a 6-DoF recording, in the reader's order: `t`, the accelerations, the rates
/// and the attitude ([`Recording::from_csv_str`](crate::recording::Recording::from_csv_str);
/// [`crate::recording`] for units and signs).
pub const MOTION_COLUMNS: [&str; 10] = [
    "t", "a_x", "a_y", "a_z", "w_roll", "w_pitch", "w_yaw", "phi", "theta", "psi",
];

/// The columns of [`ColumnSet::Motion`].
const MOTION: Columns = Columns {
    names: &MOTION_COLUMNS,
    required: 1,
    need_motion: true,
    expected: "a header with `t` and any of `a_x, a_y, a_z, w_roll, w_pitch, w_yaw, phi, \
               theta, psi`",
    allowed: "t, a_x, a_y, a_z, w_roll, w_pitch, w_yaw, phi, theta, psi",
};

/// The largest number of columns of any column set.
const MAX_COLUMNS: usize = MOTION_COLUMNS.len();

/// Text from a file for an error message: invisible and control characters escaped
/// (`\u{feff}`, `\t`, `\u{a0}`), at most 40 characters.
fn shown(s: &str) -> String {
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i == 40 {
            out.push('…');
            break;
        }
        let esc = c.escape_debug();
        if esc.len() == 1 || matches!(c, '"' | '\'' | '\\') {
            out.push(c);
        } else {
            out.extend(esc);
        }
    }
    out
}

/// The bytes of a CSV file as text; not UTF-8 is a [`CueingError::Csv`] naming the line.
fn utf8_text(bytes: Vec<u8>) -> Result<String, CueingError> {
    if bytes.starts_with(&[0xff, 0xfe]) || bytes.starts_with(&[0xfe, 0xff]) {
        return Err(CueingError::Csv {
            line: 1,
            column: "*".into(),
            reason: "the file is UTF-16 (it starts with a UTF-16 byte order mark): save it as \
                     UTF-8"
                .into(),
        });
    }
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        let line = bytes[..at].iter().filter(|&&b| b == b'\n').count() as u64 + 1;
        CueingError::Csv {
            line,
            column: "*".into(),
            reason: format!(
                "not valid UTF-8 (byte {:#04x} at offset {at}): save the file as UTF-8",
                bytes[at]
            ),
        }
    })
}

/// The rows of a CSV recording as read, before resampling.
struct Rows {
    /// The reader's column set.
    spec: &'static Columns,
    /// 1-based file line of each row.
    lines: Vec<u64>,
    /// One column per name of `spec` (empty when absent), `t` first.
    cols: Vec<Vec<f64>>,
    /// Which of `spec`'s columns the file has.
    present: Vec<bool>,
}

/// The resampled columns of a recording: `t` and one per name of a column set (`None` when
/// absent from the file).
pub(crate) type Resampled = Vec<Option<Vec<f64>>>;

/// Read, check and resample a recording with `opts`' column set; the columns in
/// [`MOTION_COLUMNS`] order (`None` where the file has none) and the reader's warnings.
pub(crate) fn read_motion_columns(
    text: &str,
    dt: f64,
    name: &str,
    opts: &ReadOptions,
) -> Result<(Resampled, Vec<String>), CueingError> {
    let spec = match opts.columns {
        ColumnSet::Motion => &MOTION,
        ColumnSet::Longitudinal => &LONGITUDINAL,
    };
    let (mut cols, warnings) = read_columns(text, dt, name, opts, spec)?;
    let mut out: Resampled = vec![None; MOTION_COLUMNS.len()];
    for (which, nm) in spec.names.iter().enumerate() {
        if let Some(slot) = MOTION_COLUMNS.iter().position(|m| m == nm) {
            out[slot] = cols[which].take();
        }
    }
    Ok((out, warnings))
}

/// Read, check and resample a recording with one column set; the columns and the reader's
/// warnings.
fn read_columns(
    text: &str,
    dt: f64,
    name: &str,
    opts: &ReadOptions,
    spec: &'static Columns,
) -> Result<(Resampled, Vec<String>), CueingError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(CueingError::InvalidScenario {
            reason: format!("dt must be finite and > 0, got {dt}"),
        });
    }
    opts.validate()?;
    // A UTF-8 byte order mark (Excel writes one) is not part of the first column's name.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let rec = Rows::parse(text, name, spec)?;
    let mut warnings = Vec::new();
    let n = rec.check_times(dt, name, opts, &mut warnings)?;
    Ok((rec.resample(name, dt, n)?, warnings))
}

/// The text of a CSV file and the name of its recording (the file stem).
pub(crate) fn read_file(path: &std::path::Path) -> Result<(String, String), CueingError> {
    let cap = crate::input::max_input_bytes(crate::input::MAX_RECORDING_BYTES);
    let bytes = crate::input::read_bounded(path, "scenario", cap)?;
    let text = utf8_text(bytes)?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "csv".into());
    Ok((text, name))
}

/// A zero column of `n` samples, allocated fallibly.
pub(crate) fn zeros(name: &str, n: usize) -> Result<Vec<f64>, CueingError> {
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|e| CueingError::InvalidScenario {
            reason: format!("`{name}`: cannot allocate {n} samples: {e}"),
        })?;
    v.resize(n, 0.0);
    Ok(v)
}

impl Rows {
    /// Header and rows: every value finite, times strictly increasing, at least two rows. (The
    /// tilt-coordinated specific forces are formed after the plausibility guard, which bounds
    /// the angles: a finite angle is kept here however large.)
    fn parse(text: &str, name: &str, spec: &'static Columns) -> Result<Self, CueingError> {
        let known = spec.names;
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i as u64 + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let Some((header_line, header)) = lines.next() else {
            let n = text.lines().count() as u64;
            let what = if n == 0 {
                "file is empty"
            } else {
                "file holds only blank and comment lines"
            };
            return Err(CueingError::CsvHeader {
                line: n + 1,
                reason: format!("{what} (expected {})", spec.expected),
            });
        };
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        let idx = Self::columns(&names, header_line, spec)?;
        let ncols = names.len();
        let idx = &idx[..known.len()];
        let present: Vec<bool> = idx.iter().map(Option::is_some).collect();
        let mut rec = Rows {
            spec,
            lines: Vec::new(),
            cols: vec![Vec::new(); known.len()],
            present,
        };
        let mut fields: Vec<&str> = Vec::with_capacity(ncols);
        for (line, l) in lines {
            fields.clear();
            fields.extend(l.split(',').map(str::trim));
            if fields.len() != ncols {
                return Err(CueingError::Csv {
                    line,
                    column: "*".into(),
                    reason: format!("expected {ncols} fields, found {}", fields.len()),
                });
            }
            let row = Self::row(&fields, line, idx, known)?;
            if let Some(&p) = rec.cols[0].last() {
                if row[0] <= p {
                    return Err(CueingError::Csv {
                        line,
                        column: "t".into(),
                        reason: format!(
                            "time {} does not increase (previous {})",
                            num_exact(row[0]),
                            num_exact(p)
                        ),
                    });
                }
            }
            rec.lines.push(line);
            for (which, col) in rec.cols.iter_mut().enumerate() {
                if rec.present[which] {
                    col.push(row[which]);
                }
            }
        }
        let rows = rec.lines.len();
        if rows < 2 {
            return Err(CueingError::InvalidScenario {
                reason: format!("`{name}` has {rows} data rows; need at least 2"),
            });
        }
        Ok(rec)
    }

    /// Which column of the header `names` (at line `header_line`) holds each of `spec`'s
    /// names: every name known and once, the required ones present, a motion column if `spec`
    /// needs one.
    fn columns(
        names: &[&str],
        header_line: u64,
        spec: &'static Columns,
    ) -> Result<[Option<usize>; MAX_COLUMNS], CueingError> {
        let known = spec.names;
        let header_err = |reason: String| CueingError::CsvHeader {
            line: header_line,
            reason,
        };
        let mut idx: [Option<usize>; MAX_COLUMNS] = [None; MAX_COLUMNS];
        for (c, nm) in names.iter().enumerate() {
            let Some(which) = known.iter().position(|k| k == nm) else {
                let shown_nm = shown(nm);
                let hint = if nm.is_empty() {
                    " (an empty name: a stray comma?)".to_string()
                } else if shown_nm != *nm {
                    " (it contains invisible characters, shown escaped)".to_string()
                } else if let Some(k) = known.iter().find(|k| k.eq_ignore_ascii_case(nm)) {
                    format!(" (names are case-sensitive: `{k}`?)")
                } else {
                    String::new()
                };
                return Err(header_err(format!(
                    "unknown column {} `{shown_nm}`{hint} (allowed: {})",
                    c + 1,
                    spec.allowed
                )));
            };
            if idx[which].is_some() {
                return Err(header_err(format!("column `{nm}` appears twice")));
            }
            idx[which] = Some(c);
        }
        for (which, req) in known.iter().enumerate().take(spec.required) {
            if idx[which].is_none() {
                return Err(header_err(format!("missing required column `{req}`")));
            }
        }
        if spec.need_motion && idx[1..known.len()].iter().all(Option::is_none) {
            return Err(header_err(format!(
                "no motion column: need `t` and at least one of {}",
                known[1..].join(", ")
            )));
        }
        Ok(idx)
    }

    /// The values of one data row (`fields`, at `line`) in `spec` order, each a finite number.
    fn row(
        fields: &[&str],
        line: u64,
        idx: &[Option<usize>],
        known: &[&str],
    ) -> Result<[f64; MAX_COLUMNS], CueingError> {
        let mut row = [0.0f64; MAX_COLUMNS];
        for (which, slot) in idx.iter().enumerate() {
            let Some(c) = *slot else { continue };
            let s = fields[c];
            let err = |reason: String| CueingError::Csv {
                line,
                column: known[which].into(),
                reason,
            };
            let v: f64 = s
                .parse()
                .map_err(|_| err(format!("`{}` is not a number", shown(s))))?;
            if !v.is_finite() {
                return Err(err(format!("`{}` is not finite (reads as {v})", shown(s))));
            }
            row[which] = v;
        }
        Ok(row)
    }

    /// Time stamps in a smaller unit than seconds: whole-number time stamps, rows ≥ 1 apart
    /// (median `median`, over `span`), which the default gap limit would reject anyway.
    fn not_in_a_smaller_unit(
        &self,
        median: f64,
        span: f64,
        opts: &ReadOptions,
    ) -> Result<(), CueingError> {
        let t = &self.cols[0];
        let rows = t.len();
        if rows >= 3
            && median >= 1.0
            && median >= opts.max_gap
            && t.iter().all(|v| v.fract() == 0.0)
        {
            let unit = if median < 1e3 {
                "milliseconds"
            } else if median < 1e6 {
                "microseconds"
            } else {
                "nanoseconds"
            };
            return Err(CueingError::Csv {
                line: self.lines[1],
                column: "t".into(),
                reason: format!(
                    "time stamps look like {unit} (median step {} between rows, {rows} rows \
                     spanning {}): t must be in seconds; if the rows really are {} s apart, \
                     raise max_gap above that (ReadOptions::max_gap, `mca --max-gap`)",
                    num(median),
                    num(span),
                    num(median)
                ),
            });
        }
        Ok(())
    }

    /// `t₀ + k·dt` must be representable: double precision resolves about |t|·2⁻⁵² s.
    fn resolvable(&self, dt: f64) -> Result<(), CueingError> {
        let t = &self.cols[0];
        let last = t.len() - 1;
        let (big_line, big_t) = if t[0].abs() >= t[last].abs() {
            (self.lines[0], t[0])
        } else {
            (self.lines[last], t[last])
        };
        let resolution = big_t.abs() * f64::EPSILON;
        if resolution > 1e-2 * dt {
            return Err(CueingError::Csv {
                line: big_line,
                column: "t".into(),
                reason: format!(
                    "time stamp {} s is too large to resample at dt = {} s (double precision \
                     resolves only {} s there): subtract the start time",
                    num_exact(big_t),
                    num(dt),
                    num(resolution)
                ),
            });
        }
        Ok(())
    }

    /// The gaps between rows (`steps`, median `median`) above max(GAP_WARN_STEPS·dt,
    /// GAP_WARN_MEDIAN × median) as warnings (the first MAX_GAP_WARNINGS, then a count), and a
    /// warning if the rows themselves are that far apart.
    fn warn_gaps(&self, steps: &[f64], median: f64, dt: f64, warnings: &mut Vec<String>) {
        let t = &self.cols[0];
        let warn_above = (GAP_WARN_STEPS * dt).max(GAP_WARN_MEDIAN * median);
        let mut count = 0usize;
        let mut largest = (0.0f64, 0u64);
        for (i, &d) in steps.iter().enumerate() {
            if d <= warn_above {
                continue;
            }
            count += 1;
            if d > largest.0 {
                largest = (d, self.lines[i + 1]);
            }
            if count <= MAX_GAP_WARNINGS {
                warnings.push(format!(
                    "line {}: gap of {} s since the previous row (t = {} -> {}) is bridged by a \
                     straight line (gaps above max({GAP_WARN_STEPS}·dt, {GAP_WARN_MEDIAN} × \
                     median row step) = {} s are reported)",
                    self.lines[i + 1],
                    num(d),
                    num_exact(t[i]),
                    num_exact(t[i + 1]),
                    num(warn_above)
                ));
            }
        }
        if count > MAX_GAP_WARNINGS {
            warnings.push(format!(
                "… and {} more gaps above {} s (the largest {} s, at line {})",
                count - MAX_GAP_WARNINGS,
                num(warn_above),
                num(largest.0),
                largest.1
            ));
        }
        if median > GAP_WARN_STEPS * dt {
            warnings.push(format!(
                "rows are {} s apart (median), more than {GAP_WARN_STEPS}·dt = {} s: the \
                 resampled signal is a straight line between them",
                num(median),
                num(GAP_WARN_STEPS * dt)
            ));
        }
    }

    /// Check the time stamps against `dt` and the options; the number of samples after
    /// resampling (2 ≤ n ≤ `max_samples`). Notable gaps are pushed onto `warnings`.
    fn check_times(
        &self,
        dt: f64,
        name: &str,
        opts: &ReadOptions,
        warnings: &mut Vec<String>,
    ) -> Result<usize, CueingError> {
        let t = &self.cols[0];
        let rows = t.len();
        let last = rows - 1;
        let steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        let median = {
            let mut s = steps.clone();
            let mid = s.len() / 2;
            *s.select_nth_unstable_by(mid, f64::total_cmp).1
        };
        let span = t[last] - t[0];
        self.not_in_a_smaller_unit(median, span, opts)?;
        if let Some(i) = steps.iter().position(|&d| d > opts.max_gap) {
            return Err(CueingError::CsvGap {
                line: self.lines[i + 1],
                gap: steps[i],
                prev_t: t[i],
                t: t[i + 1],
                max_gap: opts.max_gap,
            });
        }
        // The resampled length, in floating point so that no span can overflow it, checked
        // before anything is allocated.
        let samples = (span / dt + 1e-9).floor() + 1.0;
        if samples.is_nan() || samples > opts.max_samples as f64 {
            return Err(CueingError::CsvTooLong {
                line: self.lines[last],
                span,
                dt,
                samples,
                max_samples: opts.max_samples,
            });
        }
        if samples < 2.0 {
            return Err(CueingError::InvalidScenario {
                reason: format!(
                    "`{name}` spans {} s, shorter than one dt = {} s",
                    num(span),
                    num(dt)
                ),
            });
        }
        self.resolvable(dt)?;
        self.warn_gaps(&steps, median, dt, warnings);
        // 2 ≤ samples ≤ max_samples: exact in usize.
        Ok(samples as usize)
    }

    /// Linear interpolation onto `t₀ + k·dt`, `k < n`; every value (and the specific forces)
    /// checked finite, naming the rows it came from. `t` and every column the file has.
    fn resample(self, name: &str, dt: f64, n: usize) -> Result<Resampled, CueingError> {
        let alloc = |e: std::collections::TryReserveError| CueingError::InvalidScenario {
            reason: format!("`{name}`: cannot allocate {n} samples: {e}"),
        };
        let known = self.spec.names;
        let mut out: Resampled = Vec::with_capacity(known.len());
        for which in 0..known.len() {
            out.push(if which == 0 || self.present[which] {
                let mut v = Vec::new();
                v.try_reserve_exact(n).map_err(alloc)?;
                Some(v)
            } else {
                None
            });
        }
        let rt = &self.cols[0];
        let lines = &self.lines;
        let t0 = rt[0];
        let mut j = 0usize;
        for k in 0..n {
            let tk = t0 + k as f64 * dt;
            while j + 2 < rt.len() && rt[j + 1] < tk {
                j += 1;
            }
            let (ta, tb) = (rt[j], rt[j + 1]);
            let s = ((tk - ta) / (tb - ta)).clamp(0.0, 1.0);
            let lerp = |c: &[f64], which: usize| -> Result<f64, CueingError> {
                let (a, b) = (c[j], c[j + 1]);
                let d = b - a;
                // `a + s (b − a)` unless `b − a` overflows; the convex combination cannot
                // (but for rounding at the very edge of the range, which is reported).
                let v = if d.is_finite() {
                    a + s * d
                } else {
                    (1.0 - s) * a + s * b
                };
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(CueingError::Csv {
                        line: lines[j + 1],
                        column: known[which].into(),
                        reason: format!(
                            "interpolating between line {} ({}) and this line ({}) overflows",
                            lines[j],
                            num(a),
                            num(b)
                        ),
                    })
                }
            };
            let mut row = [0.0f64; MAX_COLUMNS];
            row[0] = tk;
            for which in 1..known.len() {
                if self.present[which] {
                    row[which] = lerp(&self.cols[which], which)?;
                }
            }
            for (col, v) in out.iter_mut().zip(row) {
                if let Some(col) = col {
                    col.push(v);
                }
            }
        }
        Ok(out)
    }
}
