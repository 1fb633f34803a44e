//! Fuzzing of every reader: random bytes and random mutations of valid files
//! (inserted, deleted and replaced bytes, duplicated, dropped and swapped lines, huge and tiny
//! numbers, NaN/inf text, byte order marks, CRLF, comments) thrown at the CSV scenario reader
//! (from text and from a file) and at the TOML readers (`CueingConfig` and `WashoutConfig`,
//! parse + validate).
//!
//! The properties: never a panic (a panic fails the case), never an abort (the process would
//! die), work bounded by [`ReadOptions::max_samples`]; an accepted scenario has between 2 and
//! `max_samples` samples, all finite (specific force included), strictly increasing times and a
//! bounded list of warnings; a rejection is one of the reader's typed errors whose line lies in
//! the file; an accepted-and-validated configuration survives a TOML round trip.

use crate::{longitudinal, longitudinal_file};
use mca_cueing::recording::{MAX_GAP_WARNINGS, ReadOptions};
use mca_cueing::{
    ChannelDrive, CueingConfig, CueingError, Plausibility, SampleGuard, WashoutConfig,
};
use proptest::prelude::*;
use proptest::sample::Index;

/// Text fragments a mutation inserts: numbers at the edge of `f64`, non-finite spellings,
/// separators, line ends, comments, byte order marks, invisible characters, column names and
/// bits of TOML.
const TOKENS: &[&str] = &[
    "NaN",
    "nan",
    "inf",
    "-inf",
    "+infinity",
    "1e308",
    "-1.797e308",
    "1.7976931348623157e308",
    "1e-320",
    "5e-324",
    "1e400",
    "-0",
    "0",
    "1",
    "-1",
    "0.01",
    "1e12",
    "1e17",
    "1e300",
    "-1e300",
    "99999999999999999999",
    "1000",
    "10",
    ",",
    ",,",
    "\n",
    "\r\n",
    "\r",
    "#",
    "# comment\n",
    "\n# comment\n",
    "\u{feff}",
    " ",
    "\t",
    "\0",
    "t",
    "a_x",
    "w_pitch",
    "theta",
    "t,a_x,w_pitch\n",
    ".",
    "e",
    "-",
    "+",
    "\"",
    "\u{a0}",
    "\u{200b}",
    "é",
    "=",
    "[",
    "]",
    "{",
    "}",
    "[[x]]",
    "x = 1\n",
    "np = 0\n",
    "nc = 99999999\n",
    "dt = 1e-300\n",
    "dt = nan\n",
    "= inf\n",
    "\"str\"",
    "true",
    "[limits]\n",
    "[weights]\n",
    "[scaling]\n",
    "[tilt]\n",
    "[translational]\n",
    "order = 9\n",
    "'''",
];

/// One edit of a file.
#[derive(Clone, Debug)]
enum Mutation {
    Insert(Index, Index),
    InsertBytes(Index, Vec<u8>),
    Delete(Index, usize),
    Replace(Index, usize, Index),
    DuplicateLine(Index),
    DeleteLine(Index),
    SwapLines(Index, Index),
    CommentOutLine(Index),
    Bom,
    Crlf,
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        3 => (any::<Index>(), any::<Index>()).prop_map(|(p, k)| Mutation::Insert(p, k)),
        1 => (any::<Index>(), prop::collection::vec(any::<u8>(), 1..6))
            .prop_map(|(p, b)| Mutation::InsertBytes(p, b)),
        2 => (any::<Index>(), 1usize..8).prop_map(|(p, n)| Mutation::Delete(p, n)),
        3 => (any::<Index>(), 1usize..6, any::<Index>())
            .prop_map(|(p, n, k)| Mutation::Replace(p, n, k)),
        1 => any::<Index>().prop_map(Mutation::DuplicateLine),
        1 => any::<Index>().prop_map(Mutation::DeleteLine),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        1 => any::<Index>().prop_map(Mutation::CommentOutLine),
        1 => Just(Mutation::Bom),
        1 => Just(Mutation::Crlf),
    ]
}

fn lines_of(b: &[u8]) -> Vec<Vec<u8>> {
    b.split(|&c| c == b'\n').map(<[u8]>::to_vec).collect()
}

