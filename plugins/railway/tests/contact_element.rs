//! The `wheel_rail_contact` force element (contact search → Hertz → creep law) against the
//! stand-alone stages, evaluated at prescribed wheelset motions, and in a time simulation.
//!
//! Expected values come from the geometry module (`ContactSearch`, tested in
//! geometry_validation.rs against EN 15302 and published tables), the stand-alone Hertz and creep
//! solvers (contact_normal.rs / contact_tangential.rs: Johnson 1985, Kalker 1990 Table E.3, CONTACT
//! reference outputs) and the rigid-body kinematics written out here — never from the element.

use embers_framework::force::{
    evaluate, ForceElement, ForceInput, ForceOutput, MarkerState, Wrench,
};
use embers_framework::math::{Matrix3, Vector3};
use embers_railway::contact::element::{
    CreepLaw, NormalStage, Settings, Sides, WheelRailContact, CHANNELS,
};
use embers_railway::contact::fastsim::Fastsim;
use embers_railway::contact::kalker_linear::creep_coefficients;
use embers_railway::contact::polach::Polach;
use embers_railway::contact::{hertz, Creepage, Material};
use embers_railway::geometry::{
    ContactGeometry, ContactPoint, ContactSearch, RailPose, TrackGeometry, WheelsetContact,
};
use embers_railway::profile::{rail_by_name, wheel_by_name};

mod alloc_counter;
use alloc_counter::ALLOCS;

const DZ: f64 = 6.0e-5; // lowering of the wheelset below the touching position [m]

fn geometry() -> ContactGeometry {
    let w = wheel_by_name("S1002").unwrap();
    let r = rail_by_name("60E1").unwrap();
    ContactGeometry::symmetric(TrackGeometry::default(), &w, &r).unwrap()
}

/// rigid (both wheels touching) pose at lateral displacement y
fn touching(geo: &ContactGeometry, y: f64) -> WheelsetContact {
    ContactSearch::default()
        .rigid(geo, y, 0.0, &[RailPose::default(); 2])
        .unwrap()
}

fn material() -> Material {
    Material::from_young(2.1e11, 0.28).unwrap()
}

/// Hertz curvatures by their definition (rail straight along the track), no clamping
fn curvatures(cp: &ContactPoint) -> (f64, f64) {
    let a = 0.5 * cp.wheel_curv_long;
    let b = 0.5 * (cp.wheel_curv_lat + cp.rail_curv_lat);
    assert!(
        a > 1e-3 && b > embers_railway::contact::element::B_MIN,
        "the test geometry must not hit the element's curvature floor (A = {a}, B = {b})"
    );
    (a, b)
}

/// axes of a wheelset with roll φ and yaw ψ: R = Rz(ψ) Rx(φ)
fn axes(roll: f64, yaw: f64) -> Matrix3<f64> {
    let (sp, cp) = yaw.sin_cos();
    let (sf, cf) = roll.sin_cos();
    Matrix3::new(cp, -sp * cf, sp * sf, sp, cp * cf, -cp * sf, 0.0, sf, cf)
}

struct Eval {
    wrenches: [Wrench; 2],
    channels: Vec<f64>,
    potential: f64,
    dissipated: f64,
}

fn run(el: &WheelRailContact, ws: MarkerState) -> Eval {
    try_run(el, ws, 0.0, "contact").unwrap()
}

/// One evaluation of `el` (named `name`) at time `t` [s], the error of the framework's
/// `evaluate` passed on.
fn try_run(el: &WheelRailContact, ws: MarkerState, t: f64, name: &str) -> Result<Eval, String> {
    let markers = [ws, MarkerState::default()];
    let mut wrenches = [Wrench::default(); 2];
    let mut channels = vec![0.0; el.channel_names().len()];
    let mut z: [f64; 0] = [];
    let inp = ForceInput {
        t,
        markers: &markers,
        z: &[],
        record: true,
    };
    let mut out = ForceOutput {
        wrenches: &mut wrenches,
        z_dot: &mut z,
        channels: &mut channels,
    };
    let e = evaluate(name, el, &inp, &mut out)?;
    Ok(Eval {
        wrenches,
        channels,
        potential: e.potential,
        dissipated: e.dissipated,
    })
}

fn ch(el: &WheelRailContact, e: &Eval, side: &str, name: &str) -> f64 {
    let n = format!("{side}.{name}");
    let i = el
        .channel_names()
        .iter()
        .position(|c| *c == n)
        .unwrap_or_else(|| panic!("no channel {n}"));
    e.channels[i]
}

