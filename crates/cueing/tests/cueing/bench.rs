//! The benches and the QP export (`mca_cueing::bench`): a bench row's safety counts are those of
//! an independent run of the same controller over the same drive (for the 6-DoF bench the
//! warm-up and the reset leave no trace), its timing is ordered, its pass follows the drive's
//! length; the export's QPs are the ones the controller solved (each recorded solution is
//! feasible and its objective is `½ zᵀHz + gᵀz`, recomputed here from the exported arrays), the
//! reduced export is the full one's rows; the `.npy` files follow the format's layout; the
//! flags' checks name the flag.

use super::sixdof_bench::{N, cfg, spiky};
use mca_cueing::Recording;
use mca_cueing::bench::{
    self, BenchPass, BenchPhase, BenchProgress, ExportMeta, NpyArray, QpBenchPlan, QpExport,
    SixDofRow,
};
use mca_cueing::channel::Channel;
use mca_cueing::error::HorizonsFault;
use mca_cueing::sixdof;
use mca_cueing::{ChannelDrive, CueingConfig, CueingError, ValidatedConfig, simulate};

/// Records the passes and counts the steps it is told about.
#[derive(Default)]
struct Log {
    setups: Vec<String>,
    passes: Vec<(BenchPhase, String, usize)>,
    steps: Vec<usize>,
}

impl BenchProgress for Log {
    fn setup(&mut self, text: &str) {
        self.setups.push(text.to_string());
    }
    fn pass(&mut self, phase: BenchPhase, text: &str, steps: usize) {
        self.passes.push((phase, text.to_string(), steps));
        self.steps.push(0);
    }
    fn step(&mut self) {
        *self.steps.last_mut().unwrap() += 1;
    }
}

#[test]
fn six_dof_bench_counts_equal_an_independent_run() {
    let (cfg, drive) = (cfg(), spiky());
    let pass = BenchPass::over(None, 200, &drive).unwrap();
    let mut log = Log::default();
    let row = bench::bench_six_dof(&cfg, &drive, pass, &mut log).unwrap();
    let run = sixdof::simulate(&cfg, &drive).unwrap();
    let sum = |f: fn(&mca_cueing::Metrics) -> usize| -> usize {
        Channel::ALL.iter().map(|&c| f(run.metrics(c))).sum()
    };
    let counts = (
        row.infeasible_steps,
        row.envelope_steps,
        row.implausible_samples,
        row.leg_violations,
        row.cartesian_violations,
    );
    let independent = (
        sum(|m| m.infeasible_steps),
        sum(|m| m.envelope_steps),
        sum(|m| m.implausible_samples),
        run.leg_violations,
        run.cartesian_violations,
    );
    assert_eq!(counts, independent);
    // The three spikes are each flagged once, on their own channel.
    assert_eq!(row.implausible_samples, 3);
    assert_eq!(
        (row.np, row.nc, row.steps, row.warmup, row.scenario.as_str()),
        (60, 3, N, 200, "spiky")
    );
    assert_eq!(log.setups, ["bench: setting up Np=60 Nc=3"]);
    assert_eq!(
        log.passes,
        [
            (
                BenchPhase::Warmup,
                "bench: Np=60 Nc=3 warm-up step".into(),
                200
            ),
            (BenchPhase::Timed, "bench: Np=60 Nc=3 step".into(), N)
        ]
    );
    assert_eq!(log.steps, [200, N]);
}

