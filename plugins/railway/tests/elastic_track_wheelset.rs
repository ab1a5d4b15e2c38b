//! A single wheelset rolling on the elastic track (`elastic_track` element, docs/track.md
//! "Elastic track in a model"), against the same wheelset on rigid rails (`wheel_rail_contact`
//! on the moving track frame). References: the static load balance (mean wheel loads = the
//! weight carried, on either track), the static deflection of the track model under that load
//! (`ElasticTrack::static_deflection`, the validated model), the sleeper-passing frequency, and
//! the energy balance of the whole run.

use embers_framework::model::registry::Registry;
use embers_framework::model::Model;
use embers_railway::geometry::{ContactGeometry, ContactSearch, RailPose, TrackGeometry};
use embers_railway::profile::{rail_by_name, wheel_by_name};
use embers_railway::track::elastic::{ElasticTrack, RailPoint, TrackParams};
use std::f64::consts::PI;
use std::path::PathBuf;

const M_WS: f64 = 1500.0; // kg
const P_AXLE: f64 = 100e3; // N, dead load on the axle
const G: f64 = 9.81; // m/s²
const V: f64 = 200.0 / 3.6; // m/s

/// the section: 16 sleepers (a short section for a test) with the default cut-offs: the rail
/// basis must reach the harmonics of the sleeper spacing for the support to look discrete to
/// the wheel — with the modes cut at 800 Hz (rail basis 1500 Hz) the deflection under the
/// wheel varies by 0.007 % over a bay instead of 2 %
const TRACK: &str = "{sleepers: 16, mesh_size: 0.008}";

fn track_params() -> TrackParams {
    TrackParams {
        sleepers: 16,
        mesh_size: 0.008,
        ..Default::default()
    }
}

/// rigid-constraint height and roll of the centred wheelset on the default geometry
fn touching() -> (f64, f64) {
    let w = wheel_by_name("S1002").unwrap();
    let r = rail_by_name("60E1").unwrap();
    let geo = ContactGeometry::symmetric(TrackGeometry::default(), &w, &r).unwrap();
    let c = ContactSearch::default()
        .rigid(&geo, 0.0, 0.0, &[RailPose::default(); 2])
        .unwrap();
    (c.pose.z, c.pose.roll)
}

fn model(elastic: bool, t_end: f64) -> Model {
    let (z0, roll0) = touching();
    let contact = "{wheelset: ws, track: track, tangential: kalker_linear}";
    let forces = if elastic {
        format!("  - {{name: et, type: elastic_track, x0: 0.3, track: {TRACK}, contacts: [{contact}]}}\n")
    } else {
        format!("  - {{name: et, type: wheel_rail_contact, wheelset: ws, track: track, tangential: kalker_linear}}\n")
    };
    let yaml = format!(
        r#"
name: wheelset_on_{kind}_track
frames:
  - {{name: track, type: moving, velocity: [{V}, 0, 0]}}
bodies:
  - {{name: ws, type: rigid, mass: {M_WS}, inertia: [800, 120, 800]}}
joints:
  - {{name: j, type: general, dofs: [ty, tz, rx, rz, ry], parent: track, child: ws, q0: [0, {z}, {roll0}, 0, 0], v0: [0, 0, 0, 0, {om}]}}
forces:
  - {{name: gravity, type: gravity, g: [0, 0, -{G}]}}
  - {{name: load, type: prescribed_load, marker: ws, force: [0, 0, -{P_AXLE}]}}
  - {{name: guide, type: bushing, from: track, to: ws, stiffness: [0, 1.0e6, 0], damping: [0, 2.0e4, 0], rotational_stiffness: [0, 0, 1.0e6], rotational_damping: [0, 0, 1.0e4]}}
{forces}integrator: {{method: dopri5, rtol: 1.0e-8, atol: 1.0e-12}}
outputs: {{sample_rate: 2000}}
scenario: {{t_end: {t_end}}}
"#,
        kind = if elastic { "elastic" } else { "rigid" },
        z = z0 - 1.0e-4,
        om = V / 0.46,
    );
    embers_framework::model::load_str(&yaml, "<wheelset>", &[], &Registry::builtin())
        .unwrap_or_else(|e| panic!("{e}"))
}

