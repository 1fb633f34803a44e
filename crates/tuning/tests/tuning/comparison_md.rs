//! `compare.md` rendered from the typed report: every number in its tables reads back as the
//! report's, and the wins are the lowest RMSEs, counted here again.

use mca_cueing::{Channel, Recording};
use mca_cueing::{CueingConfig, WashoutConfig};
use mca_tuning::comparison::{Cell, CompareReport, DriveResults, Entrant, RowReport, Standings};
use mca_tuning::fidelity::Candidate;

/// The rows of the Markdown tables (lines starting `| `), cells trimmed.
fn table_rows(md: &str) -> Vec<Vec<&str>> {
    md.lines()
        .filter(|l| {
            l.starts_with("| ") && !l.starts_with("| algorithm") && !l.starts_with("| drives")
        })
        .map(|l| l.trim_matches('|').split('|').map(str::trim).collect())
        .collect()
}

#[test]
fn the_markdown_reads_back_as_the_report() {
    let mpc = Candidate::Mpc(CueingConfig::default());
    let wo = Candidate::washout(WashoutConfig::default());
    let full = Recording::builtin(CueingConfig::default().dt)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap();
    // Two drives: the start of the built-in drive (training) and a longer start (validation).
    let drives = [full.truncated(300).unwrap(), full.truncated(500).unwrap()];
    let splits = ["training", "validation"];
    let labels = ["default", "washout"];
    let cells: Vec<Vec<Cell>> = drives
        .iter()
        .map(|d| {
            [&mpc, &wo]
                .iter()
                .zip(labels)
                .map(|(c, l)| Cell::of(l, c.run(d).unwrap()))
                .collect()
        })
        .collect();
    let entrants = [
        Entrant {
            label: "default",
            mpc: true,
            causal: true,
        },
        Entrant {
            label: "washout",
            mpc: false,
            causal: true,
        },
    ];
    let standings = Standings::of(&entrants, &cells, &[1]);
    let cmd = vec!["compare".to_string()];
    let report = CompareReport {
        command: &cmd,
        rows: vec![
            RowReport::new("default", &mpc, true, None),
            RowReport::new("washout", &wo, true, Some(std::path::Path::new("w.toml"))),
        ],
        drives: drives
            .iter()
            .zip(&cells)
            .zip(splits)
            .map(|((d, c), split)| DriveResults {
                name: d.name(),
                file: None,
                split,
                samples: d.len(),
                duration_s: d.duration(),
                theta_recorded: d.tilt().is_some(),
                results: c,
            })
            .collect(),
        wins: &standings.wins,
        pairs: &standings.pairs,
        exit_status: 0,
    };
    assert_eq!(report.validation_drives(), 1);
    let md = report.markdown();
    assert!(md.contains("| default | `CueingConfig::default()` |"));
    assert!(md.contains("| washout | `w.toml` |"));
    // One section per drive with its samples, then the summary.
    for (d, split) in drives.iter().zip(splits) {
        assert!(md.contains(&format!(
            "## {} ({split}, {:.1} s, {} samples",
            d.name(),
            d.duration(),
            d.len()
        )));
    }
    assert!(md.contains("on the 1 validation drives and on all 2 drives"));

    let rows = table_rows(&md);
    // The drive tables: 12 columns, in drive order, each the cell's numbers.
    let drive_rows: Vec<&Vec<&str>> = rows.iter().filter(|r| r.len() == 12).collect();
    assert_eq!(drive_rows.len(), 4);
    for (row, cell) in drive_rows.iter().zip(cells.iter().flatten()) {
        assert_eq!(row[0], cell.row);
        let rmse_f: f64 = row[1].parse().unwrap();
        let rmse_w: f64 = row[3].parse().unwrap();
        assert!((rmse_f - cell.metrics.rmse_f_hat).abs() <= 5e-5);
        assert!((rmse_w - cell.metrics.rmse_w_hat).abs() <= 5e-6);
        let viol = cell.metrics.workspace_violations
            + cell.metrics.hexapod.as_ref().map_or(0, |h| h.violations);
        assert_eq!(row[10], viol.to_string());
    }
    // The wins: on how many drives each row has the lowest f̂ RMSE, counted here.
    let wins_rows: Vec<&Vec<&str>> = rows.iter().filter(|r| r.len() == 5).collect();
    assert_eq!(wins_rows.len(), 2);
    for (k, label) in labels.iter().enumerate() {
        let lowest = |d: &Vec<Cell>| {
            d.iter()
                .all(|c| c.metrics.rmse_f_hat >= d[k].metrics.rmse_f_hat)
        };
        let all = cells.iter().filter(|d| lowest(d)).count();
        let validation = usize::from(lowest(&cells[1]));
        let row = wins_rows.iter().find(|r| r[0] == *label).unwrap();
        assert_eq!(
            (row[1], row[3]),
            (validation.to_string().as_str(), all.to_string().as_str())
        );
    }
    // The pairwise tallies: one on the validation drive, one on both.
    let pair_rows: Vec<&Vec<&str>> = rows.iter().filter(|r| r.len() == 9).collect();
    assert_eq!(pair_rows.len(), 2);
    assert_eq!(
        (pair_rows[0][0], pair_rows[1][0]),
        ("validation (1)", "all (2)")
    );
    let lower_f = cells
        .iter()
        .filter(|d| d[0].metrics.rmse_f_hat < d[1].metrics.rmse_f_hat)
        .count();
    assert_eq!(pair_rows[1][3], format!("{lower_f}/2"));
}
