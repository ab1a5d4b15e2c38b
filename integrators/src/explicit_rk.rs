//! Dormand–Prince 5(4) with dense output of order 4.
//!
//! Dormand & Prince (1980), "A family of embedded Runge–Kutta formulae", J. Comput. Appl. Math.
//! 6, 19–26; step-size control, starting step and continuous extension as in Hairer, Nørsett &
//! Wanner, "Solving Ordinary Differential Equations I" (2nd ed., 1993), §II.4 (eqs. 4.11–4.13
//! and the starting-step algorithm), §II.5 (Table 5.2) and §II.6 (dense output), following their
//! code DOPRI5 (version of 2004): PI controller with β = 0.04, safety 0.9, step ratio in
//! [0.2, 10]. The method is FSAL: the last stage of an accepted step is the first of the next.
//!
//! An error of the right-hand side in a stage rejects the step (a grown step can put a stage far
//! from the solution, e.g. deep into a contact that refuses such states) and the step shrinks
//! by 4; it is reported when the step cannot shrink further. Non-finite values in the error
//! estimate are reported as [`IntegratorError::System`]. Stiffness detection is not implemented: use `bdf` or
//! `esdirk` for stiff systems.

use crate::events::Events;
use crate::{Advance, Checkpoint, Integrator, IntegratorError, OdeSystem, Settings, Stats};

// Butcher tableau (Hairer, Nørsett & Wanner, Table II.5.2)
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// difference of the 5th- and 4th-order weights (the error estimate)
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// dense output (Shampine's 4th-order continuous extension, as in DOPRI5)
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

// step-size controller of DOPRI5
const SAFE: f64 = 0.9;
const FAC_MIN: f64 = 0.2; // h_new / h ≥ 0.2
const FAC_MAX: f64 = 10.0; // h_new / h ≤ 10
const BETA: f64 = 0.04; // PI (Gustafsson) gain; 0 gives the classical controller
const EXPO1: f64 = 0.2 - BETA * 0.75;

const HISTORY_VERSION: f64 = 1.0;

/// Dormand–Prince 5(4), adaptive, with order-4 dense output and root location.
///
/// Checkpoints are exact: `Checkpoint::{t, y}` are the last output time and state, `history`
/// holds the internal step (its end state, FSAL derivative, dense-output coefficients and
/// controller memory), so a restored run continues bit-identically.
pub struct Dopri5 {
    settings: Settings,
    n: usize,
    initialised: bool,
    /// end of the last internal step
    t: f64,
    y: Vec<f64>,
    /// start and length of the last step (dense output interval)
    t_old: f64,
    h_last: f64,
    has_step: bool,
    /// proposed next step
    h: f64,
    facold: f64,
    reject: bool,
    /// k[0] = f(t, y) (FSAL), k[1..7] stages of the step in progress
    k: [Vec<f64>; 7],
    y_stage: Vec<f64>,
    y_new: Vec<f64>,
    /// dense-output coefficients of the last step, 5 blocks of n
    rcont: Vec<f64>,
    events: Events,
    stats: Stats,
}

impl Dopri5 {
    pub fn new(settings: Settings) -> Self {
        Dopri5 {
            settings,
            n: 0,
            initialised: false,
            t: 0.0,
            y: Vec::new(),
            t_old: 0.0,
            h_last: 0.0,
            has_step: false,
            h: 0.0,
            facold: 1e-4,
            reject: false,
            k: Default::default(),
            y_stage: Vec::new(),
            y_new: Vec::new(),
            rcont: Vec::new(),
            events: Events::default(),
            stats: Stats::default(),
        }
    }

    fn allocate(&mut self, n: usize, n_roots: usize) {
        self.n = n;
        self.y = vec![0.0; n];
        for k in &mut self.k {
            *k = vec![0.0; n];
        }
        self.y_stage = vec![0.0; n];
        self.y_new = vec![0.0; n];
        self.rcont = vec![0.0; 5 * n];
        self.events = Events::new(n_roots, n);
    }

