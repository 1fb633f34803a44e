//! Output directories: `--force` replaces the whole result set of the command (no
//! file of an earlier run stays beside the new ones; a user's other files are kept), and SIGTERM
//! and SIGHUP clean up like Ctrl-C.

use mca_test_support::cli::{code, entries, signal, stderr, temp_dir, wait_for};
use mca_test_support::mca;
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

fn hidden(dir: &Path) -> Vec<String> {
    entries(dir)
        .into_iter()
        .filter(|n| n.contains(".mca-"))
        .collect()
}

/// A 6-DoF recording `t,a_x,a_y` of `rows` rows 0.02 s apart.
fn recording6(path: &Path, rows: usize, amp: f64) {
    let mut s = String::from("t,a_x,a_y\n");
    for k in 0..rows {
        let t = k as f64 * 0.02;
        s.push_str(&format!(
            "{t},{},{}\n",
            amp * (0.3 * t).sin(),
            amp * (0.5 * t).cos()
        ));
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn force_replaces_an_earlier_run_as_a_whole() {
    let d = temp_dir("force6");
    let out = d.join("out");
    let (first, second) = (d.join("first.csv"), d.join("second.csv"));
    recording6(&first, 1500, 0.5);
    recording6(&second, 700, 0.8);
    let run = |rec: &Path, extra: &[&str]| {
        mca!()
            .args([
                "simulate",
                "--channels",
                "all",
                "--algorithm",
                "washout",
                "--scenario",
            ])
            .arg(rec)
            .args(extra)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    let o = run(&first, &[]);
    assert!(matches!(code(&o), 0 | 3..=5), "{}", stderr(&o));
    let svgs = |dir: &Path| -> Vec<String> {
        entries(dir)
            .into_iter()
            .filter(|n| n.ends_with(".svg"))
            .collect()
    };
    assert_eq!(svgs(&out).len(), 4, "{:?}", entries(&out));
    std::fs::write(out.join("notes.txt"), "my notes").unwrap();
    std::fs::write(out.join("sensations-extra.svg"), "my own plot").unwrap();
    // The earlier run's SVGs are results of the 6-DoF simulate: refused without --force, also when the
    // new run would not write them.
    let o = run(&second, &["--no-plots"]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    assert_eq!(svgs(&out).len(), 5);
    // With --force the whole result set is the new run's: no SVG of the 30 s drive beside the
    // metrics of the 14 s one; the user's files are kept.
    let o = run(&second, &["--no-plots", "--force"]);
    assert!(matches!(code(&o), 0 | 3..=5), "{}", stderr(&o));
    assert_eq!(svgs(&out), ["sensations-extra.svg"]);
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "my notes"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("sensations-extra.svg")).unwrap(),
        "my own plot"
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(m["scenario"], "second");
    assert!(hidden(&out).is_empty(), "{:?}", hidden(&out));
    // Every file left is the new run's or the user's.
    let mut expected: Vec<String> = ["longitudinal", "lateral", "vertical", "yaw"]
        .iter()
        .map(|c| format!("trajectory-{c}.csv"))
        .collect();
    expected.extend(
        [
            "metrics.json",
            "notes.txt",
            "pose.csv",
            "sensations-extra.svg",
        ]
        .map(String::from),
    );
    expected.sort();
    assert_eq!(entries(&out), expected);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn sigterm_and_sighup_clean_up_like_ctrl_c() {
    let d = temp_dir("signals");
    let long = d.join("long.csv");
    // 300,001 samples through the MPC: a run of several seconds.
    let mut s = String::from("t,a_x,w_pitch\n");
    for k in 0..6001 {
        let t = k as f64 * 0.5;
        s.push_str(&format!(
            "{t},{},{}\n",
            (0.05 * k as f64).sin(),
            0.01 * (0.7 * t).sin()
        ));
    }
    std::fs::write(&long, s).unwrap();
    for sig in ["TERM", "HUP"] {
        let out = d.join(format!("out-{sig}"));
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("notes.txt"), "mine").unwrap();
        let mut child = mca!()
            .args(["simulate", "--allow-expensive", "--scenario"])
            .arg(&long)
            .arg("--out")
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let staged = wait_for(|| !hidden(&out).is_empty(), Duration::from_secs(60));
        assert!(staged, "{sig}: no staging directory seen");
        std::thread::sleep(Duration::from_millis(200));
        signal(&child, sig);
        let t = Instant::now();
        let st = child.wait().unwrap();
        let mut err = String::new();
        std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
        assert_eq!(st.code(), Some(130), "SIG{sig}: {st:?} {err}");
        assert!(err.contains("interrupted: partial output removed"), "{err}");
        assert!(t.elapsed() < Duration::from_secs(5), "{:?}", t.elapsed());
        assert!(hidden(&out).is_empty(), "SIG{sig}: {:?}", hidden(&out));
        assert_eq!(entries(&out), ["notes.txt"], "SIG{sig}");
    }
    let _ = std::fs::remove_dir_all(&d);
}
