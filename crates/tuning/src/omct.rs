//! The Objective Motion Cueing Test (OMCT): the frequency response of the complete cueing
//! system — algorithm, safety envelope and platform — measured with sinusoidal vehicle inputs,
//! as gain and phase per test at fixed frequencies (ICAO Doc 9625; Advani & Hosman; applied to
//! the classical washout by Stroosma et al., AIAA 2013-4834). User guide: `docs/omct.md`.
//!
//! # The runs
//!
//! An [`Omct`] tests one cueing channel ([`mca_cueing::channel`]), the channel of the configuration
//! it is built from: the longitudinal one of [`mca_cueing::CueingConfig`], or any channel of a 6-DoF
//! configuration ([`ValidatedSixDof::channel`]; [`omct_six_dof_mpc`], [`omct_six_dof_washout`]
//! test several and merge the reports, [`OmctReport::merge`]). The channels of the 6-DoF
//! controller are independent (small-angle decoupling, [`mca_cueing::sixdof`]), so a run excites one
//! channel and its closed loop is that channel's alone.
//!
//! At each frequency `ω` (default the twelve OMCT frequencies `ω_k = 10^(−1 + 0.2k)` rad/s,
//! `k = 0 … 11`, [`omct_frequencies`]) and for each input [`Axis`] of the channel, one
//! closed-loop run ([`ClosedLoop::run_observed`]: the plant simulated independently of the
//! algorithm, as in every other command; the observer switches the algorithm's limit watching,
//! [`OmctProbe`], over the analysis window) is driven by a sinusoid sampled at `t_k = k·dt`, starting at rest at
//! `t_0 = 0`. The input is the body-frame vehicle sample of [`Axis::vehicle_sample`] projected
//! into the channel's frame by [`Channel::project`], as the 6-DoF controller feeds its channels:
//!
//! * translations ([`Axis::Surge`], [`Axis::Sway`], [`Axis::Heave`]): vehicle specific force
//!   (for heave the acceleration about 1 g) `f_v(t) = A sin ωt`, no rotation;
//! * rotations ([`Axis::Pitch`], [`Axis::Roll`], [`Axis::Yaw`]): vehicle angle
//!   `ρ_v(t) = B sin ωt`, i.e. rate `ω_v = Bω cos ωt`, with the vehicle's specific force
//!   unchanged (the angle not recorded): a pure rotation, so that the translation's response to
//!   it is a false cue. The lateral channel's rotation is `−φ` ([`Axis::channel_sign`]).
//!
//! Each run first **settles** for `max(settle_periods·P, settle_min)` seconds (`P = 2π/ω`; by
//! default 2 periods and at least 60 s, 15 time constants of the slowest washout filter and
//! twice the canal's 30 s) and is then **analysed** over `m = max(analysis_periods,
//! ⌈analysis_min/P⌉)` whole periods (default at least 2 periods and 20 s), i.e. over
//! `N = round(m·P/dt)` samples: a whole number of periods does not fall on a whole number of
//! samples, so the window is whole periods only to within half a sample. That does not matter
//! for the estimate, which is a least-squares fit, not a DFT bin.
//!
//! # The fundamental
//!
//! Every signal `y_k` over the window is fitted by least squares with
//! `y_k ≈ c₀ + a cos ωt_k + b sin ωt_k`; its phasor is `Y = a − jb` (so that the fundamental is
//! `Re(Y e^{jωt})`). The fit is exact for a pure sinusoid (plus a constant) on any window, so
//! there is no leakage from the window length; harmonics leak into it only through the half
//! sample by which the window misses whole periods (relative `O(1/N)`). The **distortion** of a
//! signal is `‖r‖/‖ŷ₁‖`, the RMS of the residual `r_k = y_k − c₀ − Re(Y e^{jωt_k})` (harmonics,
//! anything aperiodic, an unsettled transient) over the RMS of the fitted fundamental `ŷ₁`.
//! The constant `c₀` is fitted so that an offset does not bias the fundamental.
//!
//! **Settling** is checked, not assumed: the response is also computed on the first and on the
//! second half of the window, and `settling = |H₁ − H₂| / |H|` is reported with every point.
//!
//! # The platform's signals
//!
//! The platform moves in continuous time: the commands `u_k = [a, ω]` (channel frame: for the
//! longitudinal channel `[a_x, ω_θ]`) are held over `[t_k, t_k + dt)` (zero-order hold) and the
//! platform's rotation `ρ(t)` (pitch `θ`) is the integral of the held rate, linear between the
//! samples. The direct and cross-coupling tests take the
//! fundamental of these *continuous* signals, computed exactly from the sampled fits: a held
//! sequence with phasor `Y` has the continuous fundamental `Y·e^{−jωdt/2}·sinc(ωdt/2)`
//! ([`hold_factor`]), a sequence joined by straight lines `Y·sinc²(ωdt/2)` ([`ramp_factor`]),
//! with `sinc x = sin x / x`. So the platform specific force `f_x(t) = a_x(t) + g θ(t)` (paper
//! eq. 1; in the channel frame `f = a + g_c ρ`, [`Channel::tilt_gain`]: `f_y = a_y − gφ`,
//! `f_z = a_z`) has the fundamental `F = h_hold·A_x + g·h_ramp·Θ`, and the hold's half-sample delay
//! (5 ms at 100 Hz: 4.5° of phase at 15.85 rad/s) is part of the measured response, as on a
//! real simulator.
//!
//! # The tests ([`OmctTest`])
//!
//! | test | input | response `H(jω)` |
//! |---|---|---|
//! | `surge` | surge | `F_x / F_v`: platform specific force against vehicle specific force |
//! | `pitch` | pitch | `Ω_p / Ω_v`: platform pitch rate against vehicle pitch rate |
//! | `pitch-to-surge` | pitch | `F_x / (g Θ_v)`: the false specific force of a pure vehicle rotation, against the gravity component a platform pitch of `θ_v` would add |
//! | `surge-to-pitch` | surge | `Θ_p / (F_v / g)`: tilt coordination, the platform pitch against the pitch that would supply the whole vehicle specific force |
//! | `sway` | sway | `F_y / F_y,v`: platform `f_y = a_y − gφ` against the vehicle's |
//! | `roll` | roll | `Ω_φ,p / Ω_φ,v`: platform roll rate against the vehicle's |
//! | `roll-to-sway` | roll | `F_y / (−g Φ_v)`: the false lateral specific force of a pure vehicle roll, against the gravity component a platform roll of `φ_v` would add |
//! | `sway-to-roll` | sway | `Φ_p / (−F_y,v / g)`: tilt coordination, against the roll that would supply the whole `f_y` |
//! | `heave` | heave | `A_z / A_z,v`: platform vertical acceleration against the vehicle's |
//! | `yaw` | yaw | `Ω_ψ,p / Ω_ψ,v`: platform yaw rate against the vehicle's |
//! | `sensed-…` | as above | the same ratios on the **sensations**: the platform's sensed `f̂`, `ω̂` (the plant's otolith and canal, sampled) against the vehicle's sensed signal (the same vestibular models, unit scaling, sampled) of the corresponding input (`f_v`, `ω_v`, `g θ_v`, `ḟ_v / g`) |
//!
//! Each test is one [`TestKind`] on one channel, computed by the same code for every channel
//! (in the channel frame, where the lateral ratios equal the body-frame ones above: numerator
//! and denominator change sign together). The direct tests are the OMCT's surge, pitch, sway,
//! roll, heave and yaw tests, the cross-coupling tests its pitch-to-surge, surge-to-pitch,
//! roll-to-sway and sway-to-roll tests (see `docs/omct.md`); the vertical and yaw channels have
//! no tilt, so no cross-coupling test. The sensed tests compare the
//! signals the MPC's cost compares (up to the scale factors). Where the closed loop is linear,
//! the same vestibular model stands on both sides of a sensed ratio and cancels: a sensed test
//! then equals its direct test, but for the sampling convention (sample instants on both sides,
//! so the hold's half-sample delay largely cancels too — up to `ωdt/2` of phase). A difference
//! beyond that is a sign of nonlinearity.
//!
//! # Describing function
//!
//! The MPC is nonlinear when a constraint is active, so what is measured is a describing
//! function of the chosen amplitudes (defaults `A = 0.5 m/s²` for surge and sway, 0.15 m/s² for
//! heave, `B = 0.002 rad` for pitch, roll and yaw, inside the limits (Table I's positions or the
//! 6-DoF box, rates certified against the legs), the tilt-rate limit of a perception-aware MPC and
//! the washout's clip and tilt-rate limits, for the shipped defaults: the largest use is 0.76, the
//! lateral MPC's tilt rate). Every run therefore reports, over its analysis window, the steps at
//! which a limit acted ([`OmctRun::limited_steps`], via [`OmctProbe`]: for the MPC a constraint
//! of its QP at its bound anywhere over the horizon, for the washout its clip or tilt-rate
//! limiter) and the peak use of any limit ([`OmctRun::peak_limit_usage`], 1 = at the limit), and
//! over the whole run the safety envelope's interventions, infeasible steps and implausible
//! samples. With none of them ([`OmctRun::is_linear`]) the measured response is the loop's
//! linear frequency response. Workspace violations are counted too ([`OmctRun::is_safe`]); the
//! simulated plant itself is linear and unbounded, so they make a run unsafe, not nonlinear.
//!
//! The simulated closed loop is a channel's; the 6-DoF platform's pose integration and leg
//! checks ([`mca_cueing::sixdof::SixDof`]) are not run (a test in `tests/tuning/omct.rs` checks that the
//! 6-DoF washout platform's body-frame pose gives the same responses).
//!
//! ```
//! use mca_tuning::omct::{Omct, OmctSettings, OmctTest};
//! use mca_cueing::config::WashoutConfig;
//! use mca_cueing::washout::Washout;
//! use mca_cueing::CueingConfig;
//!
//! let cfg = CueingConfig::default().validate()?;
//! let settings = OmctSettings { frequencies: vec![1.0], ..OmctSettings::default() };
//! let omct = Omct::new(&cfg, settings)?;
//! let params = WashoutConfig::default().validate()?;
//! let report = omct.measure(|_| Ok(Washout::new(&params, cfg.dt())?.with_limits(cfg.limits())))?;
//! let p = report.point(OmctTest::Surge, 0).unwrap();
//! assert!(p.gain > 0.0 && p.gain < 0.2); // high-pass surge, below the 0.2 scale factor
//! assert!(report.is_linear());
//! # Ok::<(), mca_tuning::TuningError>(())
//! ```

