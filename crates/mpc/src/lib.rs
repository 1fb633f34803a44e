//! Generic LTI condensed-QP model predictive control in the Δu form.
//!
//! This crate is the engine of the motion-cueing algorithm of the paper in `shared/seeds/`
//! ("Optimising control and prediction horizons of a model predictive control-based motion cueing
//! algorithm using butterfly optimization algorithm"). It knows nothing about vestibular organs or
//! hexapods: it controls any discrete linear time-invariant [`Plant`].
//!
//! Data flow: [`Plant`] → [`Condensed`] (built once per horizon) → [`QpSolver`] (built once per
//! horizon, chosen with [`Backend`]) → [`Mpc::step`] (once per control period).
//!
//! # Formulation
//!
//! **Plant** (paper eq. 2, plus the feed-through docs/model.md §3 requires):
//!
//! ```text
//! x(k+1) = A x(k) + B u(k),      y(k) = C x(k) + D u(k)
//! ```
//!
//! **Δu form** (eq. 5–6). The paper augments the state with the output to make `Δu(k) = u(k) −
//! u(k−1)` the input. We keep the plant as it is and treat the previous input `u_prev = u(k−1)` as
//! a parameter of the QP: the predictions are the same, and `D ≠ 0` is carried exactly (eq. 5
//! assumes `y = C x`). The decision variable is `ΔU = [Δu(k); …; Δu(k+Nc−1)]` (`n = Nc·nu`);
//! after the `Nc` moves the input is held: `u(k+j) = u(k+Nc−1)` for `j ≥ Nc`.
//!
//! **Prediction** (eq. 7–9). With the step-response blocks
//! `S_t = D + Σ_{s<t} C A^s B` (`t = 0, 1, …`; `S_0 = D`), the predicted outputs at the `Np` steps
//! `i = 1..Np`,
//!
//! ```text
//! y(k+i) = C x(k+i) + D u(k+i),   stacked:   Y = f + G ΔU                                (8)
//! f_i = C A^i x(k) + S_i u(k−1)                                                      (9.a)
//! G_{i,l} = S_{i−l}  for i ≥ l,  0 otherwise     (i = 1..Np, l = 0..Nc−1)            (9.b)
//! ```
//!
//! `G` is the paper's eq. 9.b: the Markov parameters of the augmented model (eq. 5) are the step
//! response of the original plant. With `D ≠ 0` the block `G_{i,i} = D` is non-zero (the output at
//! step `i` sees the input applied at step `i`). Following the paper (whose `f` starts at `CA`),
//! the current sample `y(k) = C x(k) + D u(k)` is not part of the cost or the constraints, even
//! though with `D ≠ 0` it depends on `Δu(k)`: the prediction window is `y(k+1) … y(k+Np)`, and
//! `u(k+Np)` (held) enters `y(k+Np)` through `D`.
//!
//! **Input succession** (eq. 11): `U = T ΔU + Ū` over the `Nc` moves, `T` block lower-triangular
//! of identities, `Ū = [u(k−1); …; u(k−1)]`.
//!
//! **Cost** (eq. 10, 12, 13), with diagonal weights [`Weights`] `Q` (outputs, repeated over `Np`
//! steps), `S` (inputs, over the `Nc` moves) and `R` (increments, over the `Nc` moves):
//!
//! ```text
//! J = (R_ref − Y)ᵀ Q (R_ref − Y) + Uᵀ S U + ΔUᵀ R ΔU  =  ½ ΔUᵀ H ΔU + gᵀ ΔU + const
//! H = 2 (Gᵀ Q G + R + Tᵀ S T)                          (constant per horizon)
//! g = 2 (Gᵀ Q (f − R_ref) + Tᵀ S Ū)                    (affine in x(k), u(k−1), R_ref)
//! ```
//!
//! `R_ref` is a [`Reference`]: one value held over the horizon, or a trajectory of `Np` rows.
//!
//! **Constraints** (eq. 14, Table I), as two-sided rows `lo ≤ A ΔU ≤ hi` ([`Bounds`], `±∞`
//! allowed; a channel with both sides infinite gets no rows):
//!
//! ```text
//! M1:  Δu_min ≤ Δu(k+j) ≤ Δu_max                              j = 0..Nc−1
//! M1s: s_min ≤ Σ_{i∈I_s} Δu_i(k+j) ≤ s_max                    j = 0..Nc−1, each rate sum s
//! M2:  u_min − u(k−1) ≤ (T ΔU)_j ≤ u_max − u(k−1)             j = 0..Nc−1
//! M3:  y_min − f_i ≤ (G ΔU)_i ≤ y_max − f_i                   i = 1..Np, constrained outputs
//! ```
//!
//! The rate sums ([`RateSum`], M1s) bound the increment of a sum of inputs: two inputs that
//! add up to one physical rate share its acceleration limit instead of each taking a fixed part.
//!
//! # What is precomputed, what a step costs
//!
//! [`Condensed::new`] never forms `G` as a dense matrix: it computes `C A^i` and `S_t` once
//! (`O(Np·nx²·ny)`), the first block row of `GᵀQG` directly and the rest by the Toeplitz
//! recursion `W(l+1, l'+1) = W(l, l') + [l=l'=0] DᵀQD − S_{Np−l}ᵀ Q S_{Np−l'}`
//! (`O(Nc·Np·nu²·ny)` in all), and the gradient maps `g = K_x x(k) + K_u u(k−1) + K_r r`.
//! [`Condensed::fill`] then costs `O(Nc·nu·(nx+nu+ny))` for `g` and `O(Np·n_yc·(nx+nu))` for the
//! output-row bounds (`n_yc` constrained outputs) — a handful of dense axpys, no allocation.
//! A [`Reference::Trajectory`] adds `O(Np·Nc·nu·ny)`.
//!
//! **Parametric fast path** (native backend, [`Reference::Constant`]). With
//! `p = [x(k); u(k−1); r]` (`dim p = nx + nu + ny`), `g`, `lo`, `hi` are affine in `p`, and so
//! are the data the native solver actually uses in its least-distance form (see [`native`]):
//! the centre `w₀ = −L⁻¹g = W₀ + W p` and the shifted bounds `lo − M w₀ = c_lo + K p`,
//! `hi − M w₀ = c_hi + K p` (`M = A L⁻ᵀ`, `H = L Lᵀ`). [`Mpc::new`] precomputes `W` (n × dim p)
//! and `K` (m × dim p) by evaluating [`Condensed::fill`] at `p = 0` and the unit vectors; a
//! step then costs `(n + m)·dim p` multiply-adds (zero entries of `p` skipped) and calls
//! [`native::NativeSolver::solve_shifted`]'s first-move variant — no `g`/`lo`/`hi`, no `O(n²)` substitution. The
//! generic path (fill + [`QpSolver::solve`]) stays for trajectories, for Clarabel, for the
//! softened fallback and when switched off with [`Mpc::set_parametric`]; both paths agree to
//! rounding (tested).
//!
//! **Implied rows** ([`presolve`], [`MpcSettings::reduce_rows`], on by default). An output row
//! of M3 is `lo_c ≤ [G_i, Φ_i, S_i]·[ΔU; x(k); u(k−1)] ≤ hi_c` with bounds that do not depend
//! on `i`; where this extended row is affine in `i` over a run of steps (a constrained output
//! that integrates a held input, e.g. a platform's velocity or tilt beyond `Nc`), the run's two
//! end rows imply every row between them for all data, so [`Mpc::new`] drops them before
//! building the solvers (verified row by row to 1e-11 relative). On the motion-cueing plant the
//! velocity and pitch tails go: at `(570, 18)` 660 of 1,764 rows remain. The optimum is
//! unchanged; [`Mpc::active_set`] reports rows of the full [`Condensed::a`].
//!
//! **First move only.** On the fast path the solver recovers only `Δu(k)` (`z_j = t_jᵀ w` with
//! `k` precomputed rows of `L⁻ᵀ`, `O(nu·n)`); [`Mpc::moves`] completes `ΔU` on demand.
//!
//! **Set-up.** The softened problem's Hessian is `blockdiag(H, μI)` and its rows are hard rows
//! plus a slack entry, so its native solver reuses the hard factor and the hard `M` rows
//! (`O(m n)` instead of refactoring and re-solving `O(m n²)`); its dense constraint matrix
//! ([`SoftProblem::a`]) is only built when asked for (the Clarabel backend).
//!
//! **New weights, same horizon** ([`Condensed::with_weights`], [`Mpc::with_weights`],
//! [`MpcTemplate`]). Of the set-up only `H`, the gradient maps `K_x, K_u, K_r`, the factor
//! `L`, `M = A L⁻ᵀ`, the softened solver and the parametric maps depend on the weights; the
//! prediction (`Φ_i`, `S_t`), `A`, the output-row offsets, the presolve's kept rows and the
//! softened rows do not, and a re-weighted problem shares them. With `G_c` the `Np` rows of `G`
//! of output `c` and `Φ_c` those of `Φ`,
//!
//! ```text
//! GᵀQG = Σ_c q_c G_cᵀG_c,          K_x = 2 Σ_c q_c G_cᵀΦ_c,
//! K_u,l = 2 W(0, l)ᵀ + 2 (Nc − l) S  (W(0, l) the block (0, l) of GᵀQG),
//! K_r,l = −2 (Σ_t S_t)ᵀ Q            (t = max(1 − l, 0)..=Np − l, sums fixed per horizon),
//! ```
//!
//! so the first re-weighting of a horizon computes the unweighted `G_cᵀG_c` (block `(l, l')` is
//! `Σ_i S_{i−l}[c,:]ᵀ S_{i−l'}[c,:]`, by the same Toeplitz recursion as `H`) and `G_cᵀΦ_c` once
//! for all channels, and every re-weighting after it forms `H` and `K_g` as weighted sums of
//! them: `O(ny·Nc²·nu²/2 + ny·Nc·nu·(nx+nu))`, independent of `Np`. What is left of a
//! re-weighted [`Mpc`] is the solver set-up (`O(n³/3 + m n²/2)` for `L` and `M`) and the
//! parametric maps (`O((dim p)·(m n + n²))`). The result equals a fresh build up to rounding.
//!
//! # Infeasibility: the softened problem
//!
//! Hard output bounds can be infeasible (e.g. a velocity bound the acceleration bound cannot
//! reach in time). [`Mpc::step`] then re-solves [`SoftProblem`]: one slack `ε_c ≥ 0` per
//! constrained output channel, shared by that channel's `Np` rows, relaxes them to
//! `y_min − ε_c ≤ y ≤ y_max + ε_c`, and is charged `ρ ε_c + ½ μ ε_c²` ([`SoftPenalty`]; `μ > 0`
//! keeps the Hessian positive definite). `Δu` and `u` bounds stay hard. By the exact-penalty
//! theorem, whenever the hard problem is feasible the softened problem has the same solution
//! with `ε = 0` provided `ρ > Σ_i λ_i` for each channel, the sum over the Lagrange multipliers
//! of that channel's output rows (a shared slack relaxes all of them, so their L1 norm — not
//! the largest multiplier — is the threshold). The default `ρ = 10⁶` is far above the
//! multipliers of well-scaled problems; check it for yours. Because the slack is shared, the
//! softened problem minimises the *peak* predicted violation of each channel. The step reports
//! the fallback ([`StepReport::soft`], [`StepReport::max_slack`]) and [`MpcStats`] counts it; if
//! even the softened problem has no solution the step is an [`MpcError::SolveFailed`] error,
//! never a NaN or an unconstrained move.
//!
//! # Example
//!
//! A double integrator (position, velocity; acceleration in) driven to a position of 1 with the
//! velocity bounded by 0.5:
//!
//! ```
//! use mca_mpc::{Bounds, Mpc, MpcSettings, Plant, Reference, Weights};
//!
//! let dt = 0.1;
//! let a = faer::mat![[1.0, dt], [0.0, 1.0]];
//! let b = faer::mat![[0.5 * dt * dt], [dt]];
//! let c = faer::mat![[1.0, 0.0], [0.0, 1.0]];
//! let plant = Plant::strictly_proper(a.as_ref(), b.as_ref(), c.as_ref())?;
//!
//! let weights = Weights { q: vec![1.0, 0.0], s: vec![0.0], r: vec![0.1] };
//! let mut bounds = Bounds::unbounded(1, 2);
//! bounds.u_min = vec![-1.0];
//! bounds.u_max = vec![1.0];
//! bounds.y_min[1] = -0.5;
//! bounds.y_max[1] = 0.5;
//!
//! let mut mpc = Mpc::new(&plant, 50, 5, &weights, &bounds, &MpcSettings::default())?;
//! let (mut x, mut u) = (vec![0.0, 0.0], vec![0.0]);
//! let mut x_next = vec![0.0; 2];
//! for _ in 0..100 {
//!     let out = mpc.step(&x, &u, Reference::Constant(&[1.0, 0.0]))?;
//!     assert!(!out.report.soft);
//!     u.copy_from_slice(out.u);
//!     plant.step(&x, &u, &mut x_next)?;
//!     x.copy_from_slice(&x_next);
//!     assert!(x[1] <= 0.5 + 1e-6); // the velocity bound holds
//! }
//! assert!((x[0] - 1.0).abs() < 0.05);
//! # Ok::<(), mca_mpc::MpcError>(())
//! ```

pub mod backend;
pub mod condensed;
pub mod controller;
pub mod error;
mod parametric;
pub mod plant;
pub mod presolve;
pub mod qp;

pub use backend::{Backend, SolverKind};
pub use condensed::{
    Bounds, Condensed, RateSum, Reference, RowLayout, SoftPenalty, SoftProblem, Weights,
};
pub use controller::{Mpc, MpcSettings, MpcStats, MpcTemplate, StepOutput, StepReport};
pub use error::MpcError;
pub use plant::Plant;
pub use qp::{ActiveConstraint, ParametricSolver, QpSolver, QpStatus, Side, SlackRow, SolveInfo};
#[cfg(feature = "clarabel")]
pub mod clarabel_backend;
pub mod native;
