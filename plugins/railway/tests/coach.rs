//! The passenger coach (models/coach/): static wheel loads, symmetry on ideal track.

use embers_framework::engine::equilibrium::{static_equilibrium, EquilibriumOptions};
use embers_framework::engine::system::MultibodySystem;
use embers_framework::model::{load, registry::Registry, Model};
use std::path::Path;

fn coach(extra: &[&str]) -> Model {
    coach_file("coach_60E1_1to40_1435.yaml", extra)
}

fn coach_file(file: &str, extra: &[&str]) -> Model {
    // link the railway plugin's object code, so that its types are in the registry
    embers_railway::contact::element::WheelRailContact::new(&Default::default(), [0, 1]).unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../models/coach")
        .join(file);
    let mut set: Vec<String> = vec!["parameters.irregularity_scale=0".into()];
    set.extend(extra.iter().map(|s| s.to_string()));
    load(&path, &set, &Registry::builtin()).unwrap_or_else(|e| panic!("{e}"))
}

fn channel(m: &Model, sys: &MultibodySystem, element: &str, name: &str) -> f64 {
    let fi = m
        .force(element)
        .unwrap_or_else(|| panic!("no element {element}"));
    let ci = m.forces[fi]
        .channels
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("{element} has no channel {name}"));
    sys.data.force_channels[fi][ci]
}

/// statics: at the steady-rolling equilibrium the four track supports carry the weight of the
/// vehicle and the track elements, shared equally by the (fore–aft and left–right symmetric)
/// wheelsets; the wheels of one wheelset carry equal loads
#[test]
fn wheel_loads_are_the_weight_shares() {
    let m = coach(&["parameters.speed_kmh=100"]);
    let mut sys = MultibodySystem::new(&m);
    let mut y = m.y0.clone();
    static_equilibrium(&mut sys, 0.0, &mut y, &EquilibriumOptions::default()).unwrap();
    let mut f = vec![0.0; y.len()];
    sys.evaluate(0.0, &y, &mut f).unwrap();
    // masses of models/coach/SOURCE.md
    assert_weight_shares(&m, &sys, 1813.0);
}

/// the four track supports carry equal shares of the weight of carbody, 2 bolsters, 2 bogie
/// frames, 4 wheelsets of `ws_mass` (kg) and 4 track elements, and the wheels of each wheelset
/// equal loads; returns the summed support force (N)
fn assert_weight_shares(m: &Model, sys: &MultibodySystem, ws_mass: f64) -> f64 {
    let g = 9.81;
    let total = (32000.0 + 2.0 * 600.0 + 2.0 * 2615.0 + 4.0 * ws_mass + 4.0 * 600.0) * g;
    let mut sum = 0.0;
    for w in ["ws1", "ws2", "ws3", "ws4"] {
        // bushing channel fz is the spring force on the `from` marker (the frame): minus the
        // force carrying the track element
        let fz = -channel(m, sys, &format!("track_{w}_support"), "fz");
        sum += fz;
        assert!(
            (fz - total / 4.0).abs() < 1e-3 * total / 4.0,
            "{w}: support force {fz} N, share {} N",
            total / 4.0
        );
        let (l, r) = (
            channel(m, sys, &format!("contact_{w}"), "left.fn"),
            channel(m, sys, &format!("contact_{w}"), "right.fn"),
        );
        // the equilibrium tolerance (1e-3 m/s² on a 1813 kg wheelset: ≈ 2 N) bounds the difference
        assert!((l - r).abs() < 1e-4 * l, "{w}: left {l} N, right {r} N");
    }
    // the equilibrium tolerance (1e-3 m/s²) bounds the force error by Σ m·1e-3 ≈ 50 N
    assert!(
        (sum - total).abs() < 1e-4 * total,
        "supports {sum} N, weight {total} N"
    );
    sum
}