use crate::error::TuningError;
use mca_cueing::algorithm::CueingAlgorithm;
use mca_cueing::channel::Channel;
use mca_cueing::channel::G;
use mca_cueing::channel_drive::{ChannelDrive, ChannelSample};
use mca_cueing::config::{Limits, Scaling, ValidatedConfig};
use mca_cueing::controller::MpcCueing;
use mca_cueing::error::CueingError;
use mca_cueing::metrics::Metrics;
use mca_cueing::plant::VestibularModels;
use mca_cueing::recording::MotionSample;
use mca_cueing::reference::ReferenceGenerator;
use mca_cueing::runner::{ClosedLoop, Step, StepObserver};
use mca_cueing::sixdof::ValidatedSixDof;
use mca_cueing::trajectory::Trajectory;
use mca_cueing::washout::Washout;
use mca_vestibular::c64;
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::PI;

/// Number of OMCT frequencies.
pub const OMCT_FREQUENCY_COUNT: usize = 12;

/// The twelve OMCT frequencies `ω_k = 10^(−1 + 0.2k)` rad/s, `k = 0 … 11` (0.100 … 15.85).
///
/// ```
/// let w = mca_tuning::omct::omct_frequencies();
/// assert!((w[0] - 0.1).abs() < 1e-15 && (w[5] - 1.0).abs() < 1e-15);
/// assert!((w[11] - 15.848931924611133).abs() < 1e-12);
/// ```
pub fn omct_frequencies() -> [f64; OMCT_FREQUENCY_COUNT] {
    std::array::from_fn(|k| 10f64.powf(-1.0 + 0.2 * k as f64))
}

/// An input axis of the vehicle (body frame, [`mca_cueing::channel`]: `x` forward, `y` right, `z`
/// down; roll positive right side down, pitch nose up, yaw nose right). Each belongs to one
/// cueing channel ([`Axis::channel`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum Axis {
    /// Specific force along x: `f_v = A sin ωt` (m/s²).
    Surge,
    /// Rotation about y: `θ_v = B sin ωt` (rad), `ω_v = Bω cos ωt`.
    Pitch,
    /// Specific force along y: `f_y = A sin ωt` (m/s²).
    Sway,
    /// Rotation about x: `φ_v = B sin ωt` (rad), `ω_φ = Bω cos ωt`.
    Roll,
    /// Acceleration along z (about the 1 g of gravity): `a_z = A sin ωt` (m/s²).
    Heave,
    /// Rotation about z: `ψ_v = B sin ωt` (rad), `ω_ψ = Bω cos ωt`.
    Yaw,
}

impl Axis {
    /// The axes of the longitudinal channel.
    pub const LONGITUDINAL: [Axis; 2] = [Axis::Surge, Axis::Pitch];

    /// Every axis, channel by channel ([`Channel::ALL`] order).
    pub const ALL: [Axis; 6] = [
        Axis::Surge,
        Axis::Pitch,
        Axis::Sway,
        Axis::Roll,
        Axis::Heave,
        Axis::Yaw,
    ];

    /// The axes of `channel`, translation first: surge and pitch, sway and roll, heave, yaw.
    pub fn of(channel: Channel) -> impl Iterator<Item = Axis> {
        Self::ALL
            .into_iter()
            .filter(move |a| a.channel() == channel)
    }

    /// The channel that cues this axis.
    pub fn channel(self) -> Channel {
        match self {
            Axis::Surge | Axis::Pitch => Channel::Longitudinal,
            Axis::Sway | Axis::Roll => Channel::Lateral,
            Axis::Heave => Channel::Vertical,
            Axis::Yaw => Channel::Yaw,
        }
    }

    /// Whether the input is a rotation (pitch, roll, yaw) rather than a specific force.
    pub fn is_rotation(self) -> bool {
        matches!(self, Axis::Pitch | Axis::Roll | Axis::Yaw)
    }

    /// `"surge"`, `"pitch"`, `"sway"`, `"roll"`, `"heave"` or `"yaw"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Axis::Surge => "surge",
            Axis::Pitch => "pitch",
            Axis::Sway => "sway",
            Axis::Roll => "roll",
            Axis::Heave => "heave",
            Axis::Yaw => "yaw",
        }
    }

    /// Unit of the input amplitude: `"m/s²"` (specific force) or `"rad"` (angle).
    pub fn unit(self) -> &'static str {
        if self.is_rotation() { "rad" } else { "m/s²" }
    }

    /// The body-frame vehicle sample of the run of this axis with amplitude `amp` at `omega`,
    /// time `t`: the translation's acceleration `amp·sin ωt`, or the rotation's rate
    /// `amp·ω·cos ωt` with its angle not recorded (a pure rotation: the vehicle's specific
    /// force unchanged).
    pub fn vehicle_sample(self, amp: f64, omega: f64, t: f64) -> MotionSample {
        let (s, c) = (omega * t).sin_cos();
        let mut m = MotionSample::rest(t);
        match self {
            Axis::Surge => m.a[0] = amp * s,
            Axis::Sway => m.a[1] = amp * s,
            Axis::Heave => m.a[2] = amp * s,
            Axis::Roll => m.w[0] = amp * omega * c,
            Axis::Pitch => m.w[1] = amp * omega * c,
            Axis::Yaw => m.w[2] = amp * omega * c,
        }
        m
    }

    /// The sign of the channel-frame input relative to the body-frame one, as
    /// [`Channel::project`] maps a unit sample: `−1` for roll (the lateral channel's rotation is
    /// `ρ = −φ`), `+1` otherwise.
    pub fn channel_sign(self) -> f64 {
        // At ωt = π/4 both the sine and the cosine are 1/√2.
        let s = self
            .channel()
            .project(&self.vehicle_sample(1.0, 1.0, 0.25 * PI));
        if self.is_rotation() {
            s.w.signum()
        } else {
            s.a.signum()
        }
    }
}

/// What a test compares, in its channel's frame ([`mca_cueing::channel`]: translation `q`, rotation
/// `ρ`, specific force `f = a + g_c ρ`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum TestKind {
    /// Platform specific force against the vehicle's, translational input (surge, sway, heave).
    Translational,
    /// Platform rotation rate against the vehicle's, rotational input (pitch, roll, yaw).
    Rotational,
    /// Platform specific force against `g·ρ_v`, rotational input (pitch-to-surge, roll-to-sway:
    /// the false specific force of a pure rotation).
    RotationToTranslation,
    /// Platform rotation against `f_v / g`, translational input (surge-to-pitch, sway-to-roll:
    /// tilt coordination).
    TranslationToRotation,
}

/// One OMCT test: an input axis and the response measured (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum OmctTest {
    /// Platform specific force `f_x = a_x + gθ` against the vehicle's, surge input.
    Surge,
    /// Platform pitch rate against the vehicle's, pitch input.
    Pitch,
    /// Platform specific force against `g θ_v`, pitch input (cross-coupling: false cue).
    PitchToSurge,
    /// Platform pitch against `f_v / g`, surge input (cross-coupling: tilt coordination).
    SurgeToPitch,
    /// Sensed specific force against the vehicle's sensed specific force, surge input.
    SensedSurge,
    /// Sensed pitch rate against the vehicle's sensed pitch rate, pitch input.
    SensedPitch,
    /// Sensed specific force against the otolith's response to `g θ_v`, pitch input.
    SensedPitchToSurge,
    /// Sensed pitch rate against the canal's response to `ḟ_v / g`, surge input.
    SensedSurgeToPitch,
    /// Platform specific force `f_y = a_y − gφ` against the vehicle's, sway input.
    Sway,
    /// Platform roll rate against the vehicle's, roll input.
    Roll,
    /// Platform `f_y` against `−g φ_v`, roll input (cross-coupling: false cue).
    RollToSway,
    /// Platform roll against `−f_y,v / g`, sway input (cross-coupling: tilt coordination).
    SwayToRoll,
    /// Sensed lateral specific force against the vehicle's, sway input.
    SensedSway,
    /// Sensed roll rate against the vehicle's, roll input.
    SensedRoll,
    /// Sensed lateral specific force against the otolith's response to `−g φ_v`, roll input.
    SensedRollToSway,
    /// Sensed roll rate against the canal's response to `−ḟ_y,v / g`, sway input.
    SensedSwayToRoll,
    /// Platform vertical acceleration `a_z` against the vehicle's, heave input.
    Heave,
    /// Sensed vertical specific force against the vehicle's, heave input.
    SensedHeave,
    /// Platform yaw rate against the vehicle's, yaw input.
    Yaw,
    /// Sensed yaw rate against the vehicle's, yaw input.
    SensedYaw,
}

