//! The neutral return from anywhere in the workspace: exactly neutral, at rest, within the
//! documented time, every command inside the platform's limits (through the envelope).

use mca_cueing::{Envelope, Limits};
use mca_live::safety::{NeutralReturn, ReturnLimits, at_neutral};

/// Drive the envelope with a wild controller to a state, then return; the steps it took.
fn return_from(seed: u64, wild_steps: usize) -> (usize, f64, f64, f64) {
    let limits = Limits::default();
    let dt = 0.01;
    let mut env = Envelope::new(&limits, dt);
    let mut x = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut rnd = || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let (ua, uw) = (rnd(), rnd());
    for _ in 0..wild_steps {
        let (u, _) = env.filter([ua * 40.0 + rnd() * 5.0, uw * 3.0 + rnd() * 0.5]);
        env.commit(u);
    }
    let mut ret = NeutralReturn::new(ReturnLimits::default(), dt);
    ret.start(&env.state());
    let planned = ret.duration();
    let (mut steps, mut peak_a, mut prev_w) = (0, 0.0f64, env.state().w_pitch);
    while !ret.done() {
        let want = ret.command(&env.state());
        let (u, _) = env.filter(want);
        assert!(u[0].abs() <= limits.acceleration_max && u[1].abs() <= limits.rotation_rate_max);
        assert!((u[1] - prev_w).abs() <= limits.rotation_acceleration_max * dt * (1.0 + 1e-9));
        prev_w = u[1];
        env.commit(u);
        let s = env.state();
        assert!(s.x.abs() <= limits.translation_max * (1.0 + 1e-9));
        assert!(s.theta.abs() <= limits.rotation_max * (1.0 + 1e-9));
        peak_a = peak_a.max(u[0].abs());
        steps += 1;
        assert!(steps < 5000, "no end");
    }
    assert!(
        at_neutral(&env.state(), &limits),
        "seed {seed}: {:?}",
        env.state()
    );
    (steps, planned, peak_a, env.state().x)
}

#[test]
fn returns_from_anywhere_within_the_documented_time() {
    let ret = ReturnLimits::default();
    for seed in 0..60 {
        let (steps, planned, _, _) = return_from(seed, 10 + (seed as usize * 37) % 300);
        // The path, then one zero command.
        assert_eq!(steps, (planned / 0.01).round() as usize + 1, "seed {seed}");
        assert!(planned <= ret.max_time + 0.01, "seed {seed}: {planned} s");
    }
}

/// From the Table I corners at rest: 4.0 s (the 0.05 rad/s pitch rate of the return sets it).
#[test]
fn table_i_corners_at_rest_take_four_seconds() {
    let limits = Limits::default();
    let dt = 0.01;
    let mut env = Envelope::new(&limits, dt);
    // Creep to x ≈ +x_max, θ ≈ −θ_max and stop there.
    for _ in 0..4000 {
        let s = env.state();
        let want = [
            (0.149 - s.x) * 4.0 - 3.0 * s.v,
            ((-0.1046 - s.theta) * 2.0).clamp(-0.2, 0.2),
        ];
        let (u, _) = env.filter(want);
        env.commit(u);
    }
    for _ in 0..200 {
        let s = env.state();
        let (u, _) = env.filter([-s.v / dt, 0.0]);
        env.commit(u);
    }
    let s = env.state();
    assert!(s.x > 0.14 && s.theta < -0.104 && s.v.abs() < 1e-6, "{s:?}");
    let mut ret = NeutralReturn::new(ReturnLimits::default(), dt);
    ret.start(&s);
    assert!((ret.duration() - 4.0).abs() < 1e-9, "{}", ret.duration());
    // The path keeps the return's gentle limits (its commands are step means of it).
    let r = ReturnLimits::default();
    let (mut peak_a, mut peak_w) = (0.0f64, 0.0f64);
    while !ret.done() {
        let (u, changed) = env.filter(ret.command(&env.state()));
        assert!(!changed, "the envelope never needs to act on the return");
        env.commit(u);
        peak_a = peak_a.max(u[0].abs());
        peak_w = peak_w.max(u[1].abs());
    }
    assert!(at_neutral(&env.state(), &limits));
    assert!(peak_a <= r.accel * (1.0 + 1e-6), "{peak_a}");
    assert!(peak_w <= r.rate * (1.0 + 1e-6), "{peak_w}");
    assert!(
        peak_w > 0.9 * r.rate,
        "the rate limit set the duration: {peak_w}"
    );
}

/// Moving fast towards a limit when the return begins: the gentle path would leave the box
/// (the envelope would have to brake it), so the return brakes to rest with the envelope's own
/// braking first, then follows its path from rest; the envelope never changes a command, and
/// the platform ends at neutral.
#[test]
fn a_return_towards_a_limit_brakes_first_and_never_needs_the_envelope() {
    let limits = Limits::default();
    let dt = 0.01;
    let mut env = Envelope::new(&limits, dt);
    // Surge and pitch outwards as hard as the envelope lets them, until near the limits.
    while env.state().x < 0.9 * limits.translation_max {
        let (u, _) = env.filter([limits.acceleration_max, limits.rotation_rate_max]);
        env.commit(u);
    }
    let s = env.state();
    assert!(s.v > 0.1, "moving outwards: {s:?}");
    // The gentle path alone from here needs the envelope.
    let mut gentle = NeutralReturn::new(ReturnLimits::default(), dt);
    gentle.start(&s);
    let mut e2 = env.clone();
    let mut cut = 0;
    while !gentle.done() {
        let (u, changed) = e2.filter(gentle.command(&e2.state()));
        cut += usize::from(changed);
        e2.commit(u);
    }
    assert!(
        cut > 0,
        "the gentle path from this state needs the envelope"
    );
    // The return that brakes first does not.
    let mut ret = NeutralReturn::new(ReturnLimits::default(), dt);
    ret.start_within(&s, ret.plan(&s), &limits);
    assert!(ret.braking());
    let mut steps = 0;
    while !ret.done() {
        let (u, changed) = env.filter(ret.command_in(&env, &limits));
        assert!(!changed, "step {steps}: the envelope changed {u:?}");
        env.commit(u);
        let s = env.state();
        assert!(s.x.abs() <= limits.translation_max && s.theta.abs() <= limits.rotation_max);
        steps += 1;
        assert!(steps < 5000, "no end");
    }
    assert!(!ret.braking());
    assert!(at_neutral(&env.state(), &limits), "{:?}", env.state());
}
