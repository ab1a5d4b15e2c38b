//! The rail side of the `wheel_rail_contact` element for an elastic track
//! (`WheelRailContact::compute_on_rails`, docs/track.md "Coupling to a vehicle run"): rail heads
//! displaced and moving beyond the track marker. References, each independent of the new path:
//! the same displacement given as an irregularity (the validated `RailOffsets` path), the same
//! relative motion given to the wheelset instead of the rail (Galilean invariance of the
//! creepages), and the balance of the loads on the rails against the wrenches.

use embers_framework::force::{ForceElement, ForceInput, ForceOutput, MarkerState, Wrench};
use embers_framework::math::{Matrix3, Vector3};
use embers_railway::contact::element::{
    BemOptions, CreepLaw, NormalStage, RailLoads, RailMotion, Settings, TableOptions,
    WheelRailContact,
};
use embers_railway::geometry::{ContactGeometry, ContactSearch, RailPose, TrackGeometry};
use embers_railway::profile::{rail_by_name, wheel_by_name};
use embers_railway::track::RailOffsets;
use std::sync::Arc;

/// rail offsets constant along the track
struct Constant([RailPose; 2]);
impl RailOffsets for Constant {
    fn at(&self, _s: f64) -> [RailPose; 2] {
        self.0
    }
}

/// a wheelset at lateral y, `approach` [m] below the rigid-constraint height, roll offset
/// `droll` from it, yaw, rolling at v [m/s] with lateral velocity vy
fn state(y: f64, approach: f64, droll: f64, yaw: f64, v: f64, vy: f64) -> MarkerState {
    let w = wheel_by_name("S1002").unwrap();
    let r = rail_by_name("60E1").unwrap();
    let geo = ContactGeometry::symmetric(TrackGeometry::default(), &w, &r).unwrap();
    let c = ContactSearch::default()
        .rigid(&geo, y, 0.0, &[RailPose::default(); 2])
        .unwrap();
    let (z, roll) = (c.pose.z - approach, c.pose.roll + droll);
    let (sp, cp) = yaw.sin_cos();
    let (sf, cf) = roll.sin_cos();
    let r = Matrix3::new(cp, -sp * cf, sp * sf, sp, cp * cf, -cp * sf, 0.0, sf, cf);
    MarkerState {
        p: Vector3::new(0.0, y, z),
        rot: r,
        v: Vector3::new(v, vy, 0.0),
        w: r * Vector3::new(0.0, 0.998 * v / 0.46, 0.0),
    }
}

fn run(
    el: &WheelRailContact,
    ws: MarkerState,
    rails: &RailMotion,
) -> ([Wrench; 2], RailLoads, Vec<f64>) {
    let markers = [ws, MarkerState::default()];
    let mut wrenches = [Wrench::default(); 2];
    let mut channels = vec![0.0; el.channel_names().len()];
    let mut z: [f64; 0] = [];
    let inp = ForceInput {
        t: 0.0,
        markers: &markers,
        z: &[],
        record: true,
    };
    let mut out = ForceOutput {
        wrenches: &mut wrenches,
        z_dot: &mut z,
        channels: &mut channels,
    };
    let mut loads = RailLoads::default();
    el.compute_on_rails(&inp, &mut out, rails, &mut loads);
    (wrenches, loads, channels)
}

fn stages() -> Vec<(&'static str, Settings)> {
    vec![
        ("online + Hertz + FASTSIM", Settings::default()),
        (
            "table + Hertz + FASTSIM",
            Settings {
                table: Some(TableOptions::default()),
                ..Settings::default()
            },
        ),
        (
            "online + BEM + exact",
            Settings {
                normal: NormalStage::Bem(BemOptions {
                    dx: 1e-3,
                    ds: 1e-3,
                    ..Default::default()
                }),
                law: CreepLaw::Exact,
                ..Settings::default()
            },
        ),
    ]
}

