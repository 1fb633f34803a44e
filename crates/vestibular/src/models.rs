//! The otolith and semicircular-canal models (paper eq. 15) and literature presets.

use crate::axis::{RotationAxis, TranslationAxis};
use crate::error::{Result, VestibularError};
use crate::filter::DiscreteFilter;
use crate::ss::{DiscreteStateSpace, StateSpace};
use crate::tf::{TransferFunction, poly_mul};

/// `state_space`, `discretize` and `filter` of a model from its `transfer_function` (the same
/// for the otolith and the canal; `$doc` documents `state_space`).
macro_rules! realisations {
    ($doc:literal) => {
        #[doc = $doc]
        pub fn state_space(&self) -> StateSpace {
            self.transfer_function().state_space()
        }

        /// Exact zero-order-hold discretisation with sample time `dt` (keeps `D`).
        ///
        /// # Errors
        /// [`VestibularError::InvalidSampleTime`].
        pub fn discretize(&self, dt: f64) -> Result<DiscreteStateSpace> {
            self.state_space().discretize(dt)
        }

        /// A streaming filter at sample time `dt`, zero initial state.
        ///
        /// # Errors
        /// [`VestibularError::InvalidSampleTime`].
        pub fn filter(&self, dt: f64) -> Result<DiscreteFilter> {
            self.discretize(dt)?.filter()
        }
    };
}

fn check(name: &'static str, value: f64, allow_zero: bool) -> Result<()> {
    if !value.is_finite() {
        return Err(VestibularError::InvalidParameter {
            name,
            value,
            reason: "must be finite",
        });
    }
    if allow_zero && value < 0.0 {
        return Err(VestibularError::InvalidParameter {
            name,
            value,
            reason: "must be >= 0",
        });
    }
    if !allow_zero && value <= 0.0 {
        return Err(VestibularError::InvalidParameter {
            name,
            value,
            reason: "must be > 0",
        });
    }
    Ok(())
}

/// `(τ s + 1)` as a polynomial, or the constant `1` when `τ = 0` (factor absent).
fn lag(tau: f64) -> Vec<f64> {
    if tau == 0.0 {
        vec![1.0]
    } else {
        vec![tau, 1.0]
    }
}

/// Otolith model (paper eq. 15.a), specific force in, sensed specific force out:
///
/// ```text
/// f̂(s)/f(s) = K (τa s + 1) / ((τL s + 1)(τs s + 1))
/// ```
///
/// Its steady-state gain is `K`. Parameters are validated: `K > 0`, `τL > 0`, `τs > 0`, `τa ≥ 0`,
/// all finite. `Default` is the paper's model ([`OtolithModel::paper`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OtolithModel {
    k: f64,
    tau_a: f64,
    tau_l: f64,
    tau_s: f64,
}

impl Default for OtolithModel {
    fn default() -> Self {
        Self::paper()
    }
}

impl OtolithModel {
    /// Builds a validated otolith model `K (τa s + 1)/((τL s + 1)(τs s + 1))` (times in s).
    ///
    /// # Errors
    /// [`VestibularError::InvalidParameter`] naming the bad parameter.
    pub fn new(k: f64, tau_a: f64, tau_l: f64, tau_s: f64) -> Result<Self> {
        check("k", k, false)?;
        check("tau_a", tau_a, true)?;
        check("tau_l", tau_l, false)?;
        check("tau_s", tau_s, false)?;
        Ok(Self {
            k,
            tau_a,
            tau_l,
            tau_s,
        })
    }

    /// The paper's otolith (eq. 15.a, values from its text, which cites Asadi et al. 2016,
    /// *"A review on otolith models in human perception"*, Behav. Brain Res. 309):
    /// `K = 0.4`, `τL = 5.3 s`, `τs = 0.016 s`, `τa = 13.2 s`.
    pub fn paper() -> Self {
        Self {
            k: 0.4,
            tau_a: 13.2,
            tau_l: 5.3,
            tau_s: 0.016,
        }
    }

    /// Young–Meiry otolith: Young, L. R. and Meiry, J. L. (1968), *"A revised dynamic otolith
    /// model"*, Aerospace Medicine 39(6), 606–608, usually written
    /// `1.5 (s + 0.076) / ((s + 0.19)(s + 1.5))`, i.e. `K = 0.4`, `τa = 13.2 s`, `τL = 5.3 s`,
    /// `τs = 0.66 s` (the reading of docs/model.md §1; the paper's τs = 0.016 s differs only in the short
    /// time constant).
    pub fn young_meiry() -> Self {
        Self {
            k: 0.4,
            tau_a: 13.2,
            tau_l: 5.3,
            tau_s: 0.66,
        }
    }

    /// Telban & Cardullo otolith: Telban, R. J. and Cardullo, F. M. (2005), *"Motion cueing
    /// algorithm development: human-centered linear and nonlinear approaches"*, NASA CR-2005-213747.
    /// Values as commonly quoted from that report: `K = 0.4`, `τa = 10 s`, `τL = 5 s`,
    /// `τs = 0.016 s`. **Unverified**: these were not checked against the report itself; treat
    /// them as a plausible preset, not a citation.
    pub fn telban_cardullo() -> Self {
        Self {
            k: 0.4,
            tau_a: 10.0,
            tau_l: 5.0,
            tau_s: 0.016,
        }
    }