fn run(m: &Model, dir: &str) -> embers_framework::simulate::Recording {
    let opts = embers_framework::simulate::RunOptions {
        out_dir: PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(dir),
        ..Default::default()
    };
    embers_framework::simulate::run(m, &opts)
        .unwrap_or_else(|e| panic!("{e}"))
        .1
}

#[test]
fn wheelset_on_the_elastic_track_against_rigid_rails() {
    // 0.65 s at 200 km/h (36 m: almost four laps of the 9.6 m section), from rest on undeformed
    // track: after 0.35 s of settling, the mean wheel loads carry the weight on both tracks
    // (within 0.5 %), the wheelset sits lower on the elastic track by the track's static
    // deflection under the axle load (the track model's own static solution, within 5 %: the
    // dynamic mean over the bays against the static value between sleeper and mid-span), and
    // the wheel load oscillates at the sleeper-passing frequency v/a = 92.6 Hz (a line ten
    // times its neighbours at 0.8 and 1.2 v/a), which rigid rails lack (50 times smaller there).
    let t_end = 0.65;
    let rigid = run(&model(false, t_end), "ws_rigid_track");
    let elastic = run(&model(true, t_end), "ws_elastic_track");
    let col = |r: &embers_framework::simulate::Recording, n: &str| -> Vec<f64> {
        let i = r
            .names
            .iter()
            .position(|c| c == n)
            .unwrap_or_else(|| panic!("no channel {n}: {:?}", r.names));
        r.values[i].clone()
    };
    let t = elastic.t.clone();
    assert_eq!(t.len(), rigid.t.len());
    // 28 periods of v/a after 0.35 s of settling (the drop onto the undeformed track)
    let t0 = 0.65 - 28.0 / (V / 0.6);
    let late: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= t0).collect();
    let mean = |v: &[f64]| late.iter().map(|&i| v[i]).sum::<f64>() / late.len() as f64;
    let weight = M_WS * G + P_AXLE;
    let q_rigid: f64 = mean(&col(&rigid, "et.left.fn")) + mean(&col(&rigid, "et.right.fn"));
    let q_el: f64 = mean(&col(&elastic, "et.c0.left.fn")) + mean(&col(&elastic, "et.c0.right.fn"));
    // the wheelset's height: the elastic track lowers it by its static deflection
    let dz = mean(&col(&rigid, "ws.q.tz")) - mean(&col(&elastic, "ws.q.tz"));
    let tr = ElasticTrack::new(track_params()).unwrap();
    let crown = tr.nearest_node([0.0, 0.0]);
    let x = 4.25 * tr.params.spacing;
    let loads = [0, 1].map(|side| RailPoint {
        side,
        x,
        node: crown,
        direction: [0.0, 0.0, -0.5 * weight],
    });
    let w_static = tr
        .static_deflection(
            &loads,
            &RailPoint {
                direction: [0.0, 0.0, -1.0],
                ..loads[0]
            },
        )
        .unwrap();
    // wheel-load line at v/a
    let fz = col(&elastic, "et.c0.left.fn");
    let fp = V / tr.params.spacing;
    // amplitude of a line at f [Hz] in the late window, Hann-windowed so that the undamped
    // ≈ 200 Hz bounce of a wheelset on rigid rails does not leak into v/a
    let spectrum = |x: &[f64], f: f64| -> f64 {
        let m = mean(x);
        let nl = late.len() as f64;
        let (mut re, mut im, mut ws) = (0.0, 0.0, 0.0);
        for (k, &i) in late.iter().enumerate() {
            let w = 0.5 * (1.0 - (2.0 * PI * k as f64 / (nl - 1.0)).cos());
            let ph = 2.0 * PI * f * t[i];
            re += w * (x[i] - m) * ph.cos();
            im += w * (x[i] - m) * ph.sin();
            ws += w;
        }
        2.0 * (re * re + im * im).sqrt() / ws
    };
    let fz_r = col(&rigid, "et.left.fn");
    let amp = |f: f64| spectrum(&fz, f);
    let amp_r = |f: f64| spectrum(&fz_r, f);
    // a line: the amplitude at f against its neighbours at 0.8 f and 1.2 f
    let line = |a: &dyn Fn(f64) -> f64| a(fp) / a(0.8 * fp).max(a(1.2 * fp));
    let (line_el, line_r) = (line(&amp), line(&amp_r));
    eprintln!(
        "mean wheel loads: rigid {:.2} kN, elastic {:.2} kN (weight {:.2} kN); wheelset lower by {:.3} mm, static track deflection {:.3} mm; wheel load at v/a = {fp:.1} Hz: elastic {:.3} kN ({line_el:.1}× its neighbours at 0.8 and 1.2 v/a), rigid {:.3} kN ({line_r:.2}×)",
        q_rigid / 1e3, q_el / 1e3, weight / 1e3, dz * 1e3, w_static * 1e3, amp(fp) / 1e3, amp_r(fp) / 1e3
    );
    assert!(
        (q_rigid - weight).abs() < 5e-3 * weight,
        "rigid: {q_rigid} vs {weight}"
    );
    assert!(
        (q_el - weight).abs() < 5e-3 * weight,
        "elastic: {q_el} vs {weight}"
    );
    assert!(
        (dz - w_static).abs() < 0.05 * w_static,
        "lowered by {dz}, static deflection {w_static}"
    );
    assert!(
        line_el > 10.0,
        "no line at v/a on the elastic track: {line_el}"
    );
    assert!(
        amp(fp) > 50.0 * amp_r(fp),
        "rigid rails show the sleeper-passing line too: {}",
        amp_r(fp)
    );
}