/// the same statics with elastic wheelsets (models/coach/…_elastic_wheelsets.yaml: the FE
/// wheelset of 1116 kg plus 697 kg of axle boxes and discs on its frame, contact at the wheel
/// nodes, which turn with the material so that the contact-point shift torques deform the
/// wheels): the supports carry the same weight shares, the wheels equal loads, and the axles
/// bend under them
#[test]
fn elastic_wheelset_coach_carries_the_weight_shares() {
    let m = coach_file(
        "coach_60E1_1to40_1435_elastic_wheelsets.yaml",
        &["parameters.speed_kmh=100"],
    );
    for w in ["ws1", "ws2", "ws3", "ws4"] {
        for side in ["wheel_l", "wheel_r"] {
            let k = m.marker(&format!("{w}/{side}")).unwrap();
            assert!(
                m.markers[k].rotates,
                "{w}/{side} must turn with the material"
            );
        }
    }
    let mut sys = MultibodySystem::new(&m);
    let mut y = m.y0.clone();
    let r = static_equilibrium(&mut sys, 0.0, &mut y, &EquilibriumOptions::default()).unwrap();
    let mut f = vec![0.0; y.len()];
    sys.evaluate(0.0, &y, &mut f).unwrap();
    let ws_mass: f64 = ["ws1", "ws1_boxes"]
        .iter()
        .map(|b| m.bodies[m.body(b).unwrap()].body.mass_properties().mass)
        .sum();
    assert!(
        (ws_mass - 1813.0).abs() < 5.0,
        "wheelset + boxes {ws_mass} kg"
    );
    let sum = assert_weight_shares(&m, &sys, ws_mass);
    for w in ["ws1", "ws2", "ws3", "ws4"] {
        let b = m.body(w).unwrap();
        let k1 = m.bodies[b]
            .body
            .flexible()
            .unwrap()
            .coordinate_names()
            .iter()
            .position(|n| n == "k1c_1")
            .unwrap();
        let q = y[m.bodies[b].own_q().start + k1];
        assert!(q.abs() > 1e-5, "{w}: the axle must bend (k1c_1 = {q})");
    }
    println!("equilibrium {r:?}; supports {sum:.1} N");
}

/// a symmetric coach on ideal track stays centred: no lateral motion of any wheelset beyond what
/// the equilibrium tolerance leaves — a residual acceleration of 1e-3 m/s² against lateral modes
/// of ≈ 1 Hz bounds the response by a/ω² ≈ 2.5e-5 m; 5 µm is asked (0.8 µm measured), against
/// millimetres on irregular track
#[test]
fn centred_coach_on_ideal_track_stays_centred() {
    let m = coach(&["parameters.length=5"]);
    let dir = std::env::temp_dir().join(format!("embers_coach_centred_{}", std::process::id()));
    let opts = embers_framework::simulate::RunOptions {
        out_dir: dir.clone(),
        ..Default::default()
    };
    let (summary, rec) = embers_framework::simulate::run(&m, &opts).unwrap();
    assert!(summary.t_reached > 0.3, "reached {}", summary.t_reached);
    for w in ["ws1", "ws2", "ws3", "ws4"] {
        let name = format!("{w}.q.ty");
        let k = rec.names.iter().position(|n| *n == name).unwrap();
        let ymax = rec.values[k].iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(ymax < 5e-6, "{w}: lateral displacement up to {ymax} m");
    }
    let _ = std::fs::remove_dir_all(dir);
}

/// the fixed-step and the detailed runs below: `length` (m) of irregular track at 200 km/h with
/// `extra` overrides, on `threads` threads; the recording of wheelset 1's lateral displacement (m)
fn run_on_track(tag: &str, length: f64, extra: &[String], threads: usize) -> (Vec<f64>, f64) {
    let length = format!("parameters.length={length}");
    let mut set: Vec<&str> = vec!["parameters.irregularity_scale=1", &length];
    set.extend(extra.iter().map(|s| s.as_str()));
    let m = coach(&set);
    let dir = std::env::temp_dir().join(format!("embers_coach_2km_{tag}_{}", std::process::id()));
    let opts = embers_framework::simulate::RunOptions {
        out_dir: dir.clone(),
        threads,
        ..Default::default()
    };
    let (summary, rec) =
        embers_framework::simulate::run(&m, &opts).unwrap_or_else(|e| panic!("{tag}: {e}"));
    let t_end = (m.scenario.t_end - 1e-9).max(0.0);
    assert!(
        summary.t_reached >= t_end,
        "{tag} reached {} s of {t_end} s",
        summary.t_reached
    );
    let k = rec.names.iter().position(|n| n == "ws1.q.ty").unwrap();
    println!(
        "{tag}: {:.1} s wall, real-time factor {:.3}, {:?}",
        summary.wall_time_s, summary.real_time_factor, summary.stats
    );
    let _ = std::fs::remove_dir_all(dir);
    (rec.values[k].clone(), summary.wall_time_s)
}

