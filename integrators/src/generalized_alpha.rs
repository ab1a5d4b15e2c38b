//! Generalized-α for second-order systems `y = [q, v, z]`, fixed step.
//!
//! Parameters from the spectral radius at infinity ρ∞ after Chung & Hulbert (1993), "A time
//! integration algorithm for structural dynamics with improved numerical dissipation: the
//! generalized-α method", J. Appl. Mech. 60, 371–375:
//! αm = (2ρ∞ − 1)/(ρ∞ + 1), αf = ρ∞/(ρ∞ + 1), γ = 1/2 − αm + αf, β = (1 − αm + αf)²/4.
//!
//! The scheme is used in the form of Arnold & Brüls (2007), "Convergence of the generalized-α
//! scheme for constrained mechanical systems", Multibody Syst. Dyn. 18, 185–202, eqs. (7)–(8):
//! the equations of motion hold exactly at t_{n+1} (`v̇_{n+1} = a(t_{n+1}, q_{n+1}, v_{n+1},
//! z_{n+1})`) and the α's enter only through the auxiliary acceleration `a`,
//! `(1 − αm) a_{n+1} + αm a_n = (1 − αf) v̇_{n+1} + αf v̇_n`. Positions advance as in the Lie-group
//! variant of Brüls & Cardona (2010), "On the use of Lie group time integrators in multibody
//! dynamics", J. Comput. Nonlinear Dyn. 5, 031002:
//!   q_{n+1} = q_n ⊕ (h v_n + h²(1/2 − β) a_n + h² β a_{n+1}),
//!   v_{n+1} = v_n + h(1 − γ) a_n + h γ a_{n+1},
//! so rotation coordinates with n_q ≠ n_v work through [`OdeSystem::position_update`]. Internal
//! states use the trapezoidal-like rule z_{n+1} = z_n + h((1 − γ) ż_n + γ ż_{n+1}).
//! The start uses a_0 = v̇_0, which keeps second-order accuracy for unconstrained systems
//! (Arnold & Brüls 2007, §3).
//!
//! Newton runs on X = [v̇_{n+1}, ż_{n+1}] (modified Newton: the iteration matrix
//! S = I − h²β' ∂a/∂q·P − hγ' ∂a/∂v − hγ ∂/∂z, with β' = β(1 − αf)/(1 − αm), γ' = γ(1 − αf)/(1 − αm)
//! and P = ∂(q ⊕ δ)/∂δ at δ = 0, is factorised with faer's dense LU and kept over iterations and
//! steps; it is rebuilt when Newton fails or converges slowly). The jacobian comes from
//! [`OdeSystem::jacobian`] or coloured finite differences, P from central differences of
//! `position_update` (no right-hand-side calls). There is no error estimate: the step is
//! `Settings::h_fixed`; `rtol`/`atol` only set the Newton tolerance. Dense output between steps
//! is cubic Hermite in y (for rotation coordinates it leaves the manifold by O(h⁴)).
//!
//! Checkpoints are exact: the history holds the step state (v̇, a, ż and the dense-output data)
//! and the point where the iteration matrix was last built, which `restore` rebuilds there, so a
//! restored run repeats the uninterrupted one bit for bit (for a deterministic right-hand side).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::perm::PermRef;
use faer::{Mat, MatMut, Par};

use crate::events::Events;
use crate::jacobian::{validate_sparsity, FdJacobian};
use crate::{
    Advance, Checkpoint, Integrator, IntegratorError, OdeSystem, SecondOrderLayout, Settings, Stats,
};

const HISTORY_VERSION: f64 = 1.0;
const MAX_NEWTON: usize = 10;
/// Newton stops when the estimated error is this fraction of the tolerance
const KAPPA: f64 = 0.01;
/// rebuild the iteration matrix after a step that needed more iterations than this: a jacobian
/// costs tens of right-hand sides, so a slower modified Newton is cheaper than a fresh matrix
/// (2 km coach run at 1 ms: 209 jacobians and 5.8 s with 6/10, 1 761 and 7.7 s with 4/8)
const SLOW_NEWTON: usize = 6;
/// a grid step Newton cannot cross is tried in up to 2^MAX_HALVINGS equal sub-steps
const MAX_HALVINGS: u32 = 6;

