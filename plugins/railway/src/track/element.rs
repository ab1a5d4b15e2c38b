//! The `elastic_track` force element: one elastic track section (`super::elastic`) with its
//! modal coordinates as the element's internal states, and the wheel–rail contacts of the
//! wheelsets that run on it (docs/track.md, "Elastic track in a model").
//!
//! States z = [η, η̇] (the kept track modes): η̈ = Φ_head(x)ᵀ(F_y, F_z, M_x) − ΦᵀCΦ η̇ − Ω² η, with
//! the loads on each rail from each contact at the wheel's position x along the section (the
//! wheelset's world x minus `x0`, modulo the section length: the vehicle laps the ring). Each
//! contact sees the rail heads' pose and material velocity there
//! (`WheelRailContact::compute_on_rails`); the irregularities stay applied by world distance.
//! The track's rails are placed where the contacts' geometry puts them (profile, inclination,
//! the top of rail), so the two agree.
//!
//! Not yet: an analytic jacobian. The integrators difference the element's states like any
//! other (one right-hand side per state and colour), which suits short sections and few modes;
//! docs/track.md gives the plan for the structured jacobian.

use super::elastic::{ElasticTrack, RailNode, TrackParams};
use crate::contact::element::{build_contact, RailLoads, RailMotion, WheelRailContact};
use crate::geometry::RailPose;
use embers_framework::force::{Energy, ForceElement, ForceInput, ForceOutput, MarkerId};
use embers_framework::model::registry::{Builder, ForceBuilder, Kind, ParamDoc, TypeInfo};
use embers_framework::model::BuildContext;
use std::sync::Mutex;

/// Channels per contact and side.
const SIDE_CHANNELS: [&str; 3] = ["rail_dy", "rail_dz", "rail_roll"];

/// Work arrays of one evaluation (allocated once).
#[derive(Debug)]
struct Scratch {
    shapes: [Vec<[f64; 3]>; 2],
    force: Vec<f64>,
}

/// The element.
pub struct ElasticTrackElement {
    track: ElasticTrack,
    heads: [RailNode; 2],
    contacts: Vec<WheelRailContact>,
    markers: Vec<MarkerId>,
    x0: f64,
    /// channel count of each contact
    contact_channels: Vec<usize>,
    scratch: Mutex<Scratch>,
}

impl ElasticTrackElement {
    /// An element over `track` with `contacts` (each on markers `[wheelset, track]`, in order
    /// in `markers`), the section's x = 0 at world x `x0` [m].
    pub fn new(
        track: ElasticTrack,
        contacts: Vec<WheelRailContact>,
        markers: Vec<MarkerId>,
        x0: f64,
    ) -> Self {
        let heads = [track.rail_head(0), track.rail_head(1)];
        let n = track.omega.len();
        let contact_channels = contacts.iter().map(|c| c.channel_names().len()).collect();
        let scratch = Mutex::new(Scratch {
            shapes: [vec![[0.0; 3]; n], vec![[0.0; 3]; n]],
            force: vec![0.0; n],
        });
        ElasticTrackElement {
            track,
            heads,
            contacts,
            markers,
            x0,
            contact_channels,
            scratch,
        }
    }

    /// The track section.
    pub fn track(&self) -> &ElasticTrack {
        &self.track
    }