    fn rhs(
        &mut self,
        sys: &mut dyn OdeSystem,
        t: f64,
        stage: usize,
    ) -> Result<(), IntegratorError> {
        self.stats.rhs_evals += 1;
        sys.rhs(t, &self.y_stage, &mut self.k[stage])
    }

    fn weight(&self, i: usize, y1: f64) -> f64 {
        self.settings.atol + self.settings.rtol * self.y[i].abs().max(y1.abs())
    }

    /// starting step, Hairer, Nørsett & Wanner §II.4 ("Starting step size"), order 5
    fn initial_step(&mut self, sys: &mut dyn OdeSystem) -> Result<f64, IntegratorError> {
        let n = self.n as f64;
        let (mut dnf, mut dny) = (0.0, 0.0);
        for i in 0..self.n {
            let sk = self.settings.atol + self.settings.rtol * self.y[i].abs();
            dnf += (self.k[0][i] / sk).powi(2);
            dny += (self.y[i] / sk).powi(2);
        }
        let (dnf, dny) = (dnf / n, dny / n);
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            0.01 * (dny / dnf).sqrt()
        };
        if self.settings.h_max > 0.0 {
            h = h.min(self.settings.h_max);
        }
        // explicit Euler step to estimate the second derivative; this trial can land far from
        // the solution (h from the ratio of norms alone), so a right-hand side that refuses the
        // state (e.g. a contact penetrated beyond its range) shrinks the trial instead
        let mut tries = 0;
        loop {
            for i in 0..self.n {
                self.y_stage[i] = self.y[i] + h * self.k[0][i];
            }
            match self.rhs(sys, self.t + h, 1) {
                Ok(()) => break,
                Err(e) if tries == 20 => return Err(e),
                Err(_) => {
                    h *= 0.1;
                    tries += 1;
                }
            }
        }
        let mut der2 = 0.0;
        for i in 0..self.n {
            let sk = self.settings.atol + self.settings.rtol * self.y[i].abs();
            der2 += ((self.k[1][i] - self.k[0][i]) / sk).powi(2);
        }
        let der2 = (der2 / n).sqrt() / h;
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(1.0 / 5.0)
        };
        let mut h = (100.0 * h).min(h1);
        if self.settings.h_max > 0.0 {
            h = h.min(self.settings.h_max);
        }
        if !h.is_finite() {
            return Err(IntegratorError::System(format!(
                "right-hand side returned non-finite values at t = {} s",
                self.t
            )));
        }
        Ok(h)
    }

    /// one accepted step (retrying rejected attempts)
    fn step(&mut self, sys: &mut dyn OdeSystem) -> Result<(), IntegratorError> {
        let n = self.n;
        let mut h = self.h;
        // a stage the right-hand side refuses (a contact penetrated beyond its range after the
        // step has grown) rejects the step like a too large error; the refusal comes back if
        // the step cannot shrink further
        let mut refused: Option<IntegratorError> = None;
        loop {
            if h < self.settings.h_min || 0.1 * h <= self.t.abs() * f64::EPSILON {
                return Err(refused.unwrap_or(IntegratorError::StepTooSmall { t: self.t, h }));
            }
            let t = self.t;
            // evaluate stage `s` at t + c h, or reject the step with the refusal kept
            macro_rules! eval {
                ($s:expr, $c:expr) => {
                    if let Err(e) = self.rhs(sys, t + $c * h, $s) {
                        refused = Some(e);
                        self.reject = true;
                        self.stats.rejected += 1;
                        h *= 0.25;
                        continue;
                    }
                };
            }
            macro_rules! stage {
                ($s:expr, $c:expr, $($a:expr => $j:expr),+) => {
                    for i in 0..n {
                        self.y_stage[i] = self.y[i] + h * (0.0 $(+ $a * self.k[$j][i])+);
                    }
                    eval!($s, $c);
                };
            }
            stage!(1, C2, A21 => 0);
            stage!(2, C3, A31 => 0, A32 => 1);
            stage!(3, C4, A41 => 0, A42 => 1, A43 => 2);
            stage!(4, C5, A51 => 0, A52 => 1, A53 => 2, A54 => 3);
            stage!(5, 1.0, A61 => 0, A62 => 1, A63 => 2, A64 => 3, A65 => 4);
            for i in 0..n {
                let k = &self.k;
                self.y_new[i] = self.y[i]
                    + h * (A71 * k[0][i]
                        + A73 * k[2][i]
                        + A74 * k[3][i]
                        + A75 * k[4][i]
                        + A76 * k[5][i]);
            }
            self.y_stage.copy_from_slice(&self.y_new);
            eval!(6, 1.0);
            let mut err = 0.0;
            for i in 0..n {
                let k = &self.k;
                let e = h
                    * (E1 * k[0][i]
                        + E3 * k[2][i]
                        + E4 * k[3][i]
                        + E5 * k[4][i]
                        + E6 * k[5][i]
                        + E7 * k[6][i]);
                err += (e / self.weight(i, self.y_new[i])).powi(2);
            }
            let err = (err / n as f64).sqrt();
            if !err.is_finite() {
                return Err(IntegratorError::System(format!(
                    "right-hand side returned non-finite values in the step from t = {t} s (h = {h:e} s)"
                )));
            }
            // PI controller (Hairer, Nørsett & Wanner eq. IV.2.43c as coded in DOPRI5)
            let fac11 = err.powf(EXPO1);
            let fac = (fac11 / self.facold.powf(BETA) / SAFE).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
            let mut h_new = h / fac;
            if err <= 1.0 {
                self.facold = err.max(1e-4);
                self.dense_coefficients(h);
                self.t_old = t;
                self.h_last = h;
                self.t = t + h;
                std::mem::swap(&mut self.y, &mut self.y_new);
                self.k.swap(0, 6);
                self.has_step = true;
                self.stats.steps += 1;
                if self.settings.h_max > 0.0 {
                    h_new = h_new.min(self.settings.h_max);
                }
                if self.reject {
                    // no growth right after a rejection
                    h_new = h_new.min(h);
                }
                self.reject = false;
                self.h = h_new;
                return Ok(());
            }
            self.reject = true;
            self.stats.rejected += 1;
            h /= (1.0 / FAC_MIN).min(fac11 / SAFE);
        }
    }

    /// continuous extension of the step just computed (y = start, y_new = end, k[6] = f(end))
    fn dense_coefficients(&mut self, h: f64) {
        let n = self.n;
        let (r, k) = (&mut self.rcont, &self.k);
        for i in 0..n {
            let ydiff = self.y_new[i] - self.y[i];
            let bspl = h * k[0][i] - ydiff;
            r[i] = self.y[i];
            r[n + i] = ydiff;
            r[2 * n + i] = bspl;
            r[3 * n + i] = ydiff - h * k[6][i] - bspl;
            r[4 * n + i] = h
                * (D1 * k[0][i]
                    + D3 * k[2][i]
                    + D4 * k[3][i]
                    + D5 * k[4][i]
                    + D6 * k[5][i]
                    + D7 * k[6][i]);
        }
    }

    /// dense output in the last step: `y(t_old + s h)`
    fn interpolate(rcont: &[f64], n: usize, t_old: f64, h: f64, t: f64, out: &mut [f64]) {
        let s = (t - t_old) / h;
        let s1 = 1.0 - s;
        for i in 0..n {
            out[i] = rcont[i]
                + s * (rcont[n + i]
                    + s1 * (rcont[2 * n + i] + s * (rcont[3 * n + i] + s1 * rcont[4 * n + i])));
        }
    }

    /// state at `t` within the last step (exact at its end)
    fn state_at(&self, t: f64, out: &mut [f64]) {
        if t == self.t || !self.has_step {
            out.copy_from_slice(&self.y);
        } else {
            Self::interpolate(&self.rcont, self.n, self.t_old, self.h_last, t, out);
        }
    }
}

