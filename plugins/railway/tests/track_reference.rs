//! Self-validation of the independent beam reference model (`track_support/beam_reference.rs`)
//! against closed forms. Every expected value is computed here from textbook formulas (sources
//! cited at each test), never taken from the model under test.

#[path = "track_support/beam_reference.rs"]
mod beam_reference;

use beam_reference::*;
use nalgebra::{Complex, DMatrix, Matrix2, Vector2};
use std::f64::consts::PI;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn crel(a: Complex<f64>, b: Complex<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

/// A 60E1 vertical track (data of the brief) with `bays` bays.
fn track_60e1(bays: usize) -> VerticalBeamTrack {
    VerticalBeamTrack {
        bays,
        ..VerticalBeamTrack::example_60e1()
    }
}

fn lateral_60e1(bays: usize) -> LateralBeamTrack {
    LateralBeamTrack {
        bays,
        ..LateralBeamTrack::example_60e1()
    }
}

/// 5-point Gauss–Legendre on [0, 1] (Abramowitz & Stegun 25.4.30), independent of the module.
fn gauss5() -> Vec<(f64, f64)> {
    let x = [
        0.0,
        -0.5384693101056831,
        0.5384693101056831,
        -0.9061798459386640,
        0.9061798459386640,
    ];
    let w = [
        0.5688888888888889,
        0.4786286704993665,
        0.4786286704993665,
        0.2369268850561891,
        0.2369268850561891,
    ];
    (0..5).map(|i| (0.5 * (x[i] + 1.0), 0.5 * w[i])).collect()
}

fn quad_form(m: &[[f64; 4]; 4], u: &[f64; 4]) -> f64 {
    let mut s = 0.0;
    for i in 0..4 {
        for j in 0..4 {
            s += u[i] * m[i][j] * u[j];
        }
    }
    s
}

/// Element matrices: (a) the Timoshenko stiffness inverts to the cantilever flexibility
/// `[[l³/3EI + l/kGA, l²/2EI], [l²/2EI, l/EI]]` (Timoshenko & Gere, *Mechanics of Materials*;
/// Przemieniecki 1968 §5.6 derives the element from exactly this); (b) rigid-body modes carry no
/// strain energy and the kinetic energies ρAl, ρAl³/12, ρIl; (c) the shape functions interpolate
/// the nodal values, have constant shear strain and satisfy EIψ'' + kGA(w' − ψ) = 0, and their
/// quadrature reproduces the closed-form K and M; (d) the torsion element has GJ·l for a uniform
/// twist rate.
#[test]
fn element_matrices_match_closed_forms() {
    let (ei, kga, l) = (210e9 * 3038.3e-8, 0.4 * 80.8e9 * 76.7e-4, 0.0375);
    let (rho_a, rho_i) = (7850.0 * 76.7e-4, 7850.0 * 3038.3e-8);
    let phi = 12.0 * ei / (kga * l * l);
    let k = timoshenko_stiffness(ei, kga, l);
    // (a) cantilever (node 1 clamped) flexibility.
    let k22 = Matrix2::new(k[2][2], k[2][3], k[3][2], k[3][3]);
    let f = k22.try_inverse().unwrap();
    let f_exact = Matrix2::new(
        l.powi(3) / (3.0 * ei) + l / kga,
        l * l / (2.0 * ei),
        l * l / (2.0 * ei),
        l / ei,
    );
    for i in 0..2 {
        for j in 0..2 {
            assert!(
                rel(f[(i, j)], f_exact[(i, j)]) < 1e-10,
                "flexibility ({i},{j})"
            );
        }
    }
    // (b) rigid modes.
    let trans = [1.0, 0.0, 1.0, 0.0];
    let rot = [-l / 2.0, 1.0, l / 2.0, 1.0];
    let kscale = ei / l.powi(3);
    assert!(quad_form(&k, &trans).abs() < 1e-12 * kscale);
    assert!(quad_form(&k, &rot).abs() < 1e-12 * kscale);
    let mt = timoshenko_mass_translational(rho_a, phi, l);
    let mr = timoshenko_mass_rotary(rho_i, phi, l);
    assert!(rel(quad_form(&mt, &trans), rho_a * l) < 1e-12);
    assert!(quad_form(&mr, &trans).abs() < 1e-12 * rho_i * l);
    assert!(rel(quad_form(&mt, &rot), rho_a * l.powi(3) / 12.0) < 1e-10);
    assert!(rel(quad_form(&mr, &rot), rho_i * l) < 1e-10);
    // (c) shape functions.
    let (n0, p0) = timoshenko_shape(0.0, l, phi);
    let (n1, p1) = timoshenko_shape(1.0, l, phi);
    let unit = |i: usize| -> [f64; 4] {
        let mut e = [0.0; 4];
        e[i] = 1.0;
        e
    };
    for d in 0..4 {
        let e = unit(d);
        assert!((n0[d] - e[0]).abs() < 1e-14 && (p0[d] - e[1]).abs() < 1e-14);
        assert!((n1[d] - e[2]).abs() < 1e-14 && (p1[d] - e[3]).abs() < 1e-14);
    }
    let dxi = 1e-3; // central differences: exact for the quadratic ψ, O(dxi²) for the cubic w
    let deriv = |xi: f64| {
        let (wa, pa) = timoshenko_shape(xi - dxi, l, phi);
        let (wb, pb) = timoshenko_shape(xi + dxi, l, phi);
        let (_, pc) = timoshenko_shape(xi, l, phi);
        let mut dw = [0.0; 4];
        let mut dp = [0.0; 4];
        let mut ddp = [0.0; 4];
        for d in 0..4 {
            dw[d] = (wb[d] - wa[d]) / (2.0 * dxi * l);
            dp[d] = (pb[d] - pa[d]) / (2.0 * dxi * l);
            ddp[d] = (pb[d] - 2.0 * pc[d] + pa[d]) / (dxi * l).powi(2);
        }
        (dw, dp, ddp)
    };
    let mut kq = [[0.0; 4]; 4];
    let mut mtq = [[0.0; 4]; 4];
    let mut mrq = [[0.0; 4]; 4];
    let (_, p_mid) = timoshenko_shape(0.5, l, phi);
    let (dw_mid, _, _) = deriv(0.5);
    for (xi, w) in gauss5() {
        let (nw, np) = timoshenko_shape(xi, l, phi);
        let (dw, dp, ddp) = deriv(xi);
        for a in 0..4 {
            let gamma = dw[a] - np[a];
            let gamma_mid = dw_mid[a] - p_mid[a];
            assert!(
                (gamma - gamma_mid).abs() < 1e-6 * (1.0 + gamma_mid.abs() * l),
                "γ const"
            );
            let resid = ei * ddp[a] + kga * gamma;
            assert!(
                resid.abs() < 1e-4 * kga * (1.0 + 1.0 / l),
                "equilibrium {resid}"
            );
            for b in 0..4 {
                let gb = dw[b] - np[b];
                kq[a][b] += (ei * dp[a] * dp[b] + kga * gamma * gb) * w * l;
                mtq[a][b] += rho_a * nw[a] * nw[b] * w * l;
                mrq[a][b] += rho_i * np[a] * np[b] * w * l;
            }
        }
    }
    for a in 0..4 {
        for b in 0..4 {
            let ks = (k[a][a] * k[b][b]).abs().sqrt();
            assert!(
                (kq[a][b] - k[a][b]).abs() < 1e-6 * ks,
                "K[{a}][{b}]: {} vs {}",
                kq[a][b],
                k[a][b]
            );
            let ms = (mt[a][a] * mt[b][b]).sqrt();
            assert!((mtq[a][b] - mt[a][b]).abs() < 1e-10 * ms, "Mt[{a}][{b}]");
            let rs = (mr[a][a] * mr[b][b]).sqrt();
            assert!((mrq[a][b] - mr[a][b]).abs() < 1e-10 * rs, "Mr[{a}][{b}]");
        }
    }
    // (d) torsion.
    let (gj, eiw) = (80.8e9 * 2.1e-6, 210e9 * 1.5e-8);
    let kt = torsion_stiffness(gj, eiw, l);
    assert!(quad_form(&kt, &[1.0, 0.0, 1.0, 0.0]).abs() < 1e-12 * gj / l);
    assert!(rel(quad_form(&kt, &[0.0, 1.0, l, 1.0]), gj * l) < 1e-12);
    // θ = x²: θ'' = 2 → E I_w ∫4 = 4 E I_w l; GJ ∫(2x)² = 4 GJ l³/3.
    let q = [0.0, 0.0, l * l, 2.0 * l];
    assert!(
        rel(
            quad_form(&kt, &q),
            4.0 * eiw * l + 4.0 * gj * l.powi(3) / 3.0
        ) < 1e-10
    );
    let mtor = torsion_mass(2.0, 0.0, l);
    assert!(rel(quad_form(&mtor, &[1.0, 0.0, 1.0, 0.0]), 2.0 * l) < 1e-12);
}

/// The banded (folded-ring) solver reproduces a dense nalgebra LU of the same system.
#[test]
fn banded_solver_matches_dense_lu() {
    let t = track_60e1(4);
    let freqs = [0.0, 10.0, 120.0, 480.0, 1050.0, 2500.0];
    for (xf, xr) in [(0.3, 0.3), (0.6, 0.6), (0.3, 2.1), (2.25, 0.0375)] {
        let a = vertical_receptance(&t, xf, xr, &freqs);
        let b = vertical_receptance_dense(&t, xf, xr, &freqs);
        for i in 0..freqs.len() {
            assert!(
                crel(a[i], b[i]) < 1e-9,
                "vertical {xf}->{xr} @ {} Hz",
                freqs[i]
            );
        }
    }
    let tl = lateral_60e1(4);
    for (xf, hf, xr, hr) in [(0.3, 0.1, 0.3, 0.1), (0.6, -0.04, 1.8, 0.12)] {
        let a = lateral_receptance(&tl, xf, hf, xr, hr, &freqs);
        let b = lateral_receptance_dense(&tl, xf, hf, xr, hr, &freqs);
        for i in 0..freqs.len() {
            assert!(crel(a[i], b[i]) < 1e-9, "lateral @ {} Hz", freqs[i]);
        }
    }
}

/// Timoshenko dispersion (Graff, *Wave Motion in Elastic Solids*, 1975, §3.4.1): for
/// w, ψ ∝ e^{iκx} the frequency equation
/// `(kGAκ² − ρAω²)(EIκ² + kGA − ρIω²) − (kGAκ)² = 0`, i.e.
/// `ρAρI ω⁴ − [ρA(EIκ² + kGA) + ρI kGAκ²] ω² + kGA EI κ⁴ = 0`. Returns (ω₁, ω₂) [rad/s].
fn timoshenko_dispersion(ei: f64, kga: f64, rho_a: f64, rho_i: f64, kappa: f64) -> (f64, f64) {
    let a = rho_a * rho_i;
    let b = -(rho_a * (ei * kappa * kappa + kga) + rho_i * kga * kappa * kappa);
    let c = kga * ei * kappa.powi(4);
    let d = (b * b - 4.0 * a * c).sqrt();
    (
        ((-b - d) / (2.0 * a)).max(0.0).sqrt(),
        ((-b + d) / (2.0 * a)).sqrt(),
    )
}

/// Free vertical ring: the ring's modes are the waves κ_n = 2πn/L (cos/sin pairs), so its
/// eigenfrequencies must follow the Timoshenko dispersion relation. n = 1..6, 0.5 %.
#[test]
fn free_vertical_ring_matches_timoshenko_dispersion() {
    let t = track_60e1(8); // L = 4.8 m, 128 elements
    let l = t.length();
    let ei = t.youngs_modulus * t.second_moment;
    let kga = t.shear_coefficient * t.shear_modulus * t.area;
    let (rho_a, rho_i) = (t.density * t.area, t.density * t.second_moment);
    let mut exact: Vec<(f64, usize, usize)> = Vec::new(); // (Hz, n, branch)
    for n in 0..200usize {
        let kappa = 2.0 * PI * n as f64 / l;
        let (w1, w2) = timoshenko_dispersion(ei, kga, rho_a, rho_i, kappa);
        let mult = if n == 0 { 1 } else { 2 };
        for _ in 0..mult {
            exact.push((w1 / (2.0 * PI), n, 1));
            exact.push((w2 / (2.0 * PI), n, 2));
        }
    }
    exact.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    let fe = vertical_free_ring_frequencies(&t, 13);
    assert!(fe[0].abs() < 0.05, "rigid-body mode {} Hz", fe[0]);
    assert_eq!((exact[0].1, exact[0].2), (0, 1));
    for i in 1..13 {
        let (f, n, branch) = exact[i];
        assert_eq!(branch, 1, "mode {i} is expected on the flexural branch");
        assert_eq!(n, (i + 1) / 2);
        let kappa = 2.0 * PI * n as f64 / l;
        let f_eb = kappa * kappa * (ei / rho_a).sqrt() / (2.0 * PI);
        eprintln!(
            "vertical ring n={n}: FE {:9.3} Hz, Timoshenko {:9.3} Hz ({:+.4} %), Euler–Bernoulli {:9.3} Hz",
            fe[i],
            f,
            100.0 * (fe[i] - f) / f,
            f_eb
        );
        assert!(rel(fe[i], f) < 5e-3, "n={n}: {} vs {}", fe[i], f);
    }
}

/// Coupled lateral-bending / torsion dispersion for waves ∝ e^{iκx} (Gere & Lin 1958, J. Appl.
/// Mech. 25; Timoshenko, Young & Weaver *Vibration Problems in Engineering* §5.13), unknowns
/// (V, P, Θ) with v = V e^{iκx}, φ = iP e^{iκx}, θ = Θ e^{iκx}:
/// K = [[kGAκ², −kGAκ, 0], [−kGAκ, EI_zκ² + kGA, 0], [0, 0, GJκ² + EI_wκ⁴]],
/// M = ρ[[A, 0, −Ae], [0, I_z, 0], [−Ae, 0, I_pS + I_wκ²]] (lateral displacement of a point at
/// height h above the shear centre = v − hθ). Returns the three ω [rad/s], ascending.
fn lateral_dispersion(t: &LateralBeamTrack, kappa: f64) -> Vec<f64> {
    let ei = t.youngs_modulus * t.second_moment_lateral;
    let kga = t.shear_coefficient_lateral * t.shear_modulus * t.area;
    let (rho, a, e) = (t.density, t.area, t.centroid_above_shear_centre);
    let k2 = kappa * kappa;
    let k = DMatrix::from_row_slice(
        3,
        3,
        &[
            kga * k2,
            -kga * kappa,
            0.0,
            -kga * kappa,
            ei * k2 + kga,
            0.0,
            0.0,
            0.0,
            t.shear_modulus * t.torsion_constant * k2
                + t.youngs_modulus * t.warping_constant * k2 * k2,
        ],
    );
    let m = DMatrix::from_row_slice(
        3,
        3,
        &[
            rho * a,
            0.0,
            -rho * a * e,
            0.0,
            rho * t.second_moment_lateral,
            0.0,
            -rho * a * e,
            0.0,
            rho * (t.polar_moment_shear_centre + t.warping_constant * k2),
        ],
    );
    let l = nalgebra::Cholesky::new(m).unwrap().l();
    let li = l.try_inverse().unwrap();
    let s = &li * k * li.transpose();
    let s = (&s + s.transpose()) * 0.5;
    let mut w: Vec<f64> = nalgebra::SymmetricEigen::new(s)
        .eigenvalues
        .iter()
        .map(|&x| x.max(0.0).sqrt())
        .collect();
    w.sort_by(|a, b| a.partial_cmp(b).unwrap());
    w
}

/// Free lateral ring: lowest coupled flexural–torsional frequencies vs the closed-form
/// dispersion above at κ_n = 2πn/L, within 0.2 % (the brief asks 1 %; the tighter bound also
/// catches a missing rotary inertia ρI_z). The torsion modes are checked to differ from
/// their uncoupled (e = 0) values by more than the tolerance, so the mass coupling is tested.
#[test]
fn free_lateral_ring_matches_coupled_dispersion() {
    let t = lateral_60e1(8);
    let l = t.length();
    let uncoupled = LateralBeamTrack {
        centroid_above_shear_centre: 0.0,
        polar_moment_shear_centre: t.polar_moment_shear_centre
            - t.area * t.centroid_above_shear_centre.powi(2),
        ..t.clone()
    };
    let mut exact: Vec<(f64, usize, usize, f64)> = Vec::new(); // (Hz, n, branch, uncoupled Hz)
    for n in 0..100usize {
        let kappa = 2.0 * PI * n as f64 / l;
        let w = lateral_dispersion(&t, kappa);
        let wu = lateral_dispersion(&uncoupled, kappa);
        let mult = if n == 0 { 1 } else { 2 };
        for _ in 0..mult {
            for b in 0..3 {
                exact.push((w[b] / (2.0 * PI), n, b, wu[b] / (2.0 * PI)));
            }
        }
    }
    exact.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    let n_modes = 30;
    let fe = lateral_free_ring_frequencies(&t, n_modes);
    assert!(
        fe[0].abs() < 0.05 && fe[1].abs() < 0.05,
        "rigid modes {:?}",
        &fe[..2]
    );
    let mut coupling_seen = false;
    for i in 2..n_modes {
        let (f, n, b, fu) = exact[i];
        eprintln!(
            "lateral ring mode {i:2}: n={n} branch {b}: FE {:9.3} Hz, closed form {:9.3} Hz ({:+.4} %), uncoupled {:9.3} Hz",
            fe[i],
            f,
            100.0 * (fe[i] - f) / f,
            fu
        );
        assert!(rel(fe[i], f) < 2e-3, "mode {i}: {} vs {}", fe[i], f);
        if rel(fu, f) > 2e-2 {
            coupling_seen = true;
        }
    }
    assert!(
        coupling_seen,
        "no mode sensitive to the v–θ mass coupling was tested"
    );
}

/// Static deflection under a point load of an infinite *Timoshenko* beam on a continuous Winkler
/// foundation k [N/m²], by the Fourier integral `w(0)/F = (1/π) ∫₀^∞ dκ / (k + K_b(κ))` with the
/// beam's static wave stiffness `K_b = EIκ⁴ / (1 + EIκ²/(kGA))` (eliminate ψ from the static
/// Timoshenko equations; e.g. Knothe & Grassie 1993 §2.2 for the Fourier approach). Simpson to
/// κ = 400 1/m plus the tail ∫ dκ/(kGAκ²) beyond.
fn timoshenko_winkler_deflection(ei: f64, kga: f64, k: f64) -> f64 {
    let kmax = 400.0;
    let n = 400_000;
    let h = kmax / n as f64;
    let g = |q: f64| 1.0 / (k + ei * q.powi(4) / (1.0 + ei * q * q / kga));
    let mut s = g(0.0) + g(kmax);
    for i in 1..n {
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * g(i as f64 * h);
    }
    (s * h / 3.0 + 1.0 / (kga * kmax)) / PI
}

/// Static: (a) near-continuous support (a = 0.15 m, k_seat = k·a, G × 1e4 so Euler–Bernoulli)
/// converges to the Winkler beam w0 = Fβ/(2k), β = (k/4EI)^{1/4} (Hetényi 1946; Zimmermann 1888)
/// within 1 %; (b) the brief's 60E1 ring (N = 64, a = 0.6 m, pads and ballast in series,
/// k = k_seat/a): deflection under a load over a sleeper within 5 % of w0; mid-span and sleeper
/// loads within 5 % of the continuous Timoshenko-beam value (discrete support brackets it:
/// stiffer over a sleeper, softer at mid-span); (c) static equilibrium Σ k_seat w(x_k) = F.
#[test]
fn static_ring_matches_winkler() {
    let t = track_60e1(64);
    let k_seat = t.pad_stiffness * t.ballast_stiffness / (t.pad_stiffness + t.ballast_stiffness);
    let k_found = k_seat / t.spacing;
    let ei = t.youngs_modulus * t.second_moment;
    let kga = t.shear_coefficient * t.shear_modulus * t.area;
    let w0 = winkler_deflection(ei, k_found, 1.0);
    // The formula itself, from equilibrium of the continuous reaction:
    // 2 ∫₀^∞ k w0 e^{−βx}(cos βx + sin βx) dx = 2 k w0 / β = F (trapezoid to 60/β).
    let beta = (k_found / (4.0 * ei)).powf(0.25);
    let nint = 200_000;
    let dx = 60.0 / beta / nint as f64;
    let mut reaction = 0.0;
    for i in 0..=nint {
        let x = i as f64 * dx;
        let wgt = if i == 0 || i == nint { 0.5 } else { 1.0 };
        reaction += wgt
            * 2.0
            * k_found
            * w0
            * (-beta * x).exp()
            * ((beta * x).cos() + (beta * x).sin())
            * dx;
    }
    assert!(rel(reaction, 1.0) < 1e-6, "Winkler reaction {reaction}");
    // The Fourier integral reproduces Hetényi for kGA → ∞.
    assert!(rel(timoshenko_winkler_deflection(ei, kga * 1e6, k_found), w0) < 1e-4);
    let w_t = timoshenko_winkler_deflection(ei, kga, k_found);
    eprintln!(
        "Winkler: k_seat {:.4e} N/m, k = {:.4e} N/m², β = {:.4} 1/m (π/β = {:.3} m = {:.1} bays), \
         w0 = {:.4e} m/N (Euler–Bernoulli), {:.4e} m/N (Timoshenko, {:+.2} %)",
        k_seat,
        k_found,
        beta,
        PI / beta,
        PI / beta / t.spacing,
        w0,
        w_t,
        100.0 * (w_t - w0) / w0
    );
    // (a) near-continuous, Euler–Bernoulli.
    let fine = VerticalBeamTrack {
        bays: 128,
        spacing: 0.15,
        elements_per_bay: 4,
        shear_modulus: t.shear_modulus * 1e4,
        pad_stiffness: 2.0 * k_found * 0.15,
        ballast_stiffness: 2.0 * k_found * 0.15,
        ..t.clone()
    };
    let x = 64.5 * fine.spacing;
    let w_fine = vertical_static_deflection(&fine, x, x);
    eprintln!(
        "near-continuous (a = 0.15 m, EB): {:.6e} ({:+.4} % vs Winkler)",
        w_fine,
        100.0 * (w_fine - w0) / w0
    );
    assert!(
        rel(w_fine, w0) < 2e-3,
        "near-continuous {w_fine} vs Winkler {w0}"
    );
    // (b) the 60E1 ring.
    let x_sleeper = 31.5 * t.spacing;
    let x_mid = 32.0 * t.spacing;
    let w_s = vertical_static_deflection(&t, x_sleeper, x_sleeper);
    let w_m = vertical_static_deflection(&t, x_mid, x_mid);
    eprintln!(
        "60E1 static: over sleeper {:.4e} ({:+.2} % vs EB Winkler, {:+.2} % vs Timoshenko), \
         mid-span {:.4e} ({:+.2} %, {:+.2} %)",
        w_s,
        100.0 * (w_s - w0) / w0,
        100.0 * (w_s - w_t) / w_t,
        w_m,
        100.0 * (w_m - w0) / w0,
        100.0 * (w_m - w_t) / w_t
    );
    assert!(rel(w_s, w0) < 0.05, "over sleeper {w_s} vs Winkler {w0}");
    assert!(
        rel(w_s, w_t) < 0.05,
        "over sleeper {w_s} vs Timoshenko–Winkler {w_t}"
    );
    assert!(
        rel(w_m, w_t) < 0.05,
        "mid-span {w_m} vs Timoshenko–Winkler {w_t}"
    );
    assert!(
        w_s < w_t && w_t < w_m,
        "discrete support must bracket the continuous one"
    );
    // (c) Equilibrium: static seat reactions k_seat w(x_k) sum to the unit load.
    let total: f64 = (0..t.bays)
        .map(|k| k_seat * vertical_static_deflection(&t, x_mid, (k as f64 + 0.5) * t.spacing))
        .sum();
    assert!(rel(total, 1.0) < 1e-8, "Σ reactions = {total}");
}

/// At 1 Hz the receptance equals the static flexibility within 1 %.
#[test]
fn low_frequency_receptance_equals_static() {
    let t = track_60e1(16);
    for (xf, xr) in [(0.3, 0.3), (0.6, 0.6), (0.6, 1.5)] {
        let s = vertical_static_deflection(&t, xf, xr);
        let r = vertical_receptance(&t, xf, xr, &[1.0])[0];
        assert!(
            crel(r, Complex::new(s, 0.0)) < 1e-2,
            "{xf}->{xr}: {r} vs {s}"
        );
    }
}

/// Rigid rail (E, G × 1e6): the ring is a 2-DoF system, rail mass ρAL on N pads in parallel,
/// N sleeper masses on N ballast springs in parallel (Knothe & Grassie 1993, §3.1, the
/// low-frequency model): α = (N k_b* + N k_p* − ω² N m_s) / det, det =
/// (N k_p* − ω² ρAL)(N k_p* + N k_b* − ω² N m_s) − (N k_p*)², k* = k + iωc. Within 1 %.
#[test]
fn rigid_rail_vertical_receptance_matches_two_dof() {
    let mut t = track_60e1(8);
    t.youngs_modulus *= 1e6;
    t.shear_modulus *= 1e6;
    let n = t.bays as f64;
    let m_rail = t.density * t.area * t.length();
    let freqs = [2.0, 20.0, 60.0, 100.0, 150.0, 200.0, 300.0, 600.0, 1000.0];
    let fe = vertical_receptance(&t, 0.3, 0.3, &freqs);
    let fe_far = vertical_receptance(&t, 0.3, 2.7, &freqs);
    for (i, &f) in freqs.iter().enumerate() {
        let w = 2.0 * PI * f;
        let kp = Complex::new(n * t.pad_stiffness, w * n * t.pad_damping);
        let kb = Complex::new(n * t.ballast_stiffness, w * n * t.ballast_damping);
        let a11 = kp - w * w * m_rail;
        let a22 = kp + kb - w * w * n * t.sleeper_mass;
        let alpha = a22 / (a11 * a22 - kp * kp);
        eprintln!(
            "rigid rail {f:6.1} Hz: FE {:.4e}, 2-DoF {:.4e}",
            fe[i], alpha
        );
        assert!(crel(fe[i], alpha) < 1e-2, "{f} Hz: {} vs {}", fe[i], alpha);
        assert!(crel(fe_far[i], alpha) < 1e-2, "{f} Hz (far point)");
    }
}

/// Rigid rail, lateral (E, G × 1e7: the mass-controlled receptance at 800 Hz is small, so the
/// quasi-static flexible contribution must be pushed further down than vertically):
/// rigid-body (v, θ) of the whole ring, mass ρL[[A, −Ae], [−Ae, I_pS]]
/// (kinetic energy of the section with lateral displacement v − hθ at height h), N pads acting on
/// v − h_pθ plus roll springs on θ; load F(1, −h_f), response v − h_rθ. Within 1 %.
#[test]
fn rigid_rail_lateral_receptance_matches_rigid_body() {
    let mut t = lateral_60e1(8);
    t.youngs_modulus *= 1e7;
    t.shear_modulus *= 1e7;
    let n = t.bays as f64;
    let (rho, a, e, l) = (t.density, t.area, t.centroid_above_shear_centre, t.length());
    let hp = t.pad_height_above_shear_centre;
    let (hf, hr) = (0.12, -0.02);
    let freqs = [1.0, 20.0, 80.0, 150.0, 250.0, 400.0, 800.0];
    let fe = lateral_receptance(&t, 0.3, hf, 0.3, hr, &freqs);
    let fe_far = lateral_receptance(&t, 0.3, hf, 2.4, hr, &freqs);
    for (i, &f) in freqs.iter().enumerate() {
        let w = 2.0 * PI * f;
        let ky = Complex::new(n * t.pad_lateral_stiffness, w * n * t.pad_lateral_damping);
        let kr = Complex::new(n * t.pad_roll_stiffness, w * n * t.pad_roll_damping);
        let mm = [
            [rho * a * l, -rho * a * e * l],
            [-rho * a * e * l, rho * t.polar_moment_shear_centre * l],
        ];
        let kk = [[ky, -ky * hp], [-ky * hp, ky * hp * hp + kr]];
        let d = Matrix2::from_fn(|r, c| kk[r][c] - w * w * mm[r][c]);
        let x = d
            .lu()
            .solve(&Vector2::new(
                Complex::new(1.0, 0.0),
                Complex::new(-hf, 0.0),
            ))
            .unwrap();
        let alpha = x[0] - hr * x[1];
        eprintln!(
            "rigid lateral {f:6.1} Hz: FE {:.4e}, rigid body {:.4e}",
            fe[i], alpha
        );
        assert!(crel(fe[i], alpha) < 1e-2, "{f} Hz: {} vs {}", fe[i], alpha);
        assert!(crel(fe_far[i], alpha) < 1e-2, "{f} Hz (far point)");
    }
}

/// Physical check of the sign convention: with a rigid rail, the pads and the force both acting
/// at the mass centre (height e) and no roll stiffness, the rail translates without twisting:
/// the lateral receptance is 1/(N k* − ω² ρAL) at every height (Newton for the mass centre; the
/// moment about it vanishes). A wrong sign of the v–θ mass coupling would twist the rail.
#[test]
fn lateral_force_through_mass_centre_translates_only() {
    let mut t = lateral_60e1(8);
    t.youngs_modulus *= 1e7;
    t.shear_modulus *= 1e7;
    let e = t.centroid_above_shear_centre;
    t.pad_height_above_shear_centre = e;
    t.pad_roll_stiffness = 0.0;
    t.pad_roll_damping = 0.0;
    let n = t.bays as f64;
    let m = t.density * t.area * t.length();
    let freqs = [5.0, 50.0, 100.0, 200.0, 500.0];
    for hr in [e, 0.15, -0.05] {
        let fe = lateral_receptance(&t, 0.9, e, 0.9, hr, &freqs);
        for (i, &f) in freqs.iter().enumerate() {
            let w = 2.0 * PI * f;
            let alpha = 1.0
                / Complex::new(
                    n * t.pad_lateral_stiffness - w * w * m,
                    w * n * t.pad_lateral_damping,
                );
            assert!(
                crel(fe[i], alpha) < 1e-2,
                "h_r {hr}, {f} Hz: {} vs {}",
                fe[i],
                alpha
            );
        }
    }
}

/// Maxwell–Betti reciprocity α(1→2) = α(2→1), and mirror symmetry about a loaded sleeper.
#[test]
fn receptances_are_reciprocal_and_symmetric() {
    let t = track_60e1(16);
    let freqs = [50.0, 400.0, 1000.0, 2000.0];
    let a12 = vertical_receptance(&t, 0.3, 2.1375, &freqs);
    let a21 = vertical_receptance(&t, 2.1375, 0.3, &freqs);
    // Load on sleeper 4 (x = 2.7): response 0.4875 m either side.
    let ap = vertical_receptance(&t, 2.7, 2.7 + 0.4875, &freqs);
    let am = vertical_receptance(&t, 2.7, 2.7 - 0.4875, &freqs);
    for i in 0..freqs.len() {
        assert!(crel(a12[i], a21[i]) < 1e-9);
        assert!(crel(ap[i], am[i]) < 1e-9);
    }
    let tl = lateral_60e1(16);
    let b12 = lateral_receptance(&tl, 0.6, 0.1, 3.0, -0.03, &freqs);
    let b21 = lateral_receptance(&tl, 3.0, -0.03, 0.6, 0.1, &freqs);
    for i in 0..freqs.len() {
        assert!(crel(b12[i], b21[i]) < 1e-9);
        assert!(b12[i].norm() > 0.0);
    }
}

/// Local maxima of |α| on the frequency grid: (Hz, |α|).
fn peaks(freqs: &[f64], a: &[Complex<f64>]) -> Vec<(f64, f64)> {
    (1..a.len() - 1)
        .filter(|&i| a[i].norm() > a[i - 1].norm() && a[i].norm() >= a[i + 1].norm())
        .map(|i| (freqs[i], a[i].norm()))
        .collect()
}

/// Informative: vertical point receptance of a 60E1 ballasted track (N = 64, a = 0.6 m) at
/// mid-span and over a sleeper, 20–3000 Hz. Identifies the full-track resonance, the
/// rail-on-pad resonance and the pinned–pinned frequency (peak of the mid-span receptance,
/// anti-resonance over a sleeper; the simply supported Timoshenko span of length a is printed
/// for comparison). Only broad plausibility is asserted.
#[test]
fn print_60e1_vertical_receptance() {
    let t = track_60e1(64);
    let freqs: Vec<f64> = (0..=1490).map(|i| 20.0 + 2.0 * i as f64).collect();
    let x_sleeper = 31.5 * t.spacing;
    let x_mid = 32.0 * t.spacing;
    let start = std::time::Instant::now();
    let a_mid = vertical_receptance(&t, x_mid, x_mid, &freqs);
    let a_sl = vertical_receptance(&t, x_sleeper, x_sleeper, &freqs);
    eprintln!(
        "60E1 receptances ({} frequencies × 2) in {:?}",
        freqs.len(),
        start.elapsed()
    );
    eprintln!("   f [Hz]   |α| mid-span [m/N]   phase [deg]   |α| sleeper [m/N]   phase [deg]");
    for (i, f) in freqs.iter().enumerate() {
        if (*f as usize - 20) % 40 == 0 || (*f >= 900.0 && *f <= 1200.0 && (*f as usize) % 10 == 0)
        {
            eprintln!(
                "{:9.1}   {:.4e}         {:8.2}      {:.4e}         {:8.2}",
                f,
                a_mid[i].norm(),
                a_mid[i].arg().to_degrees(),
                a_sl[i].norm(),
                a_sl[i].arg().to_degrees()
            );
        }
    }
    let p_mid = peaks(&freqs, &a_mid);
    let p_sl = peaks(&freqs, &a_sl);
    eprintln!("local maxima, mid-span: {p_mid:?}");
    eprintln!("local maxima, over sleeper: {p_sl:?}");
    let dips_mid: Vec<f64> = (1..freqs.len() - 1)
        .filter(|&i| {
            a_mid[i].norm() < a_mid[i - 1].norm() && a_mid[i].norm() <= a_mid[i + 1].norm()
        })
        .map(|i| freqs[i])
        .collect();
    let dips_sl: Vec<f64> = (1..freqs.len() - 1)
        .filter(|&i| a_sl[i].norm() < a_sl[i - 1].norm() && a_sl[i].norm() <= a_sl[i + 1].norm())
        .map(|i| freqs[i])
        .collect();
    eprintln!("local minima, mid-span: {dips_mid:?}; over sleeper: {dips_sl:?}");
    let in_band = |p: &[(f64, f64)], lo: f64, hi: f64| {
        p.iter()
            .filter(|(f, _)| *f >= lo && *f <= hi)
            .max_by(|a, b| a.1.partial_cmp(&b.1).unwrap())
            .copied()
    };
    let full_track = in_band(&p_sl, 20.0, 200.0);
    let pinned = in_band(&p_mid, 800.0, 1300.0);
    // Simply supported Timoshenko span a: κ = π/a on the flexural branch.
    let ei = t.youngs_modulus * t.second_moment;
    let kga = t.shear_coefficient * t.shear_modulus * t.area;
    let (w_pp, _) = timoshenko_dispersion(
        ei,
        kga,
        t.density * t.area,
        t.density * t.second_moment,
        PI / t.spacing,
    );
    eprintln!(
        "nominal damping: full-track resonance {full_track:?}; rail-on-pad peak in 150–900 Hz: \
         sleeper {:?}, mid-span {:?}; pinned–pinned {pinned:?} (simply supported Timoshenko span \
         a: {:.1} Hz)",
        in_band(&p_sl, 150.0, 900.0),
        in_band(&p_mid, 150.0, 900.0),
        w_pp / (2.0 * PI)
    );
    // The rail-on-pad resonance is over-damped with the nominal pad damping; show it with the
    // pad and ballast damping reduced ten-fold (informative only).
    let light = VerticalBeamTrack {
        pad_damping: t.pad_damping * 0.1,
        ballast_damping: t.ballast_damping * 0.1,
        ..t.clone()
    };
    let f2: Vec<f64> = (0..=400).map(|i| 100.0 + 2.0 * i as f64).collect();
    let l_sl = vertical_receptance(&light, x_sleeper, x_sleeper, &f2);
    let l_mid = vertical_receptance(&light, x_mid, x_mid, &f2);
    eprintln!(
        "damping / 10: local maxima over sleeper {:?}, mid-span {:?}",
        peaks(&f2, &l_sl),
        peaks(&f2, &l_mid)
    );
    // Two-mass estimate: rail of one bay against one sleeper on the pad,
    // f = (1/2π) √(k_p (1/(ρAa) + 1/m_s)).
    let m_bay = t.density * t.area * t.spacing;
    eprintln!(
        "rail-on-pad (damping / 10): {:?} Hz; two-mass estimate {:.1} Hz",
        in_band(&peaks(&f2, &l_sl), 150.0, 350.0),
        (t.pad_stiffness * (1.0 / m_bay + 1.0 / t.sleeper_mass)).sqrt() / (2.0 * PI)
    );
    let (f_pp, _) = pinned.expect("pinned–pinned peak of the mid-span receptance");
    assert!((800.0..=1300.0).contains(&f_pp), "pinned–pinned {f_pp} Hz");
    // Broad plausibility: the track is stiffer over a sleeper at low frequency.
    assert!(a_sl[0].norm() < a_mid[0].norm());
}
