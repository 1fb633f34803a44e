//! The older names of the renamed configuration fields in the tuning: search variables named
//! the old way (`weights.w_pitch`, `pitch_target_tau`) are the new fields, in `Candidate::set`,
//! `get`, `needs` and `--range`, and a results directory written before the rename (its
//! `resume` record with the old keys) still resumes.

use mca_cueing::config::{OLD_KEYS, WashoutConfig};
use mca_cueing::{Channel, CueingConfig, Recording};
use mca_tuning::error::ResumeProblem;
use mca_tuning::fidelity::{
    Candidate, FidelitySettings, Param, ParamRange, Target, needs, param_name,
};
use mca_tuning::fidelity_runs;
use mca_tuning::resume;
use mca_tuning::study::{Algo, Method, StudySettings};
use mca_tuning::tuning::{HorizonProblem, TuningSettings};
use serde_json::json;

const RENAMED: [(&str, &str); 8] = [
    ("weights.x", "weights.translation"),
    ("weights.v", "weights.velocity"),
    ("weights.theta", "weights.rotation"),
    ("weights.a_x", "weights.acceleration"),
    ("weights.w_pitch", "weights.rotation_rate"),
    ("weights.da_x", "weights.d_acceleration"),
    ("weights.dw_pitch", "weights.d_rotation_rate"),
    ("pitch_target_tau", "rotation_target_tau"),
];

#[test]
fn old_variable_names_are_the_new_fields() {
    for (old, new) in RENAMED {
        assert_eq!(param_name(old), new);
        assert_eq!(param_name(new), new);
        assert_eq!(needs(old), needs(new), "{old}");
        let mut by_old = Candidate::Mpc(CueingConfig::default());
        let mut by_new = by_old.clone();
        by_old.set(old, 0.375).unwrap();
        by_new.set(new, 0.375).unwrap();
        assert_eq!(by_old, by_new, "{old}");
        assert_eq!(by_new.get(old), Some(0.375));
        assert_eq!(by_new.get(new), Some(0.375));
    }
    // The limits are no MPC search variable: their old names are left alone, and the washout's
    // own `limits.w_max` is its field.
    assert_eq!(param_name("limits.w_max"), "limits.w_max");
    let mut w = Candidate::washout(WashoutConfig::default());
    w.set("limits.w_max", 0.25).unwrap();
    assert_eq!(w.get("limits.w_max"), Some(0.25));
    let Candidate::Washout { washout: wc, .. } = &w else {
        unreachable!()
    };
    assert_eq!(wc.limits.w_max, 0.25);
    assert!(
        Candidate::Mpc(CueingConfig::default())
            .set("limits.x_max", 0.1)
            .is_err()
    );
}

#[test]
fn a_range_given_by_an_old_name_sets_the_new_variable() {
    let mut params = vec![
        Param::log("weights.translation", 1e-3, 1e2),
        Param::log("weights.rotation_rate", 1e-2, 1e6),
    ];
    "weights.w_pitch=0.5:50"
        .parse::<ParamRange>()
        .unwrap()
        .apply(&mut params)
        .unwrap();
    assert_eq!((params[1].lo, params[1].hi), (0.5, 50.0));
    assert_eq!(params[0], Param::log("weights.translation", 1e-3, 1e2));
    // A washout variable keeps its own name.
    let mut wp = vec![Param::linear("limits.w_max", 0.1, 1.0)];
    "limits.w_max=0.2:0.4"
        .parse::<ParamRange>()
        .unwrap()
        .apply(&mut wp)
        .unwrap();
    assert_eq!((wp[0].lo, wp[0].hi), (0.2, 0.4));
}

/// `text` (a configuration as TOML, as written today) with the keys a file had before the
/// rename: the new key lines of the one-channel tables given their old names.
fn with_old_toml_keys(text: &str) -> String {
    let mut table = String::new();
    let mut out = String::new();
    for line in text.lines() {
        if line.starts_with('[') {
            table = line.trim_matches(['[', ']']).to_string();
        }
        let mut line = line.to_string();
        for (old, new) in OLD_KEYS {
            let (t, o, n) = match (old.split_once('.'), new.split_once('.')) {
                (Some((t, o)), Some((_, n))) => (t, o, n),
                _ => ("", old, new),
            };
            if t == table && line.starts_with(&format!("{n} = ")) {
                line = line.replacen(n, o, 1);
            }
        }
        out.push_str(&line);
        out.push('\n');
    }
    out
}

fn fidelity_key(base: &Candidate, params: &[Param]) -> serde_json::Value {
    let drive = Recording::builtin(0.01)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
        .truncated(200)
        .unwrap();
    let budget = StudySettings {
        runs: 2,
        population: 4,
        iterations: 2,
        base_seed: 3,
    };
    fidelity_runs::resume_key(
        &[Target::Weights, Target::PitchTarget],
        Method::Ga,
        &budget,
        &FidelitySettings::default(),
        None,
        params,
        base,
        &[drive],
    )
    .unwrap()
}

