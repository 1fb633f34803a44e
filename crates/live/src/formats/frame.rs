//! Rotations between a simulator's axes and the body axes of docs/model.md §8.
//!
//! Body axes x forward, y right, z down; the attitude is the aerospace z-y-x sequence: yaw ψ
//! about the local vertical (nose right positive), then pitch θ (nose up positive), then roll φ
//! (right side down positive). The world frame of this module is north-east-down (NED); each
//! format maps its own world axes onto it.

use mca_cueing::channel::G;

/// A 3×3 matrix, rows first.
pub(crate) type Mat3 = [[f64; 3]; 3];

/// The body-to-world rotation `R = Rz(ψ) Ry(θ) Rx(φ)`: its columns are the body axes x, y, z
/// written in NED, and `v_world = R v_body`.
pub(crate) fn euler_zyx(phi: f64, theta: f64, psi: f64) -> Mat3 {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
    [
        [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
        [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
        [-st, ct * sf, ct * cf],
    ]
}

/// `m v`.
pub(crate) fn mul(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

/// `mᵀ v`.
pub(crate) fn mul_t(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
        m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
        m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
    ]
}

/// `a b`.
pub(crate) fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    m
}

/// Column `j` of `m`.
pub(crate) fn column(m: &Mat3, j: usize) -> [f64; 3] {
    [m[0][j], m[1][j], m[2][j]]
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn scale(v: [f64; 3], s: f64) -> [f64; 3] {
    [v[0] * s, v[1] * s, v[2] * s]
}

pub(crate) fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn norm(v: [f64; 3]) -> f64 {
    dot(v, v).sqrt()
}

/// Gravity in body axes, `g_body = g (−sin θ, sin φ cos θ, cos φ cos θ)`, so that the specific
/// force is `f = a − g_body` (§8: `f_z = −g` at rest).
pub(crate) fn gravity_body(phi: f64, theta: f64) -> [f64; 3] {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    [-G * st, G * sf * ct, G * cf * ct]
}

/// Acceleration without gravity from a specific force (an accelerometer, a "g-force").
pub(crate) fn accel_from_specific_force(f: [f64; 3], phi: f64, theta: f64) -> [f64; 3] {
    add(f, gravity_body(phi, theta))
}

/// Specific force from an acceleration without gravity.
pub(crate) fn specific_force_from_accel(a: [f64; 3], phi: f64, theta: f64) -> [f64; 3] {
    sub(a, gravity_body(phi, theta))
}

/// The yaw rate `ψ̇ = (q sin φ + r cos φ) / cos θ` of body rates `(p, q, r)`; a vertical nose
/// (cos θ = 0) holds the heading.
pub(crate) fn yaw_rate(phi: f64, theta: f64, w: [f64; 3]) -> f64 {
    let ct = theta.cos();
    if ct.abs() < 1e-9 {
        return 0.0;
    }
    (w[1] * phi.sin() + w[2] * phi.cos()) / ct
}

/// The rotation `exp([v]×)` of the rotation vector `v` (Rodrigues).
pub(crate) fn exp_so3(v: [f64; 3]) -> Mat3 {
    let angle = norm(v);
    let k = [[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]];
    let (a, b) = if angle < 1e-9 {
        (1.0, 0.5)
    } else {
        (angle.sin() / angle, (1.0 - angle.cos()) / (angle * angle))
    };
    let k2 = mat_mul(&k, &k);
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = f64::from(u8::from(i == j)) + a * k[i][j] + b * k2[i][j];
        }
    }
    m
}

/// The rotation vector of a rotation matrix (the inverse of [`exp_so3`] for angles below π).
pub(crate) fn log_so3(m: &Mat3) -> [f64; 3] {
    let vee = [m[2][1] - m[1][2], m[0][2] - m[2][0], m[1][0] - m[0][1]];
    let cos = ((m[0][0] + m[1][1] + m[2][2] - 1.0) / 2.0).clamp(-1.0, 1.0);
    let angle = cos.acos();
    let sin = angle.sin();
    let s = if sin < 1e-9 { 0.5 } else { angle / (2.0 * sin) };
    scale(vee, s)
}

/// `x` wrapped into (−π, π].
pub(crate) fn wrap_pi(x: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let y = x.rem_euclid(TAU);
    if y > PI { y - TAU } else { y }
}

/// Which direction vector of a packet is not a unit vector ([`axes_from_directions`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum BadDirection {
    /// The forward vector.
    Forward,
    /// The right vector (or it is parallel to the forward one).
    Right,
}