    /// The paper's otolith for a given axis: [`OtolithModel::paper`] for every axis. The paper
    /// (eq. 15.a) is longitudinal only and gives one otolith model, for `x`; it states nothing
    /// per axis, so the same parameters are used for `y` and `z` (an assumption of this crate,
    /// not of the paper). For `z` the input is the specific force about its 1 g rest value,
    /// `f_z + g` (docs/model.md §8).
    pub fn paper_axis(axis: TranslationAxis) -> Self {
        match axis {
            TranslationAxis::X | TranslationAxis::Y | TranslationAxis::Z => Self::paper(),
        }
    }

    /// The Young–Meiry otolith for a given axis: [`OtolithModel::young_meiry`] for every axis
    /// (Young & Meiry 1968 give one model for the utricle and saccule alike; the same
    /// parameters are used along `x`, `y` and `z`).
    pub fn young_meiry_axis(axis: TranslationAxis) -> Self {
        match axis {
            TranslationAxis::X | TranslationAxis::Y | TranslationAxis::Z => Self::young_meiry(),
        }
    }

    /// Gain `K` (the steady-state gain).
    pub fn k(&self) -> f64 {
        self.k
    }
    /// Lead time constant `τa`, s.
    pub fn tau_a(&self) -> f64 {
        self.tau_a
    }
    /// Long time constant `τL`, s.
    pub fn tau_l(&self) -> f64 {
        self.tau_l
    }
    /// Short time constant `τs`, s.
    pub fn tau_s(&self) -> f64 {
        self.tau_s
    }

    /// The transfer function of eq. 15.a.
    pub fn transfer_function(&self) -> TransferFunction {
        let num: Vec<f64> = lag(self.tau_a).iter().map(|c| c * self.k).collect();
        let den = poly_mul(&lag(self.tau_l), &lag(self.tau_s));
        // Validated parameters: finite coefficients, leading denominator coefficient > 0 and
        // numerator degree <= denominator degree.
        TransferFunction::from_validated(num, den)
    }

    realisations!(
        "Continuous state-space realisation (controllable canonical form, 2 states, `D = 0`)."
    );
}

/// Semicircular-canal model, angular velocity in, sensed angular velocity out. The general form
///
/// ```text
/// ω̂(s)/ω(s) = τa τL s² (τlead s + 1) / ((τa s + 1)(τL s + 1)(τs s + 1))
/// ```
///
/// covers the paper's two-pole model (eq. 15.b, `τs = τlead = 0`, with τ1 = τL), the three-pole
/// Reid & Nahon model (`τlead = 0`) and Telban & Cardullo's model with a lead term. A factor with
/// time constant 0 is absent. Parameters are validated: `τa > 0`, `τL > 0`, `τs ≥ 0`, `τlead ≥ 0`,
/// all finite, and `τlead > 0` only with `τs > 0` (else the model would be improper). The two-pole model is biproper (`D = 1`); its step response jumps to 1 and decays to
/// 0. `Default` is the paper's model ([`CanalModel::paper`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CanalModel {
    tau_a: f64,
    tau_l: f64,
    tau_s: f64,
    tau_lead: f64,
}

impl Default for CanalModel {
    fn default() -> Self {
        Self::paper()
    }
}

impl CanalModel {
    /// Builds a validated canal model (times in s; pass 0 for an absent `τs` or `τlead`).
    ///
    /// # Errors
    /// [`VestibularError::InvalidParameter`] naming the bad parameter.
    pub fn new(tau_a: f64, tau_l: f64, tau_s: f64, tau_lead: f64) -> Result<Self> {
        check("tau_a", tau_a, false)?;
        check("tau_l", tau_l, false)?;
        check("tau_s", tau_s, true)?;
        check("tau_lead", tau_lead, true)?;
        if tau_lead > 0.0 && tau_s == 0.0 {
            return Err(VestibularError::InvalidParameter {
                name: "tau_lead",
                value: tau_lead,
                reason: "a lead term needs tau_s > 0 (otherwise the model is improper)",
            });
        }
        Ok(Self {
            tau_a,
            tau_l,
            tau_s,
            tau_lead,
        })
    }

    /// The two-pole model of eq. 15.b, `τ1 τa s² / ((τa s + 1)(τ1 s + 1))`.
    ///
    /// # Errors
    /// [`VestibularError::InvalidParameter`].
    pub fn two_pole(tau_a: f64, tau_1: f64) -> Result<Self> {
        Self::new(tau_a, tau_1, 0.0, 0.0)
    }

    /// The paper's canal (eq. 15.b, values from its text, which cites Asadi et al. 2017,
    /// *"Semicircular canal modeling in human perception"*, Rev. Neurosci. 28(5)):
    /// `τ1 = 5.3 s`, `τa = 30 s`.
    pub fn paper() -> Self {
        Self {
            tau_a: 30.0,
            tau_l: 5.3,
            tau_s: 0.0,
            tau_lead: 0.0,
        }
    }