/// rms of a and of a − b (same samples)
fn rms_and_difference(a: &[f64], b: &[f64]) -> (f64, f64) {
    let n = a.len().min(b.len()) as f64;
    let rms = (a.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
    let d = (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / n).sqrt();
    (rms, d)
}

fn fixed_step() -> Vec<String> {
    [
        "integrator.method=generalized_alpha",
        "integrator.h_fixed=1.0e-3",
        "integrator.rho_inf=0.5",
        "integrator.rtol=0.1",
        "integrator.atol=1.0e-4",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// The cheap variant's fixed step against error control (docs/integrators.md): the 2 km of
/// issue #5 with tables + Hertz + FASTSIM, generalized-α at 1 ms against BDF at rtol 1e-4 (the
/// models' integrator, which resolves the ≈ 400 Hz contact vibration): wheelset 1's lateral
/// displacement agrees to 2 % of its rms (measured 0.5 %: the fixed step loses the contact
/// vibration above ≈ 100 Hz, not the lateral dynamics). ≈ 80 s.
#[test]
#[ignore]
fn coach_2km_fixed_step_agrees_with_error_control() {
    let table: Vec<String> = (1..=4)
        .map(|i| format!("forces.contact_ws{i}.geometry=table"))
        .collect();
    let (bdf, _) = run_on_track("table_bdf", 2000.0, &table, 1);
    let mut ga_set = table.clone();
    ga_set.extend(fixed_step());
    let (ga, _) = run_on_track("table_galpha", 2000.0, &ga_set, 1);
    let (rms, d) = rms_and_difference(&bdf, &ga);
    println!(
        "ws1 lateral: rms {:.3} mm, difference rms {:.4} mm ({:.2} %)",
        rms * 1e3,
        d * 1e3,
        100.0 * d / rms
    );
    assert!(d < 0.02 * rms, "difference {d} m against rms {rms} m");
}

/// Issue #5's 2 km with the cheap contact (online + region Hertz + FASTSIM, the models' stages)
/// and with the detailed contact (boundary elements + Kalker's exact theory at all eight
/// wheels, 1 mm elements, tolerances 1e-6 / 1e-5), both on generalized-α at 1 ms: both
/// complete, and wheelset 1's lateral displacement agrees to 15 % of its rms (measured 9.9 %,
/// 0.31 of 3.14 mm; the rms values themselves 2.2 % apart; docs/vehicle.md, "Detailed contact
/// in the coach"). ≈ 30 min on 2 threads.
#[test]
#[ignore]
fn coach_cheap_and_detailed_contact_agree() {
    let (cheap, _) = run_on_track("online_galpha", 2000.0, &fixed_step(), 2);
    let mut det = fixed_step();
    let mut eq = Vec::new();
    for i in 1..=4 {
        det.push(format!("forces.contact_ws{i}.normal=bem"));
        det.push(format!("forces.contact_ws{i}.tangential=exact"));
        det.push(format!(
            "forces.contact_ws{i}.bem={{normal_tolerance: 1.0e-6, tangential_tolerance: 1.0e-5}}"
        ));
        eq.push(format!("\"forces.contact_ws{i}.normal=hertz\""));
        eq.push(format!("\"forces.contact_ws{i}.tangential=fastsim\""));
        eq.push(format!("\"forces.contact_ws{i}.bem=null\""));
    }
    // the detailed forces are too rough for the start equilibrium's differences: it comes from
    // the cheap stages (docs/vehicle.md)
    det.push(format!(
        "scenario.equilibrium_overrides=[{}]",
        eq.join(", ")
    ));
    let (detailed, _) = run_on_track("bem_exact_galpha", 2000.0, &det, 2);
    let (rms, d) = rms_and_difference(&detailed, &cheap);
    println!(
        "ws1 lateral: detailed rms {:.3} mm, cheap − detailed rms {:.4} mm ({:.1} %)",
        rms * 1e3,
        d * 1e3,
        100.0 * d / rms
    );
    assert!(d < 0.15 * rms, "difference {d} m against rms {rms} m");
}
