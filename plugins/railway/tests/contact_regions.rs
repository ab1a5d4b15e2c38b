//! The region law of the Hertz stage (`normal: hertz`, `ContactSearch::hertz_regions`): one
//! strip-law patch per interpenetration region, against Hertz where the gap is Hertzian and
//! against Vollebregt's CONTACT (boundary elements, exact half-space) on the Manchester
//! benchmark profiles, where S1002 on UIC60 1:40 has wide, flat (near-conformal) gaps.
//! References: Johnson 1985 §4.2 through the stand-alone Hertz solver (contact_normal.rs);
//! CONTACT's output `models/contact-cases/mbench_a22_right.ref_summary.csv` and
//! `mbench_a22_left.ref_out` (CONTACT examples, Apache-2.0) — never the code under test.

mod contact_support;
use contact_support::case_file;
use embers_railway::contact::element::{curvatures, B_MIN};
use embers_railway::contact::hertz::{self, StripStiffness};
use embers_railway::contact::inp::module1_cases;
use embers_railway::contact::{Material, Module1Case};
use embers_railway::geometry::{
    ContactGeometry, ContactPoint, ContactSearch, RailPose, RegionPatch, TrackGeometry,
    WheelsetPose, MAX_CONTACTS,
};
use embers_railway::profile::{rail_by_name, wheel_by_name};

fn regions(
    geo: &ContactGeometry,
    side: usize,
    pose: &WheelsetPose,
    rail: &RailPose,
    strip: &StripStiffness,
) -> Vec<RegionPatch> {
    let mut out = [RegionPatch::default(); MAX_CONTACTS];
    let k = |a: f64, b: f64| strip.k(a.max(1e-3), b.max(B_MIN));
    let n = ContactSearch::default().hertz_regions(geo, side, pose, rail, &k, &mut out);
    out[..n].to_vec()
}

/// Point-contact Hertz force of all penetrating patches (the `hertz_point` stage).
fn point_force(
    geo: &ContactGeometry,
    side: usize,
    pose: &WheelsetPose,
    rail: &RailPose,
    mat: &Material,
) -> f64 {
    let mut pts = [ContactPoint::default(); MAX_CONTACTS];
    let n = ContactSearch::default().penetrating_patches(geo, side, pose, rail, None, &mut pts);
    pts[..n]
        .iter()
        .map(|cp| {
            let (a, b) = curvatures(cp);
            hertz::from_approach(a, b, -cp.gap, mat).map_or(0.0, |h| h.force)
        })
        .sum()
}

#[test]
fn a_hertzian_gap_gives_hertz_force() {
    // S1002 on 60E1 1:40 lowered 0.05 mm below first contact at lateral shifts of ±1–8 mm: the
    // region law's force against Hertz's F(δ) at the contact point's curvatures and approach
    // δ = −gap, where the gap is Hertzian, i.e. its curvature is uniform over the region (the
    // region's load-weighted B within 2 % of the point's; at 9 of the 20 wheels): 1 % (measured
    // ≤ 0.9 %, mostly < 0.1 %; the remainder is the quadrature, (h/2b)² with h = 0.125 mm, and
    // the rest of the real gap's departure from a quadratic). Where the contact sits near a
    // boundary of the rail's arcs the curvature varies over the region and the two laws differ
    // (up to 56 % here): what that is worth is the CONTACT comparison below.
    let geo = ContactGeometry::symmetric(
        TrackGeometry::default(),
        &wheel_by_name("S1002").unwrap(),
        &rail_by_name("60E1").unwrap(),
    )
    .unwrap();
    let mat = Material::from_young(2.1e11, 0.28).unwrap();
    let strip = StripStiffness::new(&mat).unwrap();
    let search = ContactSearch::default();
    let mut hertzian = 0;
    for y in [
        1.0e-3, 2.0e-3, 3.0e-3, 4.0e-3, 5.0e-3, 6.0e-3, 8.0e-3, -2.0e-3, -4.0e-3, -6.0e-3,
    ] {
        let wc = search
            .rigid(&geo, y, 0.0, &[RailPose::default(); 2])
            .unwrap();
        let pose = WheelsetPose {
            z: wc.pose.z - 5e-5,
            ..wc.pose
        };
        for side in 0..2 {
            let mut pts = [ContactPoint::default(); MAX_CONTACTS];
            let n =
                search.penetrating_patches(&geo, side, &pose, &RailPose::default(), None, &mut pts);
            let r = regions(&geo, side, &pose, &RailPose::default(), &strip);
            assert_eq!(n, r.len());
            if n != 1 {
                continue;
            }
            let (a, b) = curvatures(&pts[0]);
            let h = hertz::from_approach(a, b, -pts[0].gap, &mat).unwrap();
            let e = (r[0].force - h.force) / h.force;
            println!(
                "y = {:.1} mm side {side}: B = {b:.3} 1/m (region {:.3}), Hertz {:.1} N, region {:.1} N ({:+.2} %), width {:.1} mm",
                y * 1e3, r[0].curv_lat, h.force, r[0].force, 100.0 * e, r[0].width * 1e3
            );
            if (r[0].curv_lat - b).abs() < 0.02 * b {
                hertzian += 1;
                assert!(e.abs() < 0.01, "y = {y}, side {side}: {e}");
            }
        }
    }
    // the comparison must not pass empty: 9 of the 20 wheels are Hertzian by the criterion
    assert!(hertzian >= 8, "{hertzian} Hertzian cases");
}