fn apply(mut b: Vec<u8>, muts: &[Mutation]) -> Vec<u8> {
    for m in muts {
        let pos = |i: &Index, b: &Vec<u8>| i.index(b.len() + 1);
        match m {
            Mutation::Insert(p, k) => {
                let at = pos(p, &b);
                let tok = TOKENS[k.index(TOKENS.len())].as_bytes();
                b.splice(at..at, tok.iter().copied());
            }
            Mutation::InsertBytes(p, bytes) => {
                let at = pos(p, &b);
                b.splice(at..at, bytes.iter().copied());
            }
            Mutation::Delete(p, n) => {
                let at = pos(p, &b);
                let end = (at + n).min(b.len());
                b.drain(at..end);
            }
            Mutation::Replace(p, n, k) => {
                let at = pos(p, &b);
                let end = (at + n).min(b.len());
                let tok = TOKENS[k.index(TOKENS.len())].as_bytes();
                b.splice(at..end, tok.iter().copied());
            }
            Mutation::DuplicateLine(i) => {
                let mut ls = lines_of(&b);
                let k = i.index(ls.len());
                let l = ls[k].clone();
                ls.insert(k, l);
                b = ls.join(&b'\n');
            }
            Mutation::DeleteLine(i) => {
                let mut ls = lines_of(&b);
                ls.remove(i.index(ls.len()));
                b = ls.join(&b'\n');
            }
            Mutation::SwapLines(i, j) => {
                let mut ls = lines_of(&b);
                let n = ls.len();
                ls.swap(i.index(n), j.index(n));
                b = ls.join(&b'\n');
            }
            Mutation::CommentOutLine(i) => {
                let mut ls = lines_of(&b);
                let k = i.index(ls.len());
                ls[k].insert(0, b'#');
                b = ls.join(&b'\n');
            }
            Mutation::Bom => {
                b.splice(0..0, "\u{feff}".bytes());
            }
            Mutation::Crlf => {
                let ls = lines_of(&b);
                b = ls.join(&b"\r\n"[..]);
            }
        }
    }
    b
}

/// A valid recording: 2–60 rows at 20–1000 Hz, columns in a random order, `theta` optional,
/// sometimes with a comment and a blank line.
fn valid_csv() -> impl Strategy<Value = String> {
    (
        Just(vec!["t", "a_x", "w_pitch", "theta"]).prop_shuffle(),
        any::<bool>(),
        any::<bool>(),
        -5.0f64..5.0,
        prop::collection::vec(
            (0.001f64..0.05, -20.0f64..20.0, -2.0f64..2.0, -0.5f64..0.5),
            2..60,
        ),
    )
        .prop_map(|(order, theta, comment, t0, rows)| {
            let cols: Vec<&str> = order
                .into_iter()
                .filter(|c| theta || *c != "theta")
                .collect();
            let mut s = String::new();
            if comment {
                s.push_str("# a recording\n\n");
            }
            s.push_str(&cols.join(","));
            s.push('\n');
            let mut t = t0;
            for (dt, a, w, th) in rows {
                let fields: Vec<String> = cols
                    .iter()
                    .map(|c| match *c {
                        "t" => t.to_string(),
                        "a_x" => a.to_string(),
                        "w_pitch" => w.to_string(),
                        _ => th.to_string(),
                    })
                    .collect();
                s.push_str(&fields.join(","));
                s.push('\n');
                t += dt;
            }
            s
        })
}

/// Reader options: mostly the defaults, sometimes a small cap or a different gap limit.
fn options() -> impl Strategy<Value = ReadOptions> {
    prop_oneof![
        3 => Just(ReadOptions::default()),
        1 => (2usize..3000).prop_map(|n| ReadOptions::default().with_max_samples(n)),
        1 => prop_oneof![Just(0.001), Just(0.03), Just(10.0), Just(f64::INFINITY)]
            .prop_map(|g| ReadOptions::default().with_max_gap(g).with_max_samples(200_000)),
    ]
}

fn dt() -> impl Strategy<Value = f64> {
    prop_oneof![3 => Just(0.01), 1 => Just(0.001), 1 => Just(0.05)]
}

