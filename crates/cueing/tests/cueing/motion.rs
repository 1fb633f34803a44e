use mca_cueing::channel::Channel;
use mca_cueing::recording::*;

#[test]
fn a_recorded_psi_is_named_as_unused_once() {
    let with = "t,w_yaw,psi\n0,0,0\n0.01,0.1,1e308\n0.02,0,0\n";
    let s = Recording::from_csv_str(with, 0.01, "psi").unwrap();
    assert_eq!(s.warnings().iter().filter(|w| *w == PSI_UNUSED).count(), 1);
    // Kept once through truncation and projection (what the commands print).
    let t = s.truncated(2).unwrap();
    assert_eq!(t.warnings(), s.warnings());
    let yaw = s.channel(Channel::Yaw).unwrap();
    assert_eq!(yaw.warnings(), s.warnings());
    // The yaw channel indeed ignores it: the same drive without psi cues the same samples.
    let without = Recording::from_csv_str("t,w_yaw\n0,0\n0.01,0.1\n0.02,0\n", 0.01, "psi").unwrap();
    assert!(without.warnings().is_empty());
    let yaw0 = without.channel(Channel::Yaw).unwrap();
    assert_eq!(
        (yaw.a(), yaw.w(), yaw.tilt()),
        (yaw0.a(), yaw0.w(), yaw0.tilt())
    );
}
