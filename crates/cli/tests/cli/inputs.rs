//! Bounded reads: every input file goes through one bounded reader
//! (`mca_cueing::input`): devices refused, FIFOs and process substitution read up to the cap,
//! files over the cap refused naming `--max-input-bytes`, files under it read as before.

use mca_test_support::cli::{code, stderr, temp_dir};
use mca_test_support::mca;
use std::io::Write;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

/// A CSV recording `t,a_x,w_pitch` of `rows` rows 0.02 s apart.
fn recording(path: &Path, rows: usize) {
    let mut s = String::from("t,a_x,w_pitch\n");
    for k in 0..rows {
        let t = k as f64 * 0.02;
        s.push_str(&format!(
            "{t},{},{}\n",
            (0.3 * t).sin(),
            0.01 * (0.7 * t).sin()
        ));
    }
    std::fs::write(path, s).unwrap();
}

/// The rows of a `trajectory.csv` without its timing column (`step_us`), which differs between
/// runs.
fn trajectory(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let skip = header.iter().position(|h| *h == "step_us").unwrap();
    text.lines()
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| *i != skip)
                .map(|(_, f)| f)
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect()
}

/// `mkfifo path`.
fn fifo(path: &Path) {
    let st = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(st.success(), "mkfifo {}", path.display());
}

/// A thread that opens the FIFO at `path` for writing and writes `head` and then `fill`
/// endlessly, until the reader closes it; returns the bytes it managed to write. Non-blocking,
/// so that it gives up (after 60 s) rather than hang the test if no reader comes.
fn endless_writer(
    path: &Path,
    head: &'static str,
    fill: &'static str,
) -> std::thread::JoinHandle<u64> {
    use std::os::unix::fs::OpenOptionsExt;
    const O_NONBLOCK: i32 = 0o4000;
    let p = path.to_path_buf();
    std::thread::spawn(move || {
        let deadline = Instant::now() + Duration::from_secs(60);
        // Opening a FIFO for writing without a reader fails (ENXIO) when non-blocking.
        let mut f = loop {
            match std::fs::OpenOptions::new()
                .write(true)
                .custom_flags(O_NONBLOCK)
                .open(&p)
            {
                Ok(f) => break f,
                Err(_) if Instant::now() < deadline => {
                    std::thread::sleep(Duration::from_millis(2));
                }
                Err(_) => return 0,
            }
        };
        let block: Vec<u8> = fill.as_bytes().repeat((1 << 16) / fill.len());
        let mut sent = 0u64;
        let mut pending: &[u8] = head.as_bytes();
        while Instant::now() < deadline {
            if pending.is_empty() {
                pending = &block;
            }
            match f.write(pending) {
                Ok(n) => {
                    sent += n as u64;
                    pending = &pending[n..];
                }
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                    std::thread::sleep(Duration::from_micros(200));
                }
                // EPIPE once the reader closed the pipe (SIGPIPE is ignored in Rust).
                Err(_) => break,
            }
        }
        sent
    })
}