/// The properties of one reader call on a file of `n_lines` lines.
fn check_scenario(
    res: Result<ChannelDrive, CueingError>,
    opts: &ReadOptions,
    n_lines: usize,
) -> Result<(), TestCaseError> {
    match res {
        Ok(s) => {
            prop_assert!(s.len() >= 2 && s.len() <= opts.max_samples, "{}", s.len());
            prop_assert!(s.t().iter().all(|v| v.is_finite()));
            prop_assert!(
                s.t().windows(2).all(|w| w[1] > w[0]),
                "times not increasing"
            );
            prop_assert!(s.a().iter().all(|v| v.is_finite()));
            prop_assert!(s.w().iter().all(|v| v.is_finite()));
            if let Some(th) = s.tilt() {
                prop_assert!(th.iter().all(|v| v.is_finite()));
            }
            prop_assert!(
                guarded_forces_finite(&s),
                "f_x after the plausibility guard"
            );
            prop_assert!(s.samples().all(|v| v.validate().is_ok()));
            prop_assert!(s.warnings().len() <= MAX_GAP_WARNINGS + 2);
        }
        Err(e) => {
            let msg = e.to_string();
            prop_assert!(!msg.is_empty() && msg.len() < 1000, "{msg}");
            let line = match &e {
                CueingError::Csv { line, .. }
                | CueingError::CsvHeader { line, .. }
                | CueingError::CsvGap { line, .. }
                | CueingError::CsvTooLong { line, .. } => Some(*line),
                CueingError::InvalidScenario { .. } => None,
                e => return Err(TestCaseError::fail(format!("unexpected error {e:?}"))),
            };
            if let Some(line) = line {
                prop_assert!(line >= 1 && line as usize <= n_lines + 1, "{msg}");
            }
        }
    }
    Ok(())
}

fn read_bytes(bytes: &[u8], dt: f64, opts: &ReadOptions) -> Result<(), TestCaseError> {
    let text = String::from_utf8_lossy(bytes);
    let res = longitudinal(&text, dt, "fuzz", opts);
    check_scenario(res, opts, text.lines().count())
}

