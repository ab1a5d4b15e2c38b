//! Running diffsol 0.19 solvers (BDF, SDIRK) on an [`OdeSystem`] with sparse faer jacobians.
//!
//! diffsol's equation traits (Martin Robinson, <https://github.com/martinjrobins/diffsol>) are
//! implemented here by hand: the right-hand side is a `NonLinearOp` + `NonLinearOpJacobian`
//! whose `jacobian_sparsity` is the system's own pattern (never diffsol's NaN probing, which
//! breaks on branching right-hand sides) and whose `jacobian_inplace` writes the system's
//! analytic values, or coloured finite differences ([`FdJacobian`]), straight into the CSC
//! value array of the `FaerSparseMat`. There is no mass matrix. Linear solves use
//! `FaerSparseLU`, which computes the symbolic factorisation once and reuses it.
//!
//! Two things of diffsol's API shape this adapter:
//! * diffsol calls the equations through `&self` and a solver borrows its problem, while
//!   [`Integrator`](crate::Integrator) hands the system over as `&mut dyn OdeSystem` per call.
//!   The system pointer is therefore parked in [`Shared`] for the duration of each call (see
//!   [`SysBinding`]), and the driver owns its problem behind a raw pointer that outlives the
//!   solver borrowing it.
//! * `NonLinearOp::call_inplace` cannot fail. An error (or a non-finite value) of the system is
//!   stored and NaNs are returned instead, which makes diffsol's Newton iteration fail; diffsol
//!   then retries with a refreshed jacobian and smaller steps (so an error at a wild Newton
//!   iterate is survivable). A successful step clears the stored error; if the step finally
//!   fails, the stored error is returned — the original [`IntegratorError::System`] message.

use std::cell::{Cell, RefCell};
use std::ptr::NonNull;
use std::rc::Rc;

use diffsol::error::OdeSolverError;
use diffsol::ode_solver::state::StateCommon;
use diffsol::{
    ConstantOp, DiffsolError, FaerContext, FaerSparseLU, FaerSparseMat, FaerVec, Matrix,
    NonLinearOp, NonLinearOpJacobian, OdeBuilder, OdeEquations, OdeEquationsRef, OdeSolverMethod,
    OdeSolverProblem, OdeSolverState, Op, UnitCallable, Vector, VectorCommon,
};
use faer::sparse::SymbolicSparseColMat;

use crate::events::Events;
use crate::jacobian::{validate_sparsity, FdJacobian};
use crate::{Advance, Checkpoint, IntegratorError, OdeSystem, Settings, Stats};

pub(crate) type M = FaerSparseMat<f64>;
pub(crate) type V = FaerVec<f64>;
pub(crate) type LS = FaerSparseLU<f64>;
pub(crate) type Problem = OdeSolverProblem<DsEqn>;

/// State shared between the diffsol operators and the driver.
pub(crate) struct Shared {
    n: usize,
    /// the system, valid only while a [`SysBinding`] lives
    sys: Cell<Option<NonNull<dyn OdeSystem>>>,
    in_use: Cell<bool>,
    /// first error since the last accepted step
    error: RefCell<Option<IntegratorError>>,
    /// rhs and jacobian evaluations (only these two fields are used)
    counts: RefCell<Stats>,
    fd: RefCell<FdJacobian>,
    f0: RefCell<Vec<f64>>,
    jv: RefCell<(Vec<f64>, Vec<f64>)>,
    pattern: SymbolicSparseColMat<usize>,
    y0: RefCell<Vec<f64>>,
}

/// Keeps the system reachable from diffsol's callbacks for one call of the driver.
pub(crate) struct SysBinding<'a>(&'a Shared);

impl Drop for SysBinding<'_> {
    fn drop(&mut self) {
        self.0.sys.set(None);
    }
}

impl Shared {
    /// Make `sys` reachable until the binding drops. Until then `sys` must be reached only
    /// through [`Shared::with_sys`] (the binding borrows it for its whole life).
    pub(crate) fn bind<'a>(&'a self, sys: &'a mut dyn OdeSystem) -> SysBinding<'a> {
        let ptr: NonNull<dyn OdeSystem + 'a> = NonNull::from(sys);
        // SAFETY: only the lifetime is erased; the pointer is cleared when the binding drops,
        // before `'a` ends, and `with_sys` refuses to run without it.
        let ptr: NonNull<dyn OdeSystem> = unsafe { std::mem::transmute(ptr) };
        self.sys.set(Some(ptr));
        SysBinding(self)
    }

