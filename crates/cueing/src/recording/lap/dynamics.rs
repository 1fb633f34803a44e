//! The lap's vehicle model: its suspension and heave constants, the state derivative and
//! [`Recording::from_lap_spec`], which integrates it.

use super::{LapProfile, LapSpec};
use crate::error::CueingError;
use crate::recording::Recording;
use crate::recording::{MAX_SAMPLES, PITCH_GAIN, PITCH_OMEGA_N, PITCH_ZETA};
use std::f64::consts::PI;

/// Wheelbase (m): the rear axle meets a bump `LAP_WHEELBASE / v` after the front axle.
pub const LAP_WHEELBASE: f64 = 2.7;
/// Natural frequency of the lap's roll suspension model (rad/s).
pub const ROLL_OMEGA_N: f64 = 2.0 * PI * 1.0;
/// Damping ratio of the lap's roll suspension model.
pub const ROLL_ZETA: f64 = 0.5;
/// Static roll gain (rad per m/s² of lateral acceleration; the body rolls out of the corner).
pub const ROLL_GAIN: f64 = 0.008;
/// Natural frequency of the lap's heave (quarter-car body) model (rad/s).
pub const HEAVE_OMEGA_N: f64 = 2.0 * PI * 1.3;
/// Damping ratio of the lap's heave model.
pub const HEAVE_ZETA: f64 = 0.35;

impl LapProfile {
    /// The model's state derivative at `t`: state `[θ, θ̇, φ, φ̇, y, ẏ, ψ]`.
    fn deriv(&self, t: f64, x: &[f64; 7]) -> [f64; 7] {
        let (a, v, k) = (self.accel(t), self.speed(t), self.curvature(t));
        let w_yaw = v * k;
        let a_y = v * w_yaw;
        let (hf, hr, df, dr) = self.road(t);
        let (wt, zt) = (PITCH_OMEGA_N, PITCH_ZETA);
        let (wr, zr) = (ROLL_OMEGA_N, ROLL_ZETA);
        let (wz, zz) = (HEAVE_OMEGA_N, HEAVE_ZETA);
        let th_road = (hf - hr) / LAP_WHEELBASE;
        let (hm, dm) = (0.5 * (hf + hr), 0.5 * (df + dr));
        [
            x[1],
            wt * wt * (PITCH_GAIN * a + th_road - x[0]) - 2.0 * zt * wt * x[1],
            x[3],
            wr * wr * (-ROLL_GAIN * a_y - x[2]) - 2.0 * zr * wr * x[3],
            x[5],
            wz * wz * (hm - x[4]) + 2.0 * zz * wz * (dm - x[5]),
            w_yaw,
        ]
    }
}

impl Recording {
    /// The drive `spec` of the lap's vehicle model (module docs) sampled at `dt`
    /// (`0 < dt ≤ 0.1`), named `spec.name`: samples at `t_k = k·dt` for
    /// `k = 0..=round(spec.duration/dt)`, all three attitude angles recorded. The spec is
    /// validated first ([`LapProfile::from_spec`]); errors are
    /// [`CueingError::InvalidScenario`].
    pub fn from_lap_spec(spec: &LapSpec, dt: f64) -> Result<Recording, CueingError> {
        if !(dt.is_finite() && dt > 0.0 && dt <= 0.1) {
            return Err(CueingError::InvalidScenario {
                reason: format!("lap {:?} needs 0 < dt ≤ 0.1, got {dt}", spec.name),
            });
        }
        let p = LapProfile::from_spec(spec)?;
        let steps = (spec.duration / dt).round();
        if steps >= MAX_SAMPLES as f64 {
            return Err(CueingError::InvalidScenario {
                reason: format!(
                    "lap {:?}: {} s at dt = {dt} s is more than {MAX_SAMPLES} samples",
                    spec.name, spec.duration
                ),
            });
        }
        let n = steps as usize + 1;
        let sub = 10usize;
        let h = dt / sub as f64;
        let col = || Vec::with_capacity(n);
        let (mut a, mut w, mut att) = (
            [col(), col(), col()],
            [col(), col(), col()],
            [col(), col(), col()],
        );
        let mut x = [0.0f64; 7];
        let add = |x: &[f64; 7], k: &[f64; 7], c: f64| -> [f64; 7] {
            std::array::from_fn(|i| x[i] + c * k[i])
        };
        for i in 0..n {
            let t = i as f64 * dt;
            let (v, k) = (p.speed(t), p.curvature(t));
            let w_yaw = v * k;
            let d = p.deriv(t, &x);
            a[0].push(p.accel(t));
            a[1].push(v * w_yaw);
            a[2].push(-d[5]);
            w[0].push(x[3]);
            w[1].push(x[1]);
            w[2].push(w_yaw);
            att[0].push(x[2]);
            att[1].push(x[0]);
            att[2].push(x[6]);
            for j in 0..sub {
                let ts = t + j as f64 * h;
                let k1 = p.deriv(ts, &x);
                let k2 = p.deriv(ts + 0.5 * h, &add(&x, &k1, 0.5 * h));
                let k3 = p.deriv(ts + 0.5 * h, &add(&x, &k2, 0.5 * h));
                let k4 = p.deriv(ts + h, &add(&x, &k3, h));
                x = std::array::from_fn(|m| {
                    x[m] + h / 6.0 * (k1[m] + 2.0 * k2[m] + 2.0 * k3[m] + k4[m])
                });
            }
        }
        let [phi, theta, psi] = att;
        Recording::from_columns(
            spec.name.as_str(),
            dt,
            0.0,
            a,
            w,
            [Some(phi), Some(theta), Some(psi)],
        )
    }
}