/// the state at the start of a grid step, kept while it is crossed in sub-steps
#[derive(Default)]
struct StepStart {
    t: f64,
    t_old: f64,
    has_step: bool,
    y: Vec<f64>,
    f: Vec<f64>,
    y_old: Vec<f64>,
    f_old: Vec<f64>,
    acc: Vec<f64>,
    aux: Vec<f64>,
    zd: Vec<f64>,
}

enum Newton {
    Converged,
    Failed {
        nonfinite: bool,
    },
    /// the right-hand side refused an iterate (e.g. a wheel pushed deep into its rail by a stale
    /// iteration matrix): treated as a failed iteration, so that a fresh matrix and shorter
    /// sub-steps are tried before the error is reported; `true` when it was the predictor
    /// (which no iteration matrix changes)
    Refused(IntegratorError, bool),
}

/// Generalized-α (Chung & Hulbert 1993, Arnold & Brüls 2007 form), fixed step.
pub struct GeneralizedAlpha {
    settings: Settings,
    initialised: bool,
    lay: SecondOrderLayout,
    n: usize,
    m: usize,
    h: f64,
    am: f64,
    af: f64,
    gamma: f64,
    beta: f64,
    /// t_k = t_base + k h, free of accumulated round-off
    t_base: f64,
    k: u64,
    t: f64,
    y: Vec<f64>,
    f: Vec<f64>,
    acc: Vec<f64>,
    aux: Vec<f64>,
    zd: Vec<f64>,
    t_old: f64,
    y_old: Vec<f64>,
    f_old: Vec<f64>,
    has_step: bool,
    // Newton workspace
    x: Vec<f64>,
    dx: Vec<f64>,
    aux_new: Vec<f64>,
    dq: Vec<f64>,
    y_trial: Vec<f64>,
    f_trial: Vec<f64>,
    eta: f64,
    // iteration matrix
    fd: Option<FdJacobian>,
    jac_vals: Vec<f64>,
    f0: Vec<f64>,
    p: Vec<f64>,
    q_plus: Vec<f64>,
    q_minus: Vec<f64>,
    lu: Mat<f64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    mem: MemBuffer,
    lu_valid: bool,
    /// the iteration matrix was built at the current (t, y)
    jac_fresh: bool,
    t_j: f64,
    y_j: Vec<f64>,
    saved: StepStart,
    events: Events,
    stats: Stats,
}

impl GeneralizedAlpha {
    pub fn new(settings: Settings) -> Self {
        GeneralizedAlpha {
            settings,
            initialised: false,
            lay: SecondOrderLayout {
                n_q: 0,
                n_v: 0,
                n_z: 0,
            },
            n: 0,
            m: 0,
            h: 0.0,
            am: 0.0,
            af: 0.0,
            gamma: 0.0,
            beta: 0.0,
            t_base: 0.0,
            k: 0,
            t: 0.0,
            y: Vec::new(),
            f: Vec::new(),
            acc: Vec::new(),
            aux: Vec::new(),
            zd: Vec::new(),
            t_old: 0.0,
            y_old: Vec::new(),
            f_old: Vec::new(),
            has_step: false,
            x: Vec::new(),
            dx: Vec::new(),
            aux_new: Vec::new(),
            dq: Vec::new(),
            y_trial: Vec::new(),
            f_trial: Vec::new(),
            eta: 1.0,
            fd: None,
            jac_vals: Vec::new(),
            f0: Vec::new(),
            p: Vec::new(),
            q_plus: Vec::new(),
            q_minus: Vec::new(),
            lu: Mat::new(),
            perm: Vec::new(),
            perm_inv: Vec::new(),
            mem: MemBuffer::new(faer::dyn_stack::StackReq::EMPTY),
            lu_valid: false,
            jac_fresh: false,
            t_j: 0.0,
            y_j: Vec::new(),
            saved: StepStart::default(),
            events: Events::default(),
            stats: Stats::default(),
        }
    }