#[test]
fn bad_elastic_track_entries_name_file_line_and_parameter() {
    // each refused at build time with the file:line:column of the offending entry
    let base = |forces: &str| {
        format!(
            "name: bad\nframes:\n  - {{name: track, type: moving, velocity: [10, 0, 0]}}\nbodies:\n  - {{name: ws, mass: 1500, inertia: [800, 120, 800]}}\njoints:\n  - {{name: j, type: general, dofs: [ty, tz, rx, rz, ry], parent: track, child: ws, q0: [0, 0.46, 0, 0, 0]}}\nforces:\n{forces}"
        )
    };
    let cases = [
        ("  - {name: et, type: elastic_track, contacts: []}\n", "needs at least one wheel–rail contact"),
        ("  - {name: et, type: elastic_track, track: {rail: 60E2}, contacts: [{wheelset: ws, track: track}]}\n", "`rail` comes from the contacts"),
        ("  - {name: et, type: elastic_track, track: {sleepers: 1}, contacts: [{wheelset: ws, track: track}]}\n", "sleepers = 1"),
        ("  - {name: et, type: elastic_track, track: {sleeperz: 16}, contacts: [{wheelset: ws, track: track}]}\n", "unknown field `sleeperz`"),
        ("  - {name: et, type: elastic_track, contacts: [{wheelset: ws, track: track, rail: \"54E1\"}]}\n", "cross-sections of 60E1 and 60E2"),
        ("  - {name: et, type: elastic_track, contacts: [{wheelset: nowhere, track: track}]}\n", "nowhere"),
        ("  - {name: et, type: elastic_track, x0: .nan, contacts: [{wheelset: ws, track: track}]}\n", "non-finite float"),
    ];
    for (forces, want) in cases {
        let yaml = base(forces);
        let err =
            match embers_framework::model::load_str(&yaml, "bad.yaml", &[], &Registry::builtin()) {
                Ok(_) => panic!("accepted: {forces}"),
                Err(e) => e.to_string(),
            };
        assert!(err.contains(want), "{forces}: {err}");
        assert!(
            err.starts_with("bad.yaml:9:"),
            "{forces}: no file:line:column in {err}"
        );
    }
}