    /// the evaluation; returns the energy and the first contact error
    fn evaluate(&self, inp: &ForceInput, out: &mut ForceOutput) -> (Energy, Option<String>) {
        let n = self.track.omega.len();
        let (eta, rate) = inp.z.split_at(n);
        let mut guard = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
        let sc = &mut *guard;
        sc.force.iter_mut().for_each(|f| *f = 0.0);
        let len = self.track.params.length();
        let mut energy = Energy::default();
        let mut error = None;
        let mut off = 0;
        for (c, contact) in self.contacts.iter().enumerate() {
            let mk = &inp.markers[2 * c..2 * c + 2];
            let x = (mk[0].p[0] - self.x0).rem_euclid(len);
            let mut motion = RailMotion::default();
            for side in 0..2 {
                self.heads[side].shapes(x, &mut sc.shapes[side], None);
                let (mut p, mut r) = ([0.0; 3], [0.0; 3]);
                for (m, s) in sc.shapes[side].iter().enumerate() {
                    for k in 0..3 {
                        p[k] += s[k] * eta[m];
                        r[k] += s[k] * rate[m];
                    }
                }
                motion.pose[side] = RailPose {
                    dy: p[0],
                    dz: p[1],
                    roll: p[2],
                };
                motion.rate[side] = RailPose {
                    dy: r[0],
                    dz: r[1],
                    roll: r[2],
                };
            }
            let nc = self.contact_channels[c];
            let mut loads = RailLoads::default();
            let mut no_states: [f64; 0] = [];
            let (e, deepest) = contact.compute_on_rails(
                &ForceInput {
                    t: inp.t,
                    markers: mk,
                    z: &[],
                    record: inp.record,
                },
                &mut ForceOutput {
                    wrenches: &mut out.wrenches[2 * c..2 * c + 2],
                    z_dot: &mut no_states,
                    channels: &mut out.channels[off..off + nc],
                },
                &motion,
                &mut loads,
            );
            if let Some((side, d)) = deepest {
                if d > crate::contact::element::MAX_APPROACH && error.is_none() {
                    error = Some(format!(
                        "contact {c}: the {} wheel is {:.2} mm inside its rail: derailed, or a state the motion cannot reach",
                        if side == 0 { "left" } else { "right" },
                        d * 1e3
                    ));
                }
            }
            energy.dissipated += e.dissipated;
            energy.potential += e.potential;
            off += nc;
            for side in 0..2 {
                let (fy, fz, mx) = (
                    loads.force[side].y,
                    loads.force[side].z,
                    loads.moment_x[side],
                );
                for (m, s) in sc.shapes[side].iter().enumerate() {
                    sc.force[m] += s[0] * fy + s[1] * fz + s[2] * mx;
                }
                let p = motion.pose[side];
                out.channels[off..off + 3].copy_from_slice(&[p.dy, p.dz, p.roll]);
                off += 3;
            }
            out.channels[off] = x;
            off += 1;
        }
        // the track's modal equations, block by block (ΦᵀCΦ is zero between blocks)
        let (zq, zv) = out.z_dot.split_at_mut(n);
        zq.copy_from_slice(rate);
        let (mut stored, mut diss) = (0.0, 0.0);
        let cm = &self.track.modal_damping;
        for block in &self.track.block_modes {
            for &i in block {
                let cv: f64 = block.iter().map(|&j| cm[(i, j)] * rate[j]).sum();
                let w2 = self.track.omega[i] * self.track.omega[i];
                zv[i] = sc.force[i] - cv - w2 * eta[i];
                diss += rate[i] * cv;
                stored += 0.5 * (rate[i] * rate[i] + w2 * eta[i] * eta[i]);
            }
        }
        out.channels[off] = stored;
        // the track's kinetic and strain energy is the element's stored energy
        energy.potential += stored;
        energy.dissipated += diss;
        (energy, error)
    }
}

impl ForceElement for ElasticTrackElement {
    fn type_name(&self) -> &'static str {
        "elastic_track"
    }
    fn markers(&self) -> &[MarkerId] {
        &self.markers
    }
    fn n_states(&self) -> usize {
        2 * self.track.omega.len()
    }
    fn channel_names(&self) -> Vec<String> {
        let mut v = Vec::new();
        for (c, contact) in self.contacts.iter().enumerate() {
            for name in contact.channel_names() {
                v.push(format!("c{c}.{name}"));
            }
            for side in ["left", "right"] {
                for ch in SIDE_CHANNELS {
                    v.push(format!("c{c}.{side}.{ch}"));
                }
            }
            v.push(format!("c{c}.x"));
        }
        v.push("energy".into());
        v
    }
    fn compute(&self, inp: &ForceInput, out: &mut ForceOutput) -> Energy {
        self.evaluate(inp, out).0
    }
    fn compute_checked(&self, inp: &ForceInput, out: &mut ForceOutput) -> Result<Energy, String> {
        match self.evaluate(inp, out) {
            (e, None) => Ok(e),
            (_, Some(err)) => Err(err),
        }
    }
}

/// Parameters of `elastic_track` besides `contacts` (SI units).
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    /// the section: sleepers, pads, ballast, cut-offs (rail, inclination and rail spacing come
    /// from the contacts)
    #[serde(default)]
    track: serde_json::Value,
    /// world x of the section's x = 0 [m]
    #[serde(default)]
    x0: f64,
    /// the wheel–rail contacts on this section (each a `wheel_rail_contact` entry)
    #[allow(dead_code)]
    contacts: Vec<serde_json::Value>,
}