/// The element with the point-contact Hertz stage (`normal: hertz_point`): Hertz at each gap
/// minimum with the curvatures there, which the stand-alone references below compute; the
/// region law (`normal: hertz`, the default) is tested against them in contact_regions.rs.
fn element(law: CreepLaw) -> WheelRailContact {
    WheelRailContact::new(
        &Settings {
            law,
            normal: NormalStage::HertzPoint,
            ..Settings::default()
        },
        [0, 1],
    )
    .unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn static_load_is_the_hertz_force_of_the_geometry() {
    // A wheelset at the centred position, lowered by DZ below first contact: each wheel's normal
    // approach is DZ·cos δ (δ the contact angle), the normal force Hertz's F(δ) for the profile
    // curvatures at the contact point (Johnson 1985 §4.2; stand-alone solver, contact_normal.rs),
    // the vertical force sum 2·Fn·cos δ, the lateral sum zero (symmetry).
    let geo = geometry();
    let wc = touching(&geo, 0.0);
    let cp = *wc.wheels[0].primary().unwrap();
    let (a, b) = curvatures(&cp);
    let approach = DZ * cp.contact_angle.cos();
    let h = hertz::from_approach(a, b, approach, &material()).unwrap();
    let el = element(CreepLaw::Fastsim(Fastsim::default()));
    let ws = MarkerState {
        p: Vector3::new(0.0, 0.0, wc.pose.z - DZ),
        ..Default::default()
    };
    let e = run(&el, ws);
    let (fl, fr) = (ch(&el, &e, "left", "fn"), ch(&el, &e, "right", "fn"));
    let fz = e.wrenches[0].force.z;
    println!(
        "centred, lowered {DZ} m: δ_c = {:.4} rad, A = {a:.4}, B = {b:.4} 1/m, approach {approach:.4e} m → Hertz Fn = {:.2} N, element {fl:.2} / {fr:.2} N; Fz = {fz:.2} N vs 2 Fn cos δ = {:.2} N; p0 {:.1} MPa",
        cp.contact_angle,
        h.force,
        2.0 * h.force * cp.contact_angle.cos(),
        h.p_max * 1e-6
    );
    assert!(rel(fl, h.force) < 1e-5 && rel(fr, h.force) < 1e-5);
    assert!(rel(ch(&el, &e, "left", "pmax"), h.p_max) < 1e-5);
    assert!(rel(fz, 2.0 * h.force * cp.contact_angle.cos()) < 1e-5);
    assert!(
        e.wrenches[0].force.y.abs() < 1e-6 * h.force
            && e.wrenches[0].force.x.abs() < 1e-6 * h.force
    );
    // at rest: no creepage, no creep force, no dissipation
    assert!(
        ch(&el, &e, "left", "fx").abs() < 1e-9
            && ch(&el, &e, "left", "fy").abs() < 1e-9
            && e.dissipated.abs() < 1e-9
    );
    // action = reaction, and the moments balance about the world origin
    let f = e.wrenches[0].force + e.wrenches[1].force;
    let p_ws = Vector3::new(0.0, 0.0, wc.pose.z - DZ);
    let m = p_ws.cross(&e.wrenches[0].force) + e.wrenches[0].torque + e.wrenches[1].torque;
    assert!(
        f.norm() < 1e-9 * h.force && m.norm() < 1e-9 * h.force,
        "{f} {m}"
    );
    // potential energy = ∫₀^δ F dδ' per wheel, by Simpson's rule over the stand-alone Hertz law
    let n = 200;
    let mut s = 0.0;
    for k in 0..=n {
        let d = approach * k as f64 / n as f64;
        let fk = if k == 0 {
            0.0
        } else {
            hertz::from_approach(a, b, d, &material()).unwrap().force
        };
        s += fk
            * if k == 0 || k == n {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
    }
    let w = 2.0 * s * approach / (3.0 * n as f64);
    println!("potential {:.6e} J vs 2 ∫F dδ = {w:.6e} J", e.potential);
    assert!(rel(e.potential, w) < 1e-4);
    // the normal force is conservative: −∂V/∂z = Fz (central difference of the reported potential)
    let hz = 1e-8;
    let pot = |z: f64| {
        run(
            &el,
            MarkerState {
                p: Vector3::new(0.0, 0.0, z),
                ..Default::default()
            },
        )
        .potential
    };
    let dvdz = (pot(wc.pose.z - DZ + hz) - pot(wc.pose.z - DZ - hz)) / (2.0 * hz);
    println!("−dV/dz = {:.2} N vs Fz = {fz:.2} N", -dvdz);
    assert!(rel(-dvdz, fz) < 1e-4);
    // lifted 0.1 mm above the rails: nothing
    let e = run(
        &el,
        MarkerState {
            p: Vector3::new(0.0, 0.0, wc.pose.z + DZ),
            ..Default::default()
        },
    );
    assert!(e.wrenches[0].force.norm() == 0.0 && e.potential == 0.0);
}

#[test]
fn longitudinal_creepage_gives_the_stand_alone_creep_force() {
    // Centred wheelset lowered by DZ, running at V = 10 m/s and spinning 0.1 % faster than
    // rolling at the contact radius (traction). Creepages from rigid-body kinematics of the wheel
    // material point at the contact point, v + ω × (p_c − p_axle) (rail at rest), divided by the
    // documented regularised speed √(V² + v_min²); the forces on the wheel must be those of the
    // stand-alone FASTSIM (Kalker 1982), Polach (2005) and linear theory (Kalker 1967, Fx = −G a b C11 ξ) for the
    // Hertz ellipse at the same Fn; Fx > 0 (traction pulls the wheel forward).
    let geo = geometry();
    let wc = touching(&geo, 0.0);
    let mat = material();
    let (v, eps, v_min) = (10.0f64, 1e-3, 0.1f64);
    let vr = (v * v + v_min * v_min).sqrt();
    for law in ["fastsim", "polach", "kalker_linear"] {
        let el = element(match law {
            "fastsim" => CreepLaw::Fastsim(Fastsim::default()),
            "polach" => CreepLaw::Polach(Polach::default()),
            _ => CreepLaw::KalkerLinear,
        });
        let cp0 = *wc.wheels[0].primary().unwrap();
        let omega = (1.0 + eps) * v / cp0.rolling_radius;
        let ws = MarkerState {
            p: Vector3::new(0.0, 0.0, wc.pose.z - DZ),
            v: Vector3::new(v, 0.0, 0.0),
            w: Vector3::new(0.0, omega, 0.0),
            ..Default::default()
        };
        let e = run(&el, ws);
        let mut fx_sum = 0.0;
        for (side, name) in [(0, "left"), (1, "right")] {
            let cp = *wc.wheels[side].primary().unwrap();
            let (a, b) = curvatures(&cp);
            let h = hertz::from_approach(a, b, DZ * cp.contact_angle.cos(), &mat).unwrap();
            let d = Vector3::new(cp.position[0], cp.position[1], cp.position[2] - wc.pose.z);
            let dv = Vector3::new(v, 0.0, 0.0) + Vector3::new(0.0, omega, 0.0).cross(&d);
            let n = Vector3::from(cp.normal);
            let yc = n.cross(&Vector3::x());
            let c = Creepage {
                xi: dv.x / vr,
                eta: dv.dot(&yc) / vr,
                phi: omega * n.y / vr,
            };
            let fx = match law {
                "fastsim" => {
                    Fastsim::default()
                        .solve_hertz(h.a, h.b, h.force, &c, 0.35, &mat)
                        .unwrap()
                        .fx
                }
                "polach" => {
                    Polach::default()
                        .forces(h.a, h.b, h.force, &c, 0.35, vr, &mat)
                        .unwrap()
                        .0
                }
                _ => {
                    -mat.shear_modulus
                        * h.a
                        * h.b
                        * creep_coefficients(h.a / h.b, mat.poisson)[0]
                        * c.xi
                }
            };
            let got = ch(&el, &e, name, "fx");
            println!(
                "{law} {name}: ξ = {:.4e} (element {:.4e}), φ = {:.4} 1/m, a = {:.2} mm, b = {:.2} mm, Fn = {:.0} N: Fx = {fx:.2} N, element {got:.2} N",
                c.xi,
                ch(&el, &e, name, "xi"),
                c.phi,
                h.a * 1e3,
                h.b * 1e3,
                h.force
            );
            assert!(
                (c.xi + eps * v / vr).abs() < 1e-9,
                "the contact point lies below the axle"
            );
            assert!(
                rel(ch(&el, &e, name, "xi"), c.xi) < 1e-6
                    && (ch(&el, &e, name, "phi") - c.phi).abs() < 1e-6 * c.phi.abs().max(1.0)
            );
            assert!(fx > 0.0 && rel(got, fx) < 1e-5);
            fx_sum += fx;
        }
        assert!(rel(e.wrenches[0].force.x, fx_sum) < 1e-5);
        // traction: the wheel slips backwards against a forward force, −F·Δv > 0
        assert!(e.dissipated > 0.0);
    }
}

#[test]
fn lateral_displacement_gives_a_restoring_gravitational_force() {
    // Wheelset displaced 3 mm to the left at its rigid-contact roll, lowered by DZ, at rest: the
    // left contact angle grows and the right one shrinks, so the lateral components of the normal
    // forces, −Fn_L sin δ_L + Fn_R sin δ_R, push the wheelset back to the centre — the
    // "gravitational stiffness" (Wickens 1965, "The dynamics of railway vehicles on straight track:
    // fundamental considerations of lateral stability", Proc. IMechE 180(3F); Iwnicki (ed.),
    // Handbook of Railway Vehicle Dynamics, 2006, ch. 7 and 9: K_gy ≈ W·λ/l₀ > 0 for coned or
    // worn wheels). Expected value from the geometry and the stand-alone Hertz law.
    let geo = geometry();
    let y = 3e-3;
    let wc = touching(&geo, y);
    let mat = material();
    let el = element(CreepLaw::Fastsim(Fastsim::default()));
    let ws = MarkerState {
        p: Vector3::new(0.0, y, wc.pose.z - DZ),
        rot: axes(wc.pose.roll, 0.0),
        ..Default::default()
    };
    let e = run(&el, ws);
    let mut fy = 0.0;
    let mut ang = [0.0; 2];
    for (side, name) in [(0, "left"), (1, "right")] {
        let cp = *wc.wheels[side].primary().unwrap();
        let (a, b) = curvatures(&cp);
        let h = hertz::from_approach(a, b, DZ * cp.contact_angle.cos(), &mat).unwrap();
        assert!(
            rel(ch(&el, &e, name, "fn"), h.force) < 1e-4,
            "{name}: {} vs {}",
            ch(&el, &e, name, "fn"),
            h.force
        );
        fy += h.force * cp.normal[1];
        ang[side] = cp.contact_angle;
    }
    println!("y = {y} m, roll {:.3e} rad: δ_L = {:.4}, δ_R = {:.4} rad; Fy = {:.1} N (expected {fy:.1} N)", wc.pose.roll, ang[0], ang[1], e.wrenches[0].force.y);
    assert!(ang[0] > ang[1]);
    assert!(fy < 0.0, "restoring");
    assert!(rel(e.wrenches[0].force.y, fy) < 1e-4);
    // mirrored displacement: mirrored force
    let ws = MarkerState {
        p: Vector3::new(0.0, -y, wc.pose.z - DZ),
        rot: axes(-wc.pose.roll, 0.0),
        ..Default::default()
    };
    let e2 = run(&el, ws);
    assert!(rel(-e2.wrenches[0].force.y, fy) < 1e-4);
}

#[test]
fn one_side_only_and_channel_names() {
    let el = WheelRailContact::new(
        &Settings {
            sides: Sides::Left,
            ..Settings::default()
        },
        [0, 1],
    )
    .unwrap();
    let names = el.channel_names();
    assert_eq!(names.len(), CHANNELS.len());
    assert!(names.iter().all(|n| n.starts_with("left.")));
    let geo = geometry();
    let wc = touching(&geo, 0.0);
    let e = run(
        &el,
        MarkerState {
            p: Vector3::new(0.0, 0.0, wc.pose.z - DZ),
            ..Default::default()
        },
    );
    // one wheel: a lateral force towards the track centre (−y) from the inclined normal
    assert!(e.wrenches[0].force.y < 0.0 && e.wrenches[0].force.z > 0.0);
}

#[test]
fn wheelset_on_a_moving_track_frame_runs() {
    // One wheelset (general joint ty, tz, rx, rz, ry under a track frame moving at 10 m/s), axle
    // load from gravity + a prescribed 100 kN, started at the static Hertz deflection and rolling
    // at V/r. After 0.2 s the wheel loads carry the axle load: Σ Fn cos δ = W (static
    // equilibrium, the vertical oscillation being small), the axle stays centred.
    let geo = geometry();
    let wc = touching(&geo, 0.0);
    let cp = *wc.wheels[0].primary().unwrap();
    let (a, b) = curvatures(&cp);
    let (m, g, p) = (1500.0, 9.81, 100e3);
    let w = m * g + p;
    let fn_static = 0.5 * w / cp.contact_angle.cos();
    let dz = hertz::from_curvatures(a, b, fn_static, &material())
        .unwrap()
        .approach
        / cp.contact_angle.cos();
    let (v, r) = (10.0, cp.rolling_radius);
    let yaml = format!(
        r#"
name: wheelset_on_track
frames:
  - {{name: track, type: moving, velocity: [{v}, 0, 0]}}
bodies:
  - {{name: ws, type: rigid, mass: {m}, inertia: [800.0, 120.0, 800.0]}}
joints:
  - {{name: j, type: general, dofs: [ty, tz, rx, rz, ry], parent: track, child: ws, q0: [0, {z0}, 0, 0, 0], v0: [0, 0, 0, 0, {om}]}}
forces:
  - {{name: gravity, type: gravity}}
  - {{name: load, type: prescribed_load, marker: ws, force: [0, 0, -{p}]}}
  - name: contact
    type: wheel_rail_contact
    wheelset: ws
    track: track
    side: both
    wheel: S1002
    rail: "60E1"
    gauge: 1.435
    inclination: "1:40"
    normal: hertz_point
    tangential: fastsim
    mu: 0.35
integrator: {{method: bdf, rtol: 1.0e-6, atol: 1.0e-9}}
outputs: {{sample_rate: 1000, channels: ["contact.*", "ws.q.*"]}}
scenario: {{t_end: 0.2}}
"#,
        z0 = wc.pose.z - dz,
        om = v / r
    );
    let registry = embers_framework::model::registry::Registry::builtin();
    let model = embers_framework::model::load_str(&yaml, "<contact_element>", &[], &registry)
        .unwrap_or_else(|e| panic!("{e}"));
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("contact_element_run");
    let opts = embers_framework::simulate::RunOptions {
        out_dir: dir,
        ..Default::default()
    };
    let (sum, rec) =
        embers_framework::simulate::run(&model, &opts).unwrap_or_else(|e| panic!("{e}"));
    let get = |n: &str| {
        sum.final_values
            .iter()
            .find(|(k, _)| k == n)
            .unwrap_or_else(|| panic!("no channel {n}: {:?}", rec.names))
            .1
    };
    let (fl, fr) = (get("contact.left.fn"), get("contact.right.fn"));
    println!(
        "t = {} s, {} steps: Fn = {fl:.0} / {fr:.0} N (static {fn_static:.0} N), ξ = {:.2e}, y = {:.2e} m, wall {:.2} s",
        sum.t_reached,
        sum.stats.steps,
        get("contact.left.xi"),
        get("ws.q.ty"),
        sum.wall_time_s
    );
    assert!((sum.t_reached - 0.2).abs() < 1e-9);
    assert!(rel(fl, fn_static) < 0.05 && rel(fr, fn_static) < 0.05);
    assert!(get("ws.q.ty").abs() < 1e-4);
}

#[test]
fn an_evaluation_allocates_nothing() {
    // the element is evaluated many times per time step: no heap allocation per evaluation
    // (counted by this test binary's global allocator, on this thread)
    let geo = geometry();
    let wc = touching(&geo, 3e-3);
    for law in [
        CreepLaw::Fastsim(Fastsim::default()),
        CreepLaw::Polach(Default::default()),
        CreepLaw::KalkerLinear,
    ] {
        let el = element(law);
        let ws = MarkerState {
            p: Vector3::new(0.0, 3e-3, wc.pose.z - DZ),
            rot: axes(wc.pose.roll, 2e-3),
            v: Vector3::new(20.0, 0.01, 0.0),
            w: Vector3::new(0.0, 20.0 / 0.46, 0.1),
        };
        let markers = [ws, MarkerState::default()];
        let mut wrenches = [Wrench::default(); 2];
        let mut channels = vec![0.0; el.channel_names().len()];
        let inp = ForceInput {
            t: 0.0,
            markers: &markers,
            z: &[],
            record: true,
        };
        let mut z: [f64; 0] = [];
        let mut out = ForceOutput {
            wrenches: &mut wrenches,
            z_dot: &mut z,
            channels: &mut channels,
        };
        let before = ALLOCS.with(|c| c.get());
        for _ in 0..10 {
            evaluate("contact", &el, &inp, &mut out).unwrap();
        }
        let n = ALLOCS.with(|c| c.get()) - before;
        assert_eq!(n, 0, "{n} allocations in 10 evaluations");
        assert!(out.wrenches[0].force.z > 0.0);
    }
}

#[test]
fn free_wheelset_oscillates_with_the_klingel_wavelength() {
    // A free wheelset (no suspension) displaced 1 mm runs in a kinematic (Klingel) oscillation of
    // wavelength L = 2π √(r0 l0 / λ) (Klingel 1883; Wickens 2003, Fundamentals of Rail Vehicle
    // Dynamics, §2.2; Iwnicki 2006 ch. 9), with λ = Δr/(2y) the conicity at that amplitude and l0 half
    // the lateral distance between the contact points, both from the geometry. Klingel's formula
    // is the kinematic limit (no inertia, no gravitational stiffness, constant conicity); the
    // gravitational stiffness shortens the wavelength and the S1002/60E1 conicity varies with the
    // amplitude, so we check 10 % (measured −7.7 %). The conicity is the rigid contact's, so
    // the element runs the point-contact Hertz stage (the region law spreads the load of the
    // flat S1002/60E1 gap near the centre and has a smaller effective Δr there).
    let geo = geometry();
    let y0 = 1e-3;
    let wc0 = touching(&geo, 0.0);
    let wc = touching(&geo, y0);
    let lam = wc.delta_r().unwrap() / (2.0 * y0);
    let (cl, cr) = (
        wc0.wheels[0].primary().unwrap(),
        wc0.wheels[1].primary().unwrap(),
    );
    let l0 = 0.5 * (cl.position[1] - cr.position[1]);
    let r0 = cl.rolling_radius;
    let klingel = 2.0 * std::f64::consts::PI * (r0 * l0 / lam).sqrt();
    let (a, b) = curvatures(cl);
    let (m, g, p) = (1500.0, 9.81, 100e3);
    let fn_static = 0.5 * (m * g + p) / cl.contact_angle.cos();
    let dz = hertz::from_curvatures(a, b, fn_static, &material())
        .unwrap()
        .approach
        / cl.contact_angle.cos();
    let v = 10.0;
    let t_end = 1.35 * klingel / v;
    let yaml = format!(
        r#"
frames:
  - {{name: track, type: moving, velocity: [{v}, 0, 0]}}
bodies:
  - {{name: ws, type: rigid, mass: {m}, inertia: [800.0, 120.0, 800.0]}}
joints:
  - {{name: j, type: general, dofs: [ty, tz, rx, rz, ry], parent: track, child: ws, q0: [{y0}, {z0}, {roll}, 0, 0], v0: [0, 0, 0, 0, {om}]}}
forces:
  - {{name: gravity, type: gravity}}
  - {{name: load, type: prescribed_load, marker: ws, force: [0, 0, -{p}]}}
  - {{name: contact, type: wheel_rail_contact, wheelset: ws, track: track, rail: "60E1", normal: hertz_point, tangential: fastsim}}
integrator: {{method: bdf, rtol: 1.0e-6, atol: 1.0e-9}}
outputs: {{sample_rate: 500, channels: ["ws.q.ty"]}}
scenario: {{t_end: {t_end}}}
"#,
        z0 = wc.pose.z - dz,
        roll = wc.pose.roll,
        om = v / r0
    );
    let registry = embers_framework::model::registry::Registry::builtin();
    let model = embers_framework::model::load_str(&yaml, "<klingel>", &[], &registry)
        .unwrap_or_else(|e| panic!("{e}"));
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("contact_element_klingel");
    let opts = embers_framework::simulate::RunOptions {
        out_dir: dir,
        ..Default::default()
    };
    let (sum, rec) =
        embers_framework::simulate::run(&model, &opts).unwrap_or_else(|e| panic!("{e}"));
    let y = &rec.values[0];
    // downward zero crossings of y(t)
    let mut cross = Vec::new();
    for i in 1..y.len() {
        if y[i - 1] > 0.0 && y[i] <= 0.0 {
            let s = y[i - 1] / (y[i - 1] - y[i]);
            cross.push(rec.t[i - 1] + s * (rec.t[i] - rec.t[i - 1]));
        }
    }
    let ymax = y.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    println!("λ = {lam:.4}, l0 = {l0:.4} m, r0 = {r0:.4} m: Klingel {klingel:.2} m; crossings {cross:?}, max |y| {ymax:.2e} m, wall {:.1} s", sum.wall_time_s);
    assert!(cross.len() >= 2, "no oscillation");
    let wl = (cross[cross.len() - 1] - cross[0]) / (cross.len() - 1) as f64 * v;
    println!(
        "wavelength {wl:.2} m vs Klingel {klingel:.2} m ({:+.1} %)",
        100.0 * (wl / klingel - 1.0)
    );
    assert!(rel(wl, klingel) < 0.1);
}

#[test]
fn bad_parameters_are_reported() {
    let base = "frames:\n  - {name: track, type: fixed}\nbodies:\n  - {name: ws, type: rigid, mass: 1500.0, inertia: [800.0, 120.0, 800.0]}\njoints:\n  - {name: j, type: general, dofs: [ty, tz, rx, rz, ry], parent: track, child: ws, q0: [0, 0.46, 0, 0, 0]}\nforces:\n  - {name: contact, type: wheel_rail_contact, wheelset: ws, track: track, EXTRA}\n";
    let registry = embers_framework::model::registry::Registry::builtin();
    let err = |extra: &str| match embers_framework::model::load_str(
        &base.replace("EXTRA", extra),
        "<bad>",
        &[],
        &registry,
    ) {
        Ok(_) => panic!("`{extra}` accepted"),
        Err(e) => e.to_string(),
    };
    let e = err("tangential: exact");
    assert!(
        e.contains("tangential") && e.contains("fastsim, polach, kalker_linear"),
        "{e}"
    );
    let e = err("rail: 60E1");
    assert!(e.contains("quote"), "{e}");
    let e = err("normal: bem");
    assert!(e.contains("normal") && e.contains("hertz"), "{e}");
    let e = err("mu: -0.1");
    assert!(e.contains("mu"), "{e}");
    let e = err("wheel: no_such_profile.txt");
    assert!(e.contains("no_such_profile"), "{e}");
    let e = err("side: middle");
    assert!(e.contains("side"), "{e}");
    // and the good one builds
    assert!(embers_framework::model::load_str(
        &base.replace("EXTRA", "side: left"),
        "<ok>",
        &[],
        &registry
    )
    .is_ok());
}

/// Run a wheelset on six free coordinates under a fixed track frame (no constraint does work)
/// for 0.1 s; returns (dissipated energy, worst |ΔE + W_diss − W_ext|) [J].
fn energy_run(y0: f64, yaw0: f64, spin: f64) -> (f64, f64) {
    let geo = geometry();
    let wc = touching(&geo, y0);
    let cl = *wc.wheels[0].primary().unwrap();
    let (m, p, v) = (1500.0, 100e3, 10.0);
    let yaml = format!(
        r#"
frames:
  - {{name: track, type: fixed}}
bodies:
  - {{name: ws, type: rigid, mass: {m}, inertia: [800.0, 120.0, 800.0]}}
joints:
  - {{name: j, type: general, dofs: [tx, ty, tz, rx, rz, ry], parent: track, child: ws, q0: [0, {y0}, {z0}, {roll}, {yaw0}, 0], v0: [{v}, 0, 0, 0, 0, {om}]}}
forces:
  - {{name: gravity, type: gravity}}
  - {{name: load, type: prescribed_load, marker: ws, force: [0, 0, -{p}]}}
  - {{name: contact, type: wheel_rail_contact, wheelset: ws, track: track, rail: "60E1", tangential: fastsim}}
integrator: {{method: bdf, rtol: 1.0e-8, atol: 1.0e-11}}
outputs: {{sample_rate: 10000, channels: ["energy.total", "power.*"]}}
scenario: {{t_end: 0.1}}
"#,
        z0 = wc.pose.z - 5e-5,
        roll = wc.pose.roll,
        om = spin * v / cl.rolling_radius
    );
    let registry = embers_framework::model::registry::Registry::builtin();
    let model = embers_framework::model::load_str(&yaml, "<energy>", &[], &registry)
        .unwrap_or_else(|e| panic!("{e}"));
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("contact_element_energy_{y0}_{spin}"));
    let opts = embers_framework::simulate::RunOptions {
        out_dir: dir,
        ..Default::default()
    };
    let (_, rec) = embers_framework::simulate::run(&model, &opts).unwrap_or_else(|e| panic!("{e}"));
    let col = |n: &str| &rec.values[rec.names.iter().position(|k| k == n).unwrap()];
    let (e, pd, pe) = (
        col("energy.total"),
        col("power.dissipated"),
        col("power.external"),
    );
    let (mut wd, mut we, mut worst) = (0.0, 0.0, 0.0f64);
    for i in 1..rec.t.len() {
        let dt = rec.t[i] - rec.t[i - 1];
        wd += 0.5 * (pd[i] + pd[i - 1]) * dt;
        we += 0.5 * (pe[i] + pe[i - 1]) * dt;
        worst = worst.max((e[i] - e[0] + wd - we).abs());
    }
    println!("y0 = {y0}, yaw0 = {yaw0}, spin ×{spin}: dissipated {wd:.4} J, external {we:.4} J, ΔE {:.4} J, worst imbalance {worst:.2e} J", e[e.len() - 1] - e[0]);
    (wd, worst)
}

#[test]
fn energy_balance_of_a_running_wheelset() {
    // d(T + V)/dt = P_ext − P_diss (engine docs, "Force elements") with the element's Hertz
    // potential (2/5)·Fn·δ and frictional power −F·Δv: centred wheelset spinning 0.1 % fast
    // (longitudinal creep and the spin of the coned treads dissipate), vertical contact oscillation
    // from a start 0.05 mm below first contact.
    let (wd, worst) = energy_run(0.0, 0.0, 1.001);
    assert!(wd > 0.0);
    assert!(
        worst < 5e-3 * wd,
        "imbalance {worst} J vs dissipated {wd} J"
    );
}

#[test]
#[ignore = "11 s; documents a known limitation (measured 4.2 % of the dissipated energy with the region law, 3.1 % with the point law)"]
fn energy_balance_with_lateral_motion() {
    // With lateral motion the contact point moves along the profiles and the Hertz constant
    // K(y) of F = K δ^{3/2} changes with it: (2/5)·Fn·δ is then not an exact potential of the
    // normal force (∂V/∂y ≠ −F_y by the term (2/5)(∂K/∂y)δ^{5/2}), the balance closes to a few per cent.
    // The region law (the default stage here) is in the same position: its strips' energy
    // ½∫k d_n² dl is exact for vertical motion only (the strips' stiffness and angle move
    // with y); measured 4.2 % against the point law's 3.1 %.
    let (wd, worst) = energy_run(1e-3, 1e-3, 1.0);
    assert!(wd > 0.0);
    assert!(
        worst < 0.05 * wd,
        "imbalance {worst} J vs dissipated {wd} J"
    );
}

#[test]
fn hertz_potential_is_exact_vertically_not_laterally() {
    // At y = 1 mm (rigid roll, lowered 0.05 mm): −∂V/∂z = Fz, but −∂V/∂y differs from Fy because
    // the contact point moves along the profiles with y and the Hertz constant K of F = K δ^{3/2}
    // (curvatures) and the contact angle change with it; (2/5)·Fn·δ is the exact potential only
    // for a fixed contact geometry. This is why the energy balance with lateral motion closes to
    // ≈ 3 % only (`energy_balance_with_lateral_motion`).
    let geo = geometry();
    let el = element(CreepLaw::Fastsim(Fastsim::default()));
    let wc = touching(&geo, 1e-3);
    let at = |y: f64, z: f64| {
        run(
            &el,
            MarkerState {
                p: Vector3::new(0.0, y, z),
                rot: axes(wc.pose.roll, 0.0),
                ..Default::default()
            },
        )
    };
    let (y, z) = (1e-3, wc.pose.z - 5e-5);
    let e = at(y, z);
    let h = 1e-7;
    let dvdy = (at(y + h, z).potential - at(y - h, z).potential) / (2.0 * h);
    let dvdz = (at(y, z + h).potential - at(y, z - h).potential) / (2.0 * h);
    let (fy, fz) = (e.wrenches[0].force.y, e.wrenches[0].force.z);
    println!(
        "Fy {fy:.3} N vs −∂V/∂y {:.3} N ({:+.1} %); Fz {fz:.3} N vs −∂V/∂z {:.3} N",
        -dvdy,
        100.0 * (-dvdy / fy - 1.0),
        -dvdz
    );
    assert!(rel(-dvdz, fz) < 1e-4);
    assert!(rel(-dvdy, fy) < 0.1 && fy < 0.0 && dvdy > 0.0);
}

/// A wheelset 2 mm inside its rails (a derailed one, or a state no step should reach) is an
/// error of the evaluation naming the element and the wheel, for both Hertz stages; 0.5 mm is
/// still elastic contact (`MAX_APPROACH` = 1 mm).
#[test]
fn a_wheel_deep_inside_its_rail_is_an_error() {
    let geo = geometry();
    let wc = touching(&geo, 0.0);
    for normal in [NormalStage::Hertz, NormalStage::HertzPoint] {
        let el = WheelRailContact::new(
            &Settings {
                normal,
                ..Settings::default()
            },
            [0, 1],
        )
        .unwrap();
        let eval = |dz: f64| {
            let ws = MarkerState {
                p: Vector3::new(0.0, 0.0, wc.pose.z - dz),
                ..Default::default()
            };
            try_run(&el, ws, 0.25, "contact_ws1")
        };
        assert!(eval(5e-4).is_ok());
        let Err(e) = eval(2e-3) else {
            panic!("2 mm inside the rail accepted")
        };
        println!("{e}");
        assert!(
            e.contains("contact_ws1") && e.contains("inside its rail") && e.contains("t = 0.25"),
            "{e}"
        );
    }
}

/// bad input: a track whose gauge puts the wheels beside the rails (1.70 m with a 1.360 m flange
/// back spacing) is refused when the element is built, with the reason and the parameters
#[test]
fn wheels_that_cannot_touch_the_rails_are_refused() {
    let mut s = Settings::default();
    s.track.gauge = 1.70;
    let e = WheelRailContact::new(&s, [0, 1])
        .err()
        .expect("must be refused");
    assert!(
        e.contains("centred wheelset") && e.contains("1.7"),
        "unexpected message: {e}"
    );
    // the standard track is accepted
    assert!(WheelRailContact::new(&Settings::default(), [0, 1]).is_ok());
}
