//! Harmonic oscillator x'' = −ω² x, x(0) = 1, v(0) = 0: exact solution x = cos ωt.
mod common;

use common::{run, settings, Oscillator};
use embers_integrators::{by_name, GeneralizedAlpha, Integrator, Settings};

const OMEGA: f64 = 2.0;

fn max_error(name: &str, s: Settings, t_end: f64) -> (f64, u64) {
    let mut sys = Oscillator { omega: OMEGA };
    let mut integ = by_name(name, s).unwrap();
    integ.init(&mut sys, 0.0, &[1.0, 0.0]).unwrap();
    let times: Vec<f64> = (1..=100).map(|k| t_end * k as f64 / 100.0).collect();
    let ys = run(integ.as_mut(), &mut sys, &times);
    let err = times
        .iter()
        .zip(&ys)
        .map(|(&t, y)| {
            (y[0] - (OMEGA * t).cos())
                .abs()
                .max((y[1] + OMEGA * (OMEGA * t).sin()).abs() / OMEGA)
        })
        .fold(0.0, f64::max);
    (err, integ.stats().rhs_evals)
}

/// Dormand & Prince (1980) 5(4) at rtol = 1e-10 over 3 periods: HNW I §II.4 shows global errors
/// of DOPRI5 near the requested tolerance for this kind of smooth problem; dense output (order 4)
/// is included through the 100 output points.
#[test]
fn dopri5_oscillator() {
    let (err, evals) = max_error("dopri5", settings(1e-10, 1e-12), 3.0 * std::f64::consts::PI);
    println!("dopri5 rtol 1e-10: max error {err:.3e}, {evals} rhs evals");
    assert!(err < 1e-8, "dopri5 error {err:e}");
}

/// BDF (Shampine & Reichelt 1997) and TR-BDF2 (Hosea & Shampine 1996) control the local error
/// per step. The oscillator's flow is a rotation in the norm max(|x|, |v|/ω) (no error
/// amplification), so the global error is at most the sum of the local errors (HNW I, §II.3,
/// "Lady Windermere's fan"): ≤ steps × (rtol·|y| + atol). The phase error is systematic, so the
/// error does approach this sum; tightening rtol 100× must shrink it at least 10× (for order p
/// the global error scales like tol^{p/(p+1)}, i.e. ≥ 100^{2/3} ≈ 21 for p ≥ 2).
#[test]
fn implicit_methods_oscillator() {
    for name in ["bdf", "esdirk"] {
        let mut errs = Vec::new();
        for rtol in [1e-6, 1e-8] {
            let atol = rtol * 1e-2;
            let mut sys = Oscillator { omega: OMEGA };
            let mut integ = by_name(name, settings(rtol, atol)).unwrap();
            integ.init(&mut sys, 0.0, &[1.0, 0.0]).unwrap();
            let t_end = 3.0 * std::f64::consts::PI;
            let times: Vec<f64> = (1..=100).map(|k| t_end * k as f64 / 100.0).collect();
            let ys = run(integ.as_mut(), &mut sys, &times);
            let err = times
                .iter()
                .zip(&ys)
                .map(|(&t, y)| {
                    (y[0] - (OMEGA * t).cos())
                        .abs()
                        .max((y[1] + OMEGA * (OMEGA * t).sin()).abs() / OMEGA)
                })
                .fold(0.0, f64::max);
            let st = integ.stats();
            println!(
                "{name} rtol {rtol:e}: max error {err:.3e}, {} steps, {} rhs evals",
                st.steps, st.rhs_evals
            );
            assert!(
                err < st.steps as f64 * (rtol + atol),
                "{name} error {err:e}"
            );
            errs.push(err);
        }
        assert!(
            errs[1] < errs[0] / 10.0,
            "{name}: no tolerance proportionality {errs:?}"
        );
    }
}

fn galpha_run(rho_inf: f64, h: f64, t_end: f64) -> (f64, Vec<f64>) {
    let mut sys = Oscillator { omega: OMEGA };
    let s = Settings {
        h_fixed: h,
        rho_inf,
        rtol: 1e-10,
        atol: 1e-12,
        ..Settings::default()
    };
    let mut integ = GeneralizedAlpha::new(s);
    integ.init(&mut sys, 0.0, &[1.0, 0.0]).unwrap();
    let ys = run(&mut integ, &mut sys, &[t_end]);
    let y = ys[0].clone();
    let err = (y[0] - (OMEGA * t_end).cos()).abs();
    (err, y)
}

