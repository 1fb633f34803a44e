//! Exit statuses (`mca_cueing::status`): the most severe condition wins, one warning per
//! condition naming the status it sets.

use mca_cueing::status::{
    self, FALLBACK, IMPLAUSIBLE, OK, RUNS_FAILED, Safety, VIOLATION, parts_status, parts_warnings,
    worst,
};

/// The status a warning line names (`… (exit status N)` or `…; exit status N)`).
fn named_status(line: &str) -> i32 {
    let tail = line.rsplit("exit status ").next().expect("names a status");
    tail.trim_end_matches(')').parse().expect("a number")
}

/// Every combination of the five counters.
fn all_safeties() -> Vec<Safety> {
    (0..32u32)
        .map(|bits| {
            let on = |i: u32| ((bits >> i) & 1) as usize * (i as usize + 1);
            Safety {
                workspace: on(0),
                legs: on(1),
                infeasible: on(2),
                envelope: on(3),
                implausible: on(4),
            }
        })
        .collect()
}

#[test]
fn the_most_severe_status_wins() {
    let s = Safety {
        envelope: 1,
        implausible: 2,
        ..Safety::default()
    };
    assert_eq!(s.status(), FALLBACK);
    assert_eq!(Safety::default().status(), OK);
    let v = Safety { legs: 1, ..s };
    assert_eq!(v.status(), VIOLATION);
    assert_eq!(worst(OK, RUNS_FAILED), RUNS_FAILED);
    assert_eq!(worst(RUNS_FAILED, IMPLAUSIBLE), IMPLAUSIBLE);
    assert_eq!(worst(VIOLATION, FALLBACK), VIOLATION);
    assert_eq!(worst(status::ERROR, VIOLATION), status::ERROR);
    assert_eq!(worst(FALLBACK, status::ERROR), status::ERROR);
}

/// One warning per non-zero counter, each with its count, the steps and the run's name; the
/// status is the most severe of the statuses the warnings name (an independent reading of the
/// same table), and a clean run has none.
#[test]
fn each_condition_warns_once_and_the_status_is_the_worst_named() {
    for s in all_safeties() {
        let lines = s.warnings("run x", 77);
        let counts = [s.workspace, s.legs, s.infeasible, s.envelope, s.implausible];
        let nonzero: Vec<usize> = counts.into_iter().filter(|&n| n > 0).collect();
        assert_eq!(lines.len(), nonzero.len(), "{s:?}: {lines:?}");
        for (line, n) in lines.iter().zip(&nonzero) {
            assert!(line.starts_with(&format!("run x: {n} of 77 ")), "{line}");
        }
        let named = lines.iter().map(|l| named_status(l)).fold(OK, worst);
        assert_eq!(s.status(), named, "{s:?}: {lines:?}");
    }
    let legs = Safety {
        legs: 2,
        ..Safety::default()
    };
    assert_eq!(
        legs.warnings("simulate", 10),
        [
            "simulate: 2 of 10 samples with a hexapod leg outside its stroke (leg violations; exit \
          status 3)"
        ]
    );
}

/// The report of labelled parts is the worst of the parts' statuses, and a part's status does
/// not depend on the others.
#[test]
fn parts_report_the_worst_part() {
    let safeties = all_safeties();
    for (a, b) in safeties.iter().zip(safeties.iter().rev()) {
        let parts = [("one".to_string(), *a), ("two".to_string(), *b)];
        assert_eq!(parts_status(&parts), worst(a.status(), b.status()));
        // Each part's warnings, in order, under its label.
        let mut want = a.warnings("t (one)", 5);
        want.extend(b.warnings("t (two)", 5));
        assert_eq!(parts_warnings(&parts, "t", 5), want);
    }
    assert_eq!(parts_status(&[]), OK);
    assert!(parts_warnings(&[], "t", 5).is_empty());
}
