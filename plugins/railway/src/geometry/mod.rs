//! Wheel–rail contact geometry of a wheelset on two rails: placement of the profiles in the track,
//! contact search (all contact points, tread and flange, two-point contact), rolling radii,
//! contact angles, curvatures, the undeformed gap over a potential contact area, and precomputed
//! geometry tables with interpolation.
//!
//! Coordinates: track frame x along the track, y lateral to the **left**, z **up** (metres,
//! radians). Side index 0 = left (σ = +1), 1 = right (σ = −1). Per side a mirrored lateral
//! coordinate `Ỹ = σ·y` (positive towards that side's field side) is used so that both sides are
//! treated identically. Wheelset pose: lateral `y`, vertical `z` of the axle centre, roll `φ`
//! (about x, positive lifts the left wheel), yaw `ψ` (about z).
//!
//! Method: the *locus of potential contact points* on the wheel. For each profile coordinate `s`
//! of the wheel (a surface of revolution), the point of its rolling circle whose surface normal has
//! no longitudinal component is the only candidate for contact with a prismatic rail
//! (the rail normal lies in the cross-section); with yaw this point moves off the vertical plane of
//! the axle. Contact points are the local minima over `s` of the vertical distance between this
//! locus, projected into the cross-section, and the rail profile (Netter, Schupp, Rulka &
//! Schroeder 1998, *New aspects of contact modelling and validation within multibody system
//! simulation of railway vehicles*, VSD 29 suppl.; Shabana, Zaazaa & Sugiyama 2008, *Railroad
//! Vehicle Dynamics*, ch. 4). The rigid constraint (both wheels touching) fixes `z` and `φ`: the
//! roll is found by a bracketed secant iteration on the difference of the two wheels' minimum gaps,
//! which is continuous and monotonic in `φ` even across contact jumps.

pub mod gap;
pub mod search;
pub mod table;
pub mod track;

pub use gap::GapGrid;
pub use search::{
    ContactPoint, ContactSearch, RailPose, RegionPatch, WheelContacts, WheelsetContact,
    WheelsetPose, MAX_CONTACTS,
};
pub use table::{GeometryTable, TableRow};
pub use track::{parse_inclination, GeometryError, TrackGeometry};

use crate::profile::{ProfileFn, RailProfile, WheelProfile};

/// One side (wheel + rail) placed in the track, mirrored lateral coordinates.
#[derive(Debug, Clone)]
pub struct SideGeometry {
    /// Wheel profile `F(s)` [m].
    pub wheel: ProfileFn,
    /// Name of the wheel profile.
    pub wheel_name: String,
    /// Radius at the taping line [m].
    pub r0: f64,
    /// Axle coordinate (outwards from the wheelset centre) of the taping line `s = 0` [m].
    pub a0: f64,
    /// Rail surface `Z(Ỹ)` in the mirrored track frame: inclined, top of rail at Z = 0, gauge point
    /// at Ỹ = gauge/2 [m].
    pub rail: ProfileFn,
    /// Name of the rail profile.
    pub rail_name: String,
    /// Rotation applied to the upright rail profile (the inclination) [rad].
    pub rail_angle: f64,
    /// Translation applied after the rotation: `(Ỹ, Z) = R(angle)(u, v) + offset` [m].
    pub rail_offset: [f64; 2],
    /// Ỹ of the top of rail [m].
    pub rail_top: f64,
    /// Lateral clearance between flange face and gauge face at the gauge depth, centred wheelset
    /// [m] (`None` for a wheel without flange).
    pub flange_clearance: Option<f64>,
}

impl SideGeometry {
    /// Rail profile coordinates `(u, v)` (upright rail, u towards the field side) of a point
    /// `(Ỹ, Z)` of the mirrored track frame [m].
    pub fn rail_local(&self, yt: f64, z: f64) -> [f64; 2] {
        let (c, s) = (self.rail_angle.cos(), self.rail_angle.sin());
        let (dy, dz) = (yt - self.rail_offset[0], z - self.rail_offset[1]);
        [c * dy + s * dz, -s * dy + c * dz]
    }
}

/// Contact geometry of one wheelset on one track: the two placed sides plus the parameters.
#[derive(Debug, Clone)]
pub struct ContactGeometry {
    /// Track parameters.
    pub track: TrackGeometry,
    /// `[left, right]`.
    pub sides: [SideGeometry; 2],
}

/// Steepest rail slope kept in the rail function [rad]: 80°. Steeper parts (the lower head side)
/// cannot touch a wheel whose flange angle is below 80° (S1002: 70°).
pub const RAIL_MAX_SLOPE: f64 = 80.0 * std::f64::consts::PI / 180.0;
/// Grid step of the rail function [m].
pub const RAIL_STEP: f64 = 5e-5;