#[test]
fn dev_zero_as_scenario_or_config_is_refused_at_once() {
    let d = temp_dir("zero");
    let runs: [&[&str]; 6] = [
        &["simulate", "--scenario", "/dev/zero"],
        &["simulate", "--config", "/dev/zero"],
        &[
            "simulate",
            "--algorithm",
            "washout",
            "--washout-config",
            "/dev/zero",
        ],
        &["simulate", "--channels", "all", "--scenario", "/dev/zero"],
        &["simulate", "--channels", "all", "--config", "/dev/zero"],
        &["omct", "--config", "/dev/zero"],
    ];
    for (i, args) in runs.iter().enumerate() {
        let t = Instant::now();
        let o = mca!()
            .args(*args)
            .arg("--out")
            .arg(d.join(format!("out-{i}")))
            .output()
            .unwrap();
        let e = stderr(&o);
        assert_eq!(code(&o), 1, "{args:?}: {e}");
        assert!(
            e.contains("/dev/zero is a character device, not a file"),
            "{args:?}: {e}"
        );
        assert!(
            t.elapsed() < Duration::from_secs(10),
            "{args:?}: {:?}",
            t.elapsed()
        );
        assert!(
            !d.join(format!("out-{i}")).exists(),
            "{args:?}: output created"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn an_endless_fifo_is_cut_at_the_cap() {
    let d = temp_dir("fifo");
    // The scenario at the default cap (128 MiB) and a configuration at its default (1 MiB), and
    // a scenario at a lowered cap.
    let cases: [(&str, &[&str], &str, &str, u64); 3] = [
        ("--scenario", &[], "t,a_x,w_pitch\n", "0.5,0,0\n", 128 << 20),
        ("--config", &[], "# ", "#########\n", 1 << 20),
        (
            "--scenario",
            &["--max-input-bytes", "4MiB"],
            "t,a_x,w_pitch\n",
            "0,0,0\n",
            4 << 20,
        ),
    ];
    for (i, (flag, extra, head, fill, cap)) in cases.iter().enumerate() {
        let p = d.join(format!("pipe-{i}"));
        fifo(&p);
        let writer = endless_writer(&p, head, fill);
        let t = Instant::now();
        let o = mca!()
            .args(["simulate", "--algorithm", "washout", *flag])
            .arg(&p)
            .args(*extra)
            .arg("--out")
            .arg(d.join(format!("out-{i}")))
            .output()
            .unwrap();
        let e = stderr(&o);
        assert_eq!(code(&o), 1, "{flag}: {e}");
        assert!(
            e.contains(&format!("sent more than the cap of {cap} bytes"))
                && e.contains("--max-input-bytes"),
            "{flag}: {e}"
        );
        assert!(e.contains(&p.display().to_string()), "{e}");
        let sent = writer.join().unwrap();
        // The reader stopped after cap + 1 bytes: the writer got at most a pipe buffer more.
        assert!(
            sent > *cap && sent <= cap + (2 << 20),
            "{flag}: sent {sent}"
        );
        assert!(t.elapsed() < Duration::from_secs(60), "{:?}", t.elapsed());
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_fifo_under_the_cap_is_read_like_a_file() {
    let d = temp_dir("subst");
    let rec = d.join("drive.csv");
    recording(&rec, 500);
    // Process substitution: `<(cat drive.csv)` is a FIFO at /dev/fd/N.
    let o = Command::new("bash")
        .arg("-c")
        .arg(format!(
            "exec '{}' simulate --algorithm washout --scenario <(cat '{}') --out '{}'",
            env!("CARGO_BIN_EXE_mca"),
            rec.display(),
            d.join("out").display()
        ))
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    // The same as from the file itself.
    let o = mca!()
        .args(["simulate", "--algorithm", "washout", "--scenario"])
        .arg(&rec)
        .arg("--out")
        .arg(d.join("direct"))
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let (a, b) = (
        trajectory(&d.join("out/trajectory.csv")),
        trajectory(&d.join("direct/trajectory.csv")),
    );
    assert_eq!(a.len(), 1000, "header and 999 samples");
    assert!(a == b, "the FIFO's run differs from the file's");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_file_over_the_cap_names_the_flag_and_one_under_it_is_read() {
    let d = temp_dir("cap");
    let rec = d.join("drive.csv");
    recording(&rec, 2000);
    let size = std::fs::metadata(&rec).unwrap().len();
    assert!(size > 10 << 10 && size < 1 << 20, "{size}");
    let run = |extra: &[&str], out: &str| {
        mca!()
            .args(["simulate", "--algorithm", "washout", "--scenario"])
            .arg(&rec)
            .args(extra)
            .arg("--out")
            .arg(d.join(out))
            .output()
            .unwrap()
    };
    // Over a lowered cap: refused from its size, before any work, naming the flag.
    let o = run(&["--max-input-bytes", "10KiB"], "small");
    let e = stderr(&o);
    assert_eq!(code(&o), 1, "{e}");
    assert!(
        e.contains(&format!("{} is {size} bytes", rec.display()))
            && e.contains("more than the cap of 10240 bytes")
            && e.contains("--max-input-bytes"),
        "{e}"
    );
    assert!(!d.join("small").exists());
    // Under the cap (the default, or one just large enough): read as before.
    let o = run(&[], "default");
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let cap = size.to_string();
    let o = run(&["--max-input-bytes", &cap], "exact");
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let (a, b) = (
        trajectory(&d.join("default/trajectory.csv")),
        trajectory(&d.join("exact/trajectory.csv")),
    );
    assert!(a.len() > 3000 && a == b, "{} rows", a.len());

    // A configuration over the default 1 MiB cap (comments), and the flag raising it.
    let cfg = d.join("big.toml");
    let mut text = "# padding\n".repeat(110_000);
    text.push_str("np = 60\nnc = 3\n");
    std::fs::write(&cfg, &text).unwrap();
    let cfg_run = |extra: &[&str], out: &str| {
        mca!()
            .args(["simulate", "--config"])
            .arg(&cfg)
            .args(extra)
            .arg("--out")
            .arg(d.join(out))
            .output()
            .unwrap()
    };
    let o = cfg_run(&[], "cfg-default");
    let e = stderr(&o);
    assert_eq!(code(&o), 1, "{e}");
    assert!(
        e.contains(&format!(
            "configuration {} is {} bytes",
            cfg.display(),
            text.len()
        )) && e.contains("more than the cap of 1048576 bytes")
            && e.contains("--max-input-bytes"),
        "{e}"
    );
    let o = cfg_run(&["--max-input-bytes", "2MiB"], "cfg-raised");
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("cfg-raised/metrics.json")).unwrap())
            .unwrap();
    let ch = &m["channels"]["longitudinal"];
    assert_eq!((ch["np"].as_u64(), ch["nc"].as_u64()), (Some(60), Some(3)));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_cap_values_are_usage_errors() {
    for bad in ["0", "1.5G", "12 parsecs", "MiB"] {
        let o = mca!()
            .args([
                "simulate",
                "--max-input-bytes",
                bad,
                "--out",
                "/nonexistent/x",
            ])
            .output()
            .unwrap();
        assert_eq!(code(&o), 2, "{bad}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("--max-input-bytes"),
            "{bad}: {}",
            stderr(&o)
        );
    }
}

#[test]
fn resume_state_and_substituted_configs_go_through_the_bounded_reader() {
    let d = temp_dir("state");
    // `--resume` reads the state file: a device in its place is refused, not read.
    let out = d.join("tune");
    std::fs::create_dir_all(&out).unwrap();
    std::os::unix::fs::symlink("/dev/zero", out.join("best.json")).unwrap();
    let t = Instant::now();
    let o = mca!()
        .args([
            "tune",
            "--algo",
            "tae",
            "--samples",
            "400",
            "--resume",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let e = stderr(&o);
    assert_eq!(code(&o), 1, "{e}");
    assert!(
        e.contains("cannot resume") && e.contains("best.json is a character device"),
        "{e}"
    );
    assert!(t.elapsed() < Duration::from_secs(10), "{:?}", t.elapsed());
    // A configuration through process substitution is read like a file.
    let o = Command::new("bash")
        .arg("-c")
        .arg(format!(
            "exec '{}' simulate --config <(printf 'np = 60\\nnc = 3\\n') --out '{}'",
            env!("CARGO_BIN_EXE_mca"),
            d.join("sim").display()
        ))
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("sim/metrics.json")).unwrap())
            .unwrap();
    let ch = &m["channels"]["longitudinal"];
    assert_eq!((ch["np"].as_u64(), ch["nc"].as_u64()), (Some(60), Some(3)));
    let _ = std::fs::remove_dir_all(&d);
}