fn close(a: &[Wrench; 2], b: &[Wrench; 2], tol: f64) -> f64 {
    let scale = a[0].force.norm().max(1.0);
    let mut worst = 0.0f64;
    for k in 0..2 {
        worst = worst.max((a[k].force - b[k].force).norm() / scale);
        worst = worst.max((a[k].torque - b[k].torque).norm() / scale);
    }
    assert!(worst <= tol, "wrenches differ by {worst:e} of the load");
    worst
}

#[test]
fn a_displaced_rail_head_acts_as_the_same_irregularity() {
    // per side a different lateral, vertical and roll offset (0.3 mm, −0.2 mm, 1 mrad on the
    // left; −0.1 mm, 0.15 mm, −0.5 mrad on the right): as the rail motion's pose on ideal rails,
    // and as constant irregularities — the same forces on every stage. On top of an
    // irregularity the two add.
    let pose = [
        RailPose {
            dy: 3e-4,
            dz: -2e-4,
            roll: 1e-3,
        },
        RailPose {
            dy: -1e-4,
            dz: 1.5e-4,
            roll: -5e-4,
        },
    ];
    let ws = state(1.5e-3, 8e-5, 2e-5, 1e-3, 30.0, 0.02);
    for (what, s) in stages() {
        let moved = WheelRailContact::new(&s, [0, 1]).unwrap();
        let irr = WheelRailContact::new(
            &Settings {
                rails: Some(Arc::new(Constant(pose))),
                ..s.clone()
            },
            [0, 1],
        )
        .unwrap();
        let (wm, _, _) = run(
            &moved,
            ws.clone(),
            &RailMotion {
                pose,
                ..Default::default()
            },
        );
        let (wi, _, _) = run(&irr, ws.clone(), &RailMotion::default());
        assert!(
            wi[0].force.norm() > 1e4 && wi[0].force.norm() < 1e6,
            "{what}: {} N",
            wi[0].force.norm()
        );
        let e = close(&wm, &wi, 1e-12);
        // half as irregularity, half as motion
        let half = |p: RailPose| RailPose {
            dy: 0.5 * p.dy,
            dz: 0.5 * p.dz,
            roll: 0.5 * p.roll,
        };
        let both = WheelRailContact::new(
            &Settings {
                rails: Some(Arc::new(Constant(pose.map(half)))),
                ..s
            },
            [0, 1],
        )
        .unwrap();
        let (wb, _, _) = run(
            &both,
            ws.clone(),
            &RailMotion {
                pose: pose.map(half),
                ..Default::default()
            },
        );
        let e2 = close(&wb, &wi, 1e-9);
        eprintln!("{what}: motion vs irregularity {e:.1e}, half and half {e2:.1e}");
    }
}

#[test]
fn a_moving_rail_head_gives_the_creepages_of_the_opposite_wheel_motion() {
    // the rail heads moving (lateral 0.02 m/s, vertical −0.01 m/s, roll rate 0.05 rad/s on the
    // left; other values on the right) against rails at rest under a wheelset with the opposite
    // rigid velocity field about each rail's top (Galilean invariance): the same creepages and
    // forces. One side at a time, since the wheelset is one body.
    let rates = [
        RailPose {
            dy: 0.02,
            dz: -0.01,
            roll: 0.05,
        },
        RailPose {
            dy: -0.015,
            dz: 0.02,
            roll: -0.03,
        },
    ];
    for (what, s) in stages() {
        // a fresh element per evaluation: the BEM warm-starts from its previous solution,
        // which would make the two runs differ by the solver tolerance instead of round-off
        let fresh = |side: usize| {
            let sides = if side == 0 {
                embers_railway::contact::element::Sides::Left
            } else {
                embers_railway::contact::element::Sides::Right
            };
            WheelRailContact::new(&Settings { sides, ..s.clone() }, [0, 1]).unwrap()
        };
        for side in 0..2usize {
            let ws = state(1.0e-3, 8e-5, 2e-5, 1e-3, 30.0, 0.0);
            let rate = rates[side];
            let mut motion = RailMotion::default();
            motion.rate[side] = rate;
            let el = &fresh(side);
            let (wm, lm, _) = run(el, ws.clone(), &motion);
            // the top of that rail in the track frame, as the element places the rails
            let sigma = if side == 0 { 1.0 } else { -1.0 };
            let y_top = sigma * el.geometry.sides[side].rail_top;
            let top = Vector3::new(0.0, y_top, 0.0);
            let wx = Vector3::new(rate.roll, 0.0, 0.0);
            let mut wso = ws.clone();
            wso.v -= Vector3::new(0.0, rate.dy, rate.dz) + wx.cross(&(ws.p - top));
            wso.w -= wx;
            let (wo, lo, _) = run(&fresh(side), wso, &RailMotion::default());
            assert!(
                wo[0].force.norm() > 1e4 && wo[0].force.norm() < 1e6,
                "{what}: {} N",
                wo[0].force.norm()
            );
            let e = close(&wm, &wo, 1e-11);
            assert!((lm.force[side] - lo.force[side]).norm() < 1e-9 * lo.force[side].norm());
            eprintln!("{what}, side {side}: moving rail vs opposite wheel motion {e:.1e}");
        }
    }
}