fn build(ctx: &BuildContext) -> embers_framework::Result<Box<dyn ForceElement>> {
    let p: Params = ctx.params()?;
    if !p.x0.is_finite() {
        return Err(ctx.error_at("x0", format!("must be finite, got {}", p.x0)));
    }
    let n = ctx.entries("contacts");
    if n == 0 {
        return Err(ctx.error_at("contacts", "needs at least one wheel–rail contact".into()));
    }
    let mut contacts = Vec::with_capacity(n);
    let mut markers = Vec::with_capacity(2 * n);
    for i in 0..n {
        let sub = ctx.entry("contacts", i)?;
        let c = build_contact(&sub)?;
        markers.extend_from_slice(&c.markers[..2]);
        if c.markers.len() > 2 {
            return Err(sub.error_at(
                "wheel_nodes",
                "elastic wheelsets on the elastic track are not supported yet".into(),
            ));
        }
        contacts.push(c);
    }
    // the rails where the first contact's geometry places them
    let g = &contacts[0].geometry;
    for (i, c) in contacts.iter().enumerate().skip(1) {
        if c.geometry.track != g.track || c.geometry.sides[0].rail_top != g.sides[0].rail_top {
            return Err(ctx.entry("contacts", i)?.error_at(
                "",
                "every contact on one track section needs the same rail, gauge and inclination"
                    .into(),
            ));
        }
    }
    let mut track_json = if p.track.is_null() {
        serde_json::json!({})
    } else {
        p.track.clone()
    };
    let obj = track_json
        .as_object_mut()
        .ok_or_else(|| ctx.error_at("track", "must be a mapping".into()))?;
    for k in ["rail", "inclination", "rail_spacing"] {
        if obj.contains_key(k) {
            return Err(ctx.error_at("track", format!("`{k}` comes from the contacts (their rail profile, inclination and gauge); leave it out")));
        }
    }
    let mut params: TrackParams =
        serde_json::from_value(track_json).map_err(|e| ctx.error_at("track", e.to_string()))?;
    // the rail section of the SAFE model: the contacts' rail profile by name
    let first = ctx.entry("contacts", 0)?;
    let rail = first
        .params_json()
        .get("rail")
        .map(|v| {
            v.as_str()
                .map(str::to_string)
                .unwrap_or_else(|| v.to_string())
        })
        .unwrap_or_else(|| "60E1".into());
    if rail != "60E1" && rail != "60E2" {
        return Err(first.error_at(
            "rail",
            format!("the elastic track has the cross-sections of 60E1 and 60E2, not `{rail}`"),
        ));
    }
    params.rail = rail;
    params.inclination = g.track.inclination;
    params.rail_spacing = g.sides[0].rail_top + g.sides[1].rail_top;
    let track = ElasticTrack::new(params).map_err(|e| ctx.error_at("track", e.to_string()))?;
    Ok(Box::new(ElasticTrackElement::new(
        track, contacts, markers, p.x0,
    )))
}

inventory::submit! {
    TypeInfo {
        kind: Kind::Force,
        name: "elastic_track",
        description: "an elastic track section (two SAFE rails on sleepers, pads and ballast, reduced to its own modes, as the element's states) with the wheel-rail contacts of the wheelsets on it: the contacts see the rail heads' pose and velocity at the wheels and load the rails; the wheels lap the section",
        params: &[
            ParamDoc { name: "contacts", unit: "", doc: "list of wheel_rail_contact entries (their parameters) on this section; rigid wheelsets", default: None },
            ParamDoc { name: "track", unit: "SI", doc: "track section: sleepers, spacing [m], pad_stiffness/pad_damping/ballast_stiffness/ballast_damping {lateral, vertical, longitudinal} [N/m, N s/m per rail seat], sleeper_mass [kg], sleeper_inertia [kg m^2], sleeper_height, sleeper_width [m], material, mesh_size [m], rail_cutoff_hz, cutoff_hz [Hz] (docs/track.md); rail, inclination and rail spacing come from the contacts", default: Some("the defaults of docs/track.md") },
            ParamDoc { name: "x0", unit: "m", doc: "world x of the section's x = 0 (mid-span)", default: Some("0") },
        ],
        builder: Builder::Force(build as ForceBuilder),
    }
}