/// Chung & Hulbert (1993) §3: generalized-α is second-order accurate for γ = 1/2 − αm + αf,
/// so halving h divides the global error by ≈ 4 (asymptotically exactly 4).
#[test]
fn generalized_alpha_second_order() {
    for rho in [1.0, 0.8, 0.5, 0.0] {
        let t_end = 5.0;
        let (e1, _) = galpha_run(rho, 0.01, t_end);
        let (e2, _) = galpha_run(rho, 0.005, t_end);
        let (e3, _) = galpha_run(rho, 0.0025, t_end);
        println!(
            "gα ρ∞={rho}: errors {e1:.3e} {e2:.3e} {e3:.3e}, ratios {:.3} {:.3}",
            e1 / e2,
            e2 / e3
        );
        for r in [e1 / e2, e2 / e3] {
            assert!((3.7..4.3).contains(&r), "ρ∞ = {rho}: error ratio {r}");
        }
    }
}

/// For ρ∞ = 1 (αm = αf = 1/2, γ = 1/2, β = 1/4) the scheme is the trapezoidal rule, which
/// conserves the energy of a linear undamped oscillator exactly (Chung & Hulbert 1993, spectral
/// radius 1 for all h); ρ∞ < 1 dissipates the high frequencies (here ωh = 0.2 loses energy).
/// What remains is the Newton tolerance (κ·rtol = 1e-12 per step, random in sign) and round-off:
/// √2000 · 1e-12 ≈ 5e-11, so we require a drift below 1e-10.
#[test]
fn generalized_alpha_dissipation() {
    let energy = |y: &[f64]| 0.5 * (y[1] * y[1] + OMEGA * OMEGA * y[0] * y[0]);
    let e0 = energy(&[1.0, 0.0]);
    let (_, y) = galpha_run(1.0, 0.1, 200.0);
    let drift = (energy(&y) - e0).abs() / e0;
    println!("gα ρ∞=1, 2000 steps: relative energy drift {drift:.3e}");
    assert!(drift < 1e-10, "ρ∞ = 1 drift {drift:e}");
    let (_, y) = galpha_run(0.5, 0.1, 200.0);
    let loss = (e0 - energy(&y)) / e0;
    println!("gα ρ∞=0.5, 2000 steps: relative energy loss {loss:.3e}");
    assert!(loss > 1e-3, "ρ∞ = 0.5 should dissipate, loss {loss:e}");
}

/// Free motion into a region where a constant force acts, q'' = F·H(q) (H the unit step; a
/// force that switches with position, as a wheel–rail contact point jumping across the
/// profile). The start is placed so that the first 1 ms step lands just past q = 0 (by less
/// than h²β'|F|): its Newton iteration flips between "no force" and "force" for ever, even with
/// a fresh matrix (the jacobian is zero on both sides). Crossed in sub-steps, the run goes on at
/// h, and the closed form q = v0 (t − t_s) + F (t − t_s)²/2 after t_s = −q0/v0 holds up to the
/// crossing sub-step's error: the force acts over part of one sub-step, so the velocity is off
/// by at most |F| h_sub ≤ |F| h/2 and the position at time T by at most |F| (h/2) T.
struct ForceStep {
    force: f64,
    /// the right-hand side refuses a state beyond this q (m)
    refuse_beyond: f64,
}

impl embers_integrators::OdeSystem for ForceStep {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(
        &mut self,
        _t: f64,
        y: &[f64],
        f: &mut [f64],
    ) -> Result<(), embers_integrators::IntegratorError> {
        if y[0] > self.refuse_beyond {
            return Err(embers_integrators::IntegratorError::System(format!(
                "{:.3} mm inside the layer",
                y[0] * 1e3
            )));
        }
        f[0] = y[1];
        f[1] = if y[0] > 0.0 { self.force } else { 0.0 };
        Ok(())
    }
    fn jacobian_sparsity(&self) -> embers_integrators::Sparsity {
        embers_integrators::Sparsity::from_entries(2, [(0, 1), (1, 0)])
    }
    fn second_order(&self) -> Option<embers_integrators::SecondOrderLayout> {
        Some(embers_integrators::SecondOrderLayout {
            n_q: 1,
            n_v: 1,
            n_z: 0,
        })
    }
}