#[test]
fn a_fidelity_tuning_recorded_with_the_old_names_resumes() {
    let base = Candidate::Mpc(CueingConfig::default());
    let params = [
        Param::log("weights.rotation_rate", 1e-1, 1e4),
        Param::log("rotation_target_tau", 2e-2, 1e2),
    ];
    let key = fidelity_key(&base, &params);
    // Today's record is read as it is.
    assert_eq!(resume::with_current_keys(&key), key);
    let mut old = key.clone();
    old["params"][0]["name"] = json!("weights.w_pitch");
    old["params"][1]["name"] = json!("pitch_target_tau");
    let text = key["base"].as_str().unwrap();
    let old_text = with_old_toml_keys(text);
    assert!(old_text.contains("\nx_max = ") && old_text.contains("\nw_pitch = "));
    assert!(old_text.contains("\npitch_target_tau = ") && !old_text.contains("translation_max"));
    // The old text is a configuration equal to today's.
    assert_eq!(
        CueingConfig::from_toml_str(&old_text).unwrap(),
        CueingConfig::default()
    );
    old["base"] = json!(old_text);
    assert_ne!(old, key);
    let state = json!({ "resume": old });
    resume::check_record("best.json", &state, &key).unwrap();
    // A real difference is still one.
    let mut other = old.clone();
    other["base"] = json!(old_text.replace("\nx_max = 0.15", "\nx_max = 0.14"));
    let state = json!({ "resume": other });
    let Err(ResumeProblem::OtherSettings(d)) = resume::check_record("best.json", &state, &key)
    else {
        panic!("a changed limit resumed");
    };
    assert_eq!(d.len(), 1, "{d:?}");
    assert!(d[0].starts_with("base: "), "{d:?}");
}

#[test]
fn a_washout_record_is_left_as_it_is() {
    let base = Candidate::washout(WashoutConfig::default());
    let params = [Param::linear("limits.w_max", 0.1, 1.0)];
    let key = fidelity_key(&base, &params);
    assert!(key["base"].as_str().unwrap().contains("\nw_max = "));
    assert_eq!(resume::with_current_keys(&key), key);
    // Written before the plausibility bounds had channel-neutral names: those keys (and only
    // those: the washout's own `w_max` stays) are read as today's.
    let mut old = key.clone();
    let base = key["base"].as_str().unwrap();
    let older = base
        .replace("\nacceleration_max = ", "\na_max = ")
        .replace("\nrotation_rate_max = ", "\nw_max = ")
        .replace("\ntilt_max = ", "\ntheta_max = ");
    assert_ne!(older, base);
    old["base"] = serde_json::Value::String(older);
    assert_eq!(resume::with_current_keys(&old), key);
}

/// A washout base's platform is in the record only where it is not its channel's preset (the
/// 6-DoF longitudinal box): a tuning on Table I's limits does not resume in the box, and the
/// records of the other channels' washouts (already in their box) are what they were.
#[test]
fn a_washout_record_names_its_platform_only_off_the_preset() {
    use mca_tuning::fidelity_setup::base_on_channel;
    let params = [Param::linear("limits.w_max", 0.1, 1.0)];
    let key = |c| {
        let base = base_on_channel(Candidate::washout(WashoutConfig::default()), c).unwrap();
        fidelity_key(&base, &params)
    };
    let (table_i, in_box) = (key(None), key(Some(Channel::Longitudinal)));
    assert!(table_i.get("washout_platform").is_none());
    assert_eq!(table_i["base"], in_box["base"]);
    let limits = &in_box["washout_platform"]["limits"];
    let box_limits = mca_cueing::sixdof::channel_default(Channel::Longitudinal).limits;
    assert_eq!(limits["translation_max"], box_limits.translation_max);
    assert_ne!(resume::with_current_keys(&in_box), table_i);
    assert!(
        key(Some(Channel::Lateral))
            .get("washout_platform")
            .is_none()
    );
}

#[test]
fn a_horizon_tuning_recorded_with_the_old_names_resumes() {
    let cfg = CueingConfig::paper().validate().unwrap();
    let drive = Recording::builtin(cfg.dt())
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
        .truncated(200)
        .unwrap();
    let problem = HorizonProblem::new(&cfg, drive, TuningSettings::default()).unwrap();
    let budget = StudySettings::default();
    let key = resume::horizon_key("tune", Some(Algo::Ga), &budget, &problem).unwrap();
    assert_eq!(resume::with_current_keys(&key), key);
    let mut old = key.clone();
    let config = old["config"].as_object_mut().unwrap();
    for (o, n) in OLD_KEYS {
        let (table, o, n) = match (o.split_once('.'), n.split_once('.')) {
            (Some((t, o)), Some((_, n))) => (config[t].as_object_mut().unwrap(), o, n),
            _ => (&mut *config, o, n),
        };
        let v = table.remove(n).unwrap();
        table.insert(o.to_string(), v);
    }
    assert_ne!(old, key);
    assert!(old["config"]["limits"].get("x_max").is_some());
    resume::check_record("study.json", &json!({ "resume": old }), &key).unwrap();
    // Both keys of a field in the record: not today's record.
    let mut both = old.clone();
    both["config"]["limits"]["translation_max"] = json!(0.15);
    assert!(resume::check_record("study.json", &json!({ "resume": both }), &key).is_err());
}