#[test]
fn six_dof_row_timing_is_ordered_and_names_every_channel() {
    let (cfg, drive) = (cfg(), spiky());
    let pass = BenchPass::over(Some(120), 30, &drive).unwrap();
    let row = bench::bench_six_dof(&cfg, &drive, pass, &mut ()).unwrap();
    let t = row.timing;
    assert!(0.0 < t.median_us && t.median_us <= t.p90_us, "{t:?}");
    assert!(t.p90_us <= t.p99_us && t.p99_us <= t.max_us, "{t:?}");
    let names: Vec<_> = row.channel_median_us.keys().copied().collect();
    let mut expected: Vec<_> = Channel::ALL.iter().map(|c| c.name()).collect();
    expected.sort_unstable();
    assert_eq!(names, expected);
    // A channel's step is part of the whole step, and they all run in it.
    let channels: f64 = row.channel_median_us.values().sum();
    assert!(channels <= t.max_us * 4.0, "{row:?}");
    assert!(row.setup_ms > 0.0);
    let l = cfg.channel(Channel::Longitudinal);
    assert_eq!(
        (row.solver, row.reference),
        (l.solver().as_str(), l.reference().as_str())
    );
    // The JSON line: flat timing, every field named.
    let v = serde_json::to_value(&row).unwrap();
    for k in ["median_us", "p90_us", "p99_us", "max_us", "steps", "warmup"] {
        assert!(v.get(k).is_some(), "{k} missing from {v}");
    }
    assert_eq!(v["steps"], 120);
    // The table line has one column per header column.
    let header = SixDofRow::table_header(pass, &drive, &cfg);
    let columns = header
        .split("  (")
        .next()
        .unwrap()
        .split_whitespace()
        .count();
    assert_eq!(columns, 11 + 5, "{header}"); // `setup ms` and the four timings are two words
    let line = row.table_line();
    assert_eq!(line.split_whitespace().count(), 11, "{line}");
    let long = format!("{:.2}", row.channel_median_us["longitudinal"]);
    assert_eq!(
        line.split_whitespace().nth(7),
        Some(long.as_str()),
        "{line}"
    );
    assert!(
        header.ends_with(
            "(120 steps after 30 warm-up on spiky, native solver, decay-next reference)"
        ),
        "{header}"
    );
}

#[test]
fn bench_pass_follows_the_drive() {
    let drive = spiky();
    assert_eq!(
        BenchPass::over(None, 10, &drive).unwrap(),
        BenchPass {
            steps: N,
            warmup: 10
        }
    );
    assert_eq!(BenchPass::over(Some(N), N + 5, &drive).unwrap().warmup, N);
    let e = BenchPass::over(Some(N + 1), 0, &drive).unwrap_err();
    assert!(
        matches!(&e, CueingError::BenchSteps { steps, samples, scenario }
            if (*steps, *samples, scenario.as_str()) == (N + 1, N, "spiky")),
        "{e:?}"
    );
    assert!(
        e.to_string()
            .starts_with("--steps 301 exceeds the 300 samples of spiky")
    );
}

/// The default longitudinal configuration at horizons `np`, `nc`.
fn qp_cfg(np: usize, nc: usize) -> ValidatedConfig {
    CueingConfig::default()
        .validate()
        .unwrap()
        .with_horizons(np, nc)
        .unwrap()
}

/// A 6 s longitudinal drive of strong braking and accelerating with one implausible spike
/// (`a_x = 1e3` at t = 1 s, clipped by the plausibility guard).
fn qp_drive() -> ChannelDrive {
    let mut csv = String::from("t,a_x,w_pitch\n");
    for k in 0..=600 {
        let t = k as f64 * 0.01;
        let a = if k == 100 { 1e3 } else { 6.0 * (1.3 * t).sin() };
        csv.push_str(&format!("{t},{a},{}\n", 0.05 * (0.7 * t).cos()));
    }
    Recording::from_csv_str(&csv, 0.01, "qp-drive")
        .and_then(|r| r.channel(Channel::Longitudinal))
        .unwrap()
}

#[test]
fn qp_bench_counts_equal_an_independent_run() {
    let (cfg, drive) = (qp_cfg(60, 3), qp_drive());
    let steps = 450;
    let mut log = Log::default();
    let row = bench::bench_qp(&cfg, &drive, steps, &mut log).unwrap();
    let run = simulate(&cfg, &drive.truncated(steps).unwrap()).unwrap();
    let m = &run.metrics;
    assert_eq!(
        row.fallbacks(),
        (m.infeasible_steps, m.envelope_steps, m.implausible_samples)
    );
    assert_eq!(row.implausible_samples, 1);
    assert_eq!((row.np, row.nc, row.steps), (60, 3, steps));
    // The QP's sizes are the controller's.
    let mpc = mca_cueing::MpcCueing::new(&cfg).unwrap();
    let qp = mpc.condensed();
    assert_eq!((row.n, row.m), (qp.num_variables(), qp.num_constraints()));
    assert_eq!(row.m_solver, mpc.kept_rows().unwrap().len());
    assert!(row.m_solver < row.m, "{row:?}");
    let t = (row.median_us, row.p99_us, row.max_us);
    assert!(0.0 < t.0 && t.0 <= t.1 && t.1 <= t.2, "{t:?}");
    assert_eq!(log.setups, ["bench: setting up Np=60 Nc=3"]);
    let timed = (
        BenchPhase::Timed,
        "bench: Np=60 Nc=3 step".to_string(),
        steps,
    );
    assert_eq!(log.passes, [timed]);
    assert_eq!(log.steps, [steps]);
    // The JSON line's fields, in order.
    let json = serde_json::to_string(&row).unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["m_solver"], row.m_solver);
    assert!(json.starts_with("{\"np\":60,\"nc\":3,\"n\":"), "{json}");
    assert!(json.ends_with("\"implausible_samples\":1}"), "{json}");
    // More steps than the drive has.
    let e = bench::bench_qp(&cfg, &drive, 602, &mut ()).unwrap_err();
    assert!(
        matches!(&e, CueingError::BenchSteps { steps: 602, samples: 601, scenario } if scenario == "qp-drive"),
        "{e:?}"
    );
}