    pub(crate) fn with_sys<R>(&self, f: impl FnOnce(&mut dyn OdeSystem) -> R) -> R {
        let ptr = self
            .sys
            .get()
            .expect("diffsol called the equations outside an integrator call");
        assert!(!self.in_use.replace(true), "re-entrant use of the system");
        // SAFETY: the binding guarantees the pointee is alive and otherwise unused, and
        // `in_use` rules out a second live `&mut`.
        let r = f(unsafe { &mut *ptr.as_ptr() });
        self.in_use.set(false);
        r
    }

    fn record(&self, e: IntegratorError) {
        let mut slot = self.error.borrow_mut();
        if slot.is_none() {
            *slot = Some(e);
        }
    }

    pub(crate) fn take_error(&self) -> Option<IntegratorError> {
        self.error.borrow_mut().take()
    }

    pub(crate) fn clear_error(&self) {
        *self.error.borrow_mut() = None;
    }

    pub(crate) fn counts(&self) -> Stats {
        self.counts.borrow().clone()
    }

    /// `f = f(t, x)`; failures are recorded and turn `f` into NaN
    fn rhs(&self, t: f64, x: &[f64], f: &mut [f64]) {
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            self.record(IntegratorError::System(format!(
                "state component {i} became non-finite at t = {t} s"
            )));
            f.fill(f64::NAN);
            return;
        }
        self.counts.borrow_mut().rhs_evals += 1;
        match self.with_sys(|sys| sys.rhs(t, x, f)) {
            Ok(()) => {
                if let Some(i) = f.iter().position(|v| !v.is_finite()) {
                    self.record(IntegratorError::System(format!(
                        "right-hand side component {i} is non-finite at t = {t} s"
                    )));
                }
            }
            Err(e) => {
                self.record(e);
                f.fill(f64::NAN);
            }
        }
    }

    /// jacobian values in CSC order of the pattern at `(t, x)`
    fn jacobian(&self, t: f64, x: &[f64], values: &mut [f64]) {
        let result = self.with_sys(|sys| -> Result<(), IntegratorError> {
            if sys.jacobian(t, x, values)? {
                self.counts.borrow_mut().jacobian_evals += 1;
                return Ok(());
            }
            let mut f0 = self.f0.borrow_mut();
            let mut counts = self.counts.borrow_mut();
            counts.rhs_evals += 1;
            sys.rhs(t, x, &mut f0)?;
            self.fd
                .borrow_mut()
                .compute(sys, t, x, &f0, values, &mut counts)
        });
        if let Err(e) = result {
            self.record(e);
            // a finite matrix keeps the factorisation sane; the failed Newton solve that
            // follows (the rhs fails there too) triggers diffsol's retry logic
            values.fill(0.0);
        } else if values.iter().any(|v| !v.is_finite()) {
            self.record(IntegratorError::System(format!(
                "jacobian is non-finite at t = {t} s"
            )));
            values
                .iter_mut()
                .filter(|v| !v.is_finite())
                .for_each(|v| *v = 0.0);
        }
    }
}

fn slice(v: &V) -> &[f64] {
    v.inner().col_as_slice(0)
}

fn slice_mut(v: &mut V) -> &mut [f64] {
    v.inner_mut().col_as_slice_mut(0)
}

/// the right-hand side as a diffsol operator
pub(crate) struct RhsOp {
    shared: Rc<Shared>,
    ctx: FaerContext,
}

impl Op for RhsOp {
    type T = f64;
    type V = V;
    type M = M;
    type C = FaerContext;
    fn context(&self) -> &FaerContext {
        &self.ctx
    }
    fn nstates(&self) -> usize {
        self.shared.n
    }
    fn nout(&self) -> usize {
        self.shared.n
    }
    fn nparams(&self) -> usize {
        0
    }
}

impl NonLinearOp for RhsOp {
    fn call_inplace(&self, x: &V, t: f64, y: &mut V) {
        self.shared.rhs(t, slice(x), slice_mut(y));
    }
}

