"""Seven-degree-of-freedom full-car ride model (heave, pitch, roll of the sprung mass; the
vertical motion of the four unsprung masses), linear, parameters [CR] (params.py).

Body axes x forward, y right, z down (docs/model.md §8). Coordinates (all about static equilibrium,
displacements down +): body heave ``z`` at the sprung-mass CG, pitch ``θ`` (nose up +), roll
``φ`` (right side down +), wheel displacements ``z_u,i``. Wheels i = FL, FR, RL, RR at
``x_i = (+a, +a, −b, −b)``, ``y_i = (−T_f/2, +T_f/2, −T_r/2, +T_r/2)``. A body point above
wheel i moves by ``z_s,i = z − x_i θ + y_i φ``.

Forces (down + on the body):

* suspension spring and damper per wheel ``F_i = −k_i (z_s,i − z_u,i) − c_i (ż_s,i − ż_u,i)``;
* anti-roll bar per axle (stiffness K_arb in N m/rad of relative roll
  ``φ_rel = (d_R − d_L)/T``, d = z_s − z_u): forces ``∓(K_arb/T²)(d_R − d_L)`` on the right and
  left side, so the restoring moment is ``−K_arb φ_rel``;
* tyre as a linear spring ``−k_t (z_u,i + h_i)`` (h_i the road height under wheel i, up +;
  a tyre never lifts off in this linear model);
* d'Alembert loads of the vehicle's manoeuvre, taken about the ground (roll axis height 0 in
  [CR]; the same choice for pitch, i.e. no anti-dive/anti-squat geometry): pitch moment
  ``M_θ = m_s h_s a_x`` (squat when accelerating, dive when braking), roll moment
  ``M_φ = −m_s h_s a_y`` (a right turn, a_y > 0, lowers the left side, φ < 0), and the
  destabilising moments of the weight ``m_s g h_s θ`` and ``m_s g h_s φ``;
* the vertical acceleration of the road frame ``a_f`` (down +, the crest of a hill) acting on
  every mass as ``−m a_f``.

State ``x = [q, q̇]``, ``q = (z, θ, φ, z_u,FL, z_u,FR, z_u,RL, z_u,RR)``; input
``u = (h_FL, h_FR, h_RL, h_RR, a_x, a_y, a_f)``; ``ẋ = A x + B u``. Discretised exactly for a
zero-order hold on u (matrix exponential of the augmented matrix, scaling and squaring with a
Taylor series).
"""

from __future__ import annotations

import math

import numpy as np

from . import params as P

NQ = 7
NU = 7


def geometry():
    xs = np.array([P.LF, P.LF, -P.LR, -P.LR])
    ys = np.array([-P.TRACK_F / 2, P.TRACK_F / 2, -P.TRACK_R / 2, P.TRACK_R / 2])
    return xs, ys