/// Every test: `(test, id, channel, kind, sensed, description)`, in report order.
const TESTS: [(OmctTest, &str, Channel, TestKind, bool, &str); 20] = {
    use Channel::{Lateral, Longitudinal, Vertical, Yaw};
    use TestKind::Translational;
    use TestKind::{RotationToTranslation as R2T, Rotational, TranslationToRotation as T2R};
    [
        (
            OmctTest::Surge,
            "surge",
            Longitudinal,
            Translational,
            false,
            "surge: platform f_x = a_x + gθ / vehicle f_x",
        ),
        (
            OmctTest::Pitch,
            "pitch",
            Longitudinal,
            Rotational,
            false,
            "pitch: platform pitch rate / vehicle pitch rate",
        ),
        (
            OmctTest::PitchToSurge,
            "pitch-to-surge",
            Longitudinal,
            R2T,
            false,
            "pitch to surge: platform f_x / (g θ_vehicle), pitch input",
        ),
        (
            OmctTest::SurgeToPitch,
            "surge-to-pitch",
            Longitudinal,
            T2R,
            false,
            "surge to pitch: platform θ / (f_vehicle / g), surge input",
        ),
        (
            OmctTest::SensedSurge,
            "sensed-surge",
            Longitudinal,
            Translational,
            true,
            "sensed surge: platform f̂ / vehicle f̂",
        ),
        (
            OmctTest::SensedPitch,
            "sensed-pitch",
            Longitudinal,
            Rotational,
            true,
            "sensed pitch: platform ω̂ / vehicle ω̂",
        ),
        (
            OmctTest::SensedPitchToSurge,
            "sensed-pitch-to-surge",
            Longitudinal,
            R2T,
            true,
            "sensed pitch to surge: platform f̂ / otolith(g θ_vehicle), pitch input",
        ),
        (
            OmctTest::SensedSurgeToPitch,
            "sensed-surge-to-pitch",
            Longitudinal,
            T2R,
            true,
            "sensed surge to pitch: platform ω̂ / canal(ḟ_vehicle / g), surge input",
        ),
        (
            OmctTest::Sway,
            "sway",
            Lateral,
            Translational,
            false,
            "sway: platform f_y = a_y − gφ / vehicle f_y",
        ),
        (
            OmctTest::Roll,
            "roll",
            Lateral,
            Rotational,
            false,
            "roll: platform roll rate / vehicle roll rate",
        ),
        (
            OmctTest::RollToSway,
            "roll-to-sway",
            Lateral,
            R2T,
            false,
            "roll to sway: platform f_y / (−g φ_vehicle), roll input",
        ),
        (
            OmctTest::SwayToRoll,
            "sway-to-roll",
            Lateral,
            T2R,
            false,
            "sway to roll: platform φ / (−f_y,vehicle / g), sway input",
        ),
        (
            OmctTest::SensedSway,
            "sensed-sway",
            Lateral,
            Translational,
            true,
            "sensed sway: platform f̂_y / vehicle f̂_y",
        ),
        (
            OmctTest::SensedRoll,
            "sensed-roll",
            Lateral,
            Rotational,
            true,
            "sensed roll: platform ω̂_φ / vehicle ω̂_φ",
        ),
        (
            OmctTest::SensedRollToSway,
            "sensed-roll-to-sway",
            Lateral,
            R2T,
            true,
            "sensed roll to sway: platform f̂_y / otolith(−g φ_vehicle), roll input",
        ),
        (
            OmctTest::SensedSwayToRoll,
            "sensed-sway-to-roll",
            Lateral,
            T2R,
            true,
            "sensed sway to roll: platform ω̂_φ / canal(−ḟ_y,vehicle / g), sway input",
        ),
        (
            OmctTest::Heave,
            "heave",
            Vertical,
            Translational,
            false,
            "heave: platform a_z / vehicle a_z",
        ),
        (
            OmctTest::SensedHeave,
            "sensed-heave",
            Vertical,
            Translational,
            true,
            "sensed heave: platform f̂_z / vehicle f̂_z",
        ),
        (
            OmctTest::Yaw,
            "yaw",
            Yaw,
            Rotational,
            false,
            "yaw: platform yaw rate / vehicle yaw rate",
        ),
        (
            OmctTest::SensedYaw,
            "sensed-yaw",
            Yaw,
            Rotational,
            true,
            "sensed yaw: platform ω̂_ψ / vehicle ω̂_ψ",
        ),
    ]
};

impl OmctTest {
    /// The tests of the longitudinal channel, in report order: direct, cross-coupling, sensed.
    pub const LONGITUDINAL: [OmctTest; 8] = [
        OmctTest::Surge,
        OmctTest::Pitch,
        OmctTest::PitchToSurge,
        OmctTest::SurgeToPitch,
        OmctTest::SensedSurge,
        OmctTest::SensedPitch,
        OmctTest::SensedPitchToSurge,
        OmctTest::SensedSurgeToPitch,
    ];

    /// Every test, in report order: channel by channel ([`Channel::ALL`]), within a channel
    /// direct, cross-coupling, sensed.
    pub const ALL: [OmctTest; 20] = {
        let mut out = [OmctTest::Surge; 20];
        let mut i = 0;
        while i < 20 {
            // `row` indexes the table by discriminant.
            assert!(TESTS[i].0 as usize == i);
            out[i] = TESTS[i].0;
            i += 1;
        }
        out
    };

    /// The tests of `channel`, in report order.
    pub fn of(channel: Channel) -> impl Iterator<Item = OmctTest> {
        Self::ALL
            .into_iter()
            .filter(move |t| t.channel() == channel)
    }

    fn row(
        self,
    ) -> &'static (
        OmctTest,
        &'static str,
        Channel,
        TestKind,
        bool,
        &'static str,
    ) {
        // The table is in discriminant order (checked at compile time in `ALL`).
        &TESTS[self as usize]
    }

    /// Identifier used in files: `"surge"`, `"pitch"`, `"pitch-to-surge"`, `"surge-to-pitch"`,
    /// `"sensed-surge"`, …, `"roll-to-sway"`, `"heave"`, `"sensed-yaw"`.
    pub fn id(self) -> &'static str {
        self.row().1
    }

    /// The test with identifier `id` ([`OmctTest::id`]).
    pub fn from_id(id: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.id() == id)
    }

    /// The channel the test belongs to.
    pub fn channel(self) -> Channel {
        self.row().2
    }

    /// What the test compares.
    pub fn kind(self) -> TestKind {
        self.row().3
    }

    /// The input axis of the run the test is measured on: the channel's translation for the
    /// translational and translation-to-rotation tests, its rotation for the others.
    pub fn input(self) -> Axis {
        let rotation = matches!(
            self.kind(),
            TestKind::Rotational | TestKind::RotationToTranslation
        );
        Axis::of(self.channel())
            .find(|a| a.is_rotation() == rotation)
            .unwrap_or(Axis::Surge)
    }

    /// Whether the test is on the sensations (through the vestibular models).
    pub fn is_sensed(self) -> bool {
        self.row().4
    }

    /// Whether the test is a cross-coupling test (response in another channel than the input).
    pub fn is_cross(self) -> bool {
        matches!(
            self.kind(),
            TestKind::RotationToTranslation | TestKind::TranslationToRotation
        )
    }

    /// What the response is, for reports and plot titles.
    pub fn description(self) -> &'static str {
        self.row().5
    }
}

/// How the OMCT is run: frequencies, input amplitudes, settling and analysis lengths.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OmctSettings {
    /// Frequencies (rad/s), strictly increasing, each with at least 4 samples per period.
    /// Default [`omct_frequencies`].
    pub frequencies: Vec<f64>,
    /// Amplitude `A` of the vehicle specific force of the surge runs (m/s²). Default 0.5.
    pub surge_amplitude: f64,
    /// Amplitude `B` of the vehicle pitch angle of the pitch runs (rad). Default 0.002 (0.11°;
    /// pitch rate `Bω`, 0.032 rad/s at 15.85 rad/s: a platform that followed it at the scale
    /// factor 0.5 would stay below a 3 °/s tilt-rate limit).
    pub pitch_amplitude: f64,
    /// Amplitude of the vehicle lateral specific force of the sway runs (m/s²). Default 0.5, as
    /// surge.
    pub sway_amplitude: f64,
    /// Amplitude of the vehicle roll angle of the roll runs (rad). Default 0.002, as pitch.
    pub roll_amplitude: f64,
    /// Amplitude of the vehicle vertical acceleration of the heave runs (m/s²). Default 0.1
    /// (the shipped 6-DoF vertical MPC's plan reaches its ±2.92 cm stroke below 2.5 rad/s at
    /// this amplitude and at a half and a quarter of it: a describing function there,
    /// docs/omct.md).
    pub heave_amplitude: f64,
    /// Amplitude of the vehicle yaw angle of the yaw runs (rad). Default 0.002, as pitch.
    pub yaw_amplitude: f64,
    /// Settling: at least this many periods before the analysis window. Default 2.
    pub settle_periods: f64,
    /// Settling: at least this long (s). Default 60.
    pub settle_min: f64,
    /// Analysis window: at least this many whole periods, ≥ 2 (the settling check compares the
    /// window's halves). Default 2.
    pub analysis_periods: usize,
    /// Analysis window: at least this long (s), rounded up to whole periods. Default 20.
    pub analysis_min: f64,
}

impl Default for OmctSettings {
    fn default() -> Self {
        Self {
            frequencies: omct_frequencies().to_vec(),
            surge_amplitude: 0.5,
            pitch_amplitude: 0.002,
            sway_amplitude: 0.5,
            roll_amplitude: 0.002,
            heave_amplitude: 0.1,
            yaw_amplitude: 0.002,
            settle_periods: 2.0,
            settle_min: 60.0,
            analysis_periods: 2,
            analysis_min: 20.0,
        }
    }
}

/// The error of a bad setting; a number is printed by [`mca_cueing::error::num`] (`1e300`, not 300
/// digits).
pub(crate) fn invalid(
    field: &'static str,
    value: impl std::fmt::Display,
    reason: &str,
) -> TuningError {
    let text = value.to_string();
    TuningError::InvalidOmctSetting {
        field,
        value: text.parse::<f64>().map_or(text, mca_cueing::error::num),
        reason: reason.to_string(),
    }
}