    /// (αm, αf, γ, β) for a spectral radius at infinity ρ∞ (Chung & Hulbert 1993, eqs. 25, 17)
    pub fn coefficients(rho_inf: f64) -> (f64, f64, f64, f64) {
        let am = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
        let af = rho_inf / (rho_inf + 1.0);
        let gamma = 0.5 - am + af;
        let beta = 0.25 * (1.0 - am + af).powi(2);
        (am, af, gamma, beta)
    }

    /// check the system and allocate every workspace
    fn setup(&mut self, sys: &mut dyn OdeSystem) -> Result<(), IntegratorError> {
        self.settings.check()?;
        if self.settings.h_fixed <= 0.0 {
            return Err(IntegratorError::Settings(
                "generalized_alpha has no error estimate: set h_fixed > 0".into(),
            ));
        }
        let lay = sys.second_order().ok_or_else(|| {
            IntegratorError::Settings(
                "generalized_alpha needs a second-order system (y = [q, v, z])".into(),
            )
        })?;
        let n = sys.dim();
        if lay.n_q + lay.n_v + lay.n_z != n {
            return Err(IntegratorError::Settings(format!(
                "second-order layout {}+{}+{} does not match dimension {n}",
                lay.n_q, lay.n_v, lay.n_z
            )));
        }
        let pattern = sys.jacobian_sparsity();
        validate_sparsity(&pattern, n)?;
        let m = lay.n_v + lay.n_z;
        (self.am, self.af, self.gamma, self.beta) = Self::coefficients(self.settings.rho_inf);
        self.lay = lay;
        self.n = n;
        self.m = m;
        self.h = self.settings.h_fixed;
        for v in [
            &mut self.y,
            &mut self.f,
            &mut self.y_old,
            &mut self.f_old,
            &mut self.y_trial,
            &mut self.f_trial,
        ] {
            *v = vec![0.0; n];
        }
        self.y_j = vec![0.0; n];
        self.f0 = vec![0.0; n];
        for v in [
            &mut self.acc,
            &mut self.aux,
            &mut self.aux_new,
            &mut self.dq,
        ] {
            *v = vec![0.0; lay.n_v];
        }
        self.zd = vec![0.0; lay.n_z];
        self.saved = StepStart {
            y: vec![0.0; n],
            f: vec![0.0; n],
            y_old: vec![0.0; n],
            f_old: vec![0.0; n],
            acc: vec![0.0; lay.n_v],
            aux: vec![0.0; lay.n_v],
            zd: vec![0.0; lay.n_z],
            ..StepStart::default()
        };
        self.x = vec![0.0; m];
        self.dx = vec![0.0; m];
        self.jac_vals = vec![0.0; pattern.nnz()];
        self.fd = Some(FdJacobian::new(pattern, self.settings.fd_typical));
        self.p = vec![0.0; lay.n_q * lay.n_v];
        self.q_plus = vec![0.0; lay.n_q];
        self.q_minus = vec![0.0; lay.n_q];
        self.lu = Mat::zeros(m, m);
        self.perm = vec![0; m];
        self.perm_inv = vec![0; m];
        self.mem = MemBuffer::new(
            factor::lu_in_place_scratch::<usize, f64>(m, m, Par::Seq, Default::default())
                .or(solve::solve_in_place_scratch::<usize, f64>(m, 1, Par::Seq)),
        );
        self.lu_valid = false;
        self.jac_fresh = false;
        self.eta = 1.0;
        self.events = Events::new(sys.n_roots(), n);
        Ok(())
    }

    /// Build and factorise the iteration matrix at `(t_j, y_j)`.
    fn build_matrix(&mut self, sys: &mut dyn OdeSystem) -> Result<(), IntegratorError> {
        let y = std::mem::take(&mut self.y_j);
        let r = self.build_matrix_at(sys, self.t_j, &y);
        self.y_j = y;
        self.lu_valid = r.is_ok();
        r
    }

