//! The `embers stability` command (plugins/railway/src/vehicle/cli.rs): argument validation, and
//! the three methods on a small model — a restrained wheelset (conical wheel on a crowned rail,
//! the validation profiles of models/validation/, lateral and yaw springs to a frame moving at
//! the running speed) with the parameters the command sets (speed_kmh, accel, kick,
//! irregularity_scale). The eigen method's critical speed is checked against
//! `vehicle::stability::critical_speed_linear` on the same model.

use clap::Parser;
use embers_framework::engine::equilibrium::{static_equilibrium, EquilibriumOptions};
use embers_framework::engine::system::MultibodySystem;
use embers_framework::model::registry::Registry;
use embers_railway::geometry::{ContactGeometry, ContactSearch, RailPose, TrackGeometry};
use embers_railway::profile::rail_by_name;
use embers_railway::profile::wheel_by_name;
use embers_railway::vehicle::cli::{
    compute, parse_speeds, run_stability, StabilityArgs, StabilityResult,
};
use embers_railway::vehicle::stability;
use std::path::PathBuf;

#[derive(Parser)]
struct Cli {
    #[command(flatten)]
    a: StabilityArgs,
}

fn args(argv: &[&str]) -> StabilityArgs {
    Cli::try_parse_from(std::iter::once("stability").chain(argv.iter().copied()))
        .unwrap_or_else(|e| panic!("{e}"))
        .a
}

fn tmp(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("stability_cli")
        .join(name)
}

// ---- the small model -----------------------------------------------------------------------

const R0: f64 = 0.46;
const GAMMA: f64 = 0.05;
const E0: f64 = 0.75;
const RAIL_R: f64 = 0.02;
const RAIL_U1: f64 = 0.012;

fn profile(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../models/validation")
        .join(name)
        .display()
        .to_string()
}

/// gauge that puts the centred contact of the cone on the crown at ±E0 (as in
/// tests/wheelset_dynamics.rs)
fn gauge() -> f64 {
    let uc = -RAIL_R * GAMMA.atan().sin();
    let d1 = RAIL_R - (RAIL_R * RAIL_R - RAIL_U1 * RAIL_U1).sqrt();
    let t1 = RAIL_U1 / (RAIL_R * RAIL_R - RAIL_U1 * RAIL_U1).sqrt();
    let ug = -(RAIL_U1 + (0.014 - d1) / t1);
    2.0 * (E0 - (uc - ug))
}

/// Write the restrained-wheelset model file once; returns its path.
fn model_file() -> PathBuf {
    static PATH: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    PATH.get_or_init(|| {
        let (w, r) = (profile("cone_0.05.txt"), profile("rail_crown_r20.txt"));
        let track = TrackGeometry {
            gauge: gauge(),
            inclination: 0.0,
            nominal_radius: R0,
            ..TrackGeometry::default()
        };
        let geo = ContactGeometry::symmetric(
            track,
            &wheel_by_name(&w).unwrap(),
            &rail_by_name(&r).unwrap(),
        )
        .unwrap();
        let c = ContactSearch::default()
            .rigid(&geo, 0.0, 0.0, &[RailPose::default(); 2])
            .unwrap();
        // a little below the rigid contact height: the equilibrium search finds the deflection
        let z0 = c.pose.z - 5e-5;
        let yaml = format!(
            r#"name: restrained_wheelset
parameters:
  speed_kmh: 100
  speed: "${{speed_kmh / 3.6}}"
  accel: 0
  kick: 0
  irregularity_scale: 0
frames:
  - {{name: track, type: moving, velocity: ["${{speed}}", 0, 0], acceleration: ["${{accel}}", 0, 0]}}
bodies:
  - {{name: ws1, mass: 1, inertia: [1, 1, 1]}}
  - {{name: wheels, mass: 1500, inertia: [800, 120, 800]}}
joints:
  - {{name: ja, type: general, dofs: [ty, tz, rx, rz], parent: track, child: ws1, q0: [0, {z0}, 0, 0]}}
  - {{name: jw, type: revolute, axis: y, parent: ws1, child: wheels, v0: ["${{speed / {R0}}}"]}}
forces:
  - {{name: gravity, type: gravity, g: [0, 0, -9.81]}}
  - {{name: load, type: prescribed_load, marker: ws1, force: [0, 0, -100000]}}
  - {{name: guide, type: bushing, from: track, to: ws1, stiffness: [0, 1.0e6, 0], damping: [0, 0, 0], rotational_stiffness: [0, 0, 1.0e6], rotational_damping: [0, 0, 0]}}
  - name: kick_ws1
    type: prescribed_load
    marker: ws1
    force: [0, "${{kick}}", 0]
    time: {{law: table, points: [[0, 0], [0.1, 0], [0.11, 1], [0.19, 1], [0.2, 0], [1, 0]]}}
  - {{name: contact, type: wheel_rail_contact, wheelset: wheels, track: track, wheel: "{w}", rail: "{r}", gauge: {g}, inclination: 0, rolling_radius: {R0}, normal: hertz, tangential: kalker_linear}}
outputs:
  sample_rate: 200
  channels: ["*"]
scenario:
  t_end: 1.0
  static_equilibrium: true
"#,
            g = gauge()
        );
        let dir = tmp("model");
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("restrained_wheelset.yaml");
        let part = dir.join(format!("restrained_wheelset.{}.part", std::process::id()));
        std::fs::write(&part, yaml).unwrap();
        std::fs::rename(&part, &path).unwrap();
        path
    })
    .clone()
}