/// The sample counts of one run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct RunPlan {
    /// Samples before the analysis window.
    pub settle: usize,
    /// Samples of the analysis window.
    pub analysis: usize,
    /// Whole periods the analysis window spans (to within half a sample).
    pub periods: usize,
    /// Samples run after the analysis window but not analysed ([`Omct::with_lookahead`]).
    pub tail: usize,
}

impl RunPlan {
    /// Samples of the whole run.
    pub fn samples(&self) -> usize {
        self.settle + self.analysis + self.tail
    }

    /// The analysis window's sample indices.
    pub fn window(&self) -> std::ops::Range<usize> {
        self.settle..self.settle + self.analysis
    }
}

impl OmctSettings {
    /// The samples of a run at `omega` (rad/s) with sample time `dt` (s). Call
    /// [`OmctSettings::validate`] first; on unvalidated settings the counts may be meaningless.
    pub fn plan(&self, omega: f64, dt: f64) -> RunPlan {
        let period = 2.0 * PI / omega;
        let settle_s = (self.settle_periods * period).max(self.settle_min);
        let periods = self
            .analysis_periods
            .max((self.analysis_min / period - 1e-9).ceil().max(0.0) as usize);
        RunPlan {
            settle: (settle_s / dt - 1e-9).ceil().max(0.0) as usize,
            analysis: ((periods as f64 * period / dt).round() as usize).max(1),
            periods,
            tail: 0,
        }
    }

    /// Check every field for sample time `dt`; the error
    /// ([`TuningError::InvalidOmctSetting`]) names the first bad one. A run may not exceed
    /// [`mca_cueing::recording::MAX_SAMPLES`] samples.
    pub fn validate(&self, dt: f64) -> Result<(), TuningError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(invalid("dt", dt, "must be finite and > 0"));
        }
        if self.frequencies.is_empty() {
            return Err(invalid("frequencies", "[]", "need at least one frequency"));
        }
        let nyquist4 = PI / (2.0 * dt);
        let mut prev = 0.0;
        for &w in &self.frequencies {
            if !(w.is_finite() && w > 0.0) {
                return Err(invalid(
                    "frequencies",
                    w,
                    "every frequency must be finite and > 0",
                ));
            }
            if w <= prev {
                return Err(invalid(
                    "frequencies",
                    w,
                    &format!(
                        "frequencies must increase strictly (previous {})",
                        mca_cueing::error::num(prev)
                    ),
                ));
            }
            if w > nyquist4 {
                return Err(invalid(
                    "frequencies",
                    w,
                    &format!(
                        "above π/(2·dt) = {nyquist4:.4} rad/s: fewer than 4 samples per period at \
                         dt = {dt} s"
                    ),
                ));
            }
            prev = w;
        }
        for (field, v) in [
            ("surge_amplitude", self.surge_amplitude),
            ("pitch_amplitude", self.pitch_amplitude),
            ("sway_amplitude", self.sway_amplitude),
            ("roll_amplitude", self.roll_amplitude),
            ("heave_amplitude", self.heave_amplitude),
            ("yaw_amplitude", self.yaw_amplitude),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(field, v, "must be finite and > 0"));
            }
        }
        for (field, v) in [
            ("settle_periods", self.settle_periods),
            ("settle_min", self.settle_min),
            ("analysis_min", self.analysis_min),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(field, v, "must be finite and ≥ 0"));
            }
        }
        if self.analysis_periods < 2 {
            return Err(invalid(
                "analysis_periods",
                self.analysis_periods,
                "must be ≥ 2 (the settling check compares the halves of the window)",
            ));
        }
        let w0 = self.frequencies[0];
        let samples = (self.settle_periods * 2.0 * PI / w0).max(self.settle_min) / dt
            + (self.analysis_periods as f64 * 2.0 * PI / w0).max(self.analysis_min + 2.0 * PI / w0)
                / dt;
        if samples > mca_cueing::recording::MAX_SAMPLES as f64 {
            return Err(invalid(
                "frequencies",
                w0,
                &format!(
                    "the run at the lowest frequency would take about {samples:.3e} samples, more \
                     than {}: raise the lowest frequency",
                    mca_cueing::recording::MAX_SAMPLES
                ),
            ));
        }
        Ok(())
    }

    /// The input amplitude of `axis` (m/s² for a translation, rad for a rotation).
    pub fn amplitude(&self, axis: Axis) -> f64 {
        match axis {
            Axis::Surge => self.surge_amplitude,
            Axis::Pitch => self.pitch_amplitude,
            Axis::Sway => self.sway_amplitude,
            Axis::Roll => self.roll_amplitude,
            Axis::Heave => self.heave_amplitude,
            Axis::Yaw => self.yaw_amplitude,
        }
    }
}

/// The limits activity of one step, reported by an [`OmctProbe`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LimitActivity {
    /// A limit acted on this step (a QP constraint at its bound, a clip, a rate limiter).
    pub active: bool,
    /// The largest use of any limit on this step, `|value| / limit` (1 = at the limit).
    pub usage: f64,
    /// Which limit that was, e.g. `"θ"`, `"Δω_θ"`, `"tilt rate"` (empty if none).
    pub limit: &'static str,
    /// For a predicted output of an MPC, the prediction step (1…Np) at which it was reached.
    pub step: Option<usize>,
}

/// What the OMCT needs of an algorithm beyond [`CueingAlgorithm`]: whether its own limits acted,
/// so that a describing function can be told from a frequency response. Both methods have
/// defaults for an algorithm without limits of its own.
pub trait OmctProbe: CueingAlgorithm {
    /// Start (`true`, before the first step of the analysis window) or stop (`false`, before a
    /// run) watching the limits, e.g. to switch on recording that costs time.
    fn watch(&mut self, _on: bool) {}

    /// The limits activity of the step just taken (called only while watching).
    fn activity(&mut self) -> LimitActivity {
        LimitActivity::default()
    }

    /// Steps since the last reset at which a leg of the platform left its stroke or exceeded
    /// its speed or acceleration, by exact inverse kinematics (a 6-DoF platform,
    /// [`crate::omct_six::SixDofChannel`]; 0 for a channel algorithm, which has no legs).
    fn leg_violations(&self) -> usize {
        0
    }
}

impl OmctProbe for Washout {
    /// The clip of the scaled specific force and pitch rate and the tilt-rate limiter; usage is
    /// the largest of `|f_s|/f_max`, `|w_s|/w_max`, `|ω_tilt|/r_max`.
    fn activity(&mut self) -> LimitActivity {
        let s = self.last_step();
        let c = self.params().config();
        // Without a tilt axis (the vertical and yaw channels) or with `tilt.rate_max = 0` the
        // tilt rate is held at 0: no tilt coordination, not a limiter acting.
        let tilt = c.channel.has_tilt() && c.tilt.rate_max > 0.0;
        let mut a = LimitActivity {
            active: s.f_clipped || s.w_clipped || (tilt && s.tilt_rate_limited),
            ..LimitActivity::default()
        };
        for (limit, usage) in [
            ("f_s clip", s.f_scaled.abs() / c.limits.f_max),
            ("w_s clip", s.w_scaled.abs() / c.limits.w_max),
            (
                "tilt rate",
                if tilt {
                    s.w_tilt.abs() / c.tilt.rate_max
                } else {
                    0.0
                },
            ),
        ] {
            if usage > a.usage {
                (a.usage, a.limit) = (usage, limit);
            }
        }
        a
    }
}

impl OmctProbe for MpcCueing {
    fn watch(&mut self, on: bool) {
        self.set_record_qp(on);
    }

    /// Every constraint row `lo ≤ a_iᵀΔU ≤ hi` of the step's hard QP (input rates, inputs, and
    /// the constrained outputs at every step of the horizon) at the solution: usage
    /// `|a_iᵀΔU − c_i| / h_i` with `c, h` the middle and half-width of the bounds — for the
    /// symmetric limits `|Δu|/Δu_max`, `|u|/u_max`, `|y|/y_max` over the whole horizon; active
    /// at usage ≥ 1 − 1e-6. A step that needed the softened fallback counts as active.
    fn activity(&mut self) -> LimitActivity {
        if self.diagnostics().infeasible {
            return LimitActivity {
                active: true,
                usage: 1.0,
                limit: "infeasible QP",
                step: None,
            };
        }
        let z = self.last_solution().to_vec();
        let problem = self.condensed();
        let a = problem.a();
        let layout = problem.layout();
        let nc = problem.nc();
        let (sum_start, u_start, y_start) =
            (layout.sum_start(nc), layout.u_start(nc), layout.y_start(nc));
        let split = problem.nu() == 3;
        let input = |c: usize| match (c, split) {
            (0, _) => "a_x",
            (1, false) => "ω_θ",
            (1, true) => "ω_tilt",
            _ => "ω_rot",
        };
        let rate = |c: usize| match (c, split) {
            (0, _) => "Δa_x",
            (1, false) => "Δω_θ",
            (1, true) => "Δω_tilt",
            _ => "Δω_rot",
        };
        let output = |c: usize| match c {
            mca_cueing::plant::Y_X => "x",
            mca_cueing::plant::Y_V => "v",
            mca_cueing::plant::Y_THETA => "θ",
            mca_cueing::plant::Y_W_TOTAL => "ω_θ (total)",
            _ => "output",
        };
        let (_, lo, hi) = self.last_qp();
        // A·ΔU, column by column (A is column-major).
        let mut az = vec![0.0; a.nrows()];
        for (j, &zj) in z.iter().enumerate() {
            for (i, v) in az.iter_mut().enumerate() {
                *v += a[(i, j)] * zj;
            }
        }
        let mut out = LimitActivity::default();
        for (i, &v) in az.iter().enumerate() {
            let (l, h) = (lo[i], hi[i]);
            if !(l.is_finite() && h.is_finite()) || h <= l {
                continue;
            }
            let usage = (v - 0.5 * (l + h)).abs() / (0.5 * (h - l));
            if usage > out.usage {
                out.usage = usage;
                (out.limit, out.step) = if i < sum_start {
                    let n = layout.du_channels.len().max(1);
                    (rate(layout.du_channels[i % n]), None)
                } else if i < u_start {
                    ("Δω_θ (total)", None)
                } else if i < y_start {
                    let n = layout.u_channels.len().max(1);
                    (input(layout.u_channels[(i - u_start) % n]), None)
                } else {
                    let n = layout.y_channels.len().max(1);
                    let r = i - y_start;
                    (output(layout.y_channels[r % n]), Some(r / n + 1))
                };
            }
        }
        out.active = out.usage >= 1.0 - 1e-6;
        out
    }
}