    fn build_matrix_at(
        &mut self,
        sys: &mut dyn OdeSystem,
        t: f64,
        y: &[f64],
    ) -> Result<(), IntegratorError> {
        let SecondOrderLayout { n_q, n_v, .. } = self.lay;
        self.stats.rhs_evals += 1;
        sys.rhs(t, y, &mut self.f0)?;
        if !sys.jacobian(t, y, &mut self.jac_vals)? {
            let fd = self.fd.as_mut().expect("set up");
            fd.compute(sys, t, y, &self.f0, &mut self.jac_vals, &mut self.stats)?;
        } else {
            self.stats.jacobian_evals += 1;
        }
        // P = ∂(q ⊕ δ)/∂δ at δ = 0 by central differences (error O(δ²), no rhs calls)
        let q = &y[..n_q];
        let d = f64::EPSILON.cbrt();
        self.dq.fill(0.0);
        for j in 0..n_v {
            self.dq[j] = d;
            sys.position_update(q, &self.dq, &mut self.q_plus);
            self.dq[j] = -d;
            sys.position_update(q, &self.dq, &mut self.q_minus);
            self.dq[j] = 0.0;
            for i in 0..n_q {
                self.p[i + j * n_q] = (self.q_plus[i] - self.q_minus[i]) / (2.0 * d);
            }
        }
        self.factor_matrix(t)
    }

    /// Assemble and factorise the iteration matrix for the current step `self.h` from the
    /// jacobian and P last evaluated (no right-hand-side calls: a sub-step reuses them).
    fn factor_matrix(&mut self, t: f64) -> Result<(), IntegratorError> {
        let SecondOrderLayout { n_q, n_v, .. } = self.lay;
        let (h, m) = (self.h, self.m);
        let c_a = (1.0 - self.af) / (1.0 - self.am);
        let (beta_p, gamma_p, gamma) = (self.beta * c_a, self.gamma * c_a, self.gamma);
        // S = I − h²β' J_q P − hγ' J_v − hγ J_z on the rows of v̇ and ż
        let pat = self.fd.as_ref().expect("set up").pattern();
        let lu = &mut self.lu;
        lu.fill(0.0);
        for i in 0..m {
            lu[(i, i)] = 1.0;
        }
        for c in 0..self.n {
            for k in pat.col_ptr[c]..pat.col_ptr[c + 1] {
                let r = pat.row_idx[k];
                if r < n_q {
                    continue;
                }
                let (rr, val) = (r - n_q, self.jac_vals[k]);
                if c < n_q {
                    for j in 0..n_v {
                        let pv = self.p[c + j * n_q];
                        if pv != 0.0 {
                            lu[(rr, j)] -= h * h * beta_p * val * pv;
                        }
                    }
                } else if c < n_q + n_v {
                    lu[(rr, c - n_q)] -= h * gamma_p * val;
                } else {
                    lu[(rr, c - n_q)] -= h * gamma * val;
                }
            }
        }
        factor::lu_in_place(
            self.lu.as_mut(),
            &mut self.perm,
            &mut self.perm_inv,
            Par::Seq,
            MemStack::new(&mut self.mem),
            Default::default(),
        );
        self.stats.factorizations += 1;
        if let Some(i) = (0..m).find(|&i| {
            let u = self.lu[(i, i)];
            !(u.is_finite() && u != 0.0)
        }) {
            return Err(IntegratorError::LinearSolver {
                t,
                why: format!("iteration matrix singular or non-finite (pivot {i})"),
            });
        }
        Ok(())
    }

    /// the step's state for the Newton unknown `x = [v̇_{n+1}, ż_{n+1}]`, into `y_trial`
    fn trial_state(&mut self, sys: &dyn OdeSystem) {
        let SecondOrderLayout { n_q, n_v, n_z } = self.lay;
        let (h, am, af, g, b) = (self.h, self.am, self.af, self.gamma, self.beta);
        let (q, rest) = self.y.split_at(n_q);
        let (v, z) = rest.split_at(n_v);
        for i in 0..n_v {
            let a_new = (af * self.acc[i] - am * self.aux[i] + (1.0 - af) * self.x[i]) / (1.0 - am);
            self.aux_new[i] = a_new;
            self.dq[i] = h * v[i] + h * h * ((0.5 - b) * self.aux[i] + b * a_new);
            self.y_trial[n_q + i] = v[i] + h * ((1.0 - g) * self.aux[i] + g * a_new);
        }
        for j in 0..n_z {
            self.y_trial[n_q + n_v + j] = z[j] + h * ((1.0 - g) * self.zd[j] + g * self.x[n_v + j]);
        }
        sys.position_update(q, &self.dq, &mut self.y_trial[..n_q]);
    }

