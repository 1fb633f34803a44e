use mca_cueing::channel::G;
use mca_cueing::plant::*;

/// Steady state of the continuous plant under constant tilt: with θ = θ₀ held (ω = 0,
/// a_x = 0) the otolith senses K·g·θ₀ after its transients.
#[test]
fn tilt_coordination_steady_state() {
    let p = McaPlant::paper(0.01).unwrap();
    let mut sim = PlantSim::new(p.discrete());
    let mut y = [0.0; NY];
    // Tilt to 0.05 rad with ω = 0.05 rad/s for 1 s, then hold 120 s.
    for _ in 0..100 {
        sim.advance(&[0.0, 0.05]);
    }
    for _ in 0..12000 {
        sim.advance(&[0.0, 0.0]);
    }
    sim.output(&[0.0, 0.0], &mut y);
    assert!((y[Y_THETA] - 0.05).abs() < 1e-9);
    assert!((y[Y_F_HAT] - 0.4 * G * 0.05).abs() < 1e-6, "{}", y[Y_F_HAT]);
    // The canal adapts with τa = 30 s: after 120 s only ≈ (0.05/30)·e⁻⁴ remains.
    assert!(y[Y_W_HAT].abs() < 1e-4, "{}", y[Y_W_HAT]);
}

/// Integrators are exact under ZOH: constant a_x gives x = a t²/2.
#[test]
fn integrators_exact() {
    let p = McaPlant::paper(0.01).unwrap();
    let mut sim = PlantSim::new(p.discrete());
    for _ in 0..100 {
        sim.advance(&[0.3, 0.0]);
    }
    let mut y = [0.0; NY];
    sim.output(&[0.0, 0.0], &mut y);
    assert!((y[Y_X] - 0.15).abs() < 1e-12);
    assert!((y[Y_V] - 0.3).abs() < 1e-12);
}

/// The tilt-split plant driven by `[a, ω₁, ω₂]` is the plain plant driven by `[a, ω₁ + ω₂]`
/// (outputs 0–4), its sixth output is `ω₁ + ω₂` and its seventh `ω₂`.
#[test]
fn tilt_split_is_the_plain_plant_on_the_sum() {
    let m = VestibularModels::paper();
    let plain = McaPlant::new(&m, 0.01).unwrap();
    let split = McaPlant::with_options(&m, 0.01, None, true).unwrap();
    let (mut a, mut b) = (
        PlantSim::new(plain.discrete()),
        PlantSim::new(split.discrete()),
    );
    let (mut ya, mut yb) = ([0.0; NY], [0.0; NY + 2]);
    for k in 0..2000 {
        let t = k as f64 * 0.01;
        let u = [
            0.3 * t.sin(),
            0.02 * (0.7 * t).cos(),
            0.05 * (2.3 * t).sin(),
        ];
        a.output(&[u[0], u[1] + u[2]], &mut ya);
        b.output(&u, &mut yb);
        for i in 0..NY {
            assert!((ya[i] - yb[i]).abs() < 1e-12, "k={k} output {i}");
        }
        assert!((yb[Y_W_TOTAL] - (u[1] + u[2])).abs() < 1e-15);
        assert_eq!(yb[Y_W_ROT], u[2]);
        a.advance(&[u[0], u[1] + u[2]]);
        b.advance(&u);
    }
}

/// Canal feed-through: a pitch-rate step is sensed immediately with gain 1.
#[test]
fn canal_feedthrough() {
    let p = McaPlant::paper(0.01).unwrap();
    let sim = PlantSim::new(p.discrete());
    let mut y = [0.0; NY];
    sim.output(&[0.0, 0.1], &mut y);
    assert!((y[Y_W_HAT] - 0.1).abs() < 1e-15);
}
