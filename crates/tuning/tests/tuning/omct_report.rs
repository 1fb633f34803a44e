//! The OMCT's text reports (`mca_tuning::omct_report`) on a washout measured at two
//! frequencies: `omct.csv` has a row per point with the header's column count, the limit
//! warning speaks exactly when a limit acted, and the summary has a table row per frequency.

use mca_cueing::config::WashoutConfig;
use mca_cueing::{Channel, CueingConfig};
use mca_tuning::omct::{Axis, OmctReport, OmctSettings, OmctTest, omct_washout};
use mca_tuning::omct_report::{
    Measured, OMCT_CSV_COLUMNS, SummaryOf, limit_warning, omct_csv, summary,
};
use std::path::Path;

fn washout(surge_amplitude: f64) -> OmctReport {
    let settings = OmctSettings {
        frequencies: vec![1.0, 5.0],
        surge_amplitude,
        ..OmctSettings::default()
    };
    let cfg = CueingConfig::default().validate().unwrap();
    let w = WashoutConfig::default().validate().unwrap();
    omct_washout(&cfg, &w, settings).unwrap()
}

fn measured(r: &OmctReport) -> Measured<'_> {
    Measured {
        label: "washout",
        report: r,
        seconds: 0.5,
    }
}

#[test]
fn the_csv_has_a_row_per_point_and_the_header_s_columns() {
    let r = washout(OmctSettings::default().surge_amplitude);
    let csv = String::from_utf8(omct_csv(&[measured(&r)])).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], OMCT_CSV_COLUMNS);
    assert_eq!(lines.len(), 1 + r.points.len());
    let columns = OMCT_CSV_COLUMNS.split(',').count();
    assert_eq!(columns, 19);
    for l in &lines[1..] {
        // No field of a washout row holds a comma (the limit names of a washout have none).
        assert_eq!(l.split(',').count(), columns, "{l}");
        assert!(l.contains(",washout,"), "{l}");
    }
}

#[test]
fn the_limit_warning_speaks_only_when_a_limit_acted() {
    let linear = washout(OmctSettings::default().surge_amplitude);
    assert!(linear.is_linear());
    assert_eq!(limit_warning(&measured(&linear)), None);
    let clipped = washout(20.0);
    let t = limit_warning(&measured(&clipped)).expect("a limit acted");
    let limited = clipped.runs.iter().filter(|x| x.limited_steps > 0).count();
    let want = format!("a limit acted in {limited} of {} runs", clipped.runs.len());
    assert!(
        t.starts_with("warning: omct: washout: ") && t.contains(&want),
        "{t}"
    );
    assert!(t.contains("--surge-amplitude"), "{t}");
}

#[test]
fn the_summary_has_a_row_per_frequency_of_each_direct_test() {
    let r = washout(OmctSettings::default().surge_amplitude);
    let settings = OmctSettings {
        frequencies: vec![1.0, 5.0],
        ..OmctSettings::default()
    };
    let tests: Vec<OmctTest> = OmctTest::ALL
        .into_iter()
        .filter(|t| t.channel() == Channel::Longitudinal)
        .collect();
    let of = SummaryOf {
        channels: &[Channel::Longitudinal],
        tests: &tests,
        settings: &settings,
        axes: &[Axis::Surge, Axis::Pitch],
        elapsed: 1.25,
        out: Path::new("out"),
    };
    let s = summary(&[measured(&r)], &of);
    assert!(
        s.starts_with("OMCT of washout on the longitudinal channel at 2 frequencies"),
        "{s}"
    );
    assert!(
        s.contains("in 1.2 s → out\n") || s.contains("in 1.3 s → out\n"),
        "{s}"
    );
    assert!(
        s.contains("  washout: 0.5 s, linear (no limit acted)"),
        "{s}"
    );
    let tables = tests.iter().filter(|t| !t.is_sensed()).count();
    assert!(tables > 0);
    assert_eq!(s.matches("| ω (rad/s) |").count(), tables);
    assert_eq!(s.matches("\n| 1.000 |").count(), tables);
    assert_eq!(s.matches("\n| 5.000 |").count(), tables);
    assert!(s.ends_with("|\n"), "{s}");
}
