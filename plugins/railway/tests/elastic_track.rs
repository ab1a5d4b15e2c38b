//! Validation of the elastic track (docs/track.md, "Elastic track"): the rail ring basis against
//! independent SAFE solutions and Timoshenko beam theory, the assembled track against an
//! independent beam model on discrete supports (tests/track_support/beam_reference.rs) and the
//! beam on elastic foundation, and the bad-input errors.

use embers_framework::fem::eigen::{solve, EigenOptions};
use embers_framework::fem::periodic::{PeriodicPrismatic, Phase, RingOptions};
use embers_framework::fem::shape::{self, GAUSS3};
use embers_framework::fem::{assembly::assemble, prismatic::Prismatic, Material};
use embers_railway::structure::rail::rail_mesh;
use embers_railway::track::elastic::{ElasticTrack, RailPoint, TrackParams};
use std::f64::consts::PI;

/// Reference section of 60E1 (models/structures/rail_section_reference_fe.csv, computed with
/// sectionproperties 3.10.2, EN_fillets outline): A [m²], I_h (vertical bending) [m⁴], shear
/// area for vertical shear at ν = 0.3 [m²].
const A_60E1: f64 = 76.6999177e-4;
const I_H_60E1: f64 = 3038.29848e-8;
const AS_V_60E1: f64 = 30.152157e-4;