/// Approach [mm] at which the normal force `f(dz)` of a wheelset lowered by `dz` below first
/// contact reaches `target` [N]: bisection on dz, the approach reported as CONTACT defines it,
/// the largest normal interpenetration of the undeformed surfaces.
fn approach_for(c: &Module1Case, target: f64, f: &dyn Fn(&WheelsetPose) -> f64) -> f64 {
    let search = ContactSearch::default();
    let z0 = search
        .touch_height(
            &c.geometry,
            c.side,
            c.pose.y,
            c.pose.roll,
            c.pose.yaw,
            &c.rail,
        )
        .unwrap();
    let at = |dz: f64| WheelsetPose {
        z: z0 - dz,
        ..c.pose
    };
    let (mut lo, mut hi) = (0.0, 2e-4);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if f(&at(mid)) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let wc = search.wheel(&c.geometry, c.side, &at(0.5 * (lo + hi)), &c.rail);
    -wc.as_slice()
        .iter()
        .map(|p| p.gap)
        .fold(f64::INFINITY, f64::min)
        * 1e3
}

/// Per case: (CONTACT's FN summed over patches [N], approach [mm], p_max [N/mm²]).
fn contact_reference(name: &str) -> Vec<(f64, f64, f64)> {
    if name.ends_with(".csv") {
        let text = std::fs::read_to_string(case_file(name)).unwrap();
        let mut lines = text.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
        let mut out: Vec<(f64, f64, f64)> = Vec::new();
        for l in lines {
            let v: Vec<f64> = l.split(',').map(|t| t.trim().parse().unwrap()).collect();
            let case = v[col("case")] as usize;
            if out.len() < case {
                out.push((0.0, 0.0, 0.0));
            }
            let e = &mut out[case - 1];
            e.0 += v[col("fn")];
            e.1 = e.1.max(v[col("approach")]);
            e.2 = e.2.max(v[col("pmax")]);
        }
        out
    } else {
        contact_support::read_ref_out(name)
            .iter()
            .map(|r| (r.fn_, r.approach, r.pmax))
            .collect()
    }
}

#[test]
fn approach_at_contact_load_vs_contact() {
    // Manchester, both wheels, 42 cases (lateral shifts 0–10 mm, tread to flange): the
    // approach at which each Hertz stage carries CONTACT's normal force, against CONTACT's own
    // approach. Approach is the sensitive quantity: F ∝ δ^{3/2}, so a 10 % error in approach is
    // 15 % in force at a given penetration. Where the gap is flat (the centred and near-centred
    // cases on this pair, ≥ 15 mm wide regions) the point law at the deepest minimum is too
    // stiff; the region law spreads the load over the region as the half-space does.
    let mut worst = [0.0f64; 2];
    let mut rms = [0.0f64; 2];
    let mut count = 0;
    for (inp, refs) in [
        ("mbench_a22_left.inp", "mbench_a22_left.ref_out"),
        ("mbench_a22_right.inp", "mbench_a22_right.ref_summary.csv"),
    ] {
        let cases = module1_cases(&case_file(inp)).unwrap();
        let refs = contact_reference(refs);
        assert_eq!(cases.len(), refs.len());
        for (c, &(fn_ref, pen_ref, _)) in cases.iter().zip(&refs) {
            let strip = StripStiffness::new(&c.material).unwrap();
            let fr = |p: &WheelsetPose| -> f64 {
                regions(&c.geometry, c.side, p, &c.rail, &strip)
                    .iter()
                    .map(|r| r.force)
                    .sum()
            };
            let fp = |p: &WheelsetPose| point_force(&c.geometry, c.side, p, &c.rail, &c.material);
            let pr = approach_for(c, fn_ref, &fr);
            let pp = approach_for(c, fn_ref, &fp);
            let (er, ep) = ((pr - pen_ref) / pen_ref, (pp - pen_ref) / pen_ref);
            println!(
                "{inp} case {:2}: y = {:5.2} mm, FN {fn_ref:7.0} N: CONTACT approach {pen_ref:.5} mm, region {pr:.5} ({:+.1} %), point {pp:.5} ({:+.1} %)",
                c.case, -c.pose.y * 1e3, 100.0 * er, 100.0 * ep
            );
            worst[0] = worst[0].max(er.abs());
            worst[1] = worst[1].max(ep.abs());
            rms[0] += er * er;
            rms[1] += ep * ep;
            count += 1;
        }
    }
    let rms = rms.map(|s| (s / count as f64).sqrt());
    println!(
        "region: worst {:.1} %, rms {:.1} %; point: worst {:.1} %, rms {:.1} %",
        100.0 * worst[0],
        100.0 * rms[0],
        100.0 * worst[1],
        100.0 * rms[1]
    );
    // measured: region worst 4.4 % (right wheel, y = 1.5 mm), rms 1.6 %; point worst 30.9 %
    // (right wheel, y = 0.5 mm: a 20 mm wide flat gap), rms 5.2 %
    assert!(worst[0] < 0.05, "region law: worst {}", worst[0]);
    assert!(
        rms[0] < 0.02 && rms[0] < rms[1],
        "region law: rms {} (point {})",
        rms[0],
        rms[1]
    );
}