def matrices(p: dict | None = None):
    """Mass, damping, stiffness and input matrices (M, C, K, F): M q̈ + C q̇ + K q = F u.

    ``p`` overrides parameters (keys of the defaults below), for the tests."""
    d = dict(
        m_s=P.M_S,
        i_pitch=P.I_PITCH,
        i_roll=P.I_ROLL,
        m_uf=P.M_UF,
        m_ur=P.M_UR,
        k_f=P.K_SF,
        k_r=P.K_SR,
        c_f=P.C_SF,
        c_r=P.C_SR,
        k_t=P.K_TYRE,
        arb_f=P.K_ARB_F,
        arb_r=P.K_ARB_R,
        a=P.LF,
        b=P.LR,
        t_f=P.TRACK_F,
        t_r=P.TRACK_R,
        h=P.H_CG - P.H_ROLL_AXIS,
        g=P.G,
    )
    if p:
        unknown = set(p) - set(d)
        if unknown:
            raise ValueError(f"unknown ride parameters {sorted(unknown)}")
        d.update(p)
    xs = np.array([d["a"], d["a"], -d["b"], -d["b"]])
    ys = np.array([-d["t_f"] / 2, d["t_f"] / 2, -d["t_r"] / 2, d["t_r"] / 2])
    ks = np.array([d["k_f"], d["k_f"], d["k_r"], d["k_r"]])
    cs = np.array([d["c_f"], d["c_f"], d["c_r"], d["c_r"]])
    # Body point displacement per wheel: z_s,i = S_i · (z, θ, φ), S_i = (1, −x_i, y_i).
    S = np.stack([np.ones(4), -xs, ys], axis=1)  # 4×3
    # Suspension deflection d_i = z_s,i − z_u,i = D_i · q, D = [S, −I].
    D = np.concatenate([S, -np.eye(4)], axis=1)  # 4×7
    K = D.T @ np.diag(ks) @ D
    C = D.T @ np.diag(cs) @ D
    # Anti-roll bars: energy ½ (K_arb/T²)(d_R − d_L)² per axle.
    for arb, t, (il, ir) in ((d["arb_f"], d["t_f"], (0, 1)), (d["arb_r"], d["t_r"], (2, 3))):
        r = D[ir] - D[il]
        K = K + (arb / t**2) * np.outer(r, r)
    # Tyres.
    for i in range(4):
        K[3 + i, 3 + i] += d["k_t"]
    # Weight's destabilising moments about the ground axes (negative stiffness).
    K[1, 1] -= d["m_s"] * d["g"] * d["h"]
    K[2, 2] -= d["m_s"] * d["g"] * d["h"]
    Mm = np.diag([d["m_s"], d["i_pitch"], d["i_roll"], d["m_uf"], d["m_uf"], d["m_ur"], d["m_ur"]])
    F = np.zeros((NQ, NU))
    for i in range(4):
        F[3 + i, i] = -d["k_t"]  # road up (h > 0) pushes the wheel up (z_u down + → negative)
    F[1, 4] = d["m_s"] * d["h"]  # pitch moment per a_x
    F[2, 5] = -d["m_s"] * d["h"]  # roll moment per a_y
    F[:, 6] = -np.diag(Mm)  # frame acceleration a_f (down +) on every mass
    F[1, 6] = 0.0
    F[2, 6] = 0.0
    return Mm, C, K, F


def state_space(p: dict | None = None):
    Mm, C, K, F = matrices(p)
    Minv = np.linalg.inv(Mm)
    A = np.zeros((2 * NQ, 2 * NQ))
    A[:NQ, NQ:] = np.eye(NQ)
    A[NQ:, :NQ] = -Minv @ K
    A[NQ:, NQ:] = -Minv @ C
    B = np.zeros((2 * NQ, NU))
    B[NQ:, :] = Minv @ F
    return A, B


def expm(a: np.ndarray) -> np.ndarray:
    """Matrix exponential by scaling and squaring with a 20-term Taylor series."""
    norm = np.max(np.sum(np.abs(a), axis=1))
    s = max(0, int(math.ceil(math.log2(norm))) + 1) if norm > 0.5 else 0
    x = a / (2.0**s)
    term = np.eye(a.shape[0])
    out = np.eye(a.shape[0])
    for k in range(1, 21):
        term = term @ x / k
        out = out + term
    for _ in range(s):
        out = out @ out
    return out


def discretise(A: np.ndarray, B: np.ndarray, dt: float):
    """Exact zero-order-hold discretisation (Ad, Bd)."""
    n, m = B.shape
    aug = np.zeros((n + m, n + m))
    aug[:n, :n] = A * dt
    aug[:n, n:] = B * dt
    e = expm(aug)
    return e[:n, :n], e[:n, n:]


def simulate(u: np.ndarray, dt: float, p: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
    """States (N×14) and accelerations q̈ (N×7) for the inputs u (N×7) from rest
    (x = 0; the caller pre-rolls). Accelerations from the continuous model at each sample."""
    A, B = state_space(p)
    Ad, Bd = discretise(A, B, dt)
    n = u.shape[0]
    xs = np.zeros((n, 2 * NQ))
    x = np.zeros(2 * NQ)
    # Precompute the input part once (one matrix product), then the recursion.
    bu = u @ Bd.T
    AdT = Ad.T.copy()
    for k in range(n):
        xs[k] = x
        x = x @ AdT + bu[k]
    acc = xs @ A[NQ:, :].T + u @ B[NQ:, :].T
    return xs, acc


def undamped_frequencies(p: dict | None = None) -> np.ndarray:
    """Natural frequencies (Hz) of the undamped model, ascending."""
    Mm, _, K, _ = matrices(p)
    w2 = np.linalg.eigvals(np.linalg.inv(Mm) @ K)
    return np.sort(np.sqrt(np.abs(w2.real))) / (2 * np.pi)


def static_response(u: np.ndarray, p: dict | None = None) -> np.ndarray:
    """Steady-state displacements q for a constant input u."""
    Mm, _, K, F = matrices(p)
    return np.linalg.solve(K, F @ u)