/// Vertical-bending branch of a Timoshenko beam (Graff, *Wave Motion in Elastic Solids*, §3.4):
/// with W, Ψ ∝ e^{i(κx−ωt)} the determinant of
/// [[kGAκ² − ρAω², iκkGA], [−iκkGA, EIκ² + kGA − ρIω²]] vanishes; its lower root ω [rad/s].
fn timoshenko_bending(mat: &Material, a: f64, i: f64, a_shear: f64, kappa: f64) -> f64 {
    let (e, g, rho) = (mat.youngs_modulus, mat.shear_modulus(), mat.density);
    let ks = g * a_shear;
    let qa = rho * a * rho * i;
    let qb = rho * a * (e * i * kappa * kappa + ks) + rho * i * ks * kappa * kappa;
    let qc = ks * kappa * kappa * e * i * kappa * kappa;
    let lam = (qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    lam.sqrt()
}

fn ring(len: f64, cutoff: f64, h: f64) -> PeriodicPrismatic {
    let mesh = rail_mesh("60E1", h).unwrap();
    PeriodicPrismatic::new(
        mesh,
        Material::steel(),
        len,
        RingOptions {
            cutoff_hz: cutoff,
            ..Default::default()
        },
    )
    .unwrap()
}

#[test]
fn rail_ring_frequencies_are_the_safe_dispersion_at_kappa_n() {
    // the ring's modes of harmonic n are the SAFE section modes of κ_n = 2πn/L, solved here
    // again, independently of the basis, at the wavenumbers of three harmonics; each appears
    // once at n = 0 (there split into in-plane and axial fields) and as a cos/sin pair for n > 0
    let (len, h) = (9.6, 0.008);
    let b = ring(len, 2000.0, h);
    let mesh = rail_mesh("60E1", h).unwrap();
    for n in [0usize, 3, 7] {
        let kappa = 2.0 * PI * n as f64 / len;
        let sys = assemble(&mesh, &Prismatic { kappa }, &Material::steel(), &[], &[]).unwrap();
        let e = solve(
            &sys,
            &EigenOptions {
                modes: 30,
                shift: -1.0,
                ..Default::default()
            },
        )
        .unwrap();
        let want: Vec<f64> = (0..e.lambda.len())
            .map(|i| e.frequency_hz(i))
            .filter(|&f| f <= 2000.0)
            .collect();
        let got: Vec<f64> = b
            .modes
            .iter()
            .filter(|m| m.harmonic == n && m.phase != Phase::Sin)
            .map(|m| m.omega / (2.0 * PI))
            .collect();
        let sins = b
            .modes
            .iter()
            .filter(|m| m.harmonic == n && m.phase == Phase::Sin)
            .count();
        assert_eq!(got.len(), want.len(), "n = {n}: {got:?} vs {want:?}");
        assert_eq!(sins, if n == 0 { 0 } else { want.len() });
        for (g, w) in got.iter().zip(&want) {
            // rigid-body modes of n = 0: λ at round-off of the largest (≈ 1e9 rad²/s²), so
            // f = √λ/2π up to ≈ 1e-3 Hz; the others to solver precision: the Lanczos iteration
            // stops at Ritz residuals of 1e-10·θ (framework/src/fem/eigen.rs), and the ring
            // solves κ = 0 as two problems (in-plane and axial) where this solves one, so the
            // two runs converge differently (1.3e-8 measured at 1293 Hz)
            if *w < 0.01 {
                assert!(*g < 0.01, "n = {n}: rigid-body mode at {g} Hz");
            } else {
                assert!((g - w).abs() <= 1e-7 * w, "n = {n}: {g} vs {w} Hz");
            }
        }
    }
}

/// Mass integral ∫₀ᴸ∫_A ρ u_r·u_s dA dx of two ring modes, by the mesh's 3×3 Gauss rule in the
/// section and the trapezoidal rule on 4·n_max + 8 points in x (exact for the trigonometric
/// polynomials of degree ≤ 2 n_max) — independent of the SAFE mass matrix.
fn mass_integral(b: &PeriodicPrismatic, r: usize, s: usize) -> f64 {
    let nx = 4 * b.highest_harmonic() + 8;
    let rho = b.material.density;
    let mut sum = 0.0;
    for ix in 0..nx {
        let x = b.length * ix as f64 / nx as f64;
        let (ar, br) = b.axial_factors(r, x);
        let (as_, bs) = b.axial_factors(s, x);
        let (sr, ss) = (
            &b.sections[b.modes[r].section].shape,
            &b.sections[b.modes[s].section].shape,
        );
        for (ie, e) in b.mesh.elements.iter().enumerate() {
            let xe = b.mesh.element_xy(ie);
            for (xi, wx) in GAUSS3.0.iter().zip(GAUSS3.1) {
                for (eta, wy) in GAUSS3.0.iter().zip(GAUSS3.1) {
                    let p = shape::point(&xe, *xi, *eta);
                    let (mut ur, mut us) = ([0.0; 3], [0.0; 3]);
                    for i in 0..8 {
                        for c in 0..3 {
                            ur[c] += p.n[i] * sr[e[i]][c];
                            us[c] += p.n[i] * ss[e[i]][c];
                        }
                    }
                    let dot = (ur[0] * us[0] + ur[1] * us[1]) * ar * as_ + ur[2] * us[2] * br * bs;
                    sum += wx * wy * p.det_j * rho * dot;
                }
            }
        }
    }
    sum * b.length / nx as f64
}

#[test]
fn rail_ring_modes_are_mass_orthonormal_over_the_ring() {
    // unit modal mass [kg] and orthogonality between harmonics, phases and section modes,
    // integrated over the 3-D ring
    let b = ring(4.8, 1500.0, 0.012);
    let pick: Vec<usize> = [
        (0, Phase::Uniform, 0),
        (0, Phase::Uniform, 3),
        (1, Phase::Cos, 0),
        (1, Phase::Sin, 0),
        (1, Phase::Cos, 1),
        (2, Phase::Sin, 2),
        (2, Phase::Cos, 2),
    ]
    .iter()
    .map(|&(n, ph, order)| {
        b.modes
            .iter()
            .position(|m| m.harmonic == n && m.phase == ph && b.sections[m.section].order == order)
            .unwrap_or_else(|| panic!("no mode n={n} {ph:?} order {order}"))
    })
    .collect();
    for (i, &r) in pick.iter().enumerate() {
        for &s in &pick[i..] {
            let m = mass_integral(&b, r, s);
            let want = if r == s { 1.0 } else { 0.0 };
            assert!(
                (m - want).abs() < 1e-9,
                "modes {r}, {s}: ∫ρ u·u = {m}, expected {want}"
            );
        }
    }
}

#[test]
fn rail_ring_vertical_bending_branch_vs_timoshenko() {
    // vertical bending: the section mode of each harmonic with the largest mean vertical
    // displacement, against the Timoshenko branch with the reference section's A, I and shear
    // area (κ up to 6 rad/m, beyond the pinned–pinned wavelength 2a = 1.2 m: κ = 5.2)
    let (len, h) = (9.6, 0.008);
    let b = ring(len, 3000.0, h);
    let mat = Material::steel();
    let mean_w = |sec: usize| -> f64 {
        let sh = &b.sections[sec].shape;
        sh.iter().map(|v| v[1]).sum::<f64>() / sh.len() as f64
    };
    let mut worst = 0.0f64;
    for n in 1..=9usize {
        let kappa = 2.0 * PI * n as f64 / len;
        let sec = (0..b.sections.len())
            .filter(|&s| b.sections[s].harmonic == n)
            .max_by(|&p, &q| mean_w(p).abs().total_cmp(&mean_w(q).abs()))
            .unwrap();
        let f = b.sections[sec].frequency_hz;
        let t = timoshenko_bending(&mat, A_60E1, I_H_60E1, AS_V_60E1, kappa) / (2.0 * PI);
        let err = (f - t) / t;
        eprintln!(
            "n = {n}, κ = {kappa:.3} rad/m: SAFE {f:.2} Hz, Timoshenko {t:.2} Hz ({:+.2} %)",
            100.0 * err
        );
        worst = worst.max(err.abs());
    }
    assert!(
        worst < 0.02,
        "vertical bending branch off Timoshenko by {:.2} %",
        100.0 * worst
    );
}

fn small_track() -> ElasticTrack {
    ElasticTrack::new(TrackParams {
        sleepers: 16,
        mesh_size: 0.008,
        rail_cutoff_hz: 4000.0,
        cutoff_hz: 2500.0,
        ..Default::default()
    })
    .unwrap()
}

/// Unit forces at `node` of both rails at x: along `dir` on each (in phase), or `dir` on
/// the left rail and its mirror image on the right (pushed apart) when `mirrored`.
fn both_rails(x: f64, node: usize, dir: [f64; 3], mirrored: bool) -> [RailPoint; 2] {
    let right = if mirrored {
        [dir[0], -dir[1], dir[2]]
    } else {
        dir
    };
    [
        RailPoint {
            side: 0,
            x,
            node,
            direction: dir,
        },
        RailPoint {
            side: 1,
            x,
            node,
            direction: right,
        },
    ]
}

#[test]
fn static_deflection_vs_beam_on_elastic_foundation() {
    // one unit wheel load on each rail (symmetric: the sleepers only heave), above a sleeper and
    // at mid-span, against (a) Zimmermann's infinite Euler–Bernoulli beam on a Winkler
    // foundation with the modulus of one rail seat spread over the bay, k = k_seat/a, k_seat =
    // pad and ballast in series (Hetényi, *Beams on Elastic Foundation*, 1946, §II.9: w₀ =
    // Fβ/(2k), β = (k/4EI)^¼), and (b) the Timoshenko beam on the same discrete supports
    // (tests/track_support/beam_reference.rs). The influence length 1/β ≈ 0.86 m is short
    // against the 9.6 m ring. (a) within 5 % above a sleeper, where discreteness and shear
    // partly cancel; at mid-span both add (+5.6 %: shear alone gives +5.2 % on a continuous
    // foundation, the reference's self-test), so there the discrete Timoshenko beam is the
    // reference: (b) within 2 % at both positions (the SAFE rail's pad spreads over the foot
    // width and its section deforms; the beam's does neither).
    let (t, vert, _) = track_pair(1.0);
    let p = &t.params;
    let kseat = 1.0 / (1.0 / p.pad_stiffness.vertical + 1.0 / p.ballast_stiffness.vertical);
    let k = kseat / p.spacing;
    let beta = (k / (4.0 * p.material.youngs_modulus * I_H_60E1)).powf(0.25);
    let w0 = beta / (2.0 * k);
    let crown = t.nearest_node([0.0, 0.0]);
    for (what, x) in [
        ("above a sleeper", 4.5 * p.spacing),
        ("mid-span", 4.0 * p.spacing),
    ] {
        let loads = both_rails(x, crown, [0.0, 0.0, -1.0], false);
        let w = t.static_deflection(&loads, &loads[0]).unwrap();
        let wb = beam_reference::vertical_static_deflection(&vert, x, x);
        eprintln!(
            "{what}: w = {w:.4e} m/N; Winkler {w0:.4e} ({:+.2} %), discrete Timoshenko beam {wb:.4e} ({:+.2} %)",
            100.0 * (w - w0) / w0,
            100.0 * (w - wb) / wb
        );
        assert!(
            (w - wb).abs() < 0.02 * wb,
            "{what}: {w} vs discrete beam {wb}"
        );
        if what == "above a sleeper" {
            assert!((w - w0).abs() < 0.05 * w0, "{what}: {w} vs Winkler {w0}");
        }
    }
}

#[test]
fn bad_track_parameters_are_refused() {
    // each error names the parameter (or says what is missing); no track is built
    let base = TrackParams {
        sleepers: 4,
        mesh_size: 0.012,
        rail_cutoff_hz: 1500.0,
        cutoff_hz: 1000.0,
        ..Default::default()
    };
    let err = |p: TrackParams| {
        ElasticTrack::new(p)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    let mut p = base.clone();
    p.pad_stiffness.vertical = -6.5e7;
    assert!(
        err(p).contains("pad_stiffness.vertical = -65000000"),
        "negative pad stiffness"
    );
    let mut p = base.clone();
    p.ballast_damping.lateral = f64::NAN;
    assert!(err(p).contains("ballast_damping.lateral = NaN"));
    assert!(err(TrackParams {
        sleepers: 1,
        ..base.clone()
    })
    .contains("sleepers = 1"));
    assert!(err(TrackParams {
        spacing: 0.0,
        ..base.clone()
    })
    .contains("spacing = 0"));
    assert!(err(TrackParams {
        rail: "UIC54".into(),
        ..base.clone()
    })
    .contains("rail 'UIC54'"));
    assert!(err(TrackParams {
        rail_cutoff_hz: 500.0,
        ..base.clone()
    })
    .contains("rail_cutoff_hz = 500 Hz lies below the track cut-off"));
    // a cut-off below the lowest track mode leaves no mode
    let e = err(TrackParams {
        cutoff_hz: 5.0,
        ..base.clone()
    });
    assert!(e.contains("no track mode below the cut-off 5 Hz"), "{e}");
    // no lateral ballast and no lateral pad: the track slides sideways freely
    let mut p = base.clone();
    p.ballast_stiffness.lateral = 0.0;
    let e = err(p);
    assert!(e.contains("zero stiffness"), "{e}");
}

#[test]
fn modal_truncation_and_damping_vs_full_damped_system() {
    // point receptances at the crown (vertical and lateral, above a sleeper and at mid-span,
    // 20–2000 Hz) of the track modes with the projected damping ΦᵀCΦ against the full damped
    // system in the physical coordinates ((K + iωC − ω²M) q = f):
    // * with every mode kept the two are the same system: equal to round-off (1e-4);
    // * truncated at 2500 Hz: |H| within 5 % up to 400 Hz. The dropped modes carry a
    //   quasi-static share and their damping coupling to the kept ones; both grow towards the
    //   cut-off, and the phase suffers first (complex difference 7 % at mid-span below 400 Hz,
    //   printed; docs/track.md);
    // * the diagonal of ΦᵀCΦ alone (classical modal damping) is printed: it misses the
    //   receptance by up to 2× near 1–1.4 kHz, because the pads damp locally (docs/track.md).
    let t = small_track();
    let all = ElasticTrack::new(TrackParams {
        cutoff_hz: 4000.0,
        ..t.params.clone()
    })
    .unwrap();
    assert_eq!(all.omega.len(), all.coordinates(), "every mode kept");
    let a = t.params.spacing;
    let crown = t.nearest_node([0.0, 0.0]);
    let freqs: Vec<f64> = (0..40)
        .map(|i| 20.0 * (100.0f64).powf(i as f64 / 39.0))
        .collect();
    for (what, x, dir) in [
        ("vertical, sleeper", 4.5 * a, [0.0, 0.0, 1.0]),
        ("vertical, mid-span", 4.0 * a, [0.0, 0.0, 1.0]),
        ("lateral, sleeper", 4.5 * a, [0.0, 1.0, 0.0]),
        ("lateral, mid-span", 4.0 * a, [0.0, 1.0, 0.0]),
    ] {
        let p = RailPoint {
            side: 0,
            x,
            node: crown,
            direction: dir,
        };
        let hf = t.receptance_full(&p, &p, &freqs);
        let hall = all.receptance(&p, &p, &freqs);
        let ht = t.receptance(&p, &p, &freqs);
        let hd = t.receptance_diagonal(&p, &p, &freqs);
        let rel = |h: &[faer::c64], i: usize| (h[i] - hf[i]).norm() / hf[i].norm();
        let mag = |h: &[faer::c64], i: usize| (h[i].norm() - hf[i].norm()).abs() / hf[i].norm();
        let (mut e_all, mut e_t, mut e_tc, mut e_d) = (0.0f64, 0.0f64, 0.0f64, (0.0f64, 0.0));
        for i in 0..freqs.len() {
            e_all = e_all.max(rel(&hall, i));
            if freqs[i] <= 400.0 {
                e_t = e_t.max(mag(&ht, i));
                e_tc = e_tc.max(rel(&ht, i));
            }
            if rel(&hd, i) > e_d.0 {
                e_d = (rel(&hd, i), freqs[i]);
            }
        }
        eprintln!(
            "{what}: all modes {e_all:.1e}; truncated at 2500 Hz: |H| {:.2} %, complex {:.2} % (≤ 400 Hz), |H| {:.1} % at {:.0} Hz, {:.1} % at {:.0} Hz; diagonal damping {:.0} % at {:.0} Hz",
            100.0 * e_t,
            100.0 * e_tc,
            100.0 * mag(&ht, 34),
            freqs[34],
            100.0 * mag(&ht, 37),
            freqs[37],
            100.0 * e_d.0,
            e_d.1
        );
        // round-off: two complex LU solves of 556 unknowns whose stiffness spans 1e5 … 6e8 s⁻²
        assert!(e_all < 1e-4, "{what}: every mode kept, {e_all}");
        // several points with one factorisation per frequency: the same numbers
        let pr = t.point_receptances(&[p, p], &freqs[..5]);
        for i in 0..5 {
            assert!((pr[1][i] - ht[i]).norm() <= 1e-12 * ht[i].norm());
        }
        assert!(e_t < 0.05, "{what}: truncated, {e_t}");
    }
}

#[path = "track_support/beam_reference.rs"]
mod beam_reference;

use embers_railway::track::receptance::peaks;

/// Reference section of 60E1 for the lateral beam (models/structures/rail_section_reference_fe.csv):
/// I_v [m⁴], J [m⁴], I_ω about the shear centre [m⁶], lateral shear area (ν = 0.3) [m²],
/// centroid and (Trefftz) shear centre above the foot [m].
const I_V_60E1: f64 = 512.296307e-8;
const J_60E1: f64 = 220.902897e-8;
const IW_60E1: f64 = 15970.2398e-12;
const AS_L_60E1: f64 = 41.3882509e-4;
const Z_C_60E1: f64 = 80.9233221e-3;
const Z_S_60E1: f64 = 46.2671107e-3;

/// The SAFE track and the beam reference with the same data; `damping` scales every damper.
fn track_pair(
    damping: f64,
) -> (
    ElasticTrack,
    beam_reference::VerticalBeamTrack,
    beam_reference::LateralBeamTrack,
) {
    let mut p = TrackParams {
        sleepers: 16,
        mesh_size: 0.008,
        rail_cutoff_hz: 4000.0,
        cutoff_hz: 2500.0,
        ..Default::default()
    };
    for d in [&mut p.pad_damping, &mut p.ballast_damping] {
        d.lateral *= damping;
        d.vertical *= damping;
        d.longitudinal *= damping;
    }
    let mat = p.material;
    let vert = beam_reference::VerticalBeamTrack {
        youngs_modulus: mat.youngs_modulus,
        shear_modulus: mat.shear_modulus(),
        area: A_60E1,
        second_moment: I_H_60E1,
        shear_coefficient: AS_V_60E1 / A_60E1,
        density: mat.density,
        bays: p.sleepers,
        spacing: p.spacing,
        pad_stiffness: p.pad_stiffness.vertical,
        pad_damping: p.pad_damping.vertical,
        // symmetric loading of both rails: each rail carries half the sleeper
        sleeper_mass: 0.5 * p.sleeper_mass,
        ballast_stiffness: p.ballast_stiffness.vertical,
        ballast_damping: p.ballast_damping.vertical,
        elements_per_bay: 16,
    };
    // the pad acts over the 150 mm foot: its roll stiffness is k b²/12
    let b2 = 0.150f64 * 0.150 / 12.0;
    let e = Z_C_60E1 - Z_S_60E1;
    let lat = beam_reference::LateralBeamTrack {
        youngs_modulus: mat.youngs_modulus,
        shear_modulus: mat.shear_modulus(),
        area: A_60E1,
        second_moment_lateral: I_V_60E1,
        shear_coefficient_lateral: AS_L_60E1 / A_60E1,
        torsion_constant: J_60E1,
        warping_constant: IW_60E1,
        polar_moment_shear_centre: I_H_60E1 + I_V_60E1 + A_60E1 * e * e,
        centroid_above_shear_centre: e,
        density: mat.density,
        bays: p.sleepers,
        spacing: p.spacing,
        pad_lateral_stiffness: p.pad_stiffness.lateral,
        pad_lateral_damping: p.pad_damping.lateral,
        pad_height_above_shear_centre: -Z_S_60E1,
        pad_roll_stiffness: p.pad_stiffness.vertical * b2,
        pad_roll_damping: p.pad_damping.vertical * b2,
        elements_per_bay: 16,
    };
    (ElasticTrack::new(p).unwrap(), vert, lat)
}

/// The peak of |H| nearest to `near` [Hz] within ±30 %.
fn peak_near(freqs: &[f64], h: &[faer::c64], near: f64) -> Option<f64> {
    peaks(freqs, h)
        .into_iter()
        .map(|p| p.0)
        .filter(|f| (f / near - 1.0).abs() < 0.3)
        .min_by(|a, b| (a - near).abs().total_cmp(&(b - near).abs()))
}

fn to_faer(h: &[beam_reference::C64]) -> Vec<faer::c64> {
    h.iter().map(|z| faer::c64::new(z.re, z.im)).collect()
}

#[test]
fn vertical_receptance_vs_timoshenko_beam_on_discrete_supports() {
    // both rails loaded in phase at the crown (the sleepers heave only, so each rail is the
    // beam on pads, half-sleeper masses and ballast of the reference); point receptance at
    // mid-span and above a sleeper. The rail-on-pad resonance is over-damped with the nominal
    // damping (no peak in either model), so it is compared at a tenth of the damping, with the
    // other two peaks; the full-track resonance and the pinned–pinned peak also at the nominal
    // damping. Peaks by a parabola in log f through 200 points per decade.
    let freqs = embers_railway::track::receptance::log_frequencies(30.0, 1500.0, 200);
    for (damping, checks) in [
        (
            1.0,
            vec![
                ("full track", 75.0, "midspan"),
                ("pinned–pinned", 1070.0, "midspan"),
                ("full track", 75.0, "sleeper"),
            ],
        ),
        (
            0.1,
            vec![
                ("full track", 75.0, "midspan"),
                ("rail on pad", 245.0, "sleeper"),
                ("pinned–pinned", 1070.0, "midspan"),
            ],
        ),
    ] {
        let (t, vert, _) = track_pair(damping);
        let a = t.params.spacing;
        let crown = t.nearest_node([0.0, 0.0]);
        for (what, near, at) in checks {
            let x = if at == "midspan" { 4.0 * a } else { 4.5 * a };
            let loads = both_rails(x, crown, [0.0, 0.0, 1.0], false);
            let h = t.receptance_of(&loads, &loads[0], &freqs);
            let hr = to_faer(&beam_reference::vertical_receptance(&vert, x, x, &freqs));
            let (fs, fr) = (peak_near(&freqs, &h, near), peak_near(&freqs, &hr, near));
            eprintln!("damping ×{damping}: {what} ({at}): SAFE {fs:?} Hz, beam {fr:?} Hz");
            let (fs, fr) = (fs.expect("SAFE peak"), fr.expect("beam peak"));
            assert!(
                (fs - fr).abs() < 0.03 * fr,
                "{what} at {at}, damping ×{damping}: {fs} vs {fr} Hz"
            );
        }
    }
}

#[test]
fn lateral_receptance_vs_beam_with_torsion_on_discrete_supports() {
    // both rails pushed outwards at the crown (mirror-symmetric: the sleepers stay put), point
    // receptance of the left crown at mid-span and above a sleeper against the lateral
    // Timoshenko beam coupled with Vlasov torsion about the shear centre on lateral pads at the
    // foot and roll springs. The beam has no cross-section deformation: above ≈ 900 Hz the
    // SAFE rail (web bending) departs from it (printed). Below 800 Hz — the lateral
    // full-track resonance, the waves around the ring and the lateral pinned–pinned peak near
    // 500 Hz — every peak of the beam must have one of the SAFE rail within 3 %.
    let freqs = embers_railway::track::receptance::log_frequencies(30.0, 2000.0, 200);
    let (t, _, lat) = track_pair(1.0);
    let a = t.params.spacing;
    let crown = t.nearest_node([0.0, 0.0]);
    let h_load = 0.172 - Z_S_60E1;
    for x in [4.0 * a, 4.5 * a] {
        let loads = both_rails(x, crown, [0.0, 1.0, 0.0], true);
        let h = t.receptance_of(&loads, &loads[0], &freqs);
        let hr = to_faer(&beam_reference::lateral_receptance(
            &lat, x, h_load, x, h_load, &freqs,
        ));
        let (ps, pr) = (peaks(&freqs, &h), peaks(&freqs, &hr));
        eprintln!(
            "x = {x}: SAFE peaks {:?}",
            ps.iter().map(|p| (p.0.round(), p.1)).collect::<Vec<_>>()
        );
        eprintln!(
            "         beam peaks {:?}",
            pr.iter().map(|p| (p.0.round(), p.1)).collect::<Vec<_>>()
        );
        for i in (0..freqs.len()).step_by(40) {
            eprintln!(
                "   {:7.1} Hz  SAFE {:.3e}  beam {:.3e}",
                freqs[i],
                h[i].norm(),
                hr[i].norm()
            );
        }
        // every peak of the beam below 800 Hz has one of the SAFE rail within 3 %
        for &(fr, _) in pr.iter().filter(|p| p.0 < 800.0) {
            let fs = ps
                .iter()
                .map(|p| p.0)
                .min_by(|a, b| (a - fr).abs().total_cmp(&(b - fr).abs()))
                .unwrap();
            assert!(
                (fs - fr).abs() < 0.03 * fr,
                "lateral peak at x = {x}: beam {fr} Hz, nearest SAFE {fs} Hz"
            );
        }
    }
}

#[test]
fn moving_point_shapes_equal_the_projected_point_load() {
    // the Fourier-sum evaluator of a moving point against the projection of a point load
    // assembled in the physical coordinates, at positions off the sleepers and on them, both
    // rails, vertical and lateral; its slope against a central difference
    let t = small_track();
    let crown = t.nearest_node([0.0, 0.0]);
    let foot_edge = t.nearest_node([0.075, -0.172]);
    for side in 0..2 {
        for node in [crown, foot_edge] {
            let rn = t.rail_node(side, node);
            let nm = rn.n_modes();
            let (mut s, mut d) = (vec![[0.0; 3]; nm], vec![[0.0; 3]; nm]);
            for x in [0.0, 0.37, 2.7, 9.1] {
                rn.shapes(x, &mut s, Some(&mut d));
                for dir in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
                    let p = t.participation(&[RailPoint {
                        side,
                        x,
                        node,
                        direction: dir,
                    }]);
                    let scale = p.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                    for m in 0..nm {
                        let v = s[m][0] * dir[0] + s[m][1] * dir[1] + s[m][2] * dir[2];
                        assert!(
                            (v - p[m]).abs() < 1e-10 * scale,
                            "side {side} node {node} x {x} mode {m}: {v} vs {p:?}",
                            p = p[m]
                        );
                    }
                }
                let hx = 1e-5;
                let (mut sp, mut sm) = (vec![[0.0; 3]; nm], vec![[0.0; 3]; nm]);
                rn.shapes(x + hx, &mut sp, None);
                rn.shapes(x - hx, &mut sm, None);
                let scale = d.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
                for m in 0..nm {
                    for c in 0..3 {
                        let fd = (sp[m][c] - sm[m][c]) / (2.0 * hx);
                        assert!(
                            (fd - d[m][c]).abs() < 1e-6 * scale,
                            "slope mode {m} comp {c}: {fd} vs {}",
                            d[m][c]
                        );
                    }
                }
            }
        }
    }
}

#[test]
#[ignore = "the default 64-sleeper track: build and receptance timings for docs/performance.md (≈ 1–2 min)"]
fn default_track_timings() {
    let t0 = std::time::Instant::now();
    let t = ElasticTrack::new(TrackParams::default()).unwrap();
    let build = t0.elapsed().as_secs_f64();
    let crown = t.nearest_node([0.0, 0.0]);
    let p = RailPoint {
        side: 0,
        x: 0.0,
        node: crown,
        direction: [0.0, 0.0, 1.0],
    };
    let t1 = std::time::Instant::now();
    let h = t.receptance(&p, &p, &[100.0, 500.0, 1000.0, 1060.0]);
    let rec = t1.elapsed().as_secs_f64() / 4.0;
    let rn = t.rail_node(0, crown);
    let mut s = vec![[0.0; 3]; rn.n_modes()];
    let t2 = std::time::Instant::now();
    for k in 0..1000 {
        rn.shapes(0.001 * k as f64, &mut s, None);
    }
    let mp = t2.elapsed().as_secs_f64() / 1000.0;
    eprintln!(
        "default track: {} ring coordinates per rail (harmonics 0…{}), {} physical coordinates, {} track modes ≤ {} Hz; build {build:.1} s; receptance {rec:.3} s per frequency; moving point {:.1} µs; |H| {:?}",
        t.rail_coordinates(),
        t.rail.highest_harmonic(),
        t.coordinates(),
        t.omega.len(),
        t.params.cutoff_hz,
        mp * 1e6,
        h.iter().map(|z| z.norm()).collect::<Vec<_>>()
    );
}

#[test]
fn rail_head_pose_under_vertical_and_lateral_loads() {
    // the head's rigid-section fit under quasi-static (1 Hz) loads at the crown of both rails:
    // vertical in phase — head vertical = crown vertical within 1 % (the head barely compresses),
    // roll 0 by symmetry; pushed outwards — head lateral within 1 % of the crown's, and the head roll against the twist θ of the
    // beam with Vlasov torsion (beam_reference.rs, θ from two response heights): the SAFE head
    // turns more (measured +5 % at mid-span, +9 % above a sleeper), by the bending of the web
    // that the beam has not.
    let (t, _, lat) = track_pair(1.0);
    let a = t.params.spacing;
    let crown = t.nearest_node([0.0, 0.0]);
    let w = 2.0 * PI * 1.0;
    for x in [4.0 * a, 4.5 * a] {
        let head = t.rail_head(0);
        let node = t.rail_node(0, crown);
        let nm = head.n_modes();
        let (mut sh, mut sn) = (vec![[0.0; 3]; nm], vec![[0.0; 3]; nm]);
        head.shapes(x, &mut sh, None);
        node.shapes(x, &mut sn, None);
        let vert = both_rails(x, crown, [0.0, 0.0, 1.0], false);
        let latl = both_rails(x, crown, [0.0, 1.0, 0.0], true);
        let r = t.modal_response(w, &[t.participation(&vert), t.participation(&latl)]);
        let dot = |s: &[[f64; 3]], c: usize, q: &[faer::c64]| -> f64 {
            (0..nm).map(|m| s[m][c] * q[m].re).sum()
        };
        let (hz, cz, hroll_v) = (dot(&sh, 1, &r[0]), dot(&sn, 2, &r[0]), dot(&sh, 2, &r[0]));
        let (hy, cy, hroll) = (dot(&sh, 0, &r[1]), dot(&sn, 1, &r[1]), dot(&sh, 2, &r[1]));
        // beam: lateral at height h above the shear centre is v − hθ
        let (h1, h2) = (0.172 - Z_S_60E1, 0.0);
        let b1 = beam_reference::lateral_receptance(&lat, x, h1, x, h1, &[1.0])[0].re;
        let b2 = beam_reference::lateral_receptance(&lat, x, h1, x, h2, &[1.0])[0].re;
        let theta = -(b1 - b2) / (h1 - h2);
        eprintln!(
            "x = {x:.2}: vertical: head {hz:.4e}, crown {cz:.4e} m/N, roll {hroll_v:.1e}; lateral: head {hy:.4e}, crown {cy:.4e} m/N; head roll {hroll:.4e} rad/N, beam twist {theta:.4e} ({:+.1} %)",
            100.0 * (hroll - theta) / theta
        );
        assert!(
            (hz - cz).abs() < 0.01 * cz.abs(),
            "vertical head {hz} vs crown {cz}"
        );
        assert!(
            hroll_v.abs() < 1e-6 * hz.abs() / 0.1,
            "roll under symmetric vertical load {hroll_v}"
        );
        assert!(
            (hy - cy).abs() < 0.01 * cy.abs(),
            "lateral head {hy} vs crown {cy}"
        );
        assert!(
            hroll.signum() == theta.signum() && hroll.abs() >= theta.abs(),
            "head roll {hroll} vs beam twist {theta}"
        );
    }
}