/// The body axes (forward, right, down) in a game's world axes (Y up) and `φ, θ`, from the
/// packet's forward and right direction vectors (F1, DiRT): the right vector made normal to the
/// forward one, both normalised; a norm outside `[0.5, max_norm]` is refused. `down_sign` is the
/// sign that turns `forward × right` (computed as in right-handed axes) into the downward
/// normal; it is learned from any packet whose car is not on its side and kept for the others.
pub(crate) fn axes_from_directions(
    fwd: [f64; 3],
    right: [f64; 3],
    down_sign: &mut Option<f64>,
    max_norm: f64,
) -> Result<(Mat3, f64, f64), BadDirection> {
    let nf = norm(fwd);
    if !(nf >= 0.5 && nf <= max_norm) {
        return Err(BadDirection::Forward);
    }
    let f = scale(fwd, 1.0 / nf);
    let r = sub(right, scale(f, dot(right, f)));
    let nr = norm(r);
    if !(nr >= 0.5 && nr <= max_norm) {
        return Err(BadDirection::Right);
    }
    let r = scale(r, 1.0 / nr);
    let n = cross(f, r);
    let sign = if n[1].abs() > 0.1 {
        let s = if n[1] > 0.0 { -1.0 } else { 1.0 };
        *down_sign = Some(s);
        s
    } else {
        down_sign.unwrap_or(-1.0)
    };
    let d = scale(n, sign);
    let theta = f[1].clamp(-1.0, 1.0).asin();
    let phi = (-r[1]).atan2(-d[1]);
    Ok(([f, r, d], phi, theta))
}

/// The car's orientation an encoder keeps (F1, DiRT): with an attitude `φ, θ` from the sample
/// and the heading `ψ̇ = (ω_y sin φ + ω_z cos φ) / cos θ` integrated; without one the body rates
/// integrated, `R ← R exp([ω]× Δt)`, so that a decoder's differentiation gives back `ω`. Starts
/// level, facing north; a time that does not advance (a replay restarting) holds it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Orientation {
    r: Mat3,
    last_t: Option<f64>,
}

impl Default for Orientation {
    fn default() -> Self {
        Self {
            r: euler_zyx(0.0, 0.0, 0.0),
            last_t: None,
        }
    }
}

impl Orientation {
    /// The orientation at `sample.t` (body to NED).
    pub(crate) fn advance(&mut self, sample: &crate::telemetry::Telemetry) -> Mat3 {
        let dt = self.last_t.map_or(0.0, |t0| sample.t - t0);
        let dt = if dt > 0.0 && dt.is_finite() { dt } else { 0.0 };
        self.last_t = Some(sample.t);
        let r = &self.r;
        self.r = match sample.attitude {
            Some([phi, theta]) => {
                let psi = r[1][0].atan2(r[0][0]) + yaw_rate(phi, theta, sample.w) * dt;
                euler_zyx(phi, theta, wrap_pi(psi))
            }
            None => mat_mul(r, &exp_so3(scale(sample.w, dt))),
        };
        self.r
    }
}

/// The heading an encoder sends: the integral of the sample's yaw rate over the sample times
/// (a recording carries `ω` and perhaps `φ, θ`, never `ψ`). Starts at ψ = 0 (north).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Heading {
    psi: f64,
    last_t: Option<f64>,
}

impl Heading {
    /// ψ at `sample.t`: the previous ψ advanced by `ψ̇(sample) · (t − t_prev)`; a time that does
    /// not advance (a replay restarting) holds ψ.
    pub(crate) fn advance(&mut self, sample: &crate::telemetry::Telemetry) -> f64 {
        let [phi, theta] = sample.attitude.unwrap_or([0.0, 0.0]);
        if let Some(t0) = self.last_t {
            let dt = sample.t - t0;
            if dt > 0.0 && dt.is_finite() {
                self.psi = wrap_pi(self.psi + yaw_rate(phi, theta, sample.w) * dt);
            }
        }
        self.last_t = Some(sample.t);
        self.psi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_from_directions_reads_the_attitude_and_refuses_non_unit_vectors() {
        // World axes X east, Y up, Z north: a car facing north, pitched up by θ, rolled by φ.
        let (phi, theta) = (0.2_f64, -0.3_f64);
        let fwd = [0.0, theta.sin(), theta.cos()];
        // The right axis rolled about the forward one: level right is east, [1, 0, 0].
        let up = [0.0, theta.cos(), -theta.sin()];
        let right = [phi.cos(), -phi.sin() * up[1], -phi.sin() * up[2]];
        let mut down = None;
        let (axes, p, t) = axes_from_directions(fwd, right, &mut down, 1.5).unwrap();
        assert!((t - theta).abs() < 1e-12, "{t}");
        assert!((p - phi).abs() < 1e-12, "{p}");
        assert_eq!(down, Some(-1.0));
        // The down axis is a unit vector normal to both.
        assert!((norm(axes[2]) - 1.0).abs() < 1e-12);
        assert!(dot(axes[2], axes[0]).abs() < 1e-12 && dot(axes[2], axes[1]).abs() < 1e-12);
        // Scaled inputs give the same axes; out-of-range norms are named.
        let (_, p2, t2) =
            axes_from_directions(scale(fwd, 1.2), scale(right, 0.8), &mut down, 1.5).unwrap();
        assert!((p2 - phi).abs() < 1e-12 && (t2 - theta).abs() < 1e-12);
        assert_eq!(
            axes_from_directions([0.0; 3], right, &mut down, 1.5),
            Err(BadDirection::Forward)
        );
        assert_eq!(
            axes_from_directions(scale(fwd, 2.0), right, &mut down, 1.5),
            Err(BadDirection::Forward)
        );
        assert_eq!(
            axes_from_directions(fwd, fwd, &mut down, 1.5),
            Err(BadDirection::Right)
        );
        assert_eq!(
            axes_from_directions([f64::NAN, 0.0, 1.0], right, &mut down, f64::INFINITY),
            Err(BadDirection::Forward)
        );
    }
}