fn model_arg() -> String {
    model_file().display().to_string()
}

// ---- argument validation -------------------------------------------------------------------

fn err_of(argv: &[&str]) -> String {
    let a = args(argv);
    let e = run_stability(&a).expect_err("bad arguments must fail");
    e.to_string()
}

#[test]
fn speed_lists_are_parsed() {
    assert_eq!(
        parse_speeds("50:80:10").unwrap(),
        vec![50.0, 60.0, 70.0, 80.0]
    );
    assert_eq!(
        parse_speeds("80:50:10").unwrap(),
        vec![80.0, 70.0, 60.0, 50.0]
    );
    assert_eq!(parse_speeds("50:75:10").unwrap(), vec![50.0, 60.0, 70.0]);
    assert_eq!(
        parse_speeds("100, 150,200").unwrap(),
        vec![100.0, 150.0, 200.0]
    );
    assert_eq!(parse_speeds("120").unwrap(), vec![120.0]);
}

#[test]
fn bad_arguments_are_refused() {
    let m = model_arg();
    let out = tmp("bad").display().to_string();
    let base = |extra: &[&'static str]| {
        let mut v: Vec<String> = vec![m.clone(), "--out".into(), out.clone()];
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let err = |extra: &[&'static str]| {
        let v = base(extra);
        err_of(&v.iter().map(String::as_str).collect::<Vec<_>>())
    };
    let e = err(&["--method", "eigen", "--speeds", "-50:300:10"]);
    assert!(e.contains("positive"), "{e}");
    let e = err(&["--method", "eigen", "--speeds", "0,100"]);
    assert!(e.contains("positive"), "{e}");
    let e = err(&["--method", "eigen", "--speeds", ""]);
    assert!(e.contains("no speeds"), "{e}");
    let e = err(&["--method", "eigen", "--speeds", " , "]);
    assert!(e.contains("no speeds"), "{e}");
    let e = err(&["--method", "eigen"]);
    assert!(e.contains("needs --speeds"), "{e}");
    let e = err(&["--method", "eigen", "--speeds", "50:300:0"]);
    assert!(e.contains("step"), "{e}");
    let e = err(&["--method", "eigen", "--speeds", "50:x:10"]);
    assert!(e.contains("not a number"), "{e}");
    let e = err(&["--method", "ramp", "--from", "50", "--to", "300"]);
    assert!(e.contains("must be above"), "{e}");
    let e = err(&["--method", "ramp", "--from", "100", "--to", "100"]);
    assert!(e.contains("must be above"), "{e}");
    let e = err(&["--method", "ramp", "--from", "300", "--to", "-5"]);
    assert!(e.contains("positive"), "{e}");
    let e = err(&[
        "--method", "ramp", "--from", "300", "--to", "50", "--decel", "0",
    ]);
    assert!(e.contains("--decel"), "{e}");
    let e = err(&["--method", "ramp", "--to", "50"]);
    assert!(e.contains("--from"), "{e}");
    let e = err(&[
        "--method",
        "bifurcation",
        "--speeds",
        "300:100:20",
        "--duration",
        "-1",
    ]);
    assert!(e.contains("--duration"), "{e}");
    let e = err(&["--method", "eigen", "--speeds", "100", "--follow"]);
    assert!(e.contains("--follow is for --method bifurcation"), "{e}");
    let e = err(&["--method", "modal", "--speeds", "100"]);
    assert!(e.contains("unknown"), "{e}");
    // a missing model file
    let e = err_of(&[&profile("../simple/does_not_exist.yaml"), "--speeds", "100"]);
    assert!(e.contains("cannot read"), "{e}");
}

// ---- the methods on the small model --------------------------------------------------------

#[test]
fn eigen_critical_speed_matches_critical_speed_linear() {
    let m = model_arg();
    let out = tmp("eigen");
    let a = args(&[
        &m,
        "--method",
        "eigen",
        "--speeds",
        "100:500:100",
        "--out",
        out.to_str().unwrap(),
    ]);
    let StabilityResult::Eigen(r) = compute(&a).unwrap() else {
        panic!("not an eigen result")
    };
    for s in &r.modes {
        println!(
            "{:>6.1} km/h: Re {:+.4} 1/s, {:.3} Hz, ζ = {:+.5}",
            s.speed_kmh, s.real_part, s.frequency_hz, s.damping_ratio
        );
    }
    let vc = r.critical_speed_kmh.expect("a critical speed in the range");
    println!("critical speed {vc:.2} km/h");
    // the bracket of the table
    let lo = r
        .modes
        .iter()
        .filter(|s| s.real_part < 0.0 && s.speed_kmh < vc)
        .map(|s| s.speed_kmh)
        .fold(0.0, f64::max);
    let hi = r
        .modes
        .iter()
        .filter(|s| s.real_part >= 0.0)
        .map(|s| s.speed_kmh)
        .fold(f64::INFINITY, f64::min);
    assert!(lo < vc && vc < hi, "{lo} < {vc} < {hi}");
    // the same search directly on the model
    let reg = Registry::builtin();
    let path = model_file();
    let build = |v: f64| {
        let model = embers_framework::model::load(
            &path,
            &[
                format!("parameters.speed_kmh={}", v * 3.6),
                "parameters.irregularity_scale=0".into(),
            ],
            &reg,
        )?;
        let mut sys = MultibodySystem::new(&model);
        let mut y = model.y0.clone();
        static_equilibrium(&mut sys, 0.0, &mut y, &EquilibriumOptions::default())?;
        Ok((model, y))
    };
    let direct = stability::critical_speed_linear(build, lo / 3.6, hi / 3.6, 0.5 / 3.6).unwrap();
    assert!(
        (direct * 3.6 - vc).abs() < 1e-9,
        "direct {} vs command {vc}",
        direct * 3.6
    );
    // and the files: PNG and manifest; --json summary keys
    run_stability(&a).unwrap();
    assert!(out.join("damping_ratio.png").exists());
    let man: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(man["method"], "eigen");
    let res = &man["results"];
    assert_eq!(res["speed_kmh"].as_array().unwrap().len(), r.modes.len());
    assert_eq!(
        res["damping_ratio"].as_array().unwrap().len(),
        r.modes.len()
    );
    assert_eq!(res["frequency_hz"].as_array().unwrap().len(), r.modes.len());
    assert!((res["critical_speed_kmh"].as_f64().unwrap() - vc).abs() < 1e-5);
}

#[test]
fn ramp_and_bifurcation_run_on_the_small_model() {
    let m = model_arg();
    // stable range (linear critical speed ≈ 307 km/h): the kick's response decays; a fast ramp
    // (10 m/s²) keeps the run short. (Above the critical speed this flangeless wheelset has no
    // limit cycle: the flange of a real profile is needed for one.)
    let out = tmp("ramp");
    let a = args(&[
        &m,
        "--method",
        "ramp",
        "--from",
        "250",
        "--to",
        "150",
        "--decel",
        "10",
        "--window",
        "0.5",
        "--kick",
        "20000",
        "--out",
        out.to_str().unwrap(),
    ]);
    run_stability(&a).unwrap();
    let StabilityResult::Ramp(r) = compute(&a).unwrap() else {
        panic!("not a ramp result")
    };
    let ymax = r.y_mm.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    println!(
        "ramp: {} samples, critical {:?} ({:?}), max |y| {ymax:.4} mm, final amplitude {:.4} mm",
        r.speed_kmh.len(),
        r.critical_speed_kmh,
        r.note,
        r.amplitude_mm.last().unwrap()
    );
    assert!((r.speed_kmh[0] - 250.0).abs() < 1e-9);
    assert!((r.speed_kmh.last().unwrap() - 150.0).abs() < 0.1);
    assert!(out.join("ramp.csv").exists() && out.join("ramp.png").exists());
    // the kick moves the wheelset by millimetres, the motion decays: no limit cycle
    assert!(ymax > 1.0, "{ymax}");
    assert!(*r.amplitude_mm.last().unwrap() < 0.1 * ymax);
    assert!(r.critical_speed_kmh.is_none());
    assert!(
        r.note.as_deref().unwrap().contains("stable"),
        "{:?}",
        r.note
    );
    let csv = std::fs::read_to_string(out.join("ramp.csv")).unwrap();
    assert_eq!(csv.lines().count(), r.speed_kmh.len() + 1);

    let out = tmp("bifurcation");
    let a = args(&[
        &m,
        "--method",
        "bifurcation",
        "--speeds",
        "150,100",
        "--duration",
        "2.0",
        "--window",
        "0.6",
        "--out",
        out.to_str().unwrap(),
    ]);
    run_stability(&a).unwrap();
    let man: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    let amp = man["results"]["amplitude_mm"].as_array().unwrap();
    let trend = man["results"]["trend"].as_array().unwrap();
    println!("bifurcation amplitudes {amp:?}, trends {trend:?}");
    assert_eq!(amp.len(), 2);
    assert!(out.join("bifurcation.png").exists());
    // below the linear critical speed the eigenvalues are damped: the kick's response decays
    // (window 0.6 s ≥ one kinematic period at 100 km/h, 16.5 m / 27.8 m/s)
    for r in trend {
        assert!(
            r.as_f64().unwrap() < embers_railway::vehicle::cli::SETTLED,
            "{trend:?}"
        );
    }
}

/// A vehicle whose longitudinal motion rests on the creep forces alone (the coach's carbody) has
/// no static equilibrium on a decelerating frame: the ramp must start from the steady rolling at
/// its start speed (before the fix: "static equilibrium not found" at the body's x velocity).
/// Nor does the frame's deceleration slow such a vehicle down: nothing pulls it back, so it coasts
/// on at the start speed (the coach did so in session 9, at 400 km/h through a "ramp" to
/// 100 km/h). The ramp refuses that, and with the deceleration applied to the bodies (gravity
/// with g_x = accel, a brake torque on the spin) the wheelset follows the frame down to the end
/// speed.
#[test]
fn ramp_starts_a_longitudinally_free_wheelset_from_the_steady_rolling() {
    let text = std::fs::read_to_string(model_file()).unwrap();
    let free = text
        .replace("dofs: [ty, tz, rx, rz]", "dofs: [tx, ty, tz, rx, rz]")
        .replace("q0: [0, ", "q0: [0, 0, ");
    assert_ne!(free, text);
    // the field decelerates the bodies, a brake torque I_y·accel/r0 the wheels' spin (without it
    // the creep forces would slow the spin and push the wheelset forward)
    let braked = free.replace(
        "g: [0, 0, -9.81]}",
        &format!(
            "g: [\"${{accel}}\", 0, -9.81]}}\n  - {{name: brake, type: prescribed_load, marker: \
             wheels, torque: [0, \"${{120 * accel / {R0}}}\", 0]}}"
        ),
    );
    assert_ne!(braked, free);
    let dir = tmp("free_x");
    std::fs::create_dir_all(&dir).unwrap();
    let ramp = |name: &str, yaml: &str| {
        let path = dir.join(format!("{name}.yaml"));
        std::fs::write(&path, yaml).unwrap();
        let out = tmp(&format!("{name}_ramp"));
        let a = args(&[
            path.to_str().unwrap(),
            "--method",
            "ramp",
            "--from",
            "250",
            "--to",
            "200",
            "--decel",
            "10",
            "--window",
            "0.5",
            "--out",
            out.to_str().unwrap(),
        ]);
        compute(&a)
    };
    let e = ramp("free_x_wheelset", &free).unwrap_err().to_string();
    println!("{e}");
    assert!(e.contains("did not follow its decelerating frame"), "{e}");
    let StabilityResult::Ramp(r) = ramp("braked_wheelset", &braked).unwrap() else {
        panic!("not a ramp result")
    };
    // the wheelset's own speed: the frame's 200 km/h at the end, up to the spin's creep lag
    let v_end = *r.speed_kmh.last().unwrap();
    println!("braked wheelset: {v_end:.3} km/h at the end");
    assert!((v_end - 200.0).abs() < 0.5, "{v_end}");
}

/// Above its critical speed the flangeless wheelset's oscillation grows until the wheel runs off
/// the crown (the contact element refuses it); that run is reported and the set goes on with the
/// next speed, its results written, and the command still ends with an error.
#[test]
fn bifurcation_reports_a_stopped_run_and_goes_on() {
    let m = model_arg();
    let out = tmp("bifurcation_stopped");
    let a = args(&[
        &m,
        "--method",
        "bifurcation",
        "--speeds",
        "450,150",
        "--duration",
        "1.0",
        "--window",
        "0.3",
        "--out",
        out.to_str().unwrap(),
    ]);
    let e = run_stability(&a).unwrap_err().to_string();
    assert!(
        e.contains("1 of 2 runs stopped") && e.contains("450"),
        "{e}"
    );
    let man: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    let res = &man["results"];
    let failed = res["failed"].as_array().unwrap();
    assert_eq!(failed.len(), 1);
    assert_eq!(failed[0]["speed_kmh"].as_f64(), Some(450.0));
    assert!(failed[0]["error"]
        .as_str()
        .unwrap()
        .contains("inside its rail"));
    let amp = res["amplitude_mm"].as_array().unwrap();
    assert!(
        amp[0].is_null() && amp[1].as_f64().unwrap().is_finite(),
        "{amp:?}"
    );
    let csv = std::fs::read_to_string(out.join("bifurcation.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert!(rows[0].ends_with(",0") && rows[1].ends_with(",1"), "{csv}");
}

/// Path following: the speeds run from the highest down, each run from the previous run's final
/// state moved onto the new speed's steady rolling; on the symmetric ideal track the steady
/// lateral displacement is zero, so the second run starts exactly where the first ended.
#[test]
fn follow_starts_each_run_from_the_previous_final_state() {
    let m = model_arg();
    let out = tmp("bifurcation_follow");
    let a = args(&[
        &m,
        "--method",
        "bifurcation",
        "--follow",
        "--speeds",
        "140,150",
        "--duration",
        "0.4",
        "--window",
        "0.1",
        "--out",
        out.to_str().unwrap(),
    ]);
    run_stability(&a).unwrap();
    let man: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(
        man["results"]["speed_kmh"],
        serde_json::json!([150.0, 140.0])
    );
    let series = |v: &str| -> Vec<f64> {
        let text = std::fs::read_to_string(out.join(format!("run_{v}kmh/timeseries.csv"))).unwrap();
        text.lines()
            .skip(1)
            .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
            .collect()
    };
    let (first, second) = (series("150"), series("140"));
    let (end, start) = (*first.last().unwrap(), second[0]);
    println!("follow: y at the end of 150 km/h {end:e} m, at the start of 140 km/h {start:e} m");
    // the kick's response is still millimetres at 0.4 s: a fresh start would be at 0
    assert!(end.abs() > 1e-4, "{end}");
    assert!((start - end).abs() < 1e-9, "{start} vs {end}");
}

/// Arguments for the shipped coach 60E1 1:40/1435 with geometry tables: `extra`, `--out`.
fn coach_args(extra: &[&str], out: &std::path::Path) -> StabilityArgs {
    let model = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../models/coach/coach_60E1_1to40_1435.yaml")
        .display()
        .to_string();
    let mut argv: Vec<String> = vec![model];
    argv.extend(extra.iter().map(|s| s.to_string()));
    argv.extend(["--out".to_string(), out.display().to_string()]);
    for n in 1..=4 {
        argv.extend([
            "--set".to_string(),
            format!("forces.contact_ws{n}.geometry=table"),
        ]);
    }
    args(&argv.iter().map(String::as_str).collect::<Vec<_>>())
}

/// The shipped coach decelerates with its frame in a ramp (gravity g_x = accel and the wheelsets'
/// brake torques of models/coach/make_models.py): wheelset 1's own speed at the end of a short
/// ramp is the end speed. Before the fix the coach coasted on at the start speed.
#[test]
fn coach_follows_its_decelerating_frame() {
    let a = coach_args(
        &[
            "--method",
            "ramp",
            "--from",
            "250",
            "--to",
            "200",
            "--decel",
            "5",
            "--kick",
            "0",
            "--set",
            "integrator.method=generalized_alpha",
            "--set",
            "integrator.h_fixed=1.0e-3",
            "--set",
            "integrator.rtol=0.1",
            "--set",
            "integrator.atol=1.0e-4",
        ],
        &tmp("coach_ramp"),
    );
    let StabilityResult::Ramp(r) = compute(&a).unwrap() else {
        panic!("not a ramp result")
    };
    let v_end = *r.speed_kmh.last().unwrap();
    println!("coach: wheelset 1 at {v_end:.3} km/h at the end of the ramp to 200 km/h");
    assert!((v_end - 200.0).abs() < 0.5, "{v_end}");
}

/// The two nonlinear methods on the shipped coach (60E1 1:40 / 1435, geometry tables, BDF): the
/// amplitude of the flange-contact limit cycle that a slow ramp passes through at 270–280 km/h
/// is the one the path-following constant-speed runs settle on at 275 km/h. Independent runs
/// (a decelerating run against constant-speed runs started from each other's final states)
/// agree only if the ramp is quasi-static and the vehicle really runs at the speed claimed; the
/// session-9 ramp, which coasted at its start speed, kept 7.8 mm at every "speed" where the
/// constant-speed runs give 6.8 mm at 275 km/h. About 6 min on one core: `--ignored`.
#[test]
#[ignore]
fn coach_ramp_and_path_following_agree() {
    let ramp = coach_args(
        &[
            "--method", "ramp", "--from", "300", "--to", "240", "--decel", "0.5",
        ],
        &tmp("coach_ramp_300"),
    );
    let StabilityResult::Ramp(r) = compute(&ramp).unwrap() else {
        panic!("not a ramp result")
    };
    let ramp_amp = r
        .speed_kmh
        .iter()
        .zip(&r.y_mm)
        .filter(|(v, _)| (270.0..=280.0).contains(*v))
        .fold(0.0f64, |m, (_, y)| m.max(y.abs()));
    let follow = coach_args(
        &[
            "--method",
            "bifurcation",
            "--follow",
            "--speeds",
            "300,275",
            "--duration",
            "8",
        ],
        &tmp("coach_follow_300"),
    );
    let StabilityResult::Bifurcation(b) = compute(&follow).unwrap() else {
        panic!("not a bifurcation result")
    };
    let follow_amp = b.amplitude_mm[1];
    println!(
        "coach 60E1 1:40/1435: ramp max |y| at 270-280 km/h {ramp_amp:.3} mm, path following \
         at 275 km/h {follow_amp:.3} mm (at 300: {:.3} mm)",
        b.amplitude_mm[0]
    );
    // the ramp crosses the band in 5.6 s at 0.5 m/s², during which the cycle's amplitude falls
    // by ≈ 0.1 mm per 10 km/h (6.84 at 275 against 7.16 mm at 300 km/h): 3 % covers that slope
    assert!(
        ramp_amp > 5.0,
        "no flange-contact cycle in the ramp: {ramp_amp} mm"
    );
    let rel = (ramp_amp - follow_amp).abs() / follow_amp;
    assert!(
        rel < 0.03,
        "ramp {ramp_amp} mm against path following {follow_amp} mm"
    );
}
