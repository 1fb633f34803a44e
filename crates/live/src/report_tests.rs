use super::*;

fn report(c: Counters, elapsed: f64) -> Report {
    Report {
        elapsed,
        mode: Mode::Active,
        counters: c,
        jitter: Percentiles::default(),
        work: Percentiles {
            p99: 12.0,
            ..Percentiles::default()
        },
        late: 0,
        missed: 0,
        pose: [0.01, -0.02, 0.0, 0.0, 0.001, 0.0],
        recorded: 0,
        finished: false,
    }
}

#[test]
fn dropped_text_names_only_the_reasons_that_happened() {
    assert_eq!(dropped_text(&Counters::default()), "0 dropped");
    let c = Counters {
        truncated: 2,
        other_sender: 3,
        ..Counters::default()
    };
    assert_eq!(c.dropped(), 5);
    let t = dropped_text(&c);
    assert!(t.starts_with("5 dropped: "), "{t}");
    assert!(
        t.contains("truncated 2") && t.contains("other sender 3"),
        "{t}"
    );
    assert!(!t.contains("malformed"), "{t}");
}

#[test]
fn status_line_shows_work_without_jitter_and_jitter_with_it() {
    let mut r = report(Counters::default(), 75.4);
    let t = status_line(&r);
    assert!(t.starts_with("[01:15] live: active, 0 steps;"), "{t}");
    assert!(t.contains("work p99 12 us"), "{t}");
    assert!(t.contains("pose x +0.0100 y -0.0200"), "{t}");
    r.jitter = Percentiles {
        n: 10,
        p99: 40.0,
        max: 90.0,
        ..Percentiles::default()
    };
    r.missed = 1;
    let t = status_line(&r);
    assert!(
        t.contains("late 0, missed 1; jitter p99 40 us, max 90 us"),
        "{t}"
    );
    assert!(!t.contains("work p99"), "{t}");
}

#[test]
fn summary_counts_steps_by_mode_and_says_lock_step() {
    let mut c = Counters {
        steps: 10,
        ..Counters::default()
    };
    c.mode_steps[Mode::Ramp as usize] = 4;
    c.mode_steps[Mode::Active as usize] = 6;
    let r = report(c, 2.0);
    let [steps, packets, timing] = summary(&r, false);
    assert_eq!(
        steps,
        "10 steps in 2.0 s (idle 0, ramp 4, active 6, returning 0, stopping 0)"
    );
    assert!(packets.starts_with("packets 0: accepted 0"), "{packets}");
    assert!(timing.starts_with("timing (lock-step):"), "{timing}");
    assert!(summary(&r, true)[2].starts_with("timing: jitter p50"));
}

#[test]
fn findings_weigh_failed_steps_and_a_stopped_recording() {
    assert!(loop_findings(&report(Counters::default(), 1.0), "live").is_empty());
    let c = Counters {
        controller_errors: 2,
        record_errors: 1,
        send_errors: 3,
        steps: 9,
        unsupported: 1,
        ..Counters::default()
    };
    let f = loop_findings(&report(c, 1.0), "bench-live");
    let weights: Vec<Severity> = f.iter().map(|f| f.severity).collect();
    assert_eq!(
        weights,
        [
            Severity::Fallback,
            Severity::Error,
            Severity::Warning,
            Severity::Warning
        ]
    );
    assert!(
        f.iter()
            .all(|f| f.text.starts_with("warning: bench-live: "))
    );
    assert!(f[2].text.contains("3 of 9 outputs"), "{}", f[2].text);
}

#[test]
fn loopback_note_is_said_once_after_the_quiet_time_on_loopback_only() {
    let quiet = report(Counters::default(), QUIET_LOOPBACK);
    let mut early = quiet;
    early.elapsed = QUIET_LOOPBACK - 0.5;
    let mut n = LoopbackNote::new("127.0.0.1:4444".parse().unwrap());
    assert_eq!(n.check(&early), None);
    let t = n.check(&quiet).expect("the note");
    assert!(t.contains("--listen 0.0.0.0:4444"), "{t}");
    assert_eq!(n.check(&quiet), None, "said once");
    let mut lan = LoopbackNote::new("0.0.0.0:4444".parse().unwrap());
    assert_eq!(lan.check(&quiet), None);
    let mut heard = quiet;
    heard.counters.packets = 1;
    assert_eq!(
        LoopbackNote::new("127.0.0.1:1".parse().unwrap()).check(&heard),
        None
    );
}

#[test]
fn a_refused_send_is_told_as_nothing_listening() {
    let n = Notice::SendFailed {
        to: None,
        kind: std::io::ErrorKind::ConnectionRefused,
    };
    let t = notice_line("live", &n);
    assert!(
        t.starts_with("warning: live: sending to the platform is refused"),
        "{t}"
    );
    let n = Notice::StoppingMisconfigured;
    assert!(notice_line("live", &n).contains(&format!("{MISCONFIGURED_STOP} misconfigured")));
}

/// The bench's `--json` line is the typed [`BenchLine`] with its keys sorted, the same text as
/// the object built key by key here.
#[test]
fn the_bench_line_is_its_fields_with_sorted_keys() {
    let pct = JsonPercentiles {
        p50_us: 1.0,
        p90_us: 2.0,
        p99_us: 3.5,
        p999_us: 4.0,
        max_us: 80.25,
        mean_us: 0.5,
        n: 6000,
    };
    let line = BenchLine {
        controller: "six-dof default".into(),
        dt: 0.01,
        channels: vec!["longitudinal", "lateral"],
        duration_s: 60.0,
        steps: 6000,
        missed_deadlines: 0,
        late_steps: 1,
        jitter: pct,
        work: JsonPercentiles { n: 5999, ..pct },
        telemetry_rate: 100.0,
        packets_sent: 6001,
        packets_accepted: 6000,
        outputs_received: 6000,
        outputs_bad: 0,
        output: "cobs".into(),
        to: "serial-pty",
        baud: Some(115_200),
        packets_dropped: 1,
        dropped: [
            ("out_of_order".to_string(), 1),
            ("truncated".to_string(), 0),
        ]
        .into(),
        send_errors: 0,
        send_refused: 0,
        losses: 0,
        spin_us: 200,
        rt_priority: None,
    };
    let p = |x: &JsonPercentiles| {
        serde_json::json!({"p50_us": x.p50_us, "p90_us": x.p90_us, "p99_us": x.p99_us,
            "p999_us": x.p999_us, "max_us": x.max_us, "mean_us": x.mean_us, "n": x.n})
    };
    let by_hand = serde_json::json!({
        "controller": "six-dof default", "dt": 0.01, "channels": ["longitudinal", "lateral"],
        "duration_s": 60.0, "steps": 6000, "missed_deadlines": 0, "late_steps": 1,
        "jitter": p(&line.jitter), "work": p(&line.work), "telemetry_rate": 100.0,
        "packets_sent": 6001, "packets_accepted": 6000, "outputs_received": 6000,
        "outputs_bad": 0, "output": "cobs", "to": "serial-pty", "baud": 115_200,
        "packets_dropped": 1, "dropped": {"out_of_order": 1, "truncated": 0},
        "send_errors": 0, "send_refused": 0, "losses": 0, "spin_us": 200,
        "rt_priority": null,
    });
    let text = line.to_json().unwrap();
    assert_eq!(text, by_hand.to_string());
    assert!(text.starts_with("{\"baud\":115200,\"channels\":"), "{text}");
    assert!(!text.contains('\n'));
}
