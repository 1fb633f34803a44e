//! Estimates that hold: the up-front cost estimate of every command against a measured run of
//! the release binary, and three costly cases (`the_three_misses_are_refused`) refused
//! without `--allow-expensive`.
//!
//! The estimates are calibrated for the optimised binary, so these tests exist only in an
//! optimised build: `cargo test --release -p mca-cli --test cli estimates::` (`.ci/run` runs it after
//! the workspace tests). In a debug build this module is left out (`main.rs`).
//!
//! Each case runs the command with `MCA_ESTIMATE_FILE` (the estimate as JSON: seconds, bytes,
//! steps, samples) and checks
//! * the work the estimate assumed against what ran — the samples after resampling to `dt`
//!   and, where the command reports them, the controller steps — exactly;
//! * the time: measured (the smaller of the wall time and the CPU time over the threads the
//!   estimate assumed, so a loaded machine does not count) within `[estimate / 10,
//!   3 × estimate + 0.5 s]` — the estimates assume busy drives and active-set work (docs/cli.md),
//!   so smooth drives come in below them;
//! * the memory: the peak resident set within `[estimate / 10, 2 × estimate]`.

use mca_test_support::cli::{repo, temp_dir};
use mca_test_support::mca;
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

/// The time factor (see the module docs).
const SLOWER: f64 = 3.0;
const FASTER: f64 = 10.0;
/// Fixed slack of the time check (process start, reading, writing small files; s).
const SLACK: f64 = 0.5;

/// One estimate as the command recorded it.
#[derive(Debug)]
struct Est {
    seconds: f64,
    bytes: f64,
    steps: f64,
    samples: u64,
}

/// A finished run: status, stdout, stderr, measured time and memory, the recorded estimates.
#[derive(Debug)]
struct Run {
    code: i32,
    stdout: String,
    stderr: String,
    wall: f64,
    cpu: f64,
    rss: f64,
    estimates: Vec<Est>,
}

/// `utime + stime` (s) and `VmHWM` (bytes) of a running process, from /proc.
fn probe(pid: u32) -> Option<(f64, f64)> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // Fields after the command name in parentheses: state is field 3, utime 14, stime 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = 100.0; // USER_HZ on Linux
    let cpu = (f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?) / ticks;
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let hwm = status
        .lines()
        .find(|l| l.starts_with("VmHWM:"))?
        .split_whitespace()
        .nth(1)?
        .parse::<f64>()
        .ok()?
        * 1024.0;
    Some((cpu, hwm))
}

fn run(dir: &Path, args: &[&str]) -> Run {
    let est = dir.join(format!("estimate-{}.jsonl", args[0]));
    let _ = std::fs::remove_file(&est);
    let (out, err) = (dir.join("stdout"), dir.join("stderr"));
    let start = Instant::now();
    let mut child = mca!()
        .args(args)
        .env("MCA_ESTIMATE_FILE", &est)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out).unwrap())
        .stderr(std::fs::File::create(&err).unwrap())
        .spawn()
        .unwrap();
    let (mut cpu, mut rss) = (0.0f64, 0.0f64);
    let status = loop {
        if let Some((c, r)) = probe(child.id()) {
            cpu = cpu.max(c);
            rss = rss.max(r);
        }
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let wall = start.elapsed().as_secs_f64();
    let estimates = std::fs::read_to_string(&est)
        .unwrap_or_default()
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            Est {
                seconds: v["seconds"].as_f64().unwrap(),
                bytes: v["bytes"].as_f64().unwrap(),
                steps: v["steps"].as_f64().unwrap(),
                samples: v["samples"].as_u64().unwrap(),
            }
        })
        .collect();
    Run {
        code: status.code().expect("killed by a signal"),
        stdout: std::fs::read_to_string(&out).unwrap(),
        stderr: std::fs::read_to_string(&err).unwrap(),
        wall,
        cpu,
        rss,
        estimates,
    }
}

fn threads() -> f64 {
    std::env::var("RAYON_NUM_THREADS")
        .ok()
        .and_then(|s| s.parse::<usize>().ok())
        .filter(|&n| n > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())) as f64
}

/// Run `args`, expect status 0 and one estimate, and check time and memory against it
/// (`parallel`: the estimate assumed the worker threads). Returns the run.
fn holds(dir: &Path, args: &[&str], parallel: bool) -> Run {
    holds_with(dir, args, parallel, 0)
}