    /// Three-pole canal of Reid & Nahon (1985), *"Flight simulation motion-base drive algorithms:
    /// part 1"*, UTIAS Report 296, pitch axis: `τa τL s² / ((τa s + 1)(τL s + 1)(τs s + 1))` with
    /// `τL = 5.3 s`, `τs = 0.1 s`, `τa = 30 s` (the values of docs/model.md §1; other axes use a
    /// different `τL`: see [`CanalModel::reid_nahon_axis`]).
    pub fn reid_nahon() -> Self {
        Self {
            tau_a: 30.0,
            tau_l: 5.3,
            tau_s: 0.1,
            tau_lead: 0.0,
        }
    }

    /// Telban & Cardullo canal: Telban, R. J. and Cardullo, F. M. (2005), NASA CR-2005-213747,
    /// `τa τL s² (τlead s + 1)/((τa s + 1)(τL s + 1)(τs s + 1))` with values as commonly quoted
    /// from that report: `τa = 80 s`, `τL = 5.73 s`, `τs = 0.005 s`, `τlead = 0.06 s`.
    /// **Unverified**: not checked against the report itself; treat as a plausible preset.
    pub fn telban_cardullo() -> Self {
        Self {
            tau_a: 80.0,
            tau_l: 5.73,
            tau_s: 0.005,
            tau_lead: 0.06,
        }
    }

    /// The paper's canal for a given axis: [`CanalModel::paper`] for every axis. The paper
    /// (eq. 15.b) is longitudinal only and gives one canal model, for pitch; it states nothing
    /// per axis, so the same `τ1 = 5.3 s`, `τa = 30 s` are used for roll and yaw (an assumption of
    /// this crate, not of the paper). For per-axis time constants use
    /// [`CanalModel::reid_nahon_axis`].
    pub fn paper_axis(axis: RotationAxis) -> Self {
        match axis {
            RotationAxis::Roll | RotationAxis::Pitch | RotationAxis::Yaw => Self::paper(),
        }
    }

    /// Reid & Nahon's three-pole canal for a given axis,
    /// `τa τL s² / ((τa s + 1)(τL s + 1)(τs s + 1))` with `τs = 0.1 s`, `τa = 30 s` and the
    /// per-axis long time constant [`CanalModel::reid_nahon_tau_l`]: roll 6.1 s, pitch 5.3 s,
    /// yaw 10.2 s. Source: Reid, L. D. and Nahon, M. A. (1985), *"Flight simulation motion-base
    /// drive algorithms: part 1"*, UTIAS Report 296. **Values as commonly cited** in the
    /// motion-cueing literature; they could not be checked against the report itself. The pitch
    /// model is exactly [`CanalModel::reid_nahon`].
    pub fn reid_nahon_axis(axis: RotationAxis) -> Self {
        match axis {
            RotationAxis::Pitch => Self::reid_nahon(),
            RotationAxis::Roll | RotationAxis::Yaw => Self {
                tau_l: Self::reid_nahon_tau_l(axis),
                ..Self::reid_nahon()
            },
        }
    }

    /// Reid & Nahon's long canal time constant `τL` per axis, s: roll 6.1, pitch 5.3, yaw 10.2
    /// (the values as commonly cited from UTIAS Report 296; see [`CanalModel::reid_nahon_axis`]).
    pub const fn reid_nahon_tau_l(axis: RotationAxis) -> f64 {
        match axis {
            RotationAxis::Roll => 6.1,
            RotationAxis::Pitch => 5.3,
            RotationAxis::Yaw => 10.2,
        }
    }

    /// Adaptation time constant `τa`, s.
    pub fn tau_a(&self) -> f64 {
        self.tau_a
    }
    /// Long time constant `τL` (the paper's τ1), s.
    pub fn tau_l(&self) -> f64 {
        self.tau_l
    }
    /// Short time constant `τs` (0 = absent), s.
    pub fn tau_s(&self) -> f64 {
        self.tau_s
    }
    /// Lead time constant `τlead` (0 = absent), s.
    pub fn tau_lead(&self) -> f64 {
        self.tau_lead
    }

    /// The transfer function (eq. 15.b for the paper's parameters).
    pub fn transfer_function(&self) -> TransferFunction {
        let gain = self.tau_a * self.tau_l;
        let num: Vec<f64> = poly_mul(&[gain, 0.0, 0.0], &lag(self.tau_lead));
        let den = poly_mul(
            &poly_mul(&lag(self.tau_a), &lag(self.tau_l)),
            &lag(self.tau_s),
        );
        // Validated parameters: finite coefficients, leading denominator coefficient > 0 and
        // numerator degree <= denominator degree.
        TransferFunction::from_validated(num, den)
    }

    realisations!(
        "Continuous state-space realisation (controllable canonical form; `D = 1` for the two-pole model)."
    );
}
