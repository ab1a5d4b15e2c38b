//! The stages of the `wheel_rail_contact` force element beyond online + Hertz (contact_element.rs):
//! the geometry table, rail offsets (irregularities), the detailed BEM + exact stage, and the
//! contact-map channels. References: the online path, the stand-alone Hertz solver, the
//! stand-alone FASTSIM, closed-form power balances — never the element path under test itself.

use embers_framework::force::{
    evaluate, ForceElement, ForceInput, ForceOutput, MarkerState, Wrench,
};
use embers_framework::math::{Matrix3, Vector3};
use embers_railway::contact::element::{
    BemOptions, CreepLaw, MapOptions, NormalStage, Settings, TableOptions, WheelRailContact,
};
use embers_railway::contact::fastsim::Fastsim;
use embers_railway::contact::polach::Polach;
use embers_railway::contact::{hertz, Creepage, Material};
use embers_railway::geometry::{
    ContactGeometry, ContactSearch, GeometryTable, RailPose, TrackGeometry, WheelsetContact,
};
use embers_railway::profile::{rail_by_name, wheel_by_name};
use embers_railway::track::RailOffsets;
use std::sync::Arc;

mod alloc_counter;
use alloc_counter::ALLOCS;

fn geometry() -> ContactGeometry {
    let w = wheel_by_name("S1002").unwrap();
    let r = rail_by_name("60E1").unwrap();
    ContactGeometry::symmetric(TrackGeometry::default(), &w, &r).unwrap()
}

fn touching(geo: &ContactGeometry, y: f64) -> WheelsetContact {
    ContactSearch::default()
        .rigid(geo, y, 0.0, &[RailPose::default(); 2])
        .unwrap()
}

fn material() -> Material {
    Material::from_young(2.1e11, 0.28).unwrap()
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
    names: Vec<String>,
    dissipated: f64,
}

impl Eval {
    fn ch(&self, n: &str) -> f64 {
        let i = self
            .names
            .iter()
            .position(|c| c == n)
            .unwrap_or_else(|| panic!("no channel {n}"));
        self.channels[i]
    }
}

fn run(el: &WheelRailContact, ws: MarkerState) -> Eval {
    run_recording(el, ws, true)
}

fn run_recording(el: &WheelRailContact, ws: MarkerState, record: bool) -> Eval {
    let markers = [ws, MarkerState::default()];
    let mut wrenches = [Wrench::default(); 2];
    let names = el.channel_names();
    let mut channels = vec![0.0; names.len()];
    let mut z: [f64; 0] = [];
    let inp = ForceInput {
        t: 0.0,
        markers: &markers,
        z: &[],
        record,
    };
    let mut out = ForceOutput {
        wrenches: &mut wrenches,
        z_dot: &mut z,
        channels: &mut channels,
    };
    let e = evaluate("contact", el, &inp, &mut out).unwrap();
    Eval {
        wrenches,
        channels,
        names,
        dissipated: e.dissipated,
    }
}

fn element(s: Settings) -> WheelRailContact {
    WheelRailContact::new(&s, [0, 1]).unwrap()
}

fn table_settings() -> Settings {
    Settings {
        table: Some(TableOptions::default()),
        ..Settings::default()
    }
}