impl Integrator for Dopri5 {
    fn name(&self) -> &'static str {
        "dopri5"
    }

    fn init(
        &mut self,
        sys: &mut dyn OdeSystem,
        t0: f64,
        y0: &[f64],
    ) -> Result<(), IntegratorError> {
        self.settings.check()?;
        let n = sys.dim();
        if y0.len() != n {
            return Err(IntegratorError::Settings(format!(
                "y0 has {} entries, system dimension {n}",
                y0.len()
            )));
        }
        self.allocate(n, sys.n_roots());
        self.t = t0;
        self.t_old = t0;
        self.h_last = 0.0;
        self.has_step = false;
        self.y.copy_from_slice(y0);
        self.facold = 1e-4;
        self.reject = false;
        self.stats = Stats::default();
        self.stats.rhs_evals += 1;
        sys.rhs(t0, y0, &mut self.k[0])?;
        if self.k[0].iter().any(|v| !v.is_finite()) {
            return Err(IntegratorError::System(format!(
                "right-hand side non-finite at t0 = {t0} s"
            )));
        }
        self.h = if self.settings.h0 > 0.0 {
            self.settings.h0
        } else {
            self.initial_step(sys)?
        };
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
            // events in the unchecked part of the last step, up to t_out
            let t_hi = self.t.min(t_out);
            if t_hi > self.events.t_lo {
                let (rcont, n, t_old, h_last) = (&self.rcont, self.n, self.t_old, self.h_last);
                let mut interp = |t: f64, out: &mut [f64]| {
                    Self::interpolate(rcont, n, t_old, h_last, t, out);
                    Ok(())
                };
                if t_hi == self.t {
                    y_out.copy_from_slice(&self.y);
                } else {
                    interp(t_hi, y_out)?;
                }
                let root =
                    self.events
                        .locate(t_hi, y_out, h_last, &mut interp, &mut |t, y, g| {
                            sys.roots(t, y, g)
                        })?;
                if let Some((t_root, index)) = root {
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
            self.t,
            self.t_old,
            self.h_last,
            self.has_step as u8 as f64,
            self.facold,
            self.reject as u8 as f64,
        ];
        history.extend_from_slice(&self.y);
        history.extend_from_slice(&self.k[0]);
        history.extend_from_slice(&self.rcont);
        history.extend_from_slice(&self.events.g_lo);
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
        self.settings.check()?;
        let (n, nr) = (sys.dim(), sys.n_roots());
        let h = &cp.history;
        if cp.method != self.name() {
            return Err(IntegratorError::Checkpoint(format!(
                "checkpoint of `{}`, not dopri5",
                cp.method
            )));
        }
        if h.len() != 9 + 7 * n + nr
            || h[0] != HISTORY_VERSION
            || h[1] != n as f64
            || h[2] != nr as f64
            || cp.y.len() != n
        {
            return Err(IntegratorError::Checkpoint(
                "dopri5 checkpoint does not fit this system".into(),
            ));
        }
        self.allocate(n, nr);
        self.t = h[3];
        self.t_old = h[4];
        self.h_last = h[5];
        self.has_step = h[6] != 0.0;
        self.facold = h[7];
        self.reject = h[8] != 0.0;
        let mut o = 9;
        self.y.copy_from_slice(&h[o..o + n]);
        o += n;
        self.k[0].copy_from_slice(&h[o..o + n]);
        o += n;
        self.rcont.copy_from_slice(&h[o..o + 5 * n]);
        o += 5 * n;
        self.events.g_lo.copy_from_slice(&h[o..o + nr]);
        self.events.t_lo = cp.t;
        self.h = cp.h;
        self.stats = cp.stats.clone();
        self.initialised = true;
        Ok(())
    }
}