#[test]
fn qp_table_lines_match_the_header() {
    let cfg = qp_cfg(40, 2);
    let row = bench::bench_qp(&cfg, &qp_drive(), 30, &mut ()).unwrap();
    let header = bench::QpRow::table_header(30, &cfg);
    assert!(
        header.ends_with("(30 steps, native solver, decay-next reference)"),
        "{header}"
    );
    let line = row.table_line();
    let cells: Vec<&str> = line.split_whitespace().collect();
    assert_eq!(cells.len(), 10, "{line}");
    assert_eq!(
        cells[..5],
        [
            "40",
            "2",
            &row.n.to_string(),
            &row.m.to_string(),
            &row.m_solver.to_string()
        ]
    );
    // The header's columns end where the line's do (right-aligned).
    let width = header.split("  (").next().unwrap().len();
    assert_eq!(line.len(), width, "{header}\n{line}");
}

#[test]
fn horizons_parse_and_name_what_is_wrong() {
    assert_eq!(
        bench::parse_horizons("300x3, 450X9 ,2x2").unwrap(),
        [(300, 3), (450, 9), (2, 2)]
    );
    for (text, pair, fault, message) in [
        (
            "60y3",
            "60y3",
            HorizonsFault::NotAPair,
            "--horizons: `60y3` is not of the form NPxNC",
        ),
        (
            "60x3,ax3",
            "ax3",
            HorizonsFault::BadNp,
            "--horizons: bad Np `a` in `ax3`",
        ),
        (
            "60x",
            "60x",
            HorizonsFault::BadNc,
            "--horizons: bad Nc `` in `60x`",
        ),
        (
            "0x0",
            "0x0",
            HorizonsFault::Zero,
            "--horizons: `0x0`: a horizon must be ≥ 1",
        ),
        (
            "3x5",
            "3x5",
            HorizonsFault::NcAboveNp { np: 3, nc: 5 },
            "--horizons: `3x5`: Nc = 5 exceeds Np = 3 (the control horizon must not exceed the prediction horizon)",
        ),
    ] {
        let e = bench::parse_horizons(text).unwrap_err();
        assert!(
            matches!(&e, CueingError::Horizons { pair: p, fault: f } if p == pair && *f == fault),
            "{text}: {e:?}"
        );
        assert_eq!(e.to_string(), message);
    }
}

#[test]
fn qp_bench_plan_checks_the_flags_in_order() {
    let plan = QpBenchPlan::new("builtin", None, None, None).unwrap();
    assert_eq!(
        plan.horizons,
        bench::parse_horizons(bench::LONGITUDINAL_HORIZONS).unwrap()
    );
    assert_eq!(plan.steps, mca_cueing::recording::builtin_len(0.01));
    assert_eq!(plan.steps_at(0.01).unwrap(), plan.steps);
    // The default steps do not fit the built-in drive at a larger dt: refused, not capped.
    assert!(matches!(
        plan.steps_at(0.02),
        Err(CueingError::BuiltinSteps {
            steps: 3501,
            samples: 1751,
            ..
        })
    ));
    let plan = QpBenchPlan::new("builtin", None, Some("60x3"), Some(100)).unwrap();
    assert_eq!(
        (plan.horizons.as_slice(), plan.steps_at(0.02).unwrap()),
        (&[(60, 3)][..], 100)
    );
    // The drive is checked first, then --samples, --horizons, --steps.
    let e = QpBenchPlan::new("a.csv", Some(3), Some("bad"), Some(0)).unwrap_err();
    assert!(
        matches!(&e, CueingError::BenchScenario { scenario } if scenario == "a.csv"),
        "{e:?}"
    );
    let e = QpBenchPlan::new("builtin", Some(3), Some("bad"), Some(0)).unwrap_err();
    assert!(matches!(e, CueingError::BenchSamples), "{e:?}");
    let e = QpBenchPlan::new("builtin", None, Some("bad"), Some(0)).unwrap_err();
    assert!(matches!(e, CueingError::Horizons { .. }), "{e:?}");
    let e = QpBenchPlan::new("builtin", None, Some("6x3"), Some(0)).unwrap_err();
    assert!(matches!(e, CueingError::StepsZero), "{e:?}");
    assert_eq!(e.to_string(), "--steps must be ≥ 1");
}