/// The closed loop's observer of an [`OmctProbe`]: switches its watching on at the start of the
/// analysis window and off at its end (and before the run), and counts the steps in the window
/// at which a limit acted and the largest use of a limit.
struct Watch {
    window: std::ops::Range<usize>,
    limited: usize,
    peak: LimitActivity,
}

impl Watch {
    fn new(window: std::ops::Range<usize>) -> Self {
        Self {
            window,
            limited: 0,
            peak: LimitActivity::default(),
        }
    }
}

impl<A: OmctProbe + ?Sized> StepObserver<A> for Watch {
    fn start(&mut self, algo: &mut A, _steps: usize) {
        algo.watch(false);
        (self.limited, self.peak) = (0, LimitActivity::default());
    }
    fn before_step(&mut self, algo: &mut A, k: usize, _sample: &ChannelSample) {
        if k == self.window.start {
            algo.watch(true);
        } else if k == self.window.end {
            algo.watch(false);
        }
    }
    fn after_step(&mut self, algo: &mut A, step: &Step<'_, A>) {
        if self.window.contains(&step.index) {
            let a = algo.activity();
            self.limited += usize::from(a.active);
            if a.usage > self.peak.usage {
                self.peak = a;
            }
        }
    }
}

/// `e^{−jωdt/2}·sinc(ωdt/2)`: the continuous fundamental of a zero-order-held sequence whose
/// sampled phasor is 1 (the hold's half-sample delay and its averaging).
pub fn hold_factor(omega: f64, dt: f64) -> c64 {
    let h = 0.5 * omega * dt;
    c64::new(h.cos(), -h.sin()) * sinc(h)
}

/// `sinc²(ωdt/2)`: the continuous fundamental of a sequence joined by straight lines (the
/// platform pitch under a held pitch rate) whose sampled phasor is 1.
pub fn ramp_factor(omega: f64, dt: f64) -> f64 {
    let s = sinc(0.5 * omega * dt);
    s * s
}

fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-8 { 1.0 } else { x.sin() / x }
}

/// A least-squares fit `y_k ≈ c₀ + Re(Y e^{jωt_k})` over a window.
#[derive(Clone, Copy, Debug)]
struct Fit {
    phasor: c64,
    /// Sum of squares of the residual.
    residual: f64,
    /// Sum of squares of the fitted fundamental.
    fundamental: f64,
}

/// Fit `y[k]`, `k ∈ range`, at times `t_k = k·dt`.
fn fit(y: &[f64], range: std::ops::Range<usize>, omega: f64, dt: f64) -> Fit {
    // Normal equations of the basis [cos, sin, 1].
    let mut m = [[0.0f64; 3]; 3];
    let mut b = [0.0f64; 3];
    for k in range.clone() {
        let (s, c) = (omega * k as f64 * dt).sin_cos();
        let phi = [c, s, 1.0];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += phi[i] * phi[j];
            }
            b[i] += phi[i] * y[k];
        }
    }
    let p = solve3(m, b);
    let (mut residual, mut fundamental) = (0.0, 0.0);
    for k in range {
        let (s, c) = (omega * k as f64 * dt).sin_cos();
        let f1 = p[0] * c + p[1] * s;
        let r = y[k] - f1 - p[2];
        residual += r * r;
        fundamental += f1 * f1;
    }
    Fit {
        phasor: c64::new(p[0], -p[1]),
        residual,
        fundamental,
    }
}

/// Solve a 3×3 system by Gaussian elimination with partial pivoting (the normal equations of a
/// window of at least one period are well conditioned; a singular one gives zeros).
fn solve3(mut m: [[f64; 3]; 3], mut b: [f64; 3]) -> [f64; 3] {
    for col in 0..3 {
        let piv = (col..3)
            .max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))
            .unwrap_or(col);
        m.swap(col, piv);
        b.swap(col, piv);
        if m[col][col] == 0.0 {
            return [0.0; 3];
        }
        for r in col + 1..3 {
            let f = m[r][col] / m[col][col];
            for c in col..3 {
                m[r][c] -= f * m[col][c];
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = [0.0; 3];
    for r in (0..3).rev() {
        let mut s = b[r];
        for c in r + 1..3 {
            s -= m[r][c] * x[c];
        }
        x[r] = s / m[r][r];
    }
    x
}

/// One point of a test: the response at one frequency.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OmctPoint {
    /// The test.
    pub test: OmctTest,
    /// Frequency (rad/s).
    pub frequency: f64,
    /// Gain `|H(jω)|` (ratio).
    pub gain: f64,
    /// Phase `arg H(jω)` (degrees), unwrapped along the frequencies of the test (no jump of more
    /// than 180° between neighbours), the whole curve shifted by the multiple of 360° that
    /// brings its mean nearest 0; `None` if the gain is below 1e-9 (no response).
    pub phase_deg: Option<f64>,
    /// Distortion of the response signal: RMS of everything but the fundamental and the mean,
    /// over the RMS of the fundamental; `None` without a response.
    pub distortion: Option<f64>,
    /// `|H₁ − H₂| / |H|` of the window's two halves; `None` without a response.
    pub settling: Option<f64>,
    /// Real part of `H(jω)`.
    pub re: f64,
    /// Imaginary part of `H(jω)`.
    pub im: f64,
}

impl OmctPoint {
    /// `H(jω)` as a complex number.
    pub fn response(&self) -> c64 {
        c64::new(self.re, self.im)
    }

    /// The gain in decibels, `20 log₁₀ |H|` (−∞ without a response).
    pub fn gain_db(&self) -> f64 {
        20.0 * self.gain.log10()
    }
}

/// One closed-loop run of the OMCT (one input axis at one frequency) and what acted in it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OmctRun {
    /// Input axis.
    pub input: Axis,
    /// Frequency (rad/s).
    pub frequency: f64,
    /// Input amplitude (m/s² for a translation, rad for a rotation).
    pub amplitude: f64,
    /// Samples of the run, of its settling and of its analysis window, and the whole periods
    /// of the window.
    pub plan: RunPlan,
    /// Steps of the analysis window at which a limit of the algorithm acted
    /// ([`OmctProbe::activity`]); 0 means the measured response is the linear one.
    pub limited_steps: usize,
    /// Largest use of any of the algorithm's limits over the analysis window (1 = at a limit).
    pub peak_limit_usage: f64,
    /// Which limit that was (e.g. `"θ at prediction step 570"`, `"tilt rate"`), if any.
    pub peak_limit: Option<String>,
    /// Steps of the whole run at which the safety envelope changed the command.
    pub envelope_steps: usize,
    /// Steps of the whole run whose QP was infeasible (softened fallback).
    pub infeasible_steps: usize,
    /// Vehicle samples the plausibility guard clipped or held (whole run).
    pub implausible_samples: usize,
    /// Samples of the whole run outside the workspace limits ([`Metrics::workspace_violations`]).
    pub workspace_violations: usize,
    /// Steps of the whole run at which a leg left its stroke or exceeded its speed or
    /// acceleration ([`OmctProbe::leg_violations`]; 0 for a channel algorithm).
    pub leg_violations: usize,
    /// Peak `|q|/x_max` of the channel's translation over the analysis window (the
    /// longitudinal channel's `x`, the lateral's `y`, the vertical's `z`).
    pub usage_x: f64,
    /// Peak `|ρ|/θ_max` of the channel's rotation over the analysis window (pitch, roll, yaw).
    pub usage_theta: f64,
}

impl OmctRun {
    /// Nothing nonlinear acted: no limit of the algorithm in the analysis window, no envelope
    /// intervention, infeasible step or implausible sample in the run. (The simulated plant
    /// itself is linear and unbounded: a workspace violation is unsafe, see
    /// [`OmctRun::is_safe`], but does not make the measurement nonlinear.)
    pub fn is_linear(&self) -> bool {
        self.limited_steps == 0
            && self.envelope_steps == 0
            && self.infeasible_steps == 0
            && self.implausible_samples == 0
    }

    /// The platform stayed inside its workspace limits (and its legs inside their strokes)
    /// over the whole run.
    pub fn is_safe(&self) -> bool {
        self.workspace_violations == 0 && self.leg_violations == 0
    }
}

/// The OMCT of one algorithm: every test at every frequency, and the runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OmctReport {
    /// The algorithm's name ([`CueingAlgorithm::name`]).
    pub algorithm: String,
    /// The settings used.
    pub settings: OmctSettings,
    /// Sample time (s).
    pub dt: f64,
    /// Points, test by test ([`OmctTest::ALL`] order, the tests of the channels measured),
    /// frequency by frequency.
    pub points: Vec<OmctPoint>,
    /// Runs, axis by axis ([`Axis::ALL`] order, the axes of the channels measured), frequency
    /// by frequency.
    pub runs: Vec<OmctRun>,
}

impl OmctReport {
    /// The point of `test` at the `index`-th frequency (`None` if the test's channel was not
    /// measured).
    pub fn point(&self, test: OmctTest, index: usize) -> Option<&OmctPoint> {
        let f = *self.settings.frequencies.get(index)?;
        self.points_of(test).find(|p| p.frequency == f)
    }

    /// The channels measured, in [`Channel::ALL`] order.
    pub fn channels(&self) -> Vec<Channel> {
        Channel::ALL
            .into_iter()
            .filter(|&c| self.runs.iter().any(|r| r.input.channel() == c))
            .collect()
    }

