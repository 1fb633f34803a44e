use mca_cueing::CueingError;
use mca_cueing::config::*;

fn field_of(e: CueingError) -> String {
    match e {
        CueingError::InvalidConfig { field, .. } => field,
        e => panic!("unexpected {e}"),
    }
}

#[test]
fn defaults_are_table_one_and_validate() {
    let c = CueingConfig::default();
    // Table I's positions; rates certified against the legs (ACTUATOR_RATES).
    assert_eq!(c.limits.translation_max, 0.15);
    assert_eq!(c.limits.velocity_max, 1.0);
    assert_eq!(c.limits.acceleration_max, 15.0);
    assert_eq!(c.limits.rotation_max, 0.1047);
    assert_eq!(c.limits.rotation_rate_max, 1.0);
    assert_eq!(c.limits.rotation_acceleration_max, 26.0);
    assert!(c.validate().is_ok());
    // Empty TOML = defaults; TOML round trip.
    assert_eq!(CueingConfig::from_toml_str("").unwrap(), c);
    let back = CueingConfig::from_toml_str(&c.to_toml_string()).unwrap();
    assert_eq!(back, c);
    // The paper's configuration round-trips too: no tilt split is written as "off".
    let p = CueingConfig::paper();
    assert!(p.validate().is_ok());
    let text = p.to_toml_string();
    assert!(text.contains("tilt_rate_max = \"off\""), "{text}");
    assert_eq!(CueingConfig::from_toml_str(&text).unwrap(), p);
    // A partial [limits] table keeps the default tilt split; "off" switches it off.
    let c = CueingConfig::from_toml_str("[limits]\nx_max = 0.2\n").unwrap();
    assert_eq!(
        c.limits.tilt_rate_max,
        CueingConfig::default().limits.tilt_rate_max
    );
    assert!(c.limits.tilt_rate_max.is_some());
    let c = CueingConfig::from_toml_str("[limits]\ntilt_rate_max = \"off\"\n").unwrap();
    assert_eq!(c.limits.tilt_rate_max, None);
    let c = CueingConfig::from_toml_str("[limits]\ntilt_rate_max = 0.05\n").unwrap();
    assert_eq!(c.limits.tilt_rate_max, Some(0.05));
    let e = CueingConfig::from_toml_str("[limits]\ntilt_rate_max = \"of\"\n").unwrap_err();
    assert!(e.to_string().contains("\"off\""), "{e}");
}

#[test]
fn absurd_values_are_named_compactly() {
    let mut c = CueingConfig::default();
    c.weights.f_hat = 1e300;
    let e = c.validate().unwrap_err();
    assert!(e.to_string().len() < 200, "{e}");
    assert!(e.to_string().contains("`weights.f_hat` = 1e300"), "{e}");
    c = CueingConfig::default();
    c.scaling.translational = 1e10;
    assert_eq!(field_of(c.validate().unwrap_err()), "scaling.translational");
    c = CueingConfig::default();
    c.plausible.acceleration_max = f64::INFINITY;
    assert_eq!(
        field_of(c.validate().unwrap_err()),
        "plausible.acceleration_max"
    );
    c = CueingConfig::default();
    c.weights.slack = 1e13;
    assert_eq!(field_of(c.validate().unwrap_err()), "weights.slack");
}

#[test]
fn bad_fields_are_named() {
    let mut c = CueingConfig {
        np: 3,
        nc: 5,
        ..CueingConfig::default()
    };
    assert_eq!(field_of(c.validate().unwrap_err()), "nc");
    c = CueingConfig::default();
    c.weights.w_hat = -1.0;
    assert_eq!(field_of(c.validate().unwrap_err()), "weights.w_hat");
    c = CueingConfig::default();
    c.limits.translation_max = 0.0;
    assert_eq!(
        field_of(c.validate().unwrap_err()),
        "limits.translation_max"
    );
    c = CueingConfig::default();
    c.limits.rotation_max = -0.1;
    assert_eq!(field_of(c.validate().unwrap_err()), "limits.rotation_max");
    c = CueingConfig::default();
    c.dt = f64::NAN;
    assert_eq!(field_of(c.validate().unwrap_err()), "dt");
    let e = CueingConfig::from_toml_str("[weights]\nf_hatt = 1.0\n").unwrap_err();
    assert!(e.to_string().contains("f_hatt"), "{e}");
    let e = CueingConfig::from_toml_str("reference = \"future\"\n").unwrap_err();
    assert!(
        e.to_string().contains("reference") || e.to_string().contains("future"),
        "{e}"
    );
}

/// The solver choice is `mca_mpc::SolverKind`; the configuration keeps its spellings
/// `"native"` / `"clarabel"` both ways, and refuses others.
#[test]
fn solver_spellings_read_and_write() {
    for (name, kind) in [
        ("native", SolverKind::Native),
        ("clarabel", SolverKind::Clarabel),
    ] {
        let cfg = CueingConfig::from_toml_str(&format!("solver = \"{name}\"\n")).unwrap();
        assert_eq!(cfg.solver, kind);
        assert_eq!(kind.as_str(), name);
        let written = cfg.to_toml_string();
        assert!(
            written.lines().any(|l| l == format!("solver = \"{name}\"")),
            "{written}"
        );
    }
    assert!(CueingConfig::from_toml_str("solver = \"Clarabel\"\n").is_err());
}