/// [`holds`] for a command whose honest exit status is `code` (e.g. 4: the washout's envelope
/// acted).
fn holds_with(dir: &Path, args: &[&str], parallel: bool, code: i32) -> Run {
    let r = run(dir, args);
    assert_eq!(r.code, code, "{args:?}: {}", r.stderr);
    assert_eq!(r.estimates.len(), 1, "{args:?}: {:?}", r.estimates);
    let e = &r.estimates[0];
    // No CPU time read (a process too short for the probe, or no /proc): the wall time.
    let cpu = if r.cpu > 0.0 {
        r.cpu / if parallel { threads() } else { 1.0 }
    } else {
        r.wall
    };
    let measured = r.wall.min(cpu);
    eprintln!(
        "{args:?}: estimate {:.3} s {:.0} MB, measured {measured:.3} s (wall {:.3}, cpu {:.3}) \
         {:.0} MB",
        e.seconds,
        e.bytes / 1e6,
        r.wall,
        r.cpu,
        r.rss / 1e6
    );
    assert!(
        measured <= SLOWER * e.seconds + SLACK,
        "{args:?}: measured {measured:.3} s, estimate {:.3} s",
        e.seconds
    );
    assert!(
        measured >= e.seconds / FASTER,
        "{args:?}: measured {measured:.3} s, estimate {:.3} s",
        e.seconds
    );
    if r.rss > 0.0 {
        assert!(
            r.rss <= 2.0 * e.bytes && r.rss >= e.bytes / 10.0,
            "{args:?}: peak RSS {:.0} MB, estimate {:.0} MB",
            r.rss / 1e6,
            e.bytes / 1e6
        );
    }
    r
}

/// Data rows of a CSV file (without `#` comments and the header).
fn rows(path: &Path) -> u64 {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .count() as u64
        - 1
}

/// A longitudinal recording `t,a_x,w_pitch` of `rows` rows `step` s apart: pseudo-random
/// values (a busy drive).
fn recording(path: &Path, rows: usize, step: f64) {
    let mut s = String::from("t,a_x,w_pitch\n");
    let mut x: u64 = 12345;
    let mut next = || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for k in 0..rows {
        let t = k as f64 * step;
        s.push_str(&format!("{t:.2},{:.2},{:.3}\n", 2.0 * next(), 0.1 * next()));
    }
    std::fs::write(path, s).unwrap();
}

/// A lateral recording `t,a_x,a_y,w_roll` of random rows 0.99 s apart (a sparse
/// recording): `rows` rows.
fn sparse_lateral(path: &Path, rows: usize) {
    let mut s = String::from("t,a_x,a_y,w_roll\n");
    let mut x: u64 = 777;
    let mut next = || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for k in 0..rows {
        s.push_str(&format!(
            "{:.2},0,{:.2},{:.3}\n",
            0.99 * k as f64,
            2.0 * next(),
            0.1 * next()
        ));
    }
    std::fs::write(path, s).unwrap();
}

/// Samples of [`sparse_lateral`]'s `rows` rows after resampling to 0.01 s (both ends kept).
fn resampled(rows: usize) -> u64 {
    (0.99 * (rows - 1) as f64 / 0.01).round() as u64 + 1
}