    /// The tests measured, in report order.
    pub fn tests(&self) -> Vec<OmctTest> {
        OmctTest::ALL
            .into_iter()
            .filter(|&t| self.points.iter().any(|p| p.test == t))
            .collect()
    }

    /// One report of the reports of the same algorithm on different channels (e.g. the four
    /// channels of a 6-DoF controller, [`omct_six_dof_mpc`]): their points and runs in report
    /// order, the first report's algorithm name.
    ///
    /// # Errors
    /// [`TuningError::InvalidOmctSetting`] if there is no report, if two measure the same
    /// channel, or if their settings or sample times differ.
    pub fn merge(reports: Vec<OmctReport>) -> Result<OmctReport, TuningError> {
        let Some(first) = reports.first() else {
            return Err(invalid("channels", "[]", "no report to merge"));
        };
        let (settings, dt, algorithm) = (first.settings.clone(), first.dt, first.algorithm.clone());
        let mut seen: Vec<Channel> = Vec::new();
        for r in &reports {
            if r.dt != dt {
                return Err(invalid(
                    "dt",
                    r.dt,
                    &format!("the channels must share one sample time (the first has {dt} s)"),
                ));
            }
            if r.settings != settings {
                return Err(invalid(
                    "settings",
                    r.algorithm.clone(),
                    "the reports were measured with different settings",
                ));
            }
            for c in r.channels() {
                if seen.contains(&c) {
                    return Err(invalid("channels", c, "measured twice"));
                }
                seen.push(c);
            }
        }
        let mut points: Vec<OmctPoint> = Vec::new();
        let mut runs: Vec<OmctRun> = Vec::new();
        for r in reports {
            points.extend(r.points);
            runs.extend(r.runs);
        }
        let rank = |t: OmctTest| t as usize;
        points.sort_by_key(|p| rank(p.test));
        let axis_rank = |a: Axis| Axis::ALL.iter().position(|&b| b == a).unwrap_or(usize::MAX);
        runs.sort_by_key(|r| axis_rank(r.input));
        Ok(OmctReport {
            algorithm,
            settings,
            dt,
            points,
            runs,
        })
    }

    /// The points of `test`, by frequency.
    pub fn points_of(&self, test: OmctTest) -> impl Iterator<Item = &OmctPoint> + '_ {
        self.points.iter().filter(move |p| p.test == test)
    }

    /// The run `point` was measured in (its test's input at its frequency).
    pub fn run_of(&self, point: &OmctPoint) -> Option<&OmctRun> {
        self.runs
            .iter()
            .find(|r| r.input == point.test.input() && r.frequency == point.frequency)
    }

    /// Whether every run was linear ([`OmctRun::is_linear`]).
    pub fn is_linear(&self) -> bool {
        self.runs.iter().all(OmctRun::is_linear)
    }

    /// Whether every run stayed inside the workspace ([`OmctRun::is_safe`]).
    pub fn is_safe(&self) -> bool {
        self.runs.iter().all(OmctRun::is_safe)
    }

    /// Largest distortion over all points (0 if none has one).
    pub fn max_distortion(&self) -> f64 {
        self.points
            .iter()
            .filter_map(|p| p.distortion)
            .fold(0.0, f64::max)
    }

    /// Largest settling indicator over all points (0 if none has one).
    pub fn max_settling(&self) -> f64 {
        self.points
            .iter()
            .filter_map(|p| p.settling)
            .fold(0.0, f64::max)
    }
}

/// The measured responses of one run, per test of its axis, before phase unwrapping.
struct RunResult {
    run: OmctRun,
    name: String,
    /// `(test, H, distortion, settling)`.
    points: Vec<(OmctTest, c64, Option<f64>, Option<f64>)>,
}

/// Below this gain a response is taken as absent (no phase, distortion or settling).
const NO_RESPONSE: f64 = 1e-9;

/// The OMCT runner for one closed loop (plant, vestibular models and limits of a cueing
/// configuration) and the tests of its channel ([`mca_cueing::ValidatedPlatform::channel`]).
#[derive(Clone, Debug)]
pub struct Omct {
    settings: OmctSettings,
    lookahead: usize,
    channel: Channel,
    closed_loop: ClosedLoop,
    models: VestibularModels,
    limits: Limits,
    dt: f64,
}

impl Omct {
    /// The OMCT with the closed loop of `cfg` ([`ClosedLoop::from_config`]: plant, vestibular
    /// models, sample time) and its workspace limits: the tests of `cfg`'s channel (the
    /// longitudinal channel's for [`CueingConfig::default`](mca_cueing::CueingConfig), a 6-DoF
    /// channel's for [`ValidatedSixDof::channel`]).
    ///
    /// # Errors
    /// [`TuningError::InvalidOmctSetting`] naming the first bad setting; the closed loop's
    /// errors.
    pub fn new(
        cfg: &mca_cueing::config::ValidatedPlatform,
        settings: OmctSettings,
    ) -> Result<Self, TuningError> {
        settings.validate(cfg.dt())?;
        Ok(Self {
            settings,
            lookahead: 0,
            channel: cfg.channel(),
            closed_loop: ClosedLoop::from_config(cfg)?,
            models: cfg.models(),
            limits: *cfg.limits(),
            dt: cfg.dt(),
        })
    }

    /// The same OMCT for an algorithm that reads its input `samples` ahead — the `preview`
    /// MPC reads `Np` samples ahead and holds the last sample beyond the end of the recording,
    /// which would be a spurious sustained input near the end. Each input is extended by
    /// `samples` after the analysis window (run, not analysed), so that no analysed step sees
    /// the end of the recording.
    pub fn with_lookahead(mut self, samples: usize) -> Self {
        self.lookahead = samples;
        self
    }

    /// The settings.
    pub fn settings(&self) -> &OmctSettings {
        &self.settings
    }

    /// The channel tested.
    pub fn channel(&self) -> Channel {
        self.channel
    }

    /// The input axes of the channel tested ([`Axis::of`]).
    pub fn axes(&self) -> impl Iterator<Item = Axis> {
        Axis::of(self.channel)
    }

    /// The sample counts of the run at `omega`.
    pub fn plan(&self, omega: f64) -> RunPlan {
        RunPlan {
            tail: self.lookahead,
            ..self.settings.plan(omega, self.dt)
        }
    }

    /// The vehicle input of the run of `axis` at `omega`, in the channel's frame: the
    /// body-frame samples of [`Axis::vehicle_sample`] projected by [`Channel::project`], as the
    /// 6-DoF controller ([`mca_cueing::sixdof`]) feeds its channels.
    ///
    /// # Errors
    /// [`TuningError::InvalidOmctSetting`] naming `axis` if it is not an axis of the channel
    /// tested.
    pub fn input(&self, axis: Axis, omega: f64) -> Result<ChannelDrive, TuningError> {
        if axis.channel() != self.channel {
            return Err(invalid(
                "axis",
                axis.as_str(),
                &format!(
                    "an axis of the {} channel; this OMCT tests the {} channel",
                    axis.channel(),
                    self.channel
                ),
            ));
        }
        let n = self.plan(omega).samples();
        let amp = self.settings.amplitude(axis);
        let dt = self.dt;
        let (a_x, w): (Vec<f64>, Vec<f64>) = (0..n)
            .map(|k| {
                let s = self
                    .channel
                    .project(&axis.vehicle_sample(amp, omega, k as f64 * dt));
                (s.a, s.w)
            })
            .unzip();
        Ok(ChannelDrive::from_samples(
            format!("omct-{}-{omega:.4}", axis.as_str()),
            dt,
            0.0,
            a_x,
            w,
            None,
        )?)
    }