#[test]
fn warmup_note_says_when_the_warmup_was_shortened() {
    let drive = spiky();
    let pass = BenchPass::over(None, N + 5, &drive).unwrap();
    assert_eq!(
        pass.warmup_note(N + 5, &drive).unwrap(),
        "note: --warmup 305: the warm-up runs over the start of the drive, so it is 300 steps (the 300 samples of spiky)"
    );
    let pass = BenchPass::over(None, N, &drive).unwrap();
    assert_eq!(pass.warmup_note(N, &drive), None);
}

/// `z` of step `k` of an export.
fn row_of(v: &[f64], k: usize, width: usize) -> &[f64] {
    &v[k * width..(k + 1) * width]
}

#[test]
fn exported_qps_are_the_ones_solved() {
    let (cfg, drive) = (qp_cfg(60, 3), qp_drive());
    let steps = 300;
    let mut log = Log::default();
    let x = QpExport::record(&cfg, &drive, steps, false, &mut log).unwrap();
    let (n, m) = (x.n, x.rows.len());
    assert_eq!((m, x.m_full), (x.m_full, 255));
    assert_eq!(x.rows, (0..m).collect::<Vec<_>>());
    assert_eq!(
        (x.h.len(), x.a.len(), x.g.len(), x.lo.len()),
        (n * n, m * n, steps * n, steps * m)
    );
    assert_eq!((x.step_us.len(), x.steps()), (steps, steps));
    assert!(x.step_us.iter().all(|&t| t > 0.0));
    let run = simulate(&cfg, &drive.truncated(steps).unwrap()).unwrap();
    let mm = &run.metrics;
    assert_eq!(
        x.fallbacks(),
        (
            mm.infeasible_steps,
            mm.envelope_steps,
            mm.implausible_samples
        )
    );
    for k in (0..steps).filter(|k| !x.infeasible.contains(k)) {
        let (z, g) = (row_of(&x.z, k, n), row_of(&x.g, k, n));
        // The objective, from the exported H and g.
        let mut j = 0.0;
        for r in 0..n {
            let hz: f64 = (0..n).map(|c| x.h[r * n + c] * z[c]).sum();
            j += 0.5 * z[r] * hz + g[r] * z[r];
        }
        let tol = 1e-6 * (1.0 + j.abs());
        assert!(
            (j - x.objective[k]).abs() <= tol,
            "step {k}: {j} vs {}",
            x.objective[k]
        );
        // Feasible for the exported rows.
        for i in 0..m {
            let az: f64 = (0..n).map(|c| x.a[i * n + c] * z[c]).sum();
            let (lo, hi) = (x.lo[k * m + i], x.hi[k * m + i]);
            assert!(
                lo - 1e-6 <= az && az <= hi + 1e-6,
                "step {k}, row {i}: {lo} ≤ {az} ≤ {hi}"
            );
        }
    }
    assert_eq!(log.setups, ["export-qp: setting up Np=60 Nc=3"]);
    let texts: Vec<_> = log
        .passes
        .iter()
        .map(|p| (p.0, p.1.as_str(), p.2))
        .collect();
    assert_eq!(
        texts,
        [
            (BenchPhase::Recording, "export-qp: recording step", steps),
            (BenchPhase::Timed, "export-qp: timing step", steps)
        ]
    );
    // The reduced export: the same QPs on the rows the solver works on.
    let r = QpExport::record(&cfg, &drive, steps, true, &mut ()).unwrap();
    let mr = r.rows.len();
    assert!(
        mr < m && r.rows.windows(2).all(|w| w[0] < w[1]),
        "{:?}",
        r.rows
    );
    assert_eq!(
        (&r.h, &r.g, &r.z, &r.objective),
        (&x.h, &x.g, &x.z, &x.objective)
    );
    for (j, &i) in r.rows.iter().enumerate() {
        assert_eq!(row_of(&r.a, j, n), row_of(&x.a, i, n));
        for k in 0..steps {
            assert_eq!(
                (r.lo[k * mr + j], r.hi[k * mr + j]),
                (x.lo[k * m + i], x.hi[k * m + i])
            );
        }
    }
    let typed = r.meta(&cfg, &drive);
    assert_eq!((typed.m, typed.m_full, typed.reduced), (mr, 255, true));
    // The file is the typed report with its keys sorted (read from the text: a parsed map
    // would sort them anyway).
    let text = typed.to_json_pretty().unwrap();
    let keys: Vec<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix("  \"")?.split_once('"').map(|k| k.0))
        .collect();
    let mut sorted = keys.clone();
    sorted.sort_unstable();
    assert_eq!(keys.len(), 18, "{keys:?}");
    assert_eq!(keys, sorted);
    let meta: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(meta["problem"], ExportMeta::PROBLEM);
    assert_eq!(
        (meta["m"].as_u64(), meta["m_full"].as_u64()),
        (Some(mr as u64), Some(255))
    );
    assert_eq!(
        (meta["reduced"].as_bool(), meta["scenario"].as_str()),
        (Some(true), Some("qp-drive"))
    );
    assert_eq!(meta["config"]["np"], 60);
    let names: Vec<_> = r.arrays().unwrap().iter().map(|a| a.0).collect();
    assert_eq!(names, QpExport::FILES[..8]);
    let shapes: Vec<_> = r.arrays().unwrap().iter().map(|a| a.1.shape()).collect();
    assert_eq!(shapes[1], (mr, Some(n)));
    assert_eq!(shapes[6], (steps, None));
    let out = std::path::Path::new("out");
    assert_eq!(
        r.summary(&cfg, out),
        format!("exported {steps} QPs (n = {n}, m = {mr} of 255 rows) of Np=60 Nc=3 to out")
    );
}