#[test]
fn the_loads_on_the_rails_balance_the_wrenches() {
    // the rails' loads are the reaction of the wheelset's: Σ_sides force = −force on the
    // wheelset marker (track frame = world here); the moment about x of the track marker's
    // wrench = Σ_sides (M_x + (top × F)_x)
    for (what, s) in stages() {
        let el = WheelRailContact::new(&s, [0, 1]).unwrap();
        let ws = state(2.0e-3, 8e-5, 2e-5, 1e-3, 30.0, 0.03);
        let motion = RailMotion {
            pose: [
                RailPose {
                    dy: 1e-4,
                    dz: 0.0,
                    roll: 5e-4,
                },
                RailPose::default(),
            ],
            rate: [
                RailPose {
                    dy: 0.01,
                    dz: 0.0,
                    roll: 0.02,
                },
                RailPose::default(),
            ],
        };
        let (w, l, _) = run(&el, ws, &motion);
        let total = l.force[0] + l.force[1];
        assert!(
            (total + w[0].force).norm() < 1e-9 * w[0].force.norm(),
            "{what}: {total:?} vs {:?}",
            w[0].force
        );
        let mut mx = 0.0;
        for side in 0..2 {
            let sigma = if side == 0 { 1.0 } else { -1.0 };
            let top = Vector3::new(0.0, sigma * el.geometry.sides[side].rail_top, 0.0);
            mx += l.moment_x[side] + top.cross(&l.force[side]).x;
        }
        assert!(
            (mx - w[1].torque.x).abs() < 1e-9 * w[1].torque.norm().max(1.0),
            "{what}: {mx} vs {}",
            w[1].torque.x
        );
        eprintln!(
            "{what}: left rail {:?} N, M_x {:.1} N m; right {:?} N, M_x {:.1} N m",
            l.force[0], l.moment_x[0], l.force[1], l.moment_x[1]
        );
    }
}

#[test]
fn an_element_without_rail_motion_is_unchanged() {
    // `compute` and `compute_on_rails` with zero motion give the same wrenches and channels
    let ws = state(1.5e-3, 8e-5, 2e-5, 1e-3, 30.0, 0.02);
    for (what, s) in stages() {
        let el = WheelRailContact::new(&s, [0, 1]).unwrap();
        let markers = [ws.clone(), MarkerState::default()];
        let mut wrenches = [Wrench::default(); 2];
        let mut channels = vec![0.0; el.channel_names().len()];
        let mut z: [f64; 0] = [];
        el.compute(
            &ForceInput {
                t: 0.0,
                markers: &markers,
                z: &[],
                record: true,
            },
            &mut ForceOutput {
                wrenches: &mut wrenches,
                z_dot: &mut z,
                channels: &mut channels,
            },
        );
        let (w2, _, c2) = run(
            &WheelRailContact::new(&s, [0, 1]).unwrap(),
            ws.clone(),
            &RailMotion::default(),
        );
        assert_eq!(close(&wrenches, &w2, 0.0), 0.0, "{what}");
        assert_eq!(channels, c2, "{what}");
    }
}