impl NonLinearOpJacobian for RhsOp {
    /// directional forward difference (diffsol's BDF/SDIRK do not use it: they take the matrix)
    fn jac_mul_inplace(&self, x: &V, t: f64, v: &V, y: &mut V) {
        let (x, v) = (slice(x), slice(v));
        let norm_v = v.iter().map(|a| a * a).sum::<f64>().sqrt();
        let y = slice_mut(y);
        if norm_v == 0.0 {
            y.fill(0.0);
            return;
        }
        let norm_x = x.iter().map(|a| a * a).sum::<f64>().sqrt();
        let eps = f64::EPSILON.sqrt() * (1.0 + norm_x) / norm_v;
        let mut bufs = self.shared.jv.borrow_mut();
        let (xp, f0) = &mut *bufs;
        for i in 0..x.len() {
            xp[i] = x[i] + eps * v[i];
        }
        self.shared.rhs(t, x, f0);
        self.shared.rhs(t, xp, y);
        for i in 0..y.len() {
            y[i] = (y[i] - f0[i]) / eps;
        }
    }

    fn jacobian_inplace(&self, x: &V, t: f64, y: &mut M) {
        let values = y.inner_mut()[0].val_mut();
        self.shared.jacobian(t, slice(x), values);
    }

    fn jacobian_sparsity(&self) -> Option<SymbolicSparseColMat<usize>> {
        Some(self.shared.pattern.clone())
    }
}

/// initial condition operator (diffsol asks for one; the driver builds its states itself)
pub(crate) struct InitOp {
    shared: Rc<Shared>,
    ctx: FaerContext,
}

impl Op for InitOp {
    type T = f64;
    type V = V;
    type M = M;
    type C = FaerContext;
    fn context(&self) -> &FaerContext {
        &self.ctx
    }
    fn nstates(&self) -> usize {
        self.shared.n
    }
    fn nout(&self) -> usize {
        self.shared.n
    }
    fn nparams(&self) -> usize {
        0
    }
}

impl ConstantOp for InitOp {
    fn call_inplace(&self, _t: f64, y: &mut V) {
        slice_mut(y).copy_from_slice(&self.shared.y0.borrow());
    }
}

/// the equations `y' = f(t, y)` (identity mass, no roots: events are located by the driver)
pub(crate) struct DsEqn {
    rhs: RhsOp,
    init: InitOp,
    ctx: FaerContext,
}

impl Op for DsEqn {
    type T = f64;
    type V = V;
    type M = M;
    type C = FaerContext;
    fn context(&self) -> &FaerContext {
        &self.ctx
    }
    fn nstates(&self) -> usize {
        self.rhs.nstates()
    }
    fn nout(&self) -> usize {
        self.rhs.nout()
    }
    fn nparams(&self) -> usize {
        0
    }
}

impl<'a> OdeEquationsRef<'a> for DsEqn {
    type Mass = UnitCallable<M>;
    type Rhs = &'a RhsOp;
    type Root = UnitCallable<M>;
    type Init = &'a InitOp;
    type Out = UnitCallable<M>;
    type Reset = UnitCallable<M>;
}

impl OdeEquations for DsEqn {
    fn rhs(&self) -> &RhsOp {
        &self.rhs
    }
    fn mass(&self) -> Option<UnitCallable<M>> {
        None
    }
    fn init(&self) -> &InitOp {
        &self.init
    }
    fn set_params(&mut self, _p: &V) {}
    fn get_params(&self, _p: &mut V) {}
}

/// What distinguishes BDF from SDIRK for the driver.
pub(crate) trait Method: 'static {
    type Solver: OdeSolverMethod<'static, DsEqn>;
    const NAME: &'static str;
    /// order used by diffsol's starting-step heuristic
    const ORDER: usize;
    fn new_solver(
        problem: &'static Problem,
        state: <Self::Solver as OdeSolverMethod<'static, DsEqn>>::State,
    ) -> Result<Self::Solver, DiffsolError>;
}

/// A diffsol solver with its problem, events and statistics.
pub(crate) struct Driver<K: Method> {
    // field order matters: the solver borrows *problem and must be dropped first (see Drop)
    solver: Option<K::Solver>,
    problem: Option<NonNull<Problem>>,
    shared: Option<Rc<Shared>>,
    settings: Settings,
    n: usize,
    /// start of the last step (the dense output covers [t_prev, t])
    t_prev: f64,
    events: Events,
    vbuf: Option<V>,
    ybuf: Vec<f64>,
    /// statistics of earlier solvers (before the last init/restore)
    base: Stats,
    stats: Stats,
}

