//! Configuration errors name the field.

use mca_cueing::{CueingConfig, CueingError, MpcCueing};

/// Weights that pass the per-field checks but leave `H` numerically singular: the error names
/// `weights` instead of reporting a bare Cholesky pivot.
#[test]
fn singular_hessian_names_the_weights() {
    let mut c = CueingConfig {
        np: 50,
        nc: 3,
        ..CueingConfig::paper()
    };
    let w = &mut c.weights;
    (w.f_hat, w.w_hat, w.translation, w.velocity, w.rotation) = (0.0, 0.0, 0.0, 0.0, 0.0);
    (w.acceleration, w.d_acceleration) = (1e-300, 0.0);
    let cfg = c.validate().expect("each field is in range");
    match MpcCueing::new(&cfg) {
        Err(CueingError::InvalidConfig { field, reason, .. }) => {
            assert_eq!(field, "weights");
            assert!(reason.contains("singular"), "{reason}");
        }
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("a singular H was accepted"),
    }
}

/// The predictor's excess split (`excess_above`, `excess_tau`) names its field for a bad value
/// and for a reference mode without the decay predictor; `"off"` round-trips.
#[test]
fn frequency_split_settings_are_checked() {
    let field_of = |toml: &str| match CueingConfig::from_toml_str(toml).unwrap().validate() {
        Err(CueingError::InvalidConfig { field, .. }) => field,
        Err(e) => panic!("{toml}: unexpected error {e}"),
        Ok(_) => panic!("{toml}: accepted"),
    };
    // At dt = 0.01 the cut-off must be in (0, 50] Hz.
    for bad in [
        "transient_hz = 0.0",
        "transient_hz = -1.0",
        "transient_hz = 50.5",
    ] {
        assert_eq!(field_of(bad), "transient_hz", "{bad}");
    }
    assert!(
        CueingConfig::from_toml_str("transient_hz = 50.0")
            .unwrap()
            .validate()
            .is_ok()
    );
    for mode in ["constant", "vehicle", "preview"] {
        let toml = format!(
            "reference = \"{mode}\"\nrotation_target_tau = \"off\"\nexcess_above = \"off\"\n\
             transient_hz = 0.5"
        );
        assert_eq!(field_of(&toml), "transient_hz", "{toml}");
    }
    // The frequency split alone gives the predictor its excess state, level unbounded.
    let c =
        CueingConfig::from_toml_str("excess_above = \"off\"\ntransient_hz = 0.3\nexcess_tau = 0.2")
            .unwrap();
    let v = c.validate().unwrap();
    assert_eq!(v.excess(), Some((f64::INFINITY, 0.2)));
    assert_eq!(v.transient_hz(), Some(0.3));
    assert!(matches!(
        v.predictor(),
        Some(mca_cueing::plant::Predictor::Decay { tau_excess: Some(t), .. }) if t == 0.2
    ));
    let back = CueingConfig::from_toml_str(&c.to_toml_string()).unwrap();
    assert_eq!(back, c);
    // Off is written as "off" (a 6-DoF table that omits it takes its channel's default).
    assert!(
        CueingConfig::paper()
            .to_toml_string()
            .contains("transient_hz = \"off\"")
    );
    assert_eq!(CueingConfig::paper().transient_hz, None);
    // The longitudinal default (library v2) uses it.
    assert!(CueingConfig::default().transient_hz.is_some());
    let (off, names) = c.with_reference(mca_cueing::ReferenceMode::Constant);
    assert_eq!((off.transient_hz, names), (None, vec!["transient_hz"]));
}

#[test]
fn excess_split_settings_are_checked() {
    let field_of = |toml: &str| match CueingConfig::from_toml_str(toml).unwrap().validate() {
        Err(CueingError::InvalidConfig { field, .. }) => field,
        Err(e) => panic!("{toml}: unexpected error {e}"),
        Ok(_) => panic!("{toml}: accepted"),
    };
    for bad in [
        "excess_above = 0.0",
        "excess_above = -1.0",
        "excess_above = 1e3",
    ] {
        assert_eq!(field_of(bad), "excess_above", "{bad}");
    }
    assert_eq!(field_of("excess_tau = 0.0"), "excess_tau");
    for mode in ["constant", "vehicle", "preview"] {
        let toml =
            format!("reference = \"{mode}\"\nrotation_target_tau = \"off\"\nexcess_above = 0.5");
        assert_eq!(field_of(&toml), "excess_above", "{toml}");
    }
    let c = CueingConfig::from_toml_str("excess_above = 0.4\nexcess_tau = 0.7").unwrap();
    assert_eq!((c.excess_above, c.excess_tau), (Some(0.4), 0.7));
    assert!(c.validate().is_ok());
    let off = CueingConfig::from_toml_str("excess_above = \"off\"").unwrap();
    assert_eq!(off.excess_above, None);
    let back = CueingConfig::from_toml_str(&c.to_toml_string()).unwrap();
    assert_eq!(back, c);
}