/// The header text and the data of an `.npy` file, checked against the format's layout.
fn parse_npy(bytes: &[u8]) -> (String, Vec<f64>) {
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
    let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    assert_eq!((10 + len) % 64, 0, "the data starts 64-byte aligned");
    let header = std::str::from_utf8(&bytes[10..10 + len])
        .unwrap()
        .to_string();
    assert!(header.ends_with('\n'));
    let data = bytes[10 + len..]
        .chunks(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    (header, data)
}

#[test]
fn npy_files_round_trip() {
    let data = [1.0, -2.5, 3.0, f64::MAX, 5.0e-300, 6.0];
    let mut out = Vec::new();
    NpyArray::new(&data, 2, Some(3))
        .unwrap()
        .write_to(&mut out)
        .unwrap();
    let (header, back) = parse_npy(&out);
    assert_eq!(
        header.trim_end(),
        "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }"
    );
    assert_eq!(back, data);
    let mut one = Vec::new();
    NpyArray::new(&data[..1], 1, None)
        .unwrap()
        .write_to(&mut one)
        .unwrap();
    let (header, back) = parse_npy(&one);
    assert!(header.contains("'shape': (1,), }"), "{header}");
    assert_eq!(back, [1.0]);
    // An empty array, and a shape the data does not fill.
    let (header, back) = parse_npy(&{
        let mut e = Vec::new();
        NpyArray::new(&[], 0, Some(4))
            .unwrap()
            .write_to(&mut e)
            .unwrap();
        e
    });
    assert!(header.contains("(0, 4)") && back.is_empty(), "{header}");
    let e = NpyArray::new(&data, 4, Some(2)).unwrap_err();
    assert!(
        matches!(
            e,
            CueingError::NpyShape {
                values: 6,
                rows: 4,
                cols: Some(2)
            }
        ),
        "{e:?}"
    );
    assert!(NpyArray::new(&data, usize::MAX, Some(2)).is_err());
}

#[test]
fn six_dof_bench_sets_the_horizons_of_every_channel() {
    let cfg = sixdof::SixDofConfig::default()
        .with_horizons(40, 2)
        .validate()
        .unwrap();
    let drive = spiky();
    let pass = BenchPass::over(Some(10), 0, &drive).unwrap();
    let row = bench::bench_six_dof(&cfg, &drive, pass, &mut ()).unwrap();
    assert_eq!((row.np, row.nc, row.warmup), (40, 2, 0));
    assert!(Channel::ALL.iter().all(|&c| cfg.channel(c).np() == 40));
    assert_eq!(
        bench::parse_horizons(bench::SIX_DOF_HORIZONS)
            .unwrap()
            .len(),
        3
    );
}