    /// weighted RMS of the Newton update's effect on v and z
    fn update_norm(&self) -> f64 {
        let SecondOrderLayout { n_q, n_v, .. } = self.lay;
        let c_a = (1.0 - self.af) / (1.0 - self.am);
        let (sv, sz) = (self.h * self.gamma * c_a, self.h * self.gamma);
        let (rtol, atol) = (self.settings.rtol, self.settings.atol);
        let mut s = 0.0;
        for i in 0..self.m {
            let (scale, yi) = if i < n_v {
                (sv, self.y[n_q + i])
            } else {
                (sz, self.y[n_q + i])
            };
            s += (scale * self.dx[i] / (atol + rtol * yi.abs())).powi(2);
        }
        (s / self.m.max(1) as f64).sqrt()
    }

    fn newton(
        &mut self,
        sys: &mut dyn OdeSystem,
        t1: f64,
    ) -> Result<(Newton, usize), IntegratorError> {
        let SecondOrderLayout { n_q, n_v, .. } = self.lay;
        let m = self.m;
        // predictor: accelerations and ż held from the last step
        self.x[..n_v].copy_from_slice(&self.acc);
        self.x[n_v..].copy_from_slice(&self.zd);
        self.eta = self.eta.max(f64::EPSILON).powf(0.8);
        let mut norm_old = 0.0;
        for it in 0..MAX_NEWTON {
            self.trial_state(sys);
            self.stats.rhs_evals += 1;
            if let Err(e) = sys.rhs(t1, &self.y_trial, &mut self.f_trial) {
                return Ok((Newton::Refused(e, it == 0), it + 1));
            }
            for i in 0..m {
                self.dx[i] = self.f_trial[n_q + i] - self.x[i];
            }
            if self.dx.iter().any(|v| !v.is_finite()) {
                return Ok((Newton::Failed { nonfinite: true }, it + 1));
            }
            let perm = PermRef::new_checked(&self.perm, &self.perm_inv, m);
            solve::solve_in_place(
                self.lu.as_ref(),
                self.lu.as_ref(),
                perm,
                MatMut::from_column_major_slice_mut(&mut self.dx, m, 1),
                Par::Seq,
                MemStack::new(&mut self.mem),
            );
            for i in 0..m {
                self.x[i] += self.dx[i];
            }
            self.stats.newton_iters += 1;
            let norm = self.update_norm();
            if !norm.is_finite() {
                return Ok((Newton::Failed { nonfinite: true }, it + 1));
            }
            if it > 0 {
                let theta = norm / norm_old;
                if theta >= 0.99 {
                    return Ok((Newton::Failed { nonfinite: false }, it + 1));
                }
                self.eta = theta / (1.0 - theta);
            }
            if self.eta * norm <= KAPPA || norm == 0.0 {
                return Ok((Newton::Converged, it + 1));
            }
            norm_old = norm;
        }
        Ok((Newton::Failed { nonfinite: false }, MAX_NEWTON))
    }