// SAFETY: every `Rc<Shared>` clone lives inside this driver (in the problem's equations and
// in `shared`), the solver borrows only the problem the driver owns, and the system pointer is
// set only during a call: moving the whole driver to another thread moves all of it together.
unsafe impl<K: Method> Send for Driver<K> {}

impl<K: Method> Drop for Driver<K> {
    fn drop(&mut self) {
        self.release();
    }
}

fn to_err(e: DiffsolError, t: f64, h: f64) -> IntegratorError {
    match &e {
        DiffsolError::OdeSolverError(OdeSolverError::StepSizeTooSmall { time }) => {
            IntegratorError::StepTooSmall { t: *time, h }
        }
        DiffsolError::OdeSolverError(
            OdeSolverError::TooManyNonlinearSolverFailures { time, .. }
            | OdeSolverError::TooManyErrorTestFailures { time, .. },
        ) => IntegratorError::NoConvergence {
            t: *time,
            why: e.to_string(),
        },
        DiffsolError::LaError(_) => IntegratorError::LinearSolver {
            t,
            why: e.to_string(),
        },
        _ => IntegratorError::NoConvergence {
            t,
            why: e.to_string(),
        },
    }
}

impl<K: Method> Driver<K> {
    pub(crate) fn new(settings: Settings) -> Self {
        Driver {
            solver: None,
            problem: None,
            shared: None,
            settings,
            n: 0,
            t_prev: 0.0,
            events: Events::default(),
            vbuf: None,
            ybuf: Vec::new(),
            base: Stats::default(),
            stats: Stats::default(),
        }
    }

    /// drop the solver, then the problem it borrows
    fn release(&mut self) {
        self.solver = None;
        if let Some(p) = self.problem.take() {
            // SAFETY: created by Box::into_raw in `setup`; no solver borrows it any more
            drop(unsafe { Box::from_raw(p.as_ptr()) });
        }
    }

    /// build the problem for `sys` (pattern, tolerances, options)
    fn setup(&mut self, sys: &mut dyn OdeSystem) -> Result<(), IntegratorError> {
        self.settings.check()?;
        self.release();
        let n = sys.dim();
        let pattern = sys.jacobian_sparsity();
        validate_sparsity(&pattern, n)?;
        let symbolic = SymbolicSparseColMat::new_checked(
            n,
            n,
            pattern.col_ptr.clone(),
            None,
            pattern.row_idx.clone(),
        );
        let ctx = FaerContext::default();
        let shared = Rc::new(Shared {
            n,
            sys: Cell::new(None),
            in_use: Cell::new(false),
            error: RefCell::new(None),
            counts: RefCell::new(Stats::default()),
            fd: RefCell::new(FdJacobian::new(pattern, self.settings.fd_typical)),
            f0: RefCell::new(vec![0.0; n]),
            jv: RefCell::new((vec![0.0; n], vec![0.0; n])),
            pattern: symbolic,
            y0: RefCell::new(vec![0.0; n]),
        });
        let eqn = DsEqn {
            rhs: RhsOp {
                shared: shared.clone(),
                ctx,
            },
            init: InitOp {
                shared: shared.clone(),
                ctx,
            },
            ctx,
        };
        let mut problem = OdeBuilder::<M>::new()
            .rtol(self.settings.rtol)
            .atol([self.settings.atol])
            .build_from_eqn(eqn)
            .map_err(|e| IntegratorError::Settings(format!("diffsol problem: {e}")))?;
        // the driver decides when to stop; steps are bounded by h_min only
        problem.ode_options.max_number_timesteps = usize::MAX;
        problem.ode_options.min_timestep = self.settings.h_min.max(f64::EPSILON);
        self.problem = Some(NonNull::from(Box::leak(Box::new(problem))));
        self.shared = Some(shared);
        self.n = n;
        self.vbuf = Some(V::zeros(n, ctx));
        self.ybuf = vec![0.0; n];
        self.events = Events::new(sys.n_roots(), n);
        Ok(())
    }