    /// Run the OMCT of the algorithms `make` builds (one per run, given the run's input in the
    /// channel's frame, e.g. to load it as the preview of an MPC): every axis of the channel at
    /// every frequency, in parallel over the runs (rayon; the result does not depend on the
    /// number of threads).
    ///
    /// # Errors
    /// `make`'s errors and the closed loop's.
    pub fn measure<A, F>(&self, make: F) -> Result<OmctReport, TuningError>
    where
        A: OmctProbe,
        F: Fn(&ChannelDrive) -> Result<A, CueingError> + Sync,
    {
        let jobs: Vec<(Axis, f64)> = self
            .axes()
            .flat_map(|a| self.settings.frequencies.iter().map(move |&w| (a, w)))
            .collect();
        let results = jobs
            .par_iter()
            .map(|&(axis, omega)| {
                let scenario = self.input(axis, omega)?;
                let mut algo = make(&scenario)?;
                self.run(&mut algo, axis, omega, &scenario)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let nf = self.settings.frequencies.len();
        let mut points = Vec::with_capacity(OmctTest::of(self.channel).count() * nf);
        for test in OmctTest::of(self.channel) {
            let first = points.len();
            let mut prev: Option<f64> = None;
            for r in results.iter().filter(|r| r.run.input == test.input()) {
                let Some(&(_, h, distortion, settling)) =
                    r.points.iter().find(|(t, ..)| *t == test)
                else {
                    continue;
                };
                let gain = h.norm();
                let phase_deg = (gain >= NO_RESPONSE).then(|| {
                    let mut p = h.im.atan2(h.re).to_degrees();
                    if let Some(q) = prev {
                        p += 360.0 * ((q - p) / 360.0).round();
                    }
                    prev = Some(p);
                    p
                });
                points.push(OmctPoint {
                    test,
                    frequency: r.run.frequency,
                    gain,
                    phase_deg,
                    distortion,
                    settling,
                    re: h.re,
                    im: h.im,
                });
            }
            // Of the unwrapped curve's 360° shifts, the one whose mean phase is nearest 0 (a
            // third-order high-pass reads +244° at low frequency, not −116°).
            let phases: Vec<f64> = points[first..].iter().filter_map(|p| p.phase_deg).collect();
            if !phases.is_empty() {
                let mean = phases.iter().sum::<f64>() / phases.len() as f64;
                let shift = 360.0 * (mean / 360.0).round();
                for p in &mut points[first..] {
                    if let Some(ph) = p.phase_deg.as_mut() {
                        *ph -= shift;
                    }
                }
            }
        }
        Ok(OmctReport {
            algorithm: results.first().map(|r| r.name.clone()).unwrap_or_default(),
            settings: self.settings.clone(),
            dt: self.dt,
            points,
            runs: results.into_iter().map(|r| r.run).collect(),
        })
    }

    /// [`measure`](Self::measure) of the MPC of `cfg` (with its reference mode: a `preview` MPC
    /// previews each run's input, with a [lookahead](Self::with_lookahead) of `Np`), calling
    /// `on_run` as each run starts (e.g. for progress).
    ///
    /// # Errors
    /// [`TuningError::InvalidOmctSetting`] naming `channel` if `cfg` is for another channel
    /// than the one tested; the MPC's errors and the closed loop's.
    pub fn measure_mpc(
        &self,
        cfg: &ValidatedConfig,
        on_run: impl Fn() + Sync,
    ) -> Result<OmctReport, TuningError> {
        if cfg.channel() != self.channel {
            return Err(invalid(
                "channel",
                cfg.channel(),
                &format!(
                    "the MPC's channel; this OMCT tests the {} channel",
                    self.channel
                ),
            ));
        }
        let preview = cfg.reference() == mca_cueing::config::ReferenceMode::Preview;
        let make = |scenario: &ChannelDrive| {
            on_run();
            let mut mpc = MpcCueing::new(cfg)?;
            if preview {
                mpc.load_preview(scenario)?;
            }
            Ok(mpc)
        };
        if preview {
            self.clone().with_lookahead(cfg.np()).measure(make)
        } else {
            self.measure(make)
        }
    }

    /// [`measure`](Self::measure) of the washout of `params` on the channel tested (its
    /// `channel` set to it, as [`mca_cueing::sixdof::washout`] builds each channel's washout from
    /// one configuration) at this OMCT's sample time and with its workspace limits (for the
    /// safety envelope), calling `on_run` as each run starts.
    ///
    /// # Errors
    /// The washout's errors and the closed loop's.
    pub fn measure_washout(
        &self,
        params: &mca_cueing::config::ValidatedWashout,
        on_run: impl Fn() + Sync,
    ) -> Result<OmctReport, TuningError> {
        let params = mca_cueing::config::WashoutConfig {
            channel: self.channel,
            ..*params.config()
        }
        .validate()?;
        self.measure(|_| {
            on_run();
            Ok(Washout::new(&params, self.dt)?.with_limits(&self.limits))
        })
    }

    /// The vehicle's own sensations `(f̂_v, ω̂_v)` (unit scaling) of the first `n` samples of the
    /// input the sensed tests compare with, in the channel frame (`amp` signed as
    /// `Channel::project` maps the input): for a translational run f_v and ḟ_v/g, for a
    /// rotational run g·ρ_v and ω_v.
    fn vehicle_sensations(
        &self,
        axis: Axis,
        omega: f64,
        amp: f64,
        n: usize,
    ) -> Result<(Vec<f64>, Vec<f64>), TuningError> {
        let dt = self.dt;
        let mut vehicle = ReferenceGenerator::new(
            &self.models,
            Scaling {
                translational: 1.0,
                rotational: 1.0,
            },
            dt,
        )?;
        let (mut f_hat_v, mut w_hat_v) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for k in 0..n {
            let (s, c) = (omega * k as f64 * dt).sin_cos();
            let (f, w) = if axis.is_rotation() {
                (G * amp * s, amp * omega * c)
            } else {
                (amp * s, amp * omega * c / G)
            };
            let [fh, wh] = vehicle.step(&ChannelSample {
                t: k as f64 * dt,
                a: f,
                w,
                tilt: None,
            })?;
            f_hat_v.push(fh);
            w_hat_v.push(wh);
        }
        Ok((f_hat_v, w_hat_v))
    }

    /// One run and its analysis.
    fn run<A: OmctProbe>(
        &self,
        algo: &mut A,
        axis: Axis,
        omega: f64,
        scenario: &ChannelDrive,
    ) -> Result<RunResult, TuningError> {
        let plan = self.plan(omega);
        let dt = self.dt;
        let mut watch = Watch::new(plan.window());
        let traj = self.closed_loop.run_observed(algo, scenario, &mut watch)?;
        let (limited, peak_limit) = (watch.limited, watch.peak);
        let leg_violations = algo.leg_violations();
        let name = algo.name().to_string();
        let metrics = Metrics::compute(&traj, &self.limits);

        let amp = self.settings.amplitude(axis) * axis.channel_sign();
        let (f_hat_v, w_hat_v) = self.vehicle_sensations(axis, omega, amp, plan.samples())?;
        // The platform's specific force in the channel frame, `a + g_c ρ`.
        let g_c = self.models.tilt_gain;
        let f_x: Vec<f64> = traj
            .a_x_cmd
            .iter()
            .zip(&traj.theta)
            .map(|(a, th)| a + g_c * th)
            .collect();
        let signals = Signals {
            traj: &traj,
            g_c,
            f_x: &f_x,
            f_hat_v: &f_hat_v,
            w_hat_v: &w_hat_v,
        };

        let (lo, hi) = (plan.window().start, plan.window().end);
        let mid = lo + plan.analysis / 2;
        let mut points = Vec::new();
        for test in OmctTest::of(self.channel).filter(|t| t.input() == axis) {
            let (h, distortion) = signals.response(test, lo..hi, omega, dt, amp);
            let (h1, _) = signals.response(test, lo..mid, omega, dt, amp);
            let (h2, _) = signals.response(test, mid..hi, omega, dt, amp);
            let present = h.norm() >= NO_RESPONSE;
            points.push((
                test,
                h,
                distortion.filter(|_| present),
                present.then(|| (h1 - h2).norm() / h.norm()),
            ));
        }
        let peak = |v: &[f64], lim: f64| v[lo..hi].iter().fold(0.0f64, |m, x| m.max(x.abs())) / lim;
        let count = |v: &[bool]| v.iter().filter(|&&b| b).count();
        Ok(RunResult {
            run: OmctRun {
                input: axis,
                frequency: omega,
                amplitude: self.settings.amplitude(axis),
                plan,
                limited_steps: limited,
                peak_limit_usage: peak_limit.usage,
                peak_limit: match (peak_limit.limit, peak_limit.step) {
                    ("", _) => None,
                    (l, None) => Some(l.to_string()),
                    (l, Some(i)) => Some(format!("{l} at prediction step {i}")),
                },
                envelope_steps: count(&traj.envelope),
                infeasible_steps: count(&traj.infeasible),
                implausible_samples: count(&traj.implausible),
                workspace_violations: metrics.workspace_violations,
                leg_violations,
                usage_x: peak(&traj.x, self.limits.translation_max),
                usage_theta: peak(&traj.theta, self.limits.rotation_max),
            },
            name,
            points,
        })
    }
}

/// The signals of one run the tests are computed from (channel frame).
struct Signals<'a> {
    traj: &'a Trajectory,
    /// The channel's tilt gain `g_c` ([`Channel::tilt_gain`]).
    g_c: f64,
    /// `a[k] + g_c ρ[k]` (for the distortion of the specific force).
    f_x: &'a [f64],
    f_hat_v: &'a [f64],
    w_hat_v: &'a [f64],
}

impl Signals<'_> {
    /// `H(jω)` of `test` over `range` and the distortion of its response signal; `amp` is the
    /// channel-frame input amplitude (signed).
    fn response(
        &self,
        test: OmctTest,
        range: std::ops::Range<usize>,
        omega: f64,
        dt: f64,
        amp: f64,
    ) -> (c64, Option<f64>) {
        let t = self.traj;
        let fit = |y: &[f64]| fit(y, range.clone(), omega, dt);
        let distortion =
            |f: &Fit| (f.fundamental > 0.0).then(|| (f.residual / f.fundamental).sqrt());
        let (hold, ramp) = (hold_factor(omega, dt), ramp_factor(omega, dt));
        // Input phasors: A sin ωt → −jA; Bω cos ωt → Bω.
        let sine = |a: f64| c64::new(0.0, -a);
        // The platform's continuous specific force a(t) + g_c ρ(t).
        let specific_force = || {
            let (a, th) = (fit(&t.a_x_cmd), fit(&t.theta));
            (
                hold * a.phasor + th.phasor * (self.g_c * ramp),
                fit(self.f_x),
            )
        };
        let ratio = |num: &[f64], den: &[f64]| {
            let (n, d) = (fit(num), fit(den));
            let h = if d.phasor.norm() > 0.0 {
                n.phasor / d.phasor
            } else {
                c64::new(f64::NAN, f64::NAN)
            };
            (h, distortion(&n))
        };
        match (test.kind(), test.is_sensed()) {
            (TestKind::Translational, false) => {
                let (f, whole) = specific_force();
                (f / sine(amp), distortion(&whole))
            }
            (TestKind::RotationToTranslation, false) => {
                let (f, whole) = specific_force();
                (f / sine(G * amp), distortion(&whole))
            }
            (TestKind::Rotational, false) => {
                let w = fit(&t.w_pitch_cmd);
                (hold * w.phasor / c64::new(amp * omega, 0.0), distortion(&w))
            }
            (TestKind::TranslationToRotation, false) => {
                let th = fit(&t.theta);
                (th.phasor * ramp / sine(amp / G), distortion(&th))
            }
            (TestKind::Translational | TestKind::RotationToTranslation, true) => {
                ratio(&t.f_hat, self.f_hat_v)
            }
            (TestKind::Rotational | TestKind::TranslationToRotation, true) => {
                ratio(&t.w_hat, self.w_hat_v)
            }
        }
    }
}