    /// Newton on the step from `self.t` to `t1` with the current `self.h`, refreshing the
    /// iteration matrix once when a stale one fails; `Some(error)` when it fails with a fresh one
    fn attempt(
        &mut self,
        sys: &mut dyn OdeSystem,
        t1: f64,
    ) -> Result<Option<IntegratorError>, IntegratorError> {
        loop {
            if !self.lu_valid {
                self.t_j = self.t;
                self.y_j.copy_from_slice(&self.y);
                self.build_matrix(sys)?;
                self.jac_fresh = true;
                self.eta = 1.0;
            }
            let (result, iters) = self.newton(sys, t1)?;
            match result {
                Newton::Converged => {
                    if iters > SLOW_NEWTON {
                        self.lu_valid = false;
                    }
                    return Ok(None);
                }
                Newton::Refused(e, predictor) => {
                    self.stats.rejected += 1;
                    if !self.jac_fresh && !predictor {
                        self.lu_valid = false;
                        continue;
                    }
                    return Ok(Some(e));
                }
                Newton::Failed { nonfinite } => {
                    self.stats.rejected += 1;
                    if !self.jac_fresh {
                        self.lu_valid = false;
                        continue;
                    }
                    return Ok(Some(if nonfinite {
                        IntegratorError::System(format!(
                            "right-hand side non-finite in the step from t = {} s (h = {:e} s)",
                            self.t, self.h
                        ))
                    } else {
                        IntegratorError::NoConvergence {
                            t: self.t,
                            why: format!(
                                "Newton iteration diverged with a fresh jacobian (h = {:e} s, \
                                 also in {} equal sub-steps)",
                                self.h,
                                1u64 << MAX_HALVINGS
                            ),
                        }
                    }));
                }
            }
        }
    }

    /// take the converged x as the state at `t1`
    fn accept(&mut self, sys: &mut dyn OdeSystem, t1: f64) {
        let SecondOrderLayout { n_q, n_v, .. } = self.lay;
        // the last residual was evaluated one update earlier; its f serves only the dense output
        self.trial_state(sys);
        std::mem::swap(&mut self.y_old, &mut self.y);
        std::mem::swap(&mut self.y, &mut self.y_trial);
        std::mem::swap(&mut self.f_old, &mut self.f);
        self.f.copy_from_slice(&self.f_trial);
        self.f[n_q..n_q + n_v].copy_from_slice(&self.x[..n_v]);
        self.f[n_q + n_v..].copy_from_slice(&self.x[n_v..]);
        self.acc.copy_from_slice(&self.x[..n_v]);
        std::mem::swap(&mut self.aux, &mut self.aux_new);
        self.zd.copy_from_slice(&self.x[n_v..]);
        self.t_old = self.t;
        self.t = t1;
        self.has_step = true;
        self.jac_fresh = false;
        self.stats.steps += 1;
    }

    /// keep (or bring back) the state at the start of a grid step
    fn save_step_start(&mut self, back: bool) {
        let s = &mut self.saved;
        let pairs: [(&mut Vec<f64>, &mut Vec<f64>); 7] = [
            (&mut self.y, &mut s.y),
            (&mut self.f, &mut s.f),
            (&mut self.y_old, &mut s.y_old),
            (&mut self.f_old, &mut s.f_old),
            (&mut self.acc, &mut s.acc),
            (&mut self.aux, &mut s.aux),
            (&mut self.zd, &mut s.zd),
        ];
        for (live, keep) in pairs {
            if back {
                live.copy_from_slice(keep);
            } else {
                keep.copy_from_slice(live);
            }
        }
        if back {
            (self.t, self.t_old, self.has_step) = (s.t, s.t_old, s.has_step);
        } else {
            (s.t, s.t_old, s.has_step) = (self.t, self.t_old, self.has_step);
        }
    }