    fn problem(&self) -> &'static Problem {
        // SAFETY: the problem lives until `release`, which drops every solver first; the
        // 'static lifetime never escapes this driver
        unsafe { &*self.problem.expect("problem set up").as_ptr() }
    }

    /// start a solver at `(t, y)` with step `h` (0 = diffsol's starting-step heuristic)
    fn start(&mut self, t: f64, y: &[f64], h: f64) -> Result<(), IntegratorError> {
        let shared = self.shared.clone().expect("set up");
        let problem = self.problem();
        let ctx = FaerContext::default();
        shared.y0.borrow_mut().copy_from_slice(y);
        let yv = V::from_slice(y, ctx);
        let mut dy = V::zeros(self.n, ctx);
        shared.rhs(t, y, slice_mut(&mut dy));
        if let Some(e) = shared.take_error() {
            return Err(e);
        }
        let empty = V::zeros(0, ctx);
        let common = StateCommon {
            y: yv,
            dy,
            g: empty.clone(),
            dg: empty.clone(),
            s: empty.clone(),
            ds: empty.clone(),
            sg: empty.clone(),
            dsg: empty,
            t,
            h: if h > 0.0 { h } else { 1.0 },
        };
        let mut state =
            <K::Solver as OdeSolverMethod<'static, DsEqn>>::State::new_from_common(common);
        if h <= 0.0 {
            state.set_step_size(1.0, &problem.atol, problem.rtol, &problem.eqn, K::ORDER);
        }
        if self.settings.h_max > 0.0 && state.as_ref().h > self.settings.h_max {
            *state.as_mut().h = self.settings.h_max;
        }
        let solver = K::new_solver(problem, state);
        let solver = solver.map_err(|e| shared.take_error().unwrap_or_else(|| to_err(e, t, h)))?;
        if let Some(e) = shared.take_error() {
            return Err(e);
        }
        self.solver = Some(solver);
        self.t_prev = t;
        let ybuf = &mut self.ybuf;
        ybuf.copy_from_slice(y);
        self.events.reset(t, ybuf, &mut |t, y, g| {
            shared.with_sys(|s| s.roots(t, y, g))
        });
        self.refresh_stats();
        Ok(())
    }

    fn refresh_stats(&mut self) {
        let (Some(solver), Some(shared)) = (&self.solver, &self.shared) else {
            return;
        };
        let st = solver.get_statistics();
        let c = shared.counts();
        let b = &self.base;
        self.stats = Stats {
            steps: b.steps + st.number_of_steps as u64,
            rejected: b.rejected
                + (st.number_of_error_test_failures + st.number_of_nonlinear_solver_fails) as u64,
            rhs_evals: b.rhs_evals + c.rhs_evals,
            jacobian_evals: b.jacobian_evals + c.jacobian_evals,
            factorizations: b.factorizations + st.number_of_linear_solver_setups as u64,
            newton_iters: b.newton_iters + st.number_of_nonlinear_solver_iterations as u64,
            substeps: 0,
        };
    }

    pub(crate) fn init(
        &mut self,
        sys: &mut dyn OdeSystem,
        t0: f64,
        y0: &[f64],
    ) -> Result<(), IntegratorError> {
        if y0.len() != sys.dim() {
            return Err(IntegratorError::Settings(format!(
                "y0 has {} entries, system dimension {}",
                y0.len(),
                sys.dim()
            )));
        }
        self.setup(sys)?;
        self.base = Stats::default();
        let shared = self.shared.clone().expect("set up");
        let _bound = shared.bind(sys);
        let h0 = self.settings.h0;
        self.start(t0, y0, h0)
    }

    /// state at `t` in the last step, into `out`
    fn state_at(&mut self, t: f64, out: &mut [f64]) -> Result<(), IntegratorError> {
        let solver = self.solver.as_ref().expect("started");
        if t == solver.state().t {
            out.copy_from_slice(slice(solver.state().y));
            return Ok(());
        }
        let v = self.vbuf.as_mut().expect("set up");
        solver
            .interpolate_inplace(t, v)
            .map_err(|e| to_err(e, t, 0.0))?;
        out.copy_from_slice(slice(v));
        Ok(())
    }

    pub(crate) fn advance_to(
        &mut self,
        sys: &mut dyn OdeSystem,
        t_out: f64,
        y_out: &mut [f64],
    ) -> Result<Advance, IntegratorError> {
        if self.solver.is_none() {
            return Err(IntegratorError::Settings("advance_to before init".into()));
        }
        if y_out.len() != self.n {
            return Err(IntegratorError::Settings(format!(
                "y_out has {} entries, expected {}",
                y_out.len(),
                self.n
            )));
        }
        if t_out.is_nan() || t_out < self.events.t_lo {
            return Err(IntegratorError::Settings(format!(
                "t_out = {t_out} s lies before the last output time {} s",
                self.events.t_lo
            )));
        }
        let shared = self.shared.clone().expect("set up");
        let _bound = shared.bind(sys);
        loop {
            let (t_cur, h_cur) = {
                let s = self.solver.as_ref().expect("started").state();
                (s.t, s.h)
            };
            let t_hi = t_cur.min(t_out);
            if t_hi > self.events.t_lo {
                let mut y_hi = std::mem::take(&mut self.ybuf);
                let found = self.state_at(t_hi, &mut y_hi).and_then(|()| {
                    let (solver, vbuf, events) = (&self.solver, &mut self.vbuf, &mut self.events);
                    let solver = solver.as_ref().expect("started");
                    let vbuf = vbuf.as_mut().expect("set up");
                    let mut interp = |t: f64, out: &mut [f64]| {
                        solver
                            .interpolate_inplace(t, vbuf)
                            .map_err(|e| to_err(e, t, 0.0))?;
                        out.copy_from_slice(slice(vbuf));
                        Ok(())
                    };
                    events.locate(
                        t_hi,
                        &y_hi,
                        t_cur - self.t_prev,
                        &mut interp,
                        &mut |t, y, g| shared.with_sys(|s| s.roots(t, y, g)),
                    )
                });
                self.ybuf = y_hi;
                if let Some((t_root, index)) = found? {
                    self.state_at(t_root, y_out)?;
                    return Ok(Advance::Root { t: t_root, index });
                }
            }
            if t_cur >= t_out {
                self.state_at(t_out, y_out)?;
                self.events.t_lo = t_out;
                return Ok(Advance::Reached);
            }
            let result = self.solver.as_mut().expect("started").step();
            self.refresh_stats();
            match result {
                Ok(_) => {
                    shared.clear_error();
                    self.t_prev = t_cur;
                }
                Err(e) => {
                    return Err(shared
                        .take_error()
                        .unwrap_or_else(|| to_err(e, t_cur, h_cur)))
                }
            }
        }
    }

    pub(crate) fn t(&self) -> f64 {
        self.solver.as_ref().map_or(0.0, |s| s.state().t)
    }

    pub(crate) fn y(&self) -> &[f64] {
        self.solver.as_ref().map_or(&[], |s| slice(s.state().y))
    }

    pub(crate) fn stats(&self) -> &Stats {
        &self.stats
    }

    /// `t`, `y` of the last output and the current step size; no history (see the methods' docs)
    pub(crate) fn checkpoint(&self) -> Checkpoint {
        let mut y = vec![0.0; self.n];
        let mut h = 0.0;
        if let Some(solver) = &self.solver {
            h = solver.state().h;
            let t = self.events.t_lo;
            if t == solver.state().t {
                y.copy_from_slice(slice(solver.state().y));
            } else {
                let mut v = V::zeros(self.n, FaerContext::default());
                if solver.interpolate_inplace(t, &mut v).is_ok() {
                    y.copy_from_slice(slice(&v));
                }
            }
        }
        Checkpoint {
            method: K::NAME.into(),
            t: self.events.t_lo,
            y,
            h,
            history: Vec::new(),
            stats: self.stats.clone(),
        }
    }

    pub(crate) fn restore(
        &mut self,
        sys: &mut dyn OdeSystem,
        cp: &Checkpoint,
    ) -> Result<(), IntegratorError> {
        if cp.method != K::NAME {
            return Err(IntegratorError::Checkpoint(format!(
                "checkpoint of `{}`, not {}",
                cp.method,
                K::NAME
            )));
        }
        if cp.y.len() != sys.dim() {
            return Err(IntegratorError::Checkpoint(format!(
                "checkpoint has {} states, system dimension {}",
                cp.y.len(),
                sys.dim()
            )));
        }
        self.setup(sys)?;
        self.base = cp.stats.clone();
        let shared = self.shared.clone().expect("set up");
        let _bound = shared.bind(sys);
        self.start(cp.t, &cp.y, cp.h)
    }

    pub(crate) fn fd_colours(&self) -> usize {
        self.shared
            .as_ref()
            .map_or(0, |s| s.fd.borrow().colouring().n_colours)
    }
}