/// A smooth recording `t,a_x,w_pitch` of `rows` rows at 0.01 s.
fn smooth(path: &Path, rows: usize) {
    let mut s = String::from("t,a_x,w_pitch\n");
    for k in 0..rows {
        let t = k as f64 * 0.01;
        s.push_str(&format!(
            "{t:.2},{:.4},{:.4}\n",
            2.0 * (0.5 * t).sin(),
            0.05 * (0.3 * t).sin()
        ));
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn simulate_estimates_hold() {
    let d = temp_dir("simulate");
    let busy = d.join("busy.csv");
    recording(&busy, 1001, 0.99); // 98,902 samples at dt = 0.01
    let busy = busy.to_str().unwrap();
    let out = d.join("a");
    let r = holds(
        &d,
        &[
            "simulate",
            "--scenario",
            busy,
            "--out",
            out.to_str().unwrap(),
        ],
        false,
    );
    let e = &r.estimates[0];
    let n = rows(&out.join("trajectory.csv"));
    assert_eq!(e.samples, n, "{}", r.stderr);
    assert_eq!(e.steps, n as f64);
    // The preview MPC (the generic path at every step) on a smooth drive.
    let sm = d.join("smooth.csv");
    smooth(&sm, 20_001);
    let out = d.join("b");
    let cfg = repo("configs/preview-tuned.toml");
    let r = holds(
        &d,
        &[
            "simulate",
            "--config",
            cfg.to_str().unwrap(),
            "--scenario",
            sm.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        false,
    );
    assert_eq!(r.estimates[0].samples, rows(&out.join("trajectory.csv")));
    // The washout.
    let out = d.join("c");
    let r = holds(
        &d,
        &[
            "simulate",
            "--algorithm",
            "washout",
            "--scenario",
            busy,
            "--out",
            out.to_str().unwrap(),
        ],
        false,
    );
    assert_eq!(r.estimates[0].samples, rows(&out.join("trajectory.csv")));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn six_dof_estimates_hold() {
    let d = temp_dir("six");
    let out = d.join("a");
    let r = holds(
        &d,
        &[
            "simulate",
            "--channels",
            "all",
            "--scenario",
            "builtin-lap",
            "--out",
            out.to_str().unwrap(),
        ],
        false,
    );
    let e = &r.estimates[0];
    let n = rows(&out.join("trajectory-longitudinal.csv"));
    assert_eq!(e.samples, n);
    // Four channels, a step each per sample.
    assert_eq!(e.steps, 4.0 * n as f64);
    let out = d.join("b");
    // The washout's envelope acts on the built-in lap: status 4.
    let r = holds_with(
        &d,
        &[
            "compare",
            "--channels",
            "all",
            "--scenario",
            "builtin-lap",
            "--out",
            out.to_str().unwrap(),
        ],
        false,
        4,
    );
    assert_eq!(r.estimates[0].samples, n);
    let r = holds(
        &d,
        &[
            "bench",
            "--channels",
            "all",
            "--horizons",
            "570x18,1000x100",
            "--scenario",
            "builtin-lap",
            "--json",
        ],
        false,
    );
    assert!(r.estimates[0].steps > 0.0, "{}", r.stdout);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bench_and_export_estimates_hold() {
    let d = temp_dir("bench");
    let r = holds(
        &d,
        &[
            "bench",
            "--horizons",
            "570x18,2000x200",
            "--steps",
            "2000",
            "--json",
        ],
        false,
    );
    assert_eq!(r.estimates[0].steps, 4000.0);
    let r = holds(
        &d,
        &[
            "bench",
            "--reference",
            "preview",
            "--horizons",
            "570x18,1000x100",
            "--steps",
            "1500",
            "--json",
        ],
        false,
    );
    assert_eq!(r.estimates[0].steps, 3000.0);
    let out = d.join("x");
    let r = holds(
        &d,
        &[
            "export-qp",
            "--np",
            "1000",
            "--nc",
            "100",
            "--steps",
            "1000",
            "--out",
            out.to_str().unwrap(),
        ],
        false,
    );
    // A recording pass and a timing pass.
    assert_eq!(r.estimates[0].steps, 2000.0);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn tuning_estimates_hold() {
    let d = temp_dir("tune");
    let sp = d.join("sparse.csv");
    sparse_lateral(&sp, 302); // 29,900 samples at dt = 0.01
    let out = d.join("a");
    let r = holds(
        &d,
        &[
            "tune",
            "--tune",
            "weights",
            "--algo",
            "ga",
            "--pop",
            "4",
            "--iters",
            "1",
            "--channel",
            "lateral",
            "--scenario",
            sp.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        true,
    );
    // The samples after resampling to dt = 0.01 s, not the file's 302 rows.
    assert_eq!(r.estimates[0].samples, resampled(302), "{}", r.stderr);
    // The weights over smooth drives (the common case; the estimate's random-weight active-set
    // work makes it high here).
    let out = d.join("w");
    let train = repo("data/drives/train");
    holds(
        &d,
        &[
            "tune",
            "--tune",
            "weights",
            "--algo",
            "ga",
            "--pop",
            "6",
            "--iters",
            "1",
            "--scenario",
            train.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        true,
    );
    // The fidelity tuning of the horizons (lateral channel) and of the washout (yaw).
    let lap = repo("data/drives6/train");
    for (i, (target, channel)) in [("horizons", "lateral"), ("washout", "yaw")]
        .into_iter()
        .enumerate()
    {
        let out = d.join(format!("f{i}"));
        holds(
            &d,
            &[
                "tune",
                "--tune",
                target,
                "--algo",
                "ga",
                "--pop",
                "4",
                "--iters",
                "1",
                "--channel",
                channel,
                "--samples",
                "3000",
                "--scenario",
                lap.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
            true,
        );
    }
    // The paper's horizon tuning, a small space.
    let out = d.join("b");
    holds(
        &d,
        &[
            "tune",
            "--algo",
            "ga",
            "--pop",
            "6",
            "--iters",
            "2",
            "--np-max",
            "300",
            "--nc-max",
            "30",
            "--out",
            out.to_str().unwrap(),
        ],
        true,
    );
    let out = d.join("c");
    holds(
        &d,
        &[
            "study",
            "--runs",
            "1",
            "--pop",
            "4",
            "--iters",
            "2",
            "--np-max",
            "300",
            "--nc-max",
            "30",
            "--out",
            out.to_str().unwrap(),
        ],
        true,
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn compare_and_omct_estimates_hold() {
    let d = temp_dir("compare");
    let out = d.join("a");
    let drive = repo("data/drives/train/udds_stop_and_go.csv");
    let r = holds(
        &d,
        &[
            "compare",
            "--scenario",
            drive.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        false,
    );
    assert!(r.estimates[0].steps > 0.0);
    let out = d.join("b");
    holds(
        &d,
        &[
            "omct",
            "--frequencies",
            "0.5,2",
            "--out",
            out.to_str().unwrap(),
        ],
        true,
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// Three costly cases: each is refused up front without `--allow-expensive`.
#[test]
fn the_three_misses_are_refused() {
    let d = temp_dir("misses");
    let refused = |args: &[&str]| {
        let t = Instant::now();
        let r = run(&d, args);
        assert_eq!(r.code, 1, "{args:?}: {}", r.stderr);
        assert!(
            r.stderr.contains("refusing to start") && r.stderr.contains("--allow-expensive"),
            "{args:?}: {}",
            r.stderr
        );
        assert!(t.elapsed() < Duration::from_secs(20), "{args:?}");
        r
    };
    // 1. A 56 KB recording with a small preview configuration at dt = 1 ms (27,000 samples at
    //    Np = 2500, Nc = 250: measured 97 s; the old estimate said 1.4 s).
    let rec = d.join("rec56.csv");
    smooth(&rec, 2735);
    assert!(std::fs::metadata(&rec).unwrap().len() <= 60_000);
    let cfg = d.join("pv.toml");
    std::fs::write(
        &cfg,
        "dt = 0.001\nnp = 2500\nnc = 250\nreference = \"preview\"\nexcess_above = \"off\"\ntransient_hz = \"off\"\n",
    )
    .unwrap();
    let (rec, cfg) = (rec.to_str().unwrap(), cfg.to_str().unwrap());
    let out = d.join("o");
    let out = out.to_str().unwrap();
    refused(&["simulate", "--config", cfg, "--scenario", rec, "--out", out]);
    refused(&[
        "bench",
        "--config",
        cfg,
        "--horizons",
        "2500x250",
        "--steps",
        "30000",
    ]);
    // The same preview controller as the 6-DoF longitudinal channel (the others at their
    // defaults, dt = 1 ms).
    let six = d.join("pv6.toml");
    std::fs::write(
        &six,
        "[longitudinal]\ndt = 0.001\nnp = 2500\nnc = 250\nreference = \"preview\"\n\
         excess_above = \"off\"\n[lateral]\ndt = 0.001\n[vertical]\ndt = 0.001\n[yaw]\n\
         dt = 0.001\n",
    )
    .unwrap();
    let six = six.to_str().unwrap();
    for cmd in ["simulate", "compare"] {
        refused(&[
            cmd,
            "--channels",
            "all",
            "--config",
            six,
            "--scenario",
            rec,
            "--out",
            out,
        ]);
    }
    refused(&[
        "bench",
        "--channels",
        "all",
        "--config",
        six,
        "--horizons",
        "2500x250",
        "--scenario",
        rec,
    ]);
    // 2. configs/preview-tuned.toml: about 50 µs a step (the old estimate: 1.7 µs).
    let r = run(
        &d,
        &[
            "bench",
            "--config",
            repo("configs/preview-tuned.toml").to_str().unwrap(),
            "--horizons",
            "570x18",
            "--steps",
            "1000",
            "--json",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let per_step = r.estimates[0].seconds / r.estimates[0].steps;
    assert!(per_step > 30e-6, "{per_step} s per step");
    // 3. The sparse recording (rows 0.99 s apart, ~1 M samples after resampling) in a lateral
    //    weight tuning: measured 80–137 s; the old estimate said 15.8 s.
    let sp = d.join("sparse.csv");
    sparse_lateral(&sp, 10_102);
    assert!(std::fs::metadata(&sp).unwrap().len() <= 1_000_000);
    let r = refused(&[
        "tune",
        "--tune",
        "weights",
        "--algo",
        "ga",
        "--pop",
        "4",
        "--iters",
        "1",
        "--channel",
        "lateral",
        "--scenario",
        sp.to_str().unwrap(),
        "--out",
        out,
    ]);
    assert_eq!(r.estimates[0].samples, resampled(10_102), "{}", r.stderr);
    let _ = std::fs::remove_dir_all(&d);
}