    /// One step of the fixed grid t_k = t_base + k h. Where Newton fails even with a fresh
    /// iteration matrix (a kink of the right-hand side larger than the step can follow, e.g. a
    /// wheel–rail contact point jumping across the profile, or an iterate the right-hand side
    /// refuses, e.g. a wheel driven into its flange), the grid step is crossed in 2, 4, …
    /// 2^MAX_HALVINGS equal sub-steps, and the next grid step is h again; the error of the
    /// finest try is reported if even that fails.
    fn step(&mut self, sys: &mut dyn OdeSystem) -> Result<(), IntegratorError> {
        let h = self.settings.h_fixed;
        let t1 = self.t_base + (self.k + 1) as f64 * h;
        let Some(mut error) = self.attempt(sys, t1)? else {
            self.accept(sys, t1);
            self.k += 1;
            return Ok(());
        };
        self.save_step_start(false);
        let mut crossed = false;
        for d in 1..=MAX_HALVINGS {
            let parts = 1u64 << d;
            self.h = h / parts as f64;
            self.lu_valid = self.factor_matrix(self.t_j).is_ok();
            let t0 = self.t;
            crossed = true;
            for j in 1..=parts {
                let tj = if j == parts {
                    t1
                } else {
                    t0 + j as f64 * self.h
                };
                if let Some(e) = self.attempt(sys, tj)? {
                    error = e;
                    crossed = false;
                    break;
                }
                self.accept(sys, tj);
                self.stats.substeps += 1;
            }
            if crossed {
                break;
            }
            self.save_step_start(true);
        }
        self.h = h;
        // back to the grid step with the last jacobian; Newton re-evaluates it if it fails
        self.lu_valid = self.factor_matrix(self.t_j).is_ok();
        if !crossed {
            return Err(match error {
                IntegratorError::System(why) => IntegratorError::System(format!(
                    "{why} (also in {} equal sub-steps of the {h:e} s step from t = {} s)",
                    1u64 << MAX_HALVINGS,
                    self.t
                )),
                e => e,
            });
        }
        self.k += 1;
        Ok(())
    }

    /// cubic Hermite interpolation in the last step
    fn hermite(&self, t: f64, out: &mut [f64]) {
        let h = self.t - self.t_old;
        let s = (t - self.t_old) / h;
        let (s2, s3) = (s * s, s * s * s);
        let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
        let h10 = s3 - 2.0 * s2 + s;
        let h01 = -2.0 * s3 + 3.0 * s2;
        let h11 = s3 - s2;
        for i in 0..self.n {
            out[i] = h00 * self.y_old[i]
                + h10 * h * self.f_old[i]
                + h01 * self.y[i]
                + h11 * h * self.f[i];
        }
    }

    fn state_at(&self, t: f64, out: &mut [f64]) {
        if t == self.t || !self.has_step {
            out.copy_from_slice(&self.y);
        } else {
            self.hermite(t, out);
        }
    }
}