#[test]
fn generalized_alpha_crosses_a_force_step_in_sub_steps() {
    // ρ∞ = 1: β' = β = 1/4; the landing point ε past the step lies inside the flip window
    let (h, v0, force): (f64, f64, f64) = (1e-3, 1.0, -10.0); // s, m/s, m/s²
    let window = h * h * 0.25 * force.abs(); // m
    let q0 = -h * v0 + 0.4 * window; // m
    let s = Settings {
        h_fixed: h,
        rho_inf: 1.0,
        rtol: 1e-10,
        atol: 1e-12,
        ..Settings::default()
    };
    // without sub-steps this start cannot be crossed: Newton flips between the two sides
    let mut sys = ForceStep {
        force,
        refuse_beyond: f64::INFINITY,
    };
    let mut integ = GeneralizedAlpha::new(s);
    integ.init(&mut sys, 0.0, &[q0, v0]).unwrap();
    let t_end = 0.1; // s
    let ys = run(&mut integ, &mut sys, &[t_end]);
    let st = integ.stats().clone();
    let ts = -q0 / v0;
    let tau = t_end - ts;
    let exact = v0 * tau + 0.5 * force * tau * tau;
    let err = (ys[0][0] - exact).abs();
    let bound = force.abs() * 0.5 * h * t_end;
    println!(
        "force step: q({t_end}) = {:.6e} m, closed form {exact:.6e} m, error {err:.2e} m \
         (bound {bound:.1e}); {} steps, {} sub-steps, {} rejected",
        ys[0][0], st.steps, st.substeps, st.rejected
    );
    assert!(
        st.rejected >= 1 && st.substeps > 0,
        "the crossing should need sub-steps"
    );
    assert!(err < bound, "error {err:e} m above {bound:e} m");
}

/// A mass running into a thin repelling layer, q'' = −F for 0 < q < a (the ForceStep above as a
/// potential step), whose right-hand side refuses a state deeper than a (as the wheel–rail
/// contact refuses a wheel deep inside its rail). The true motion turns at the depth
/// v0²/(2F) < a and leaves at −v0 (the layer is conservative). The first 1 ms step's predictor
/// lands 0.8 mm deep and is refused; the step must be crossed in sub-steps instead of ending the
/// run with the refusal.
#[test]
fn generalized_alpha_crosses_a_refused_iterate_in_sub_steps() {
    let (force, v0, q0): (f64, f64, f64) = (2000.0, 1.0, -0.2e-3); // m/s², m/s, m
    let depth = v0 * v0 / (2.0 * force); // m, closed-form turning depth: 0.25 mm
    let mut sys = ForceStep {
        force: -force,
        refuse_beyond: 1.6 * depth,
    };
    let s = Settings {
        h_fixed: 1e-3,
        rho_inf: 1.0,
        rtol: 1e-10,
        atol: 1e-12,
        ..Settings::default()
    };
    let mut integ = GeneralizedAlpha::new(s);
    integ.init(&mut sys, 0.0, &[q0, v0]).unwrap();
    let t_end = 0.01; // s
    let times: Vec<f64> = (1..=10).map(|k| t_end * k as f64 / 10.0).collect();
    let ys = run(&mut integ, &mut sys, &times);
    let st = integ.stats().clone();
    let v_out = ys.last().unwrap()[1];
    println!(
        "refusing layer: rebound velocity {v_out:.5} m/s (closed form {:.1}); {} steps, {} \
         sub-steps, {} rejected",
        -v0, st.steps, st.substeps, st.rejected
    );
    assert!(
        st.rejected >= 1 && st.substeps > 0,
        "the entry should need sub-steps"
    );
    // the force acts over part of each of the two crossing (sub-)steps: the velocity is off by
    // at most F h_sub per crossing; the refusal makes the entry a sub-step (h_sub ≤ h/2), the
    // exit may be a grid step: bound F (h/2 + h)
    let bound = force * 1.5e-3;
    let err = (v_out + v0).abs();
    assert!(
        err < bound,
        "rebound velocity {v_out} m/s, {err:.3} m/s off -v0 (bound {bound})"
    );
    // it has left the layer the way it came and flies freely at the rebound velocity
    assert!(v_out < 0.0 && ys[9][0] < 0.0, "not reflected: {:?}", ys[9]);
    let dq = ys[9][0] - ys[8][0];
    assert!(
        (dq - v_out * 1e-3).abs() < 1e-9,
        "not in free flight: Δq {dq} m"
    );
}