fn place_rail(
    track: &TrackGeometry,
    rail: &RailProfile,
) -> Result<(ProfileFn, [f64; 2], f64), GeometryError> {
    let beta = track.inclination;
    let (c, s) = (beta.cos(), beta.sin());
    let curve = &rail.curve;
    let rot = |p: [f64; 2]| [c * p[0] - s * p[1], s * p[0] + c * p[1]];
    let (_, tmax) = curve.t_range();
    let n: usize = 4000;
    // top of rail: highest point of the inclined profile (dense sampling + golden refinement)
    let mut kbest = 0;
    let mut zbest = f64::NEG_INFINITY;
    for k in 0..=n {
        let p = rot(curve.eval(tmax * k as f64 / n as f64).0);
        if p[1] > zbest {
            zbest = p[1];
            kbest = k;
        }
    }
    let (mut a, mut b) = (
        tmax * (kbest.saturating_sub(1)) as f64 / n as f64,
        tmax * ((kbest + 1).min(n)) as f64 / n as f64,
    );
    for _ in 0..80 {
        let m1 = a + 0.382 * (b - a);
        let m2 = a + 0.618 * (b - a);
        if rot(curve.eval(m1).0)[1] > rot(curve.eval(m2).0)[1] {
            b = m2
        } else {
            a = m1
        }
    }
    let ttop = 0.5 * (a + b);
    let top = rot(curve.eval(ttop).0);
    // gauge point: first crossing of Z = top - depth going from the top towards the gauge side
    let target = if track.gauge_from_profile_origin {
        rot([0.0, 0.0])[1] - track.gauge_depth
    } else {
        top[1] - track.gauge_depth
    };
    let mut t1 = ttop;
    let dt = tmax / n as f64;
    let mut found = None;
    while t1 > 0.0 {
        let t0 = (t1 - dt).max(0.0);
        if rot(curve.eval(t0).0)[1] <= target {
            let (mut lo, mut hi) = (t0, t1);
            for _ in 0..80 {
                let m = 0.5 * (lo + hi);
                if rot(curve.eval(m).0)[1] <= target {
                    lo = m
                } else {
                    hi = m
                }
            }
            found = Some(rot(curve.eval(0.5 * (lo + hi)).0)[0]);
            break;
        }
        t1 = t0;
    }
    let yg = found.ok_or_else(|| GeometryError::BadParameter {
        name: "gauge measuring depth [m]",
        value: track.gauge_depth,
        why: format!(
            "the rail profile '{}' does not reach {:.1} mm below its top on the gauge side",
            curve.name,
            track.gauge_depth * 1e3
        ),
    })?;
    let offset = [0.5 * track.gauge - yg, -top[1]];
    let f = curve.to_function(beta, offset, top[0] + offset[0], RAIL_MAX_SLOPE, RAIL_STEP)?;
    Ok((f, offset, top[0] + offset[0]))
}

impl ContactGeometry {
    /// Place wheels and rails: `wheels = [left, right]`, `rails = [left, right]`, rolling radii at
    /// the taping line `r0 = [left, right]` [m]. Profiles are given in side-local coordinates (see
    /// [`crate::profile`]), so the same profile serves for both sides (symmetric wheelset).
    pub fn new(
        track: TrackGeometry,
        wheels: [&WheelProfile; 2],
        rails: [&RailProfile; 2],
        r0: [f64; 2],
    ) -> Result<Self, GeometryError> {
        track.validate()?;
        let mut sides = Vec::with_capacity(2);
        for i in 0..2 {
            if !(r0[i] > 0.1 && r0[i] < 1.0) {
                return Err(GeometryError::BadParameter {
                    name: "wheel rolling radius [m]",
                    value: r0[i],
                    why: "outside 0.1 … 1.0 m".into(),
                });
            }
            let (rail, rail_offset, rail_top) = place_rail(&track, rails[i])?;
            let a0 = 0.5 * track.flange_back_spacing + track.measuring_plane;
            let mut side = SideGeometry {
                wheel: wheels[i].f.clone(),
                wheel_name: wheels[i].name().to_string(),
                r0: r0[i],
                a0,
                rail,
                rail_name: rails[i].name().to_string(),
                rail_angle: track.inclination,
                rail_offset,
                rail_top,
                flange_clearance: None,
            };
            side.flange_clearance = flange_clearance(&track, &side);
            if let Some(c) = side.flange_clearance {
                if c <= 0.0 {
                    return Err(GeometryError::FlangeInsideRail {
                        side: if i == 0 { "left" } else { "right" },
                        gauge_m: track.gauge,
                        fb_m: track.flange_back_spacing,
                        clearance_mm: c * 1e3,
                        depth_mm: track.gauge_depth * 1e3,
                    });
                }
            }
            sides.push(side);
        }
        let right = sides.pop().unwrap();
        let left = sides.pop().unwrap();
        Ok(Self {
            track,
            sides: [left, right],
        })
    }

    /// Same wheel and rail profile on both sides, radius `track.nominal_radius`.
    pub fn symmetric(
        track: TrackGeometry,
        wheel: &WheelProfile,
        rail: &RailProfile,
    ) -> Result<Self, GeometryError> {
        let r = track.nominal_radius;
        Self::new(track, [wheel, wheel], [rail, rail], [r, r])
    }
}

/// Lateral clearance flange face ↔ gauge face at the gauge depth for the centred wheelset whose
/// taping line is at the height of the top of rail: `gauge/2 − (a0 + s_f)` where `F(s_f) = depth`
/// on the flange face (first crossing from the taping line towards the flange). `None` if the
/// wheel has no flange that high.
fn flange_clearance(track: &TrackGeometry, side: &SideGeometry) -> Option<f64> {
    let (lo, _) = side.wheel.range();
    let h = side.wheel.step();
    let mut s = 0.0;
    let target = track.gauge_depth;
    while s - h >= lo {
        let f1 = side.wheel.value(s - h);
        if f1 >= target {
            // linear interpolation within the cell (0.05 mm)
            let f0 = side.wheel.value(s);
            let sf = s - h * (target - f0) / (f1 - f0);
            return Some(0.5 * track.gauge - (side.a0 + sf));
        }
        s -= h;
    }
    None
}