impl Integrator for GeneralizedAlpha {
    fn name(&self) -> &'static str {
        "generalized_alpha"
    }

    fn init(
        &mut self,
        sys: &mut dyn OdeSystem,
        t0: f64,
        y0: &[f64],
    ) -> Result<(), IntegratorError> {
        self.setup(sys)?;
        if y0.len() != self.n {
            return Err(IntegratorError::Settings(format!(
                "y0 has {} entries, system dimension {}",
                y0.len(),
                self.n
            )));
        }
        let SecondOrderLayout { n_q, n_v, .. } = self.lay;
        self.stats = Stats::default();
        self.y.copy_from_slice(y0);
        self.stats.rhs_evals += 1;
        sys.rhs(t0, y0, &mut self.f)?;
        if self.f.iter().any(|v| !v.is_finite()) {
            return Err(IntegratorError::System(format!(
                "right-hand side non-finite at t0 = {t0} s"
            )));
        }
        self.acc.copy_from_slice(&self.f[n_q..n_q + n_v]);
        self.aux.copy_from_slice(&self.acc);
        self.zd.copy_from_slice(&self.f[n_q + n_v..]);
        self.t_base = t0;
        self.k = 0;
        self.t = t0;
        self.t_old = t0;
        self.has_step = false;
        self.events.reset(t0, y0, &mut |t, y, g| sys.roots(t, y, g));
        self.initialised = true;
        Ok(())
    }

    fn advance_to(
        &mut self,
        sys: &mut dyn OdeSystem,
        t_out: f64,
        y_out: &mut [f64],
    ) -> Result<Advance, IntegratorError> {
        crate::events::check_advance(
            self.initialised,
            self.n,
            y_out.len(),
            t_out,
            self.events.t_lo,
        )?;
        loop {
            let t_hi = self.t.min(t_out);
            if t_hi > self.events.t_lo {
                self.state_at(t_hi, y_out);
                let mut events = std::mem::take(&mut self.events);
                let this = &*self;
                let mut interp = |t: f64, out: &mut [f64]| {
                    this.hermite(t, out);
                    Ok(())
                };
                let root = events.locate(t_hi, y_out, self.h, &mut interp, &mut |t, y, g| {
                    sys.roots(t, y, g)
                });
                self.events = events;
                if let Some((t_root, index)) = root? {
                    self.state_at(t_root, y_out);
                    return Ok(Advance::Root { t: t_root, index });
                }
            }
            if self.t >= t_out {
                self.state_at(t_out, y_out);
                self.events.t_lo = t_out;
                return Ok(Advance::Reached);
            }
            self.step(sys)?;
        }
    }

    fn t(&self) -> f64 {
        self.t
    }

    fn y(&self) -> &[f64] {
        &self.y
    }

    fn stats(&self) -> &Stats {
        &self.stats
    }

    fn checkpoint(&self) -> Checkpoint {
        let mut y = vec![0.0; self.n];
        self.state_at(self.events.t_lo, &mut y);
        let mut history = vec![
            HISTORY_VERSION,
            self.n as f64,
            self.events.n() as f64,
            self.t_base,
            self.k as f64,
            self.t_old,
            self.has_step as u8 as f64,
            self.lu_valid as u8 as f64,
            self.jac_fresh as u8 as f64,
            self.t_j,
            self.eta,
        ];
        for v in [
            &self.y,
            &self.f,
            &self.y_old,
            &self.f_old,
            &self.acc,
            &self.aux,
            &self.zd,
            &self.y_j,
            &self.events.g_lo,
        ] {
            history.extend_from_slice(v);
        }
        Checkpoint {
            method: self.name().into(),
            t: self.events.t_lo,
            y,
            h: self.h,
            history,
            stats: self.stats.clone(),
        }
    }

    fn restore(&mut self, sys: &mut dyn OdeSystem, cp: &Checkpoint) -> Result<(), IntegratorError> {
        if cp.method != self.name() {
            return Err(IntegratorError::Checkpoint(format!(
                "checkpoint of `{}`, not generalized_alpha",
                cp.method
            )));
        }
        self.setup(sys)?;
        let SecondOrderLayout { n_v, n_z, .. } = self.lay;
        let (n, nr) = (self.n, self.events.n());
        let h = &cp.history;
        let len = 11 + 5 * n + 2 * n_v + n_z + nr;
        if h.len() != len
            || h[0] != HISTORY_VERSION
            || h[1] != n as f64
            || h[2] != nr as f64
            || cp.y.len() != n
        {
            return Err(IntegratorError::Checkpoint(
                "generalized_alpha checkpoint does not fit this system".into(),
            ));
        }
        if cp.h != self.h {
            return Err(IntegratorError::Checkpoint(format!(
                "checkpoint step {} s ≠ h_fixed {} s",
                cp.h, self.h
            )));
        }
        self.t_base = h[3];
        self.k = h[4] as u64;
        self.t = self.t_base + self.k as f64 * self.h;
        self.t_old = h[5];
        self.has_step = h[6] != 0.0;
        let lu_valid = h[7] != 0.0;
        self.jac_fresh = h[8] != 0.0;
        self.t_j = h[9];
        let eta = h[10];
        let mut o = 11;
        let mut take = |dst: &mut Vec<f64>| {
            let len = dst.len();
            dst.copy_from_slice(&h[o..o + len]);
            o += len;
        };
        for v in [
            &mut self.y,
            &mut self.f,
            &mut self.y_old,
            &mut self.f_old,
            &mut self.acc,
            &mut self.aux,
            &mut self.zd,
            &mut self.y_j,
            &mut self.events.g_lo,
        ] {
            take(v);
        }
        self.events.t_lo = cp.t;
        self.stats = cp.stats.clone();
        if lu_valid {
            // rebuild the very matrix the interrupted run was iterating with
            self.build_matrix(sys)?;
        }
        self.eta = eta;
        self.initialised = true;
        Ok(())
    }
}