/// The OMCT of the MPC of `cfg` (with its reference mode; a `preview` MPC previews each run's
/// input).
pub fn omct_mpc(cfg: &ValidatedConfig, settings: OmctSettings) -> Result<OmctReport, TuningError> {
    Omct::new(cfg, settings)?.measure_mpc(cfg, || {})
}

/// The OMCT of the washout of `params`, in the closed loop and with the workspace limits (for
/// its safety envelope) of the platform `cfg` (no MPC settings).
pub fn omct_washout(
    cfg: &mca_cueing::config::ValidatedPlatform,
    params: &mca_cueing::config::ValidatedWashout,
    settings: OmctSettings,
) -> Result<OmctReport, TuningError> {
    Omct::new(cfg, settings)?.measure_washout(params, || {})
}

/// The OMCT of the 6-DoF MPC of `cfg` on `channels`, one merged report
/// ([`OmctReport::merge`]). With the box each channel's MPC runs in its own closed loop
/// ([`ValidatedSixDof::channel`]: the channels are independent, so each test excites one
/// channel and the others stay at rest); with `limits = "legs"` the whole platform runs (the
/// coupled QP and the leg-space envelope, [`Omct::measure_six_dof_mpc`]).
///
/// # Errors
/// [`OmctReport::merge`]'s (no channel, a channel twice), [`Omct::measure_mpc`]'s and
/// [`Omct::measure_six_dof_mpc`]'s.
pub fn omct_six_dof_mpc(
    cfg: &ValidatedSixDof,
    channels: &[Channel],
    settings: OmctSettings,
) -> Result<OmctReport, TuningError> {
    let legs = cfg.limits_mode() == mca_cueing::sixdof::LimitsMode::Legs;
    let reports = channels
        .iter()
        .map(|&c| {
            let o = Omct::new(cfg.channel(c), settings.clone())?;
            if legs {
                o.measure_six_dof_mpc(cfg, || {})
            } else {
                o.measure_mpc(cfg.channel(c), || {})
            }
        })
        .collect::<Result<Vec<_>, _>>()?;
    OmctReport::merge(reports)
}

/// The OMCT of the 6-DoF washout of `params` ([`mca_cueing::sixdof::washout`]: `params` on every
/// channel, in each channel's closed loop and with its limits; with `limits = "legs"` on the
/// whole platform under the leg-space envelope, [`Omct::measure_six_dof_washout`]) on
/// `channels`, one merged report.
///
/// # Errors
/// [`OmctReport::merge`]'s and [`Omct::measure_washout`]'s.
pub fn omct_six_dof_washout(
    cfg: &ValidatedSixDof,
    params: &mca_cueing::config::ValidatedWashout,
    channels: &[Channel],
    settings: OmctSettings,
) -> Result<OmctReport, TuningError> {
    let legs = cfg.limits_mode() == mca_cueing::sixdof::LimitsMode::Legs;
    let reports = channels
        .iter()
        .map(|&c| {
            let o = Omct::new(cfg.channel(c), settings.clone())?;
            if legs {
                o.measure_six_dof_washout(cfg, params, || {})
            } else {
                o.measure_washout(params, || {})
            }
        })
        .collect::<Result<Vec<_>, _>>()?;
    OmctReport::merge(reports)
}

/// A test in `omct.json` (`mca omct`).
#[derive(Clone, Debug, Serialize)]
pub struct TestReport {
    /// [`OmctTest::id`].
    pub id: &'static str,
    /// The channel's name.
    pub channel: &'static str,
    /// The input axis.
    pub input: &'static str,
    /// [`OmctTest::is_sensed`].
    pub sensed: bool,
    /// [`OmctTest::is_cross`].
    pub cross_coupling: bool,
    /// [`OmctTest::description`].
    pub description: &'static str,
}

impl TestReport {
    /// The entry of `t`.
    pub fn of(t: OmctTest) -> Self {
        Self {
            id: t.id(),
            channel: t.channel().name(),
            input: t.input().as_str(),
            sensed: t.is_sensed(),
            cross_coupling: t.is_cross(),
            description: t.description(),
        }
    }
}

/// One channel's MPC in `omct.json`.
#[derive(Clone, Debug, Serialize)]
pub struct ChannelMpc {
    /// The channel's name.
    pub channel: &'static str,
    /// Prediction horizon.
    pub np: usize,
    /// Control horizon.
    pub nc: usize,
    /// Its reference mode.
    pub reference: &'static str,
}

/// One measured algorithm in `omct.json`.
#[derive(Clone, Debug, Serialize)]
pub struct AlgorithmReport<'a> {
    /// Its label.
    pub label: &'a str,
    /// `mpc` or `washout`.
    pub kind: &'static str,
    /// The MPC's reference mode (its first channel's).
    pub reference: Option<&'static str>,
    /// The MPC of each channel tested (empty for the washout).
    pub channel_mpcs: Vec<ChannelMpc>,
    /// [`OmctReport::is_linear`].
    pub linear: bool,
    /// [`OmctReport::is_safe`].
    pub safe: bool,
    /// [`OmctReport::max_distortion`].
    pub max_distortion: f64,
    /// [`OmctReport::max_settling`].
    pub max_settling: f64,
    /// Wall time of its measurement (s).
    pub wall_seconds: f64,
    /// The measurement.
    pub report: &'a OmctReport,
}

impl<'a> AlgorithmReport<'a> {
    /// The entry of algorithm `label` (`mpcs`: its configuration per channel tested, `None`
    /// for the washout) measured as `report` in `wall_seconds`.
    pub fn new(
        label: &'a str,
        mpcs: Option<&[ValidatedConfig]>,
        report: &'a OmctReport,
        wall_seconds: f64,
    ) -> Self {
        Self {
            label,
            kind: if mpcs.is_some() { "mpc" } else { "washout" },
            reference: mpcs.and_then(|c| c.first()).map(|c| c.reference().as_str()),
            channel_mpcs: mpcs
                .unwrap_or_default()
                .iter()
                .map(|v| ChannelMpc {
                    channel: v.channel().name(),
                    np: v.np(),
                    nc: v.nc(),
                    reference: v.reference().as_str(),
                })
                .collect(),
            linear: report.is_linear(),
            safe: report.is_safe(),
            max_distortion: report.max_distortion(),
            max_settling: report.max_settling(),
            wall_seconds,
            report,
        }
    }
}

/// `omct.json` of `mca omct` (written through `serde_json::Value`: keys sorted).
#[derive(Clone, Debug, Serialize)]
pub struct OmctFile<'a> {
    /// The command line's arguments.
    pub command: &'a [String],
    /// The channels tested.
    pub channels: Vec<&'static str>,
    /// The longitudinal configuration's file.
    pub config_file: Option<String>,
    /// The longitudinal configuration (TOML), if tested.
    pub config: Option<String>,
    /// The 6-DoF configuration's file.
    pub six_dof_config_file: Option<String>,
    /// The 6-DoF configuration (TOML), if a channel of it is tested.
    pub six_dof_config: Option<String>,
    /// The washout's file.
    pub washout_config_file: Option<String>,
    /// The washout (TOML), if measured.
    pub washout_config: Option<String>,
    /// The measurement's settings.
    pub settings: &'a OmctSettings,
    /// The sample time (s).
    pub dt: f64,
    /// The tests.
    pub tests: Vec<TestReport>,
    /// The algorithms measured.
    pub algorithms: Vec<AlgorithmReport<'a>>,
    /// Wall time (s).
    pub wall_seconds: f64,
    /// The command's exit status.
    pub exit_status: i32,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_is_exact_for_a_sinusoid_on_any_window() {
        let (w, dt) = (1.2345, 0.01);
        let y: Vec<f64> = (0..1000)
            .map(|k| 0.3 + 2.0 * (w * k as f64 * dt + 0.7).cos())
            .collect();
        for range in [0..1000, 17..613, 100..160] {
            let f = fit(&y, range, w, dt);
            let want = c64::new(0.7f64.cos(), 0.7f64.sin()) * 2.0;
            assert!((f.phasor - want).norm() < 1e-9, "{:?}", f.phasor);
            assert!(f.residual < 1e-18);
        }
    }

    #[test]
    fn hold_and_ramp_factors_match_the_continuous_fundamental() {
        // Numerically integrate the held and the piecewise-linear sequences of cos ωt_k over
        // many periods and compare with the factors.
        let (w, dt) = (15.0, 0.01);
        let n = 200_000usize;
        let sub = 20;
        let (mut held, mut ramp) = (c64::new(0.0, 0.0), c64::new(0.0, 0.0));
        for k in 0..n {
            let (y0, y1) = ((w * k as f64 * dt).cos(), (w * (k + 1) as f64 * dt).cos());
            for i in 0..sub {
                let s = (i as f64 + 0.5) / sub as f64;
                let t = (k as f64 + s) * dt;
                let e = c64::new((w * t).cos(), -(w * t).sin());
                held += e * y0;
                ramp += e * (y0 + s * (y1 - y0));
            }
        }
        let norm = 2.0 / (n * sub) as f64;
        let (held, ramp) = (held * norm, ramp * norm);
        assert!((held - hold_factor(w, dt)).norm() < 1e-4, "{held:?}");
        assert!(
            (ramp - c64::new(ramp_factor(w, dt), 0.0)).norm() < 1e-4,
            "{ramp:?}"
        );
    }

    #[test]
    fn plans_are_whole_periods() {
        let s = OmctSettings::default();
        let p = s.plan(0.1, 0.01);
        assert_eq!(p.periods, 2);
        assert_eq!(p.analysis, 12566);
        assert_eq!(p.settle, 12567);
        let p = s.plan(15.848931924611133, 0.01);
        assert_eq!(p.settle, 6000);
        assert!(p.periods as f64 * 2.0 * PI / 15.848931924611133 >= 20.0);
    }
}