/// The TOML readers: parse, validate, and a validated configuration survives a round trip.
fn check_toml(text: &str) -> Result<(), TestCaseError> {
    match CueingConfig::from_toml_str(text) {
        Ok(c) => {
            if c.validate().is_ok() {
                let back = CueingConfig::from_toml_str(&c.to_toml_string());
                prop_assert_eq!(back.ok(), Some(c));
            }
        }
        Err(e) => prop_assert!(!e.to_string().is_empty()),
    }
    match WashoutConfig::from_toml_str(text) {
        Ok(c) => {
            if c.validate().is_ok() {
                let back = WashoutConfig::from_toml_str(&c.to_toml_string());
                prop_assert_eq!(back.ok(), Some(c));
            }
        }
        Err(e) => prop_assert!(!e.to_string().is_empty()),
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn csv_random_bytes(bytes in prop::collection::vec(any::<u8>(), 0..400), dt in dt()) {
        read_bytes(&bytes, dt, &ReadOptions::default())?;
        // The same bytes behind a valid header, so that the row parser sees them too.
        let mut with_header = b"t,a_x,w_pitch\n".to_vec();
        with_header.extend_from_slice(&bytes);
        read_bytes(&with_header, dt, &ReadOptions::default())?;
    }

    #[test]
    fn csv_random_tokens(toks in prop::collection::vec(any::<Index>(), 0..80), dt in dt()) {
        let mut text = String::from("t,a_x,w_pitch,theta\n");
        for k in toks {
            text.push_str(TOKENS[k.index(TOKENS.len())]);
        }
        read_bytes(text.as_bytes(), dt, &ReadOptions::default())?;
    }

    #[test]
    fn csv_valid_files_are_read(csv in valid_csv(), dt in dt()) {
        // Unmutated valid files are accepted (rows at most 50 ms apart, well below max_gap).
        let res = longitudinal(&csv, dt, "valid", &ReadOptions::default());
        prop_assert!(res.is_ok() || matches!(res, Err(CueingError::InvalidScenario { .. })),
            "{:?}", res.err());
        check_scenario(res, &ReadOptions::default(), csv.lines().count())?;
    }

    #[test]
    fn csv_mutated_files(
        csv in valid_csv(),
        muts in prop::collection::vec(mutation(), 1..8),
        opts in options(),
        dt in dt(),
    ) {
        let bytes = apply(csv.into_bytes(), &muts);
        read_bytes(&bytes, dt, &opts)?;
    }

    #[test]
    fn csv_extreme_time_stamps(
        t0 in prop_oneof![Just(0.0), Just(-1e300), Just(1.7e9), Just(1e12), -1e6f64..1e6],
        log_steps in prop::collection::vec(prop_oneof![4 => -4.0f64..4.0, 1 => -320.0f64..308.0], 1..5),
        opts in prop_oneof![
            Just(ReadOptions::default()),
            Just(ReadOptions::default().with_max_gap(f64::INFINITY)),
            Just(ReadOptions::default().with_max_gap(f64::INFINITY).with_max_samples(2_000_000)),
        ],
    ) {
        let mut text = String::from("t,a_x,w_pitch\n");
        let mut t = t0;
        text.push_str(&format!("{t},1,0\n"));
        for l in log_steps {
            t += 10f64.powf(l);
            text.push_str(&format!("{t},-1,0\n"));
        }
        let res = longitudinal(&text, 0.01, "times", &opts);
        check_scenario(res, &opts, text.lines().count())?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, failure_persistence: None, ..ProptestConfig::default() })]

    /// The file reader: the same mutations, plus invalid UTF-8 reaching the disk.
    #[test]
    fn csv_mutated_files_on_disk(
        csv in valid_csv(),
        muts in prop::collection::vec(mutation(), 0..6),
        seed in any::<u64>(),
    ) {
        let bytes = apply(csv.into_bytes(), &muts);
        let dir = std::env::temp_dir().join(format!("mca-fuzz-readers-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!("f{seed}.csv"));
        std::fs::write(&path, &bytes).unwrap();
        let opts = ReadOptions::default();
        let res = longitudinal_file(&path, 0.01, &opts);
        let _ = std::fs::remove_file(&path);
        let n_lines = bytes.split(|&b| b == b'\n').count();
        check_scenario(res, &opts, n_lines)?;
    }
}

fn cueing_toml() -> String {
    CueingConfig::default().to_toml_string()
}

fn washout_toml() -> String {
    WashoutConfig::default().to_toml_string()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn toml_random_bytes(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        check_toml(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn toml_mutated_files(
        washout in any::<bool>(),
        muts in prop::collection::vec(mutation(), 1..8),
    ) {
        let base = if washout { washout_toml() } else { cueing_toml() };
        let bytes = apply(base.into_bytes(), &muts);
        check_toml(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn toml_numbers_at_the_edges(
        washout in any::<bool>(),
        line in any::<Index>(),
        value in prop_oneof![
            Just("nan".to_string()), Just("inf".to_string()), Just("-inf".to_string()),
            Just("1e308".to_string()), Just("-1e308".to_string()), Just("5e-324".to_string()),
            Just("0".to_string()), Just("-0.0".to_string()), Just("9223372036854775807".to_string()),
            Just("-9223372036854775808".to_string()), Just("18446744073709551615".to_string()),
            any::<i64>().prop_map(|v| v.to_string()),
            any::<f64>().prop_map(|v| format!("{v:?}")),
        ],
    ) {
        // Replace the value of one `key = value` line.
        let base = if washout { washout_toml() } else { cueing_toml() };
        let mut lines: Vec<String> = base.lines().map(str::to_string).collect();
        let assignments: Vec<usize> =
            (0..lines.len()).filter(|&i| lines[i].contains(" = ")).collect();
        let i = assignments[line.index(assignments.len())];
        let key = lines[i].split(" = ").next().unwrap().to_string();
        lines[i] = format!("{key} = {value}");
        check_toml(&lines.join("\n"))?;
    }
}

#[test]
fn toml_deep_nesting_is_an_error_not_a_stack_overflow() {
    for depth in [10, 100, 1000, 20_000] {
        let arrays = format!("np = {}{}\n", "[".repeat(depth), "]".repeat(depth));
        let tables = format!("np = {}1{}\n", "{a = ".repeat(depth), "}".repeat(depth));
        let dotted = format!("{} = 1\n", vec!["a"; depth].join("."));
        for text in [arrays, tables, dotted] {
            assert!(CueingConfig::from_toml_str(&text).is_err());
            assert!(WashoutConfig::from_toml_str(&text).is_err());
        }
    }
}

#[test]
fn defaults_round_trip() {
    let c = CueingConfig::from_toml_str(&cueing_toml()).unwrap();
    assert_eq!(c, CueingConfig::default());
    assert!(c.validate().is_ok());
    let w = WashoutConfig::from_toml_str(&washout_toml()).unwrap();
    assert_eq!(w, WashoutConfig::default());
    assert!(w.validate().is_ok());
}

// ---- All the motion columns (`ColumnSet::Motion`): `Recording::from_csv_*`. ----

use mca_cueing::{Channel, Recording};

/// Whether every tilt-coordinated specific force `f = a + g·θ` of `s` is finite once the
/// default plausibility guard has passed the sample: the readers keep any finite angle
/// (`-2.46e307` rad is a finite value), and the specific force is formed after the guard
/// (`mca_cueing::scenario`), which bounds the angle first.
fn guarded_forces_finite(s: &ChannelDrive) -> bool {
    let mut guard = SampleGuard::new(Plausibility::default());
    s.samples().all(|v| {
        let (g, _) = guard.guard(&v);
        g.specific_force().is_finite()
    })
}

/// The properties of one 6-DoF reader call on a file of `n_lines` lines: those of
/// [`check_scenario`], for every column and both tilt-coordinated specific forces.
fn check_motion(
    res: Result<Recording, CueingError>,
    opts: &ReadOptions,
    n_lines: usize,
) -> Result<(), TestCaseError> {
    match res {
        Ok(s) => {
            let n = s.len();
            prop_assert!(n >= 2 && n <= opts.max_samples, "{n}");
            prop_assert!(
                s.t().windows(2).all(|w| w[1] > w[0]),
                "times not increasing"
            );
            for i in 0..3 {
                prop_assert_eq!(s.a(i).len(), n);
                prop_assert_eq!(s.w(i).len(), n);
                prop_assert!(s.a(i).iter().chain(s.w(i)).all(|v| v.is_finite()));
                if let Some(att) = s.att(i) {
                    prop_assert_eq!(att.len(), n);
                    prop_assert!(att.iter().all(|v| v.is_finite()));
                }
            }
            prop_assert!(s.samples().all(|v| v.validate().is_ok()));
            prop_assert!(s.warnings().len() <= MAX_GAP_WARNINGS + 2);
            for c in Channel::ALL {
                let projected = s.channel(c);
                prop_assert!(projected.is_ok());
                prop_assert!(
                    guarded_forces_finite(&projected.unwrap()),
                    "the {c} channel's specific force after the plausibility guard"
                );
            }
        }
        Err(e) => {
            let msg = e.to_string();
            prop_assert!(!msg.is_empty() && msg.len() < 1000, "{msg}");
            let line = match &e {
                CueingError::Csv { line, .. }
                | CueingError::CsvHeader { line, .. }
                | CueingError::CsvGap { line, .. }
                | CueingError::CsvTooLong { line, .. } => Some(*line),
                CueingError::InvalidScenario { .. } => None,
                e => return Err(TestCaseError::fail(format!("unexpected error {e:?}"))),
            };
            if let Some(line) = line {
                prop_assert!(line >= 1 && line as usize <= n_lines + 1, "{msg}");
            }
        }
    }
    Ok(())
}

fn read_motion_bytes(bytes: &[u8], dt: f64, opts: &ReadOptions) -> Result<(), TestCaseError> {
    let text = String::from_utf8_lossy(bytes);
    let res = Recording::from_csv_str_with(&text, dt, "fuzz", opts);
    check_motion(res, opts, text.lines().count())
}

/// Tokens of the 6-DoF header.
const MOTION_TOKENS: &[&str] = &[
    "a_y",
    "a_z",
    "w_roll",
    "w_yaw",
    "phi",
    "psi",
    "t,a_y,phi\n",
    "t,a_z\n",
    ",phi",
    ",a_y",
];

/// A valid 6-DoF recording: a random non-empty subset of the nine motion columns in a random
/// order, 2–40 rows.
fn valid_motion_csv() -> impl Strategy<Value = String> {
    (
        Just(mca_cueing::recording::MOTION_COLUMNS.to_vec()).prop_shuffle(),
        prop::collection::vec(any::<bool>(), 9),
        prop::collection::vec(
            (0.001f64..0.05, prop::collection::vec(-5.0f64..5.0, 9)),
            2..40,
        ),
    )
        .prop_map(|(order, keep, rows)| {
            let all = mca_cueing::recording::MOTION_COLUMNS;
            let kept = |c: &str| {
                let i = all.iter().position(|k| *k == c).unwrap();
                i == 0 || keep[i - 1] || (i == 1 && keep.iter().all(|k| !k))
            };
            let cols: Vec<&str> = order.into_iter().filter(|c| kept(c)).collect();
            let mut s = cols.join(",") + "\n";
            let mut t = 0.0;
            for (dt, vals) in rows {
                let fields: Vec<String> = cols
                    .iter()
                    .map(|c| {
                        let i = all.iter().position(|k| k == c).unwrap();
                        if i == 0 {
                            t.to_string()
                        } else {
                            (vals[i - 1] * 0.1).to_string()
                        }
                    })
                    .collect();
                s += &(fields.join(",") + "\n");
                t += dt;
            }
            s
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn motion_csv_random_bytes(bytes in prop::collection::vec(any::<u8>(), 0..400), dt in dt()) {
        read_motion_bytes(&bytes, dt, &ReadOptions::default())?;
        let mut with_header = b"t,a_x,a_y,a_z,w_roll,w_pitch,w_yaw,phi,theta,psi\n".to_vec();
        with_header.extend_from_slice(&bytes);
        read_motion_bytes(&with_header, dt, &ReadOptions::default())?;
    }

    #[test]
    fn motion_csv_random_tokens(toks in prop::collection::vec(any::<Index>(), 0..80), dt in dt()) {
        let mut text = String::from("t,a_y,phi,a_x,theta\n");
        for k in toks {
            let i = k.index(TOKENS.len() + MOTION_TOKENS.len());
            text.push_str(if i < TOKENS.len() { TOKENS[i] } else { MOTION_TOKENS[i - TOKENS.len()] });
        }
        read_motion_bytes(text.as_bytes(), dt, &ReadOptions::default())?;
    }

    #[test]
    fn motion_csv_mutated_files(
        csv in valid_motion_csv(),
        muts in prop::collection::vec(mutation(), 0..8),
        opts in options(),
        dt in dt(),
    ) {
        let bytes = apply(csv.into_bytes(), &muts);
        read_motion_bytes(&bytes, dt, &opts)?;
    }

    /// Arbitrary mutations of longitudinal files: whatever the longitudinal columns accept, all
    /// the motion columns accept too, and the longitudinal channel is the same drive.
    #[test]
    fn motion_csv_reads_longitudinal_files_alike(
        csv in valid_csv(),
        muts in prop::collection::vec(mutation(), 0..6),
        opts in options(),
        dt in dt(),
    ) {
        let bytes = apply(csv.into_bytes(), &muts);
        let text = String::from_utf8_lossy(&bytes);
        let six = Recording::from_csv_str_with(&text, dt, "f", &opts);
        if let Ok(old) = longitudinal(&text, dt, "f", &opts) {
            let six = six.map_err(|e| TestCaseError::fail(e.to_string()))?;
            prop_assert_eq!(six.channel(Channel::Longitudinal).ok(), Some(old));
        } else {
            check_motion(six, &opts, text.lines().count())?;
        }
    }
}

/// The case the mutation fuzzer found (2026-12-25): a pitch angle of −2.46·10³⁰⁷ rad is finite,
/// so both readers keep it, and `a_x + g θ` of the raw sample overflows; the plausibility guard
/// bounds the angle to ±θ_max first, so the specific force the closed loops use is finite.
#[test]
fn a_huge_finite_angle_is_kept_by_the_readers_and_bounded_by_the_guard() {
    let csv = "t,a_x,w_pitch,theta\n0,0,0,0\n0.01,0,0,-0.2462488785721e308\n0.02,0,0,0\n";
    let long = longitudinal(csv, 0.01, "huge", &ReadOptions::default()).unwrap();
    let six = Recording::from_csv_str(csv, 0.01, "huge").unwrap();
    for s in [long, six.channel(Channel::Longitudinal).unwrap()] {
        let raw = s.samples().nth(1).unwrap();
        assert_eq!(raw.tilt, Some(-0.2462488785721e308));
        assert!(raw.specific_force().is_infinite());
        assert!(guarded_forces_finite(&s));
        let (g, clipped) = SampleGuard::new(Plausibility::default()).guard(&raw);
        assert!(clipped);
        assert_eq!(g.tilt, Some(-std::f64::consts::FRAC_PI_2));
    }
}
