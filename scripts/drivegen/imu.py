"""IMU and logger model: rigid-body lever arm to the mounting point, white noise of the
datasheet's noise density at the IMU's output data rate, a constant bias per drive and axis, and
the logger's decimation to 100 Hz.

* **Mounting offset.** The IMU sits at ``IMU_POS`` from the sprung-mass CG (body axes); it
  measures the acceleration of that point, ``a_P = a_O + ω̇ × r + ω × (ω × r)``, ``r`` from the
  point O about which the body rolls and pitches (on the ground below the CG, as the ride
  model's moments; simulate.py), so ``r = IMU_POS − (0, 0, h_s)``: a nose-up pitch acceleration
  moves the IMU, 0.41 m above the ground, backwards.
* **Noise.** At the output data rate f_s = 833 Hz each axis gets white noise of standard deviation
  ``ND·√(f_s/2)`` (one-sided density ND: 60 µg/√Hz and 5 mdps/√Hz, [ASM]).
* **Bias.** A constant per drive and axis, normal with σ = the datasheet's zero-level
  temperature drift over a 10 °C cabin warm-up after the logger's standstill calibration
  (1 mg, 0.1 °/s) — a modelling choice, stated in params.py.
* **Logger.** Each 100 Hz output row is the mean of the IMU samples in [t − 5 ms, t + 5 ms)
  (a boxcar decimation filter, zero phase); the attitude columns (the vehicle's true roll and
  pitch, as an attitude filter would give) are averaged over the same window.

The output columns are accelerations *without gravity* (docs/model.md §8): an accelerometer measures
``f = a − g_body``; the error terms are the same for ``f`` and ``a``, so they are added to ``a``.
"""

from __future__ import annotations

import numpy as np

from . import params as P


def lever_arm(a_cg: np.ndarray, w: np.ndarray, wdot: np.ndarray, r=P.IMU_POS) -> np.ndarray:
    """a_P = a_CG + ω̇ × r + ω × (ω × r); arrays N×3 (x, y, z body; rates roll, pitch, yaw)."""
    r = np.asarray(r, dtype=float)
    rr = np.broadcast_to(r, w.shape)
    return a_cg + np.cross(wdot, rr) + np.cross(w, np.cross(w, rr))


def measure(
    t_sim: np.ndarray,
    truth: np.ndarray,
    density: np.ndarray,
    bias_sigma: np.ndarray,
    rng: np.random.Generator,
    t_out: np.ndarray,
    odr: float = P.IMU_ODR,
) -> np.ndarray:
    """Sample the truth (N×c at t_sim) at the ODR, add noise and bias per column, and decimate
    to the output times by the centred 1/OUT_RATE boxcar. ``density`` and ``bias_sigma`` have
    one entry per column (0: a noise-free column, e.g. an attitude)."""
    n_imu = int(np.floor((t_sim[-1] - t_sim[0]) * odr)) + 1
    t_imu = t_sim[0] + np.arange(n_imu) / odr
    c = truth.shape[1]
    samp = np.empty((n_imu, c))
    for j in range(c):
        samp[:, j] = np.interp(t_imu, t_sim, truth[:, j])
    sigma = np.asarray(density, dtype=float) * np.sqrt(odr / 2.0)
    bias = np.asarray(bias_sigma, dtype=float) * rng.standard_normal(c)
    samp += rng.standard_normal((n_imu, c)) * sigma + bias
    half = 0.5 / P.OUT_RATE
    lo = np.searchsorted(t_imu, t_out - half - 1e-12, side="left")
    hi = np.searchsorted(t_imu, t_out + half - 1e-12, side="left")
    if np.any(hi <= lo):
        raise ValueError("an output row has no IMU sample (times outside the simulation)")
    csum = np.vstack([np.zeros((1, c)), np.cumsum(samp, axis=0)])
    return (csum[hi] - csum[lo]) / (hi - lo)[:, None]