fn detailed_settings(dx: f64) -> Settings {
    Settings {
        normal: NormalStage::Bem(BemOptions {
            dx,
            ds: dx,
            ..Default::default()
        }),
        law: CreepLaw::Exact,
        ..Settings::default()
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// a wheelset state at (y, z, roll, yaw) rolling at V with spin factor `spin` (ω = spin·V/r0)
/// and lateral velocity vy
fn state(y: f64, z: f64, roll: f64, yaw: f64, v: f64, spin: f64, vy: f64) -> MarkerState {
    let r = axes(roll, yaw);
    let om = spin * v / 0.46;
    MarkerState {
        p: Vector3::new(0.0, y, z),
        rot: r,
        v: Vector3::new(v, vy, 0.0),
        w: r * Vector3::new(0.0, om, 0.0),
    }
}

/// rail offsets constant along the track
struct Constant([RailPose; 2]);
impl RailOffsets for Constant {
    fn at(&self, _s: f64) -> [RailPose; 2] {
        self.0
    }
}

/// y positions (m) within half a table step of a contact jump: where the primary contact point
/// of either wheel moves by more than 1 mm along the wheel profile between two table rows
fn near_jump(t: &GeometryTable, y: f64) -> bool {
    (0..t.ny - 1).any(|i| {
        let (a, b) = (&t.rows[i], &t.rows[i + 1]);
        let jump = (0..2).any(|s| (a.wheel_s[s] - b.wheel_s[s]).abs() > 1e-3);
        jump && (y - a.y).abs() < 3.0 * t.dy + 1e-12 || jump && (y - b.y).abs() < 3.0 * t.dy + 1e-12
    })
}

#[test]
fn table_geometry_gives_the_online_normal_force() {
    // The table path's normal approach (first order in the deviation from the rigid constraint,
    // WheelRailContact::table_point) against the online contact search at the same pose, for
    // y ∈ [−6, 6] mm, lowerings of 50 and 80 µm below the rigid-constraint height (Fn 45–110 kN)
    // and roll deviations of 0, ±20 µrad (±15 µm at the contacts). Excluded: poses within three
    // table steps of a contact jump (interpolation smears it over a step) and poses where the
    // online search finds two patches on a wheel (the table keeps the primary contact only).
    let geo = geometry();
    let t0 = std::time::Instant::now();
    let tab = element(table_settings());
    let t_build = t0.elapsed();
    // the table holds contact points: compared with the point law online
    let online = element(Settings {
        normal: NormalStage::HertzPoint,
        ..Settings::default()
    });
    let table = tab.table.clone().unwrap();
    let (mut worst, mut n, mut skipped) = (0.0f64, 0, 0);
    let mut fn_range = (f64::INFINITY, 0.0f64);
    for k in -24..=24 {
        let y = k as f64 * 2.5e-4;
        if near_jump(&table, y) {
            skipped += 1;
            continue;
        }
        let wc = touching(&geo, y);
        for dz in [5e-5, 8e-5] {
            for dphi in [-2e-5, 0.0, 2e-5] {
                let ws = state(y, wc.pose.z - dz, wc.pose.roll + dphi, 0.0, 0.0, 0.0, 0.0);
                let two = (0..2).any(|s| {
                    let mut c = 0;
                    online.solve_side(s, &ws, &MarkerState::default(), |_| c += 1);
                    c > 1
                });
                if two {
                    skipped += 1;
                    continue;
                }
                let (a, b) = (run(&online, ws.clone()), run(&tab, ws));
                for s in ["left", "right"] {
                    let (fo, ft) = (a.ch(&format!("{s}.fn")), b.ch(&format!("{s}.fn")));
                    assert!(fo > 0.0, "{s} y = {y}: no contact");
                    fn_range = (fn_range.0.min(fo), fn_range.1.max(fo));
                    let e = rel(ft, fo);
                    if e > worst {
                        println!("y = {:+.2} mm, dz {dz}, dphi {dphi}, {s}: online {fo:.1} N, table {ft:.1} N ({:+.3} %)", y * 1e3, 100.0 * (ft / fo - 1.0));
                    }
                    worst = worst.max(e);
                    n += 1;
                }
            }
        }
    }
    println!(
        "table build {t_build:?} ({} rows); {n} wheel loads {:.0}–{:.0} N compared, {skipped} poses skipped; worst |ΔFn|/Fn = {:.3} %",
        table.rows.len(),
        fn_range.0,
        fn_range.1,
        worst * 100.0
    );
    assert!(n > 400);
    assert!(worst < 0.02, "worst {worst}");
}

#[test]
fn table_geometry_on_displaced_rails_gives_the_online_normal_force() {
    // Rails displaced as an irregularity displaces them — both 2 mm up and 1 mm to the left
    // (vertical and lateral alignment), the left 0.75 mm higher than the right (cross level
    // 0.5 mrad; a gauge change is the lateral offset of one rail, tested above) — and the
    // wheelset at the rigid constraint of that displaced track, lowered 50 µm (online contact
    // search, `ContactSearch::rigid` with the rails): the table, looked up in the plane of the
    // displaced rails (`table_point_on_track`), against the online point law at the same pose,
    // y ∈ [−6, 6] mm, away from contact jumps and two-patch poses as the undisplaced comparison
    // above. Vertical and lateral offsets alone: 0.77 % (as undisplaced). The cross level turns
    // the rail heads against the wheels (the rails are translated, the wheelset rolls), which
    // the table takes to first order; in the near-conformal tread contact the contact point
    // moves along the profiles by θ/2B and the error grows as θ²: measured 13 % at 2 mrad on the
    // left wheel near the contact jump, 2.1 % at 0.5 mrad. Bound 3 %: for larger cross levels
    // the online search is the model.
    let geo = geometry();
    let rails = [
        RailPose {
            dy: 1e-3,
            dz: 2.375e-3,
            roll: 0.0,
        },
        RailPose {
            dy: 1e-3,
            dz: 1.625e-3,
            roll: 0.0,
        },
    ];
    let off: Arc<dyn RailOffsets> = Arc::new(Constant(rails));
    let tab = element(Settings {
        rails: Some(off.clone()),
        ..table_settings()
    });
    let online = element(Settings {
        rails: Some(off),
        normal: NormalStage::HertzPoint,
        ..Settings::default()
    });
    let table = tab.table.clone().unwrap();
    let search = ContactSearch::default();
    let (mut worst, mut n) = (0.0f64, 0);
    for k in -24..=24 {
        let ym = 0.5 * (rails[0].dy + rails[1].dy);
        let y = k as f64 * 2.5e-4 + ym;
        let wc = search.rigid(&geo, y, 0.0, &rails).unwrap();
        // the table's argument: the lateral position in the plane of the rails, the axle
        // centre turned with the cross level (0.46 m above the rails: 0.9 mm per 2 mrad)
        let b = geo.sides[0].rail_top;
        let theta = (rails[0].dz - rails[1].dz) / (2.0 * b);
        let zm = 0.5 * (rails[0].dz + rails[1].dz);
        if near_jump(&table, y - ym + theta * (wc.pose.z - zm)) {
            continue;
        }
        let ws = state(y, wc.pose.z - 5e-5, wc.pose.roll, 0.0, 0.0, 0.0, 0.0);
        let two = (0..2).any(|s| {
            let mut c = 0;
            online.solve_side(s, &ws, &MarkerState::default(), |_| c += 1);
            c > 1
        });
        if two {
            continue;
        }
        let (a, b) = (run(&online, ws.clone()), run(&tab, ws));
        for s in ["left", "right"] {
            let (fo, ft) = (a.ch(&format!("{s}.fn")), b.ch(&format!("{s}.fn")));
            assert!(fo > 0.0, "{s} y = {y}: no contact");
            worst = worst.max(rel(ft, fo));
            n += 1;
        }
    }
    println!(
        "displaced rails: {n} wheel loads compared, worst |ΔFn|/Fn = {:.3} %",
        worst * 100.0
    );
    assert!(n > 40);
    assert!(worst < 0.03, "worst {worst}");
}

#[test]
fn lateral_rail_offset_equals_the_opposite_wheelset_shift() {
    // Both rails shifted to the left by d = 1 mm is the same contact as the wheelset shifted by
    // −d on ideal rails (the geometry is invariant under a common lateral translation); the
    // wrench on the wheelset (force, moment about the axle centre) must be the same, with creep.
    let geo = geometry();
    let d = 1e-3;
    let off: Arc<dyn RailOffsets> = Arc::new(Constant(
        [RailPose {
            dy: d,
            ..Default::default()
        }; 2],
    ));
    for table in [false, true] {
        let base = if table {
            table_settings()
        } else {
            // the reference is Hertz at the contact point: the point law
            Settings {
                normal: NormalStage::HertzPoint,
                ..Settings::default()
            }
        };
        let shifted = element(Settings {
            rails: Some(off.clone()),
            ..base.clone()
        });
        let ideal = element(base);
        for y in [2e-3, -1.5e-3] {
            let wc = touching(&geo, y - d);
            let z = wc.pose.z - 6e-5;
            let a = run(&shifted, state(y, z, wc.pose.roll, 1e-3, 10.0, 1.001, 0.01));
            let b = run(
                &ideal,
                state(y - d, z, wc.pose.roll, 1e-3, 10.0, 1.001, 0.01),
            );
            let (fa, fb) = (a.wrenches[0].force, b.wrenches[0].force);
            let (ma, mb) = (a.wrenches[0].torque, b.wrenches[0].torque);
            // (the torques are about the wheelset marker, the axle centre)
            println!("table {table}, y {y}: F {fa:?} vs {fb:?}");
            let tol = 1e-6 * fb.norm();
            assert!(
                (fa - fb).norm() < tol && (ma - mb).norm() < tol,
                "{fa} {fb} {ma} {mb}"
            );
            for s in ["left", "right"] {
                assert!(rel(a.ch(&format!("{s}.fn")), b.ch(&format!("{s}.fn"))) < 1e-6);
            }
        }
    }
}

#[test]
fn vertical_rail_offset_changes_the_wheel_load_as_hertz_predicts() {
    // Left rail raised by 15 µm under the wheelset at y = 2 mm lowered 60 µm (not centred:
    // there S1002/60E1 1:40 has its double tread contact, and the table, looked up in the plane
    // of the rails 4.6 µm off its row at y = 0, interpolates across that jump: 0.15 %): the left wheel's
    // vertical interpenetration grows to 75 µm, its normal approach to 75 µm·cos δ (the gap
    // minimum does not move along the profile under a vertical shift), the load is Hertz's
    // F(δ) with the geometry's curvatures (stand-alone solver); the right wheel is unchanged.
    let geo = geometry();
    let y0 = 2e-3;
    let wc = touching(&geo, y0);
    let mat = material();
    let (dz0, dzr) = (6e-5, 1.5e-5);
    let off: Arc<dyn RailOffsets> = Arc::new(Constant([
        RailPose {
            dz: dzr,
            ..Default::default()
        },
        RailPose::default(),
    ]));
    let expect = |side: usize, d: f64| {
        let cp = wc.wheels[side].primary().unwrap();
        let a = 0.5 * cp.wheel_curv_long;
        let b = 0.5 * (cp.wheel_curv_lat + cp.rail_curv_lat);
        hertz::from_approach(a, b, d * cp.contact_angle.cos(), &mat)
            .unwrap()
            .force
    };
    for table in [false, true] {
        let base = if table {
            table_settings()
        } else {
            // the reference is Hertz at the contact point: the point law
            Settings {
                normal: NormalStage::HertzPoint,
                ..Settings::default()
            }
        };
        let el = element(Settings {
            rails: Some(off.clone()),
            ..base
        });
        let e = run(
            &el,
            state(y0, wc.pose.z - dz0, wc.pose.roll, 0.0, 0.0, 0.0, 0.0),
        );
        let (fl, fr) = (e.ch("left.fn"), e.ch("right.fn"));
        let (el_, er_) = (expect(0, dz0 + dzr), expect(1, dz0));
        println!(
            "table {table}: left {fl:.1} N (Hertz {el_:.1}), right {fr:.1} N (Hertz {er_:.1})"
        );
        // online exact (the gap minimum does not move under a vertical offset); the table to its
        // interpolation between rows 0.1 mm apart, here 4.6 µm off a row (the cross level of
        // the one-sided offset turns the plane of the rails): 1e-3 (measured 2.6e-4)
        let tol = if table { 1e-3 } else { 1e-4 };
        assert!(rel(fl, el_) < tol && rel(fr, er_) < tol);
        // the raised rail carries more than without the offset
        assert!(fl > 1.3 * expect(0, dz0));
    }
}

fn compare(det: &Eval, cheap: &Eval, s: &str) -> [f64; 3] {
    let g = |e: &Eval, c: &str| e.ch(&format!("{s}.{c}"));
    let r = ["fn", "fx", "fy"].map(|c| g(det, c) / g(cheap, c) - 1.0);
    println!(
        "{s}: ξ {:.2e}, η {:.2e}, φ {:.3} 1/m; Fn {:.0} vs {:.0} N ({:+.2} %), Fx {:.0} vs {:.0} N ({:+.2} %), Fy {:.0} vs {:.0} N ({:+.2} %), pmax {:.0} vs {:.0} MPa",
        g(det, "xi"),
        g(det, "eta"),
        g(det, "phi"),
        g(det, "fn"),
        g(cheap, "fn"),
        100.0 * r[0],
        g(det, "fx"),
        g(cheap, "fx"),
        100.0 * r[1],
        g(det, "fy"),
        g(cheap, "fy"),
        100.0 * r[2],
        g(det, "pmax") * 1e-6,
        g(cheap, "pmax") * 1e-6
    );
    for c in ["fn", "fx", "fy"] {
        assert!(g(det, c) * g(cheap, c) > 0.0, "{s}.{c}: signs differ");
    }
    r
}

#[test]
fn detailed_stage_agrees_with_hertz_and_fastsim_where_hertz_holds() {
    // S1002/60E1 at y = ±3 mm, lowered 60 µm: the tread contact is Hertzian there (BEM and
    // Hertz normal forces within 1 %). Independent reference: online + Hertz at the contact
    // point + FASTSIM (`normal: hertz_point`; the region law of `normal: hertz` is 5.6 % off
    // the BEM on the left wheel at +3 mm, where the rail's arcs change curvature inside the
    // patch: contact_regions.rs compares it with CONTACT).
    // (a) one wheel (the one with the small contact angle, right at +3 mm, left at −3 mm: the
    //     mirror image tests the side conversions) at small creepages (ξ ≈ 1.5e-4, η = 1e-4,
    //     φ = 0.023 1/m, forces < 10 % of μFn), where FASTSIM and the exact theory both
    //     approach Kalker's linear theory: Fn within 3 %, Fx and Fy within 5 %, same signs
    //     (measured Fy +4.2 %, +4.9 % at 0.5 mm elements: not the grid; the spin, ≈ 15 % of Fy
    //     here, is where FASTSIM is known to be least accurate);
    // (b) both wheels at spin 1.0003·V/r0 (ξ_L ≈ −1.9e-3: half saturation): Fn within 3 %,
    //     Fx, Fy within 10 % — FASTSIM's approximation of the exact theory is worst in this
    //     transition between adhesion and saturation (measured 6.8 % on Fx at 1 mm elements).
    let geo = geometry();
    for (y, side, name) in [
        (
            3e-3,
            embers_railway::contact::element::Sides::Right,
            "right",
        ),
        (-3e-3, embers_railway::contact::element::Sides::Left, "left"),
    ] {
        let wc = touching(&geo, y);
        let cheap = element(Settings {
            sides: side,
            normal: NormalStage::HertzPoint,
            ..Settings::default()
        });
        let det = element(Settings {
            sides: side,
            ..detailed_settings(1e-3)
        });
        let ws = state(
            y,
            wc.pose.z - 6e-5,
            wc.pose.roll,
            0.0,
            10.0,
            1.0003,
            0.001 * y.signum(),
        );
        let r = compare(&run(&det, ws.clone()), &run(&cheap, ws), name);
        assert!(
            r[0].abs() < 0.03 && r[1].abs() < 0.05 && r[2].abs() < 0.05,
            "{r:?}"
        );
    }
    let wc = touching(&geo, 3e-3);
    let cheap = element(Settings {
        normal: NormalStage::HertzPoint,
        ..Settings::default()
    });
    let det = element(detailed_settings(1e-3));
    let ws = state(3e-3, wc.pose.z - 6e-5, wc.pose.roll, 0.0, 10.0, 1.0003, 0.0);
    let (a, b) = (run(&det, ws.clone()), run(&cheap, ws));
    for s in ["left", "right"] {
        let r = compare(&a, &b, s);
        assert!(
            r[0].abs() < 0.03 && r[1].abs() < 0.1 && r[2].abs() < 0.1,
            "{s}: {r:?}"
        );
    }
    // the wrench balances (action = reaction) and the dissipation is positive
    let f = a.wrenches[0].force + a.wrenches[1].force;
    assert!(f.norm() < 1e-9 * a.wrenches[0].force.norm() && a.dissipated > 0.0);
}

#[test]
fn fastsim_field_power_balance_in_full_slip() {
    // FASTSIM's point field (Fastsim::solve_hertz_field) in full slip (ξ = 0.05, η = 0.02, no
    // spin: the rigid slip w is uniform and far beyond the elastic slip, the traction μ·p opposes
    // it everywhere): ∫∫ −p·s dA = |F|·|w| (power per unit speed), and the totals are exactly
    // those of solve_hertz.
    let mat = material();
    let fs = Fastsim::default();
    let (a, b, fnn, mu) = (6e-3, 5e-3, 60e3, 0.35);
    let c = Creepage {
        xi: 0.05,
        eta: 0.02,
        phi: 0.0,
    };
    let mut p = 0.0;
    let mut nslip = (0, 0);
    let t = fs
        .solve_hertz_field(a, b, fnn, &c, mu, &mat, |q| {
            p += q.power_per_speed() * q.dx * q.dy;
            nslip.0 += q.slip as usize;
            nslip.1 += 1;
        })
        .unwrap();
    let t0 = fs.solve_hertz(a, b, fnn, &c, mu, &mat).unwrap();
    assert_eq!(t, t0);
    let f = t.fx.hypot(t.fy);
    let w = c.xi.hypot(c.eta);
    println!("full slip: {} of {} points slipping; ∫∫−p·s dA = {p:.3} N, |F||w| = {:.3} N ({:+.3} %), |F|/μFn = {:.4}", nslip.0, nslip.1, f * w, 100.0 * (p / (f * w) - 1.0), f / (mu * fnn));
    assert!(rel(p, f * w) < 0.02);
}

/// Σ_i wfa_i·(bin surface width)·V: the frictional power from the map (bin surface width
/// Δu / cos(δ − β) at the contact angle δ of the channel's contact)
fn map_power(e: &Eval, s: &str, m: &MapOptions, delta: f64, v: f64) -> f64 {
    let beta = TrackGeometry::default().inclination;
    (0..m.bins)
        .map(|i| e.ch(&format!("{s}.map_wfa.{i}")))
        .sum::<f64>()
        * m.du()
        / (delta - beta).cos()
        * v
}

#[test]
fn map_channels_carry_the_pressure_and_the_frictional_power() {
    // Contact-map channels at y = 3 mm (Hertzian), spinning 1 % fast at V = 10 m/s (ξ ≈ −1e-2,
    // near full slip): the friction energy per unit rail area per passage, integrated over the
    // rail surface laterally and multiplied by V, is the frictional power −(Fx ξ + Fy η + Mz φ)V
    // (the dissipation the element reports, from the totals) to 2 % — for Hertz + FASTSIM
    // (FASTSIM's point field) and for BEM + exact (the solver's field); the largest bin pressure
    // is the patch's maximum pressure. Polach has no field: pressure channels only.
    let geo = geometry();
    let wc = touching(&geo, 3e-3);
    let m = MapOptions::default();
    let v = 10.0;
    let ws = state(3e-3, wc.pose.z - 6e-5, wc.pose.roll, 0.0, v, 1.01, 0.0);
    let vr = (v * v + 0.01f64).sqrt();
    // BEM + exact: the discrete steady-rolling slip s_I = w_I + (u_I − u_{I+1})/δx leaves
    // Σ p·(u_I − u_{I+1}) ≠ 0 (its continuous counterpart ∫ p·∂u/∂x dx vanishes), an O(δx) error
    // of the field's power: measured −3.5 % at 1 mm, −1.8 % at 0.5 mm, −0.9 % at 0.25 mm
    // elements; checked at 0.25 mm (2 %) and for first-order convergence from 0.5 mm
    let mut errs = Vec::new();
    for (name, base) in [
        ("hertz+fastsim", Settings::default()),
        ("bem+exact 0.5 mm", detailed_settings(5e-4)),
        ("bem+exact 0.25 mm", detailed_settings(2.5e-4)),
    ] {
        let el = element(Settings {
            map: Some(m),
            ..base
        });
        let e = run(&el, ws.clone());
        let mut total = 0.0;
        for (k, s) in ["left", "right"].iter().enumerate() {
            let delta = wc.wheels[k].primary().unwrap().contact_angle;
            let pm = (0..m.bins)
                .map(|i| e.ch(&format!("{s}.map_p.{i}")))
                .fold(0.0, f64::max);
            let pw = map_power(&e, s, &m, delta, vr);
            let own = -(e.ch(&format!("{s}.fx")) * e.ch(&format!("{s}.xi"))
                + e.ch(&format!("{s}.fy")) * e.ch(&format!("{s}.eta"))
                + e.ch(&format!("{s}.mz")) * e.ch(&format!("{s}.phi")))
                * vr;
            let nz = (0..m.bins)
                .filter(|i| e.ch(&format!("{s}.map_p.{i}")) > 0.0)
                .count();
            println!("{name} {s}: map max p {:.1} MPa vs pmax {:.1} MPa; {nz} bins loaded; map power {pw:.1} W vs −F·c·V {own:.1} W ({:+.2} %)", pm * 1e-6, e.ch(&format!("{s}.pmax")) * 1e-6, 100.0 * (pw / own - 1.0));
            // Hertz: the bin holding the ellipse centre has p0 exactly; BEM: the largest element
            assert!(rel(pm, e.ch(&format!("{s}.pmax"))) < 1e-9);
            assert!(nz >= 5);
            if name != "bem+exact 0.5 mm" {
                assert!(rel(pw, own) < 0.02);
            }
            errs.push(rel(pw, own));
            total += pw;
        }
        if name != "bem+exact 0.5 mm" {
            assert!(rel(total, e.dissipated) < 0.02);
        }
    }
    // first-order convergence of the BEM + exact field power: halving δx roughly halves the error
    for k in 0..2 {
        assert!(errs[4 + k] < 0.7 * errs[2 + k], "{errs:?}");
    }
    let el = element(Settings {
        map: Some(m),
        law: CreepLaw::Polach(Polach::default()),
        ..Settings::default()
    });
    let names = el.channel_names();
    assert!(
        names.iter().any(|n| n == "left.map_p.70") && !names.iter().any(|n| n.contains("map_wfa"))
    );
    let e = run(&el, ws);
    let pm = (0..m.bins)
        .map(|i| e.ch(&format!("left.map_p.{i}")))
        .fold(0.0, f64::max);
    assert!(rel(pm, e.ch("left.pmax")) < 1e-9);
}

/// Outside an output sample (`record: false`, the integrator's own evaluations) the map
/// channels are left at zero and everything else — wrenches, dissipation, the other channels —
/// is bit for bit what a recorded evaluation gives (forces must not depend on recording).
#[test]
fn maps_are_left_out_only_where_nothing_is_recorded() {
    let geo = geometry();
    let wc = touching(&geo, 3e-3);
    let ws = state(
        3e-3,
        wc.pose.z - 6e-5,
        wc.pose.roll,
        1e-3,
        10.0,
        1.002,
        0.01,
    );
    let el = element(Settings {
        map: Some(MapOptions::default()),
        ..Settings::default()
    });
    let rec = run_recording(&el, ws.clone(), true);
    let not = run_recording(&el, ws, false);
    for k in 0..2 {
        assert_eq!(rec.wrenches[k].force, not.wrenches[k].force);
        assert_eq!(rec.wrenches[k].torque, not.wrenches[k].torque);
    }
    assert_eq!(rec.dissipated, not.dissipated);
    let mut mapped = 0;
    for (i, n) in rec.names.iter().enumerate() {
        if n.contains(".map_") {
            assert_eq!(not.channels[i], 0.0, "{n}");
            mapped += (rec.channels[i] != 0.0) as usize;
        } else {
            assert_eq!(rec.channels[i], not.channels[i], "{n}");
        }
    }
    assert!(mapped > 10, "{mapped} map bins loaded when recorded");
}

/// The solver tolerances of the detailed stage (`bem: {normal_tolerance, tangential_tolerance}`):
/// at 1e-6 / 1e-5 — what a time integration whose Newton stops near 1e-3 needs — the wheel's
/// forces stay within 1e-4 of the defaults (1e-8 / 1e-7), in partial slip (spin 1.0003·V/r0,
/// half saturation, the case where the sweeps converge slowest).
#[test]
fn detailed_stage_tolerances_for_time_integration() {
    let geo = geometry();
    let wc = touching(&geo, 3e-3);
    let ws = state(
        3e-3,
        wc.pose.z - 6e-5,
        wc.pose.roll,
        1e-3,
        20.0,
        1.0003,
        0.01,
    );
    let tight = run(&element(detailed_settings(1e-3)), ws.clone());
    let loose = run(
        &element(Settings {
            normal: NormalStage::Bem(BemOptions {
                normal_tolerance: 1e-6,
                tangential_tolerance: 1e-5,
                ..Default::default()
            }),
            law: CreepLaw::Exact,
            ..Settings::default()
        }),
        ws,
    );
    for s in ["left", "right"] {
        let scale = tight.ch(&format!("{s}.fn"));
        for c in ["fn", "fx", "fy"] {
            let (a, b) = (tight.ch(&format!("{s}.{c}")), loose.ch(&format!("{s}.{c}")));
            println!("{s}.{c}: {a:.3} N (1e-8/1e-7) against {b:.3} N (1e-6/1e-5)");
            assert!((a - b).abs() < 1e-4 * scale, "{s}.{c}: {a} against {b}");
        }
    }
}

#[test]
fn cheap_stages_allocate_nothing() {
    // table + Hertz + FASTSIM with maps and rail offsets, and online + Hertz + FASTSIM with maps:
    // no heap allocation per evaluation (this binary's counting allocator, this thread)
    let geo = geometry();
    let wc = touching(&geo, 3e-3);
    let off: Arc<dyn RailOffsets> = Arc::new(Constant(
        [RailPose {
            dy: 1e-4,
            dz: 1e-5,
            roll: 1e-4,
        }; 2],
    ));
    for base in [table_settings(), Settings::default()] {
        let el = element(Settings {
            map: Some(MapOptions::default()),
            rails: Some(off.clone()),
            ..base
        });
        let ws = state(
            3e-3,
            wc.pose.z - 6e-5,
            wc.pose.roll,
            2e-3,
            20.0,
            1.001,
            0.01,
        );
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
        evaluate("contact", &el, &inp, &mut out).unwrap();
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
fn stage_combinations_are_checked() {
    let base = "frames:\n  - {name: track, type: fixed}\nbodies:\n  - {name: ws, type: rigid, mass: 1500.0, inertia: [800.0, 120.0, 800.0]}\njoints:\n  - {name: j, type: general, dofs: [ty, tz, rx, rz, ry], parent: track, child: ws, q0: [0, 0.46, 0, 0, 0]}\nforces:\n  - {name: contact, type: wheel_rail_contact, wheelset: ws, track: track, EXTRA}\n";
    let registry = embers_framework::model::registry::Registry::builtin();
    let load = |extra: &str| {
        embers_framework::model::load_str(&base.replace("EXTRA", extra), "<stages>", &[], &registry)
            .map_err(|e| e.to_string())
    };
    let err = |extra: &str| match load(extra) {
        Ok(_) => panic!("`{extra}` accepted"),
        Err(e) => e,
    };
    for ok in [
        "normal: bem, tangential: exact",
        "normal: bem, tangential: exact, bem: {dx: 5.0e-4, ds: 5.0e-4}, map: {bins: 11}",
        "geometry: table, table: {y_max: 0.01, dy: 2.0e-4}, tangential: polach",
        "geometry: table, table: {y_max: 0.005, dy: 2.0e-4, yaw: [-0.002, 0.0, 0.002]}",
    ] {
        if let Err(e) = load(ok) {
            panic!("`{ok}` refused: {e}");
        }
    }
    let e = err("normal: bem, tangential: exact, bem: {tangential_tolerance: 0.0}");
    assert!(e.contains("tangential_tolerance"), "{e}");
    let e = err("geometry: table, normal: bem, tangential: exact");
    assert!(e.contains("geometry") && e.contains("online"), "{e}");
    let e = err("normal: bem, tangential: polach");
    assert!(e.contains("normal") && e.contains("exact"), "{e}");
    let e = err("bem: {dx: 1.0e-3}");
    assert!(e.contains("bem"), "{e}");
    let e = err("table: {dy: 1.0e-4}");
    assert!(e.contains("table"), "{e}");
    let e = err("geometry: tabel");
    assert!(e.contains("online, table"), "{e}");
    let e = err("geometry: table, table: {y_max: 0.01, dy: 0.0}");
    assert!(e.contains("table") && e.contains("dy"), "{e}");
    let e = err("geometry: table, table: {yaw: [0.0, 0.001, 0.003]}");
    assert!(e.contains("uniformly"), "{e}");
    let e = err("map: {bins: 1}");
    assert!(e.contains("map") && e.contains("bins"), "{e}");
}

#[test]
#[ignore = "timings, release: cargo test -p embers-railway --release --test contact_element_stages -- --ignored --nocapture"]
fn time_per_compute_of_each_stage_combination() {
    let geo = geometry();
    let wc = touching(&geo, 3e-3);
    let t0 = std::time::Instant::now();
    let tab = GeometryTable::compute(&geo, &ContactSearch::default(), 0.012, 1e-4, &[0.0]).unwrap();
    let tb = t0.elapsed();
    println!(
        "table build, ±12 mm at 0.1 mm, one yaw: {tb:?} ({} rows)",
        tab.rows.len()
    );
    assert!(tb.as_secs_f64() < 1.0);
    let combos: Vec<(&str, Settings)> = vec![
        ("online+hertz+fastsim", Settings::default()),
        (
            "online+hertz+polach",
            Settings {
                law: CreepLaw::Polach(Polach::default()),
                ..Settings::default()
            },
        ),
        (
            "online+hertz+kalker_linear",
            Settings {
                law: CreepLaw::KalkerLinear,
                ..Settings::default()
            },
        ),
        ("table+hertz+fastsim", table_settings()),
        (
            "table+hertz+polach",
            Settings {
                law: CreepLaw::Polach(Polach::default()),
                ..table_settings()
            },
        ),
        (
            "table+hertz+fastsim+map",
            Settings {
                map: Some(MapOptions::default()),
                ..table_settings()
            },
        ),
        (
            "online+hertz+fastsim+map",
            Settings {
                map: Some(MapOptions::default()),
                ..Settings::default()
            },
        ),
        ("online+bem+exact (1 mm)", detailed_settings(1e-3)),
        (
            "online+bem+exact (1 mm)+map",
            Settings {
                map: Some(MapOptions::default()),
                ..detailed_settings(1e-3)
            },
        ),
        ("online+bem+exact (0.5 mm)", detailed_settings(5e-4)),
    ];
    for (name, s) in combos {
        let el = element(s);
        let n = if name.contains("bem") { 200 } else { 2000 };
        // a slowly varying state (as in a time integration: the warm starts see small changes)
        let at = |k: usize| {
            let q = (k as f64 * 0.05).sin();
            state(
                3e-3 + 1e-5 * q,
                wc.pose.z - 6e-5 - 1e-6 * q,
                wc.pose.roll,
                0.0,
                10.0,
                1.001 + 1e-5 * q,
                0.01,
            )
        };
        let _ = run(&el, at(0));
        let mut channels = vec![0.0; el.channel_names().len()];
        let mut z: [f64; 0] = [];
        let t0 = std::time::Instant::now();
        let mut sink = 0.0;
        for k in 0..n {
            let markers = [at(k), MarkerState::default()];
            let mut wrenches = [Wrench::default(); 2];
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
            el.compute(&inp, &mut out);
            sink += wrenches[0].force.z;
        }
        let dt = t0.elapsed().as_secs_f64() / n as f64;
        println!(
            "{name}: {:.1} µs per compute (both wheels) [{sink:.0}]",
            dt * 1e6
        );
    }
}

#[test]
fn detailed_stage_running_backwards_is_the_mirror_image() {
    // Mirror symmetry x → −x of a yaw-free wheelset: running backwards at the mirrored spin gives
    // the same Fn and Fy and the opposite Fx (the element solves the mirrored patch, as the Hertz path
    // mirrors the creepages) — and the same as Hertz + FASTSIM backwards in sign.
    let geo = geometry();
    let wc = touching(&geo, 3e-3);
    let det = element(detailed_settings(1e-3));
    let f = run(
        &det,
        state(3e-3, wc.pose.z - 6e-5, wc.pose.roll, 0.0, 10.0, 1.0003, 0.0),
    );
    let b = run(
        &det,
        state(
            3e-3,
            wc.pose.z - 6e-5,
            wc.pose.roll,
            0.0,
            -10.0,
            1.0003,
            0.0,
        ),
    );
    let cheap = run(
        &element(Settings::default()),
        state(
            3e-3,
            wc.pose.z - 6e-5,
            wc.pose.roll,
            0.0,
            -10.0,
            1.0003,
            0.0,
        ),
    );
    for s in ["left", "right"] {
        let g = |e: &Eval, c: &str| e.ch(&format!("{s}.{c}"));
        println!("{s}: forward Fx {:.1} Fy {:.1}, backward Fx {:.1} Fy {:.1}, Hertz+FASTSIM backward Fx {:.1} Fy {:.1}", g(&f, "fx"), g(&f, "fy"), g(&b, "fx"), g(&b, "fy"), g(&cheap, "fx"), g(&cheap, "fy"));
        // the second solve is warm started from the first: equal to the BEM's iterative
        // tolerance (1e-8 on the pressure update), not to rounding
        println!(
            "{s}: Fn forward {:.6} N, backward {:.6} N",
            g(&f, "fn"),
            g(&b, "fn")
        );
        assert!(rel(g(&b, "fn"), g(&f, "fn")) < 1e-5);
        assert!(rel(-g(&b, "fx"), g(&f, "fx")) < 1e-3 && rel(g(&b, "fy"), g(&f, "fy")) < 1e-3);
        assert!(g(&b, "fx") * g(&cheap, "fx") > 0.0 && g(&b, "fy") * g(&cheap, "fy") > 0.0);
    }
}
