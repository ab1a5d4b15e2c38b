//! The `wheel_rail_contact` force element: contact geometry → normal contact → tangential contact
//! for one wheelset on one track, one or both wheels (docs/contact.md, "Using the contact in a
//! model"). Each stage is chosen per element:
//!
//! | stage | cheap | detailed |
//! |---|---|---|
//! | geometry | `table`: rigid-constraint table over (y, ψ), lookup | `online`: contact search on the profiles |
//! | normal | `hertz`: Hertz's approach–force law | `bem`: boundary elements on the undeformed gap, prescribed approach |
//! | tangential | `fastsim` / `polach` / `kalker_linear` | `exact`: Kalker's exact steady rolling theory (Gauss–Seidel) |
//!
//! (`online` + `hertz` + any creep law is the default; `bem` goes with `exact` and `online` only.)
//!
//! Markers: `wheelset` (axle centre, its y axis along the axle; it may or may not spin with the
//! wheelset) and `track` (on the track centreline in the plane of the rail tops, x along the track,
//! z up). Per evaluation and wheel:
//!
//! 1. pose of the wheelset relative to the track: lateral `y`, height `z` of the axle centre,
//!    roll and yaw from the direction of the axle (`R = Rz(ψ) Rx(φ)`, spin-free); rail offsets
//!    (irregularities, [`RailOffsets`]) of that side at s = world x of the wheel;
//! 2. geometry, `online` ([`ContactSearch::wheel`] with the rail offsets as the side's
//!    [`RailPose`]): every local gap minimum with interpenetration (gap < 0) is a contact patch
//!    (tread and flange: two-point contact), except that neighbouring minima whose
//!    interpenetration regions join are one patch at the deeper minimum. `table`
//!    ([`GeometryTable`]): only the primary contact, see [`WheelRailContact::table_point`] for
//!    the normal approach from the deviation of the pose from the rigid constraint;
//! 3. normal force: `hertz` from the approach δ = −gap with the curvatures of the geometry
//!    ([`curvatures`], [`hertz::from_approach`]); `bem`: the undeformed gap on a grid in the
//!    tangent plane of the contact point, the wheelset lifted onto first contact and the approach
//!    δ prescribed ([`BemNormal::solve_gap`], warm started from the previous call);
//! 4. creepages of the **wheel relative to the rail** (Kalker's body 1 = wheel) at the contact
//!    point, in the contact frame `x_c` = track x, `n` = contact normal from the rail into the wheel,
//!    `y_c = n × x_c`: ξ = Δv·x_c/V, η = Δv·y_c/V, φ = Δω·n/V, with Δv the velocity of the wheel
//!    material point minus that of the rail material point, and V the forward speed of the axle
//!    relative to the rail, regularised as `V_r = √(V² + v_min²)` (finite creepages at standstill:
//!    there the creep law becomes a stiff viscous law, ξ·V_r = Δv);
//! 5. creep forces on the wheel from the selected law (forces on body 1 oppose its creepage);
//!    `exact` works in the frame of [`super::wheelrail`] (body 1 = rail, s towards the track
//!    centre, n into the rail, the right wheel mirrored): there ξ_w = −ξ, η_w = σ η, φ_w = σ φ and
//!    back on the wheel Fx = −fx_w, Fy = σ fs_w, Mz = σ mn_w (σ = +1 left, −1 right);
//! 6. the force `Fn n + Fx x_c + Fy y_c` and the spin moment `Mz n` act on the wheel at the
//!    contact point, the opposite on the rail; both are moved to the markers with their lever arms.
//!
//! The rails are taken to move with the track marker except along the track: a `moving` track
//! frame may carry the marker along with the vehicle (rail material at rest along x); an
//! irregularity is geometry and gives the rail material no velocity. The cheap stages work on the
//! stack and allocate nothing; the detailed ones keep their solver workspaces per wheel and patch
//! in a mutex-protected cache (warm start) and allocate the patch fields.

use std::sync::{Arc, Mutex};

use crate::geometry::{
    parse_inclination, ContactGeometry, ContactPoint, ContactSearch, GeometryTable, RailPose,
    RegionPatch, TrackGeometry, WheelsetPose, MAX_CONTACTS,
};
use crate::profile::{rail_by_name, wheel_by_name};
use crate::track::irregularity::IrregularitySpec;
use crate::track::RailOffsets;
use embers_framework::force::differences::jacobian_by_differences;
use embers_framework::force::{
    Energy, ForceElement, ForceInput, ForceJacobian, ForceOutput, MarkerId, MarkerState,
};
use embers_framework::math::{Matrix3, Vector3};
use embers_framework::model::registry::{Builder, ForceBuilder, Kind, ParamDoc, TypeInfo};
use embers_framework::model::BuildContext;

use super::exact::{ExactTangential, TangentialMotion};
use super::fastsim::{Fastsim, FastsimPoint};
use super::grid::{GapGrid, Grid};
use super::hertz;
use super::kalker_linear::KalkerLinear;
use super::normal::{BemNormal, NormalSolverKind};
use super::polach::Polach;
use super::wheelrail::{solve_patch_exact, PatchSolution};
use super::{ContactError, Creepage, Material, NormalLoad};

/// The creep-force law of the tangential stage.
#[derive(Debug, Clone, Copy)]
pub enum CreepLaw {
    /// Kalker's FASTSIM (parabolic traction bound, 40 × 40 points)
    Fastsim(Fastsim),
    /// Polach's model (no spin moment)
    Polach(Polach),
    /// Kalker's linear theory (unbounded: small creepages only)
    KalkerLinear,
    /// Kalker's exact steady rolling theory on the BEM pressure field (needs [`NormalStage::Bem`])
    Exact,
}

impl CreepLaw {
    /// True for the laws that give traction and slip fields (friction-energy map).
    pub fn has_field(&self) -> bool {
        matches!(self, CreepLaw::Fastsim(_) | CreepLaw::Exact)
    }
}

fn default_bem_step() -> f64 {
    1e-3
}
fn default_headroom() -> f64 {
    1.6
}
fn default_half_width() -> f64 {
    0.03
}
fn default_normal_tolerance() -> f64 {
    1e-8
}
fn default_tangential_tolerance() -> f64 {
    1e-7
}

/// Discretisation of the boundary-element normal stage (parameter `bem:`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BemOptions {
    /// element length along the track [m]
    #[serde(default = "default_bem_step")]
    pub dx: f64,
    /// element width along the lateral tangent of the profiles [m]
    #[serde(default = "default_bem_step")]
    pub ds: f64,
    /// the grid covers the undeformed interpenetration at `headroom` × the approach (+2 elements)
    #[serde(default = "default_headroom")]
    pub headroom: f64,
    /// largest lateral half-width of a patch [m]
    #[serde(default = "default_half_width")]
    pub max_half_width: f64,
    /// relative tolerance of the normal solver (pressure update) [-]
    #[serde(default = "default_normal_tolerance")]
    pub normal_tolerance: f64,
    /// relative tolerance of the exact tangential sweeps (max |Δp| / max |p|) [-]; a time
    /// integration whose Newton stops at 1e-3 needs no more than 1e-5 (docs/contact.md)
    #[serde(default = "default_tangential_tolerance")]
    pub tangential_tolerance: f64,
}

impl Default for BemOptions {
    fn default() -> Self {
        Self {
            dx: default_bem_step(),
            ds: default_bem_step(),
            headroom: default_headroom(),
            max_half_width: default_half_width(),
            normal_tolerance: default_normal_tolerance(),
            tangential_tolerance: default_tangential_tolerance(),
        }
    }
}

/// The normal stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NormalStage {
    /// Hertz's law per interpenetration region: one equivalent Hertz patch with the region's
    /// strip integral and load-weighted curvature ([`ContactSearch::hertz_regions`]); exact
    /// Hertz for a Hertzian gap, continuous where the deepest point of a flat gap jumps
    Hertz,
    /// Hertz's approach–force law at each gap minimum with the curvatures there; regions that
    /// join are one patch at the deeper minimum (the classic point-contact law; the force
    /// jumps where two minima of a near-conformal gap swap depth)
    HertzPoint,
    /// boundary elements on the undeformed gap (prescribed approach)
    Bem(BemOptions),
}

fn default_table_ymax() -> f64 {
    0.012
}
fn default_table_dy() -> f64 {
    1e-4
}

/// The geometry table of `geometry: table` (parameter `table:`).
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableOptions {
    /// lateral range ±y_max [m]
    #[serde(default = "default_table_ymax")]
    pub y_max: f64,
    /// lateral step [m]
    #[serde(default = "default_table_dy")]
    pub dy: f64,
    /// yaw angles [rad], uniformly spaced (empty: a single table at ψ = 0, yaw ignored)
    #[serde(default)]
    pub yaw: Vec<f64>,
}

impl Default for TableOptions {
    fn default() -> Self {
        Self {
            y_max: default_table_ymax(),
            dy: default_table_dy(),
            yaw: Vec::new(),
        }
    }
}

fn default_bins() -> usize {
    71
}
fn default_u_min() -> f64 {
    -0.035
}
fn default_u_max() -> f64 {
    0.035
}

/// Contact-map channels over the lateral rail-profile coordinate u (parameter `map:`): `bins`
/// bins centred at u_i = u_min + i·Δu, Δu = (u_max − u_min)/(bins − 1), bin i = [u_i ± Δu/2].
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapOptions {
    /// number of bins (≥ 2)
    #[serde(default = "default_bins")]
    pub bins: usize,
    /// centre of the first bin [m]
    #[serde(default = "default_u_min")]
    pub u_min: f64,
    /// centre of the last bin [m]
    #[serde(default = "default_u_max")]
    pub u_max: f64,
}

impl Default for MapOptions {
    fn default() -> Self {
        Self {
            bins: default_bins(),
            u_min: default_u_min(),
            u_max: default_u_max(),
        }
    }
}

impl MapOptions {
    /// Bin width Δu [m].
    pub fn du(&self) -> f64 {
        (self.u_max - self.u_min) / (self.bins - 1) as f64
    }
    /// Centre of bin i [m].
    pub fn centre(&self, i: usize) -> f64 {
        self.u_min + i as f64 * self.du()
    }
}

/// Accumulates the map of one wheel: `p` maximum pressure per bin, `w` friction energy per unit
/// area per bin (empty when the law has no fields).
struct MapSink<'a> {
    opt: Option<MapOptions>,
    p: &'a mut [f64],
    w: &'a mut [f64],
}

impl MapSink<'_> {
    /// bins overlapping [lo, hi] (u, m): (i0, i1, u of the lower edge of bin 0, Δu)
    #[inline]
    fn range(&self, lo: f64, hi: f64) -> Option<(usize, usize, f64, f64)> {
        let o = self.opt?;
        let du = o.du();
        let e0 = o.u_min - 0.5 * du;
        let a = ((lo - e0) / du).floor();
        let b = ((hi - e0) / du).floor();
        let n = o.bins as f64;
        if !(b >= 0.0 && a < n) {
            return None;
        }
        Some((a.max(0.0) as usize, b.min(n - 1.0) as usize, e0, du))
    }
    /// a pressure over the lateral range [lo, hi]: the bins take the maximum
    #[inline]
    fn pressure(&mut self, lo: f64, hi: f64, p: f64) {
        if let Some((i0, i1, _, _)) = self.range(lo, hi) {
            for i in i0..=i1 {
                self.p[i] = self.p[i].max(p);
            }
        }
    }
    /// an energy per unit area `w` [J/m²] spread uniformly over [lo, hi]: each bin gets its
    /// overlap share, w·overlap/Δu (the bin's mean over its width)
    #[inline]
    fn energy(&mut self, lo: f64, hi: f64, w: f64) {
        if self.w.is_empty() {
            return;
        }
        if let Some((i0, i1, e0, du)) = self.range(lo, hi) {
            for i in i0..=i1 {
                let b0 = e0 + i as f64 * du;
                let ov = hi.min(b0 + du) - lo.max(b0);
                if ov > 0.0 {
                    self.w[i] += w * ov / du;
                }
            }
        }
    }
}

/// The lateral extent of one BEM patch on the gap line `h` [m] (undeformed distance at the
/// touching pose; the patch's point at index `c`), walking in direction `dir` (±1): the last
/// index with `h < bound` before the line leaves the bound — or, where the line first leaves this
/// patch's interpenetration (`h ≥ delta`) and then enters another one (`h < delta`: a second
/// gap minimum, a patch of its own), the ridge between them. With `neighbours` (the wheel has
/// other patches: the contact search found the regions apart by its vertical-gap test) any
/// descent past a ridge into `h < delta` ends the patch at the ridge, also where the line's
/// normal distance stays below `delta` in between — else the two criteria disagree in a narrow
/// band of poses and both patches carry both regions. `None` where the bound reaches the end of
/// the line (no bounded patch).
fn own_extent(
    h: &[f64],
    c: usize,
    bound: f64,
    delta: f64,
    dir: isize,
    neighbours: bool,
) -> Option<usize> {
    let n = h.len() as isize;
    let (mut j, mut last) = (c as isize, c);
    let (mut left, mut ridge) = (false, (c, h[c]));
    loop {
        let next = j + dir;
        if next < 0 || next >= n {
            return None;
        }
        let hn = h[next as usize];
        if !(hn < bound) {
            return Some(last);
        }
        if hn >= delta {
            left = true;
        }
        if hn > ridge.1 {
            ridge = (next as usize, hn);
        }
        let past_ridge = hn < ridge.1 && ridge.0 != c;
        if (left || (neighbours && past_ridge)) && hn < delta {
            return Some(ridge.0);
        }
        j = next;
        last = next as usize;
    }
}

/// Which wheels are in contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sides {
    /// the left wheel (track y > 0)
    Left,
    /// the right wheel
    Right,
    /// both wheels
    Both,
}

impl Sides {
    fn range(self) -> std::ops::Range<usize> {
        match self {
            Sides::Left => 0..1,
            Sides::Right => 1..2,
            Sides::Both => 0..2,
        }
    }
}

/// Channels per wheel, in this order, named `left.<c>` / `right.<c>` (followed by the map
/// channels `map_p.<i>`, `map_wfa.<i>` when a map is asked for).
pub const CHANNELS: [&str; 11] = [
    "fn",
    "fx",
    "fy",
    "mz",
    "xi",
    "eta",
    "phi",
    "delta",
    "y_contact_wheel",
    "y_contact_rail",
    "pmax",
];

/// The result of one contact patch (all in the contact frame; forces on the wheel).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PatchResult {
    /// normal force [N]
    pub fn_: f64,
    /// longitudinal creep force on the wheel [N]
    pub fx: f64,
    /// lateral creep force on the wheel (along y_c = n × x_c) [N]
    pub fy: f64,
    /// spin moment on the wheel about n [N·m]
    pub mz: f64,
    /// creepages of the wheel relative to the rail
    pub creep: Creepage,
    /// approach (penetration) [m]
    pub delta: f64,
    /// elastic energy of the normal contact [J]: (2/5) Fn δ (Hertz), (1/2) k ∫ d² ds for a
    /// region with the strip law Fn = k ∫ d ds
    pub potential: f64,
    /// maximum pressure [Pa]
    pub pmax: f64,
    /// semi-axes a (rolling), b (lateral) [m] (BEM: radius of the circle of the contact area)
    pub a: f64,
    /// lateral semi-axis [m]
    pub b: f64,
    /// contact (reference) point on the wheel surface, world frame [m]
    pub point: [f64; 3],
    /// the contact point from the search or the table (track frame)
    pub cp: ContactPoint,
}

/// Solver workspace of one patch of the detailed stage (warm start between calls).
struct PatchWork {
    side: usize,
    wheel_s: f64,
    used: u64,
    shape: (usize, usize),
    normal: BemNormal,
    exact: ExactTangential,
    line: crate::geometry::GapGrid,
    g: crate::geometry::GapGrid,
}

#[derive(Default)]
struct Work {
    stamp: u64,
    slots: Vec<PatchWork>,
}

impl Work {
    /// the slot of the patch at wheel profile coordinate `s` of `side`: the one last used nearest
    /// to it (within 5 mm) and not yet used in this evaluation, else a new or the oldest one
    fn slot(&mut self, side: usize, s: f64) -> &mut PatchWork {
        let stamp = self.stamp;
        let mut best: Option<(usize, f64)> = None;
        for (i, w) in self.slots.iter().enumerate() {
            if w.side != side || w.used == stamp {
                continue;
            }
            let d = (w.wheel_s - s).abs();
            if d < 5e-3 && best.is_none_or(|(_, bd)| d < bd) {
                best = Some((i, d));
            }
        }
        let i = match best {
            Some((i, _)) => i,
            None => {
                let n_side = self.slots.iter().filter(|w| w.side == side).count();
                if n_side < MAX_CONTACTS {
                    let mut normal = BemNormal::new(NormalSolverKind::Auto);
                    normal.tolerance = 1e-8;
                    self.slots.push(PatchWork {
                        side,
                        wheel_s: s,
                        used: 0,
                        shape: (0, 0),
                        normal,
                        exact: ExactTangential::new(TangentialMotion::SteadyRolling {
                            reverse: false,
                        }),
                        line: Default::default(),
                        g: Default::default(),
                    });
                    self.slots.len() - 1
                } else {
                    self.slots
                        .iter()
                        .enumerate()
                        .filter(|(_, w)| w.side == side && w.used != stamp)
                        .min_by_key(|(_, w)| w.used)
                        .map(|(i, _)| i)
                        .unwrap_or(0)
                }
            }
        };
        let w = &mut self.slots[i];
        w.used = stamp;
        w.wheel_s = s;
        w
    }
}

/// The force element.
pub struct WheelRailContact {
    /// `[wheelset, track]`, then the wheel nodes `[left, right]` if any
    pub markers: Vec<MarkerId>,
    /// elastic wheelset: per wheel, the node's position in the wheelset marker's axes (m)
    pub wheel_nodes: Option<[Vector3<f64>; 2]>,
    /// profiles placed in the track
    pub geometry: ContactGeometry,
    /// contact search settings
    pub search: ContactSearch,
    /// wheels in contact
    pub sides: Sides,
    /// normal stage
    pub normal: NormalStage,
    /// creep law
    pub law: CreepLaw,
    /// friction coefficient [-]
    pub mu: f64,
    /// combined elastic constants
    pub material: Material,
    /// strip stiffness of the region law (`normal: hertz`)
    strip: hertz::StripStiffness,
    /// speed regularisation v_min [m/s]: V_r = √(V² + v_min²)
    pub v_min: f64,
    /// geometry table (`geometry: table`); `None`: online contact search
    pub table: Option<Arc<GeometryTable>>,
    /// rail offsets (irregularities) over the world x
    pub rails: Option<Arc<dyn RailOffsets>>,
    /// contact-map channels
    pub map: Option<MapOptions>,
    work: Mutex<Work>,
    /// the element the jacobian is differenced on (detailed stages: their cheap counterpart)
    jacobian_stages: Option<Box<WheelRailContact>>,
}

/// Largest deviation of the wheelset height from the table's rigid constraint [m] for which
/// the table's first-order approach is used; beyond it (≈ 1.5 MN of Hertz load on a tread, or a
/// wheel lifting) the online search takes over for that evaluation.
pub const TABLE_MAX_DZ: f64 = 3e-4;
/// Largest roll deviation from the table's rigid constraint [rad] (0.5 mrad: a wheel 0.4 mm
/// above or below its constraint), as [`TABLE_MAX_DZ`].
pub const TABLE_MAX_DROLL: f64 = 5e-4;

/// Largest approach of a patch [m] accepted as elastic contact: Hertz at 1 mm on a tread carries
/// ≈ 5 MN. Beyond it the wheel is inside the rail (a derailed wheelset, or a state no
/// integrator step should have reached) and the evaluation is an error.
pub const MAX_APPROACH: f64 = 1e-3;

/// Smallest lateral Hertz curvature B used [1/m] (an equivalent radius of 20 m): (nearly)
/// conformal or concave contact has no Hertz ellipse; the floor keeps the law defined there.
pub const B_MIN: f64 = 0.05;

/// Hertz curvatures A (rolling), B (lateral) [1/m] at a contact point: A = κ_wheel,long / 2 (the
/// rail is straight), B = (κ_wheel,lat + κ_rail,lat) / 2, floored at 1e-3 and [`B_MIN`].
pub fn curvatures(cp: &ContactPoint) -> (f64, f64) {
    let a = 0.5 * cp.wheel_curv_long;
    let b = 0.5 * (cp.wheel_curv_lat + cp.rail_curv_lat);
    (a.max(1e-3), b.max(B_MIN))
}

/// Hertz at a prescribed approach δ with one solve of the (iterative) ellipse shape: the unit-force
/// solution scaled, F = (δ/δ₁)^{3/2}, semi-axes and p₀ ∝ F^{1/3} (the same law as
/// [`hertz::from_approach`], at half its cost).
fn hertz_at_approach(ca: f64, cb: f64, delta: f64, mat: &Material) -> Option<hertz::HertzSolution> {
    if !(delta > 0.0 && delta.is_finite()) {
        return None;
    }
    let u = hertz::from_curvatures(ca, cb, 1.0, mat).ok()?;
    let force = (delta / u.approach).powf(1.5);
    let s = force.cbrt();
    Some(hertz::HertzSolution {
        a: u.a * s,
        b: u.b * s,
        p_max: u.p_max * s,
        approach: delta,
        force,
        curv_a: ca,
        curv_b: cb,
    })
}

/// The Hertz stage's input for one patch: curvatures A, B [1/m], and for a strip-law region its
/// normal force [N] and elastic energy [J] (the ellipse is Hertz's for that force); without a
/// region, the approach −gap of the contact point and the energy (2/5) F δ.
#[derive(Debug, Clone, Copy, Default)]
struct HertzInput {
    ca: f64,
    cb: f64,
    region: Option<(f64, f64)>,
}

impl HertzInput {
    /// point contact at `cp`: its curvatures and approach
    fn point(cp: &ContactPoint) -> Self {
        let (ca, cb) = curvatures(cp);
        Self {
            ca,
            cb,
            region: None,
        }
    }
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// Creepages of the wheel relative to the rail at the world point `pc` with contact normal `nn`
/// (world, rail → wheel), x_c = track x, y_c = n × x_c, speed `vr` [m/s].
fn creepage_at(
    ws: &MarkerState,
    tr: &MarkerState,
    pc: &Vector3<f64>,
    nn: &Vector3<f64>,
    vr: f64,
) -> Creepage {
    let xt: Vector3<f64> = tr.rot.column(0).into_owned();
    let yc = nn.cross(&xt);
    let vw = ws.v + ws.w.cross(&(pc - ws.p));
    let vt = tr.v + tr.w.cross(&(pc - tr.p));
    let vrail = vt - xt * tr.v.dot(&xt);
    let dv = vw - vrail;
    let dw = ws.w - tr.w;
    Creepage {
        xi: dv.dot(&xt) / vr,
        eta: dv.dot(&yc) / vr,
        phi: dw.dot(nn) / vr,
    }
}

/// The motion of the two rail heads beyond the track marker and the irregularities — the rail
/// side an elastic track gives the contact (docs/track.md, "Coupling to a vehicle run"): per
/// side `[left, right]`, the head's pose added to the irregularity's (lateral `dy` [m], vertical
/// `dz` [m], roll [rad] about the top of rail, track frame) and its rate (the material velocity
/// of the head as a rigid section: dy/dt, dz/dt [m/s], roll rate [rad/s]), which enters the
/// creepages. Zero for the rigid track.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RailMotion {
    /// pose of each rail head
    pub pose: [RailPose; 2],
    /// rate of each rail head
    pub rate: [RailPose; 2],
}

/// What the contact puts on each rail `[left, right]`: the force in the track frame [N] and its
/// moment about the track x axis through the top of rail [N m] (the generalized forces of
/// [`RailMotion`]'s pose: by virtual work, F_y δdy + F_z δdz + M_x δroll).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RailLoads {
    /// force on each rail (track frame) [N]
    pub force: [Vector3<f64>; 2],
    /// moment about x through each rail's top [N m]
    pub moment_x: [f64; 2],
}

fn add_pose(a: RailPose, b: RailPose) -> RailPose {
    RailPose {
        dy: a.dy + b.dy,
        dz: a.dz + b.dz,
        roll: a.roll + b.roll,
    }
}

impl WheelRailContact {
    /// Relative pose of the wheelset in the track frame and the track-frame offset of the axle
    /// centre along the track (x).
    pub fn pose(ws: &MarkerState, tr: &MarkerState) -> (WheelsetPose, f64) {
        let rt: Matrix3<f64> = tr.rot;
        let d = rt.transpose() * (ws.p - tr.p);
        let e2 = rt.transpose() * ws.rot.column(1).into_owned();
        let roll = e2[2].clamp(-1.0, 1.0).asin();
        let yaw = (-e2[0]).atan2(e2[1]);
        (
            WheelsetPose {
                y: d[1],
                z: d[2],
                roll,
                yaw,
            },
            d[0],
        )
    }

    /// World position of the top of rail `side` in the track marker's cross-section: the
    /// point about which [`RailPose::roll`] and [`RailMotion`] turn the rail.
    fn rail_top_point(&self, side: usize, tr: &MarkerState) -> Vector3<f64> {
        let sigma = if side == 0 { 1.0 } else { -1.0 };
        tr.p + tr.rot * Vector3::new(0.0, sigma * self.geometry.sides[side].rail_top, 0.0)
    }

    /// Rail offsets of wheel `side` (zero without irregularities), evaluated at s = the world x
    /// of the wheel's taping-line circle centre (axle centre + σ·a0 along the axle). The contact
    /// point lies below it within the longitudinal contact offset (millimetres at yaw angles of
    /// milliradians), far below the shortest irregularity wavelengths.
    pub fn rail_pose(&self, side: usize, ws: &MarkerState) -> RailPose {
        match &self.rails {
            Some(r) => {
                let sigma = if side == 0 { 1.0 } else { -1.0 };
                let e2: Vector3<f64> = ws.rot.column(1).into_owned();
                let c = ws.p + e2 * (sigma * self.geometry.sides[side].a0);
                r.at(c[0])[side]
            }
            None => RailPose::default(),
        }
    }

    /// Table geometry: the primary contact of wheel `side` from the rigid-constraint table.
    /// `None` outside the table's lateral range (then the element falls back to the online
    /// search), `Some(None)` without interpenetration.
    ///
    /// The table holds, per y (and ψ), the rigid-constraint height z_c and roll φ_c (both wheels
    /// just touching) and per side the contact point: contact angle δ_c, lateral lever
    /// l = y_contact − y and height h = z_contact − z (≈ −r) relative to the axle centre,
    /// curvatures, radii. The rails of side s displaced laterally by dy_s are the undisplaced
    /// rails with the wheelset at y − dy_s: side s is looked up at y_s = y − dy_s. To first order
    /// in the deviation of the actual pose from the rigid constraint (Δz = z − z_c(y_s),
    /// Δφ = φ − φ_c(y_s)), the wheel surface point at the contact moves by the small rotation Δφ
    /// about the axle centre plus Δz: d_w = (0, −Δφ·h, Δz + Δφ·l); the rail point by its vertical
    /// offset and its roll θ about the top of rail (y_t, 0): d_r = (0, −θ·z_c, dz + θ·(y_c − y_t)).
    /// The surfaces being tangent at the contact, the gap along the normal
    /// n = (0, −σ sin δ_c, cos δ_c) changes by the relative normal displacement:
    /// gap = (d_w − d_r)·n, δ = −gap, i.e. for a vertical offset alone
    /// δ = −(Δz + Δφ·l − dz)·cos δ_c + Δφ·h·σ sin δ_c. Exact for a pure vertical displacement
    /// (the gap minimum does not move along the profile); the neglected terms are of second order
    /// (Δφ², Δφ·δ) plus the linear interpolation of the table (≈ dy²·z_c''/8 = 0.03 µm at 0.1 mm).
    pub fn table_point(
        &self,
        t: &GeometryTable,
        side: usize,
        pose: &WheelsetPose,
        rail: &RailPose,
    ) -> Option<Option<ContactPoint>> {
        let yaw = if t.nyaw > 1 {
            pose.yaw
                .clamp(t.yaw0, t.yaw0 + (t.nyaw - 1) as f64 * t.dyaw)
        } else {
            pose.yaw
        };
        let ys = pose.y - rail.dy;
        let row = t.lookup(ys, yaw)?;
        let sigma = if side == 0 { 1.0 } else { -1.0 };
        let d = row.contact_angle[side];
        let n = [0.0, -sigma * d.sin(), d.cos()];
        let (l, h) = (row.lever[side], row.height[side]);
        let dphi = pose.roll - row.roll;
        let dz = pose.z - row.z;
        if dz.abs() > TABLE_MAX_DZ || dphi.abs() > TABLE_MAX_DROLL {
            // far from the rigid constraint the first-order approach is meaningless (the
            // contact moves along the profiles): the online search takes over
            return None;
        }
        let (wy, wz) = (-dphi * h, dz + dphi * l);
        let yt = sigma * self.geometry.sides[side].rail_top;
        let (py, pz) = (ys + l - yt, row.z + h);
        let (ry, rz) = (-rail.roll * pz, rail.dz + rail.roll * py);
        let gap = (wy - ry) * n[1] + (wz - rz) * n[2];
        if !(gap < 0.0) {
            return Some(None);
        }
        Some(Some(ContactPoint {
            gap,
            gap_vertical: gap / n[2],
            position: [row.x[side], pose.y + l, pose.z + h],
            wheel_s: row.wheel_s[side],
            rail_u: row.rail_u[side],
            rail_v: 0.0,
            rolling_radius: row.r[side],
            contact_angle: d,
            wheel_curv_long: row.wheel_curv_long[side],
            wheel_curv_lat: row.wheel_curv_lat[side],
            rail_curv_lat: row.rail_curv_lat[side],
            normal: n,
            wheel_theta: 0.0,
            edge: false,
        }))
    }

    /// Table geometry on a track whose two rails are displaced (irregularities): the table is
    /// looked up in the plane of the displaced rails, the pose relative to it. The rails' mean
    /// lateral and vertical offsets (y_m, z_m) and their cross level θ = (dz_L − dz_R)/(2 b)
    /// (b the half distance of the rail tops) define that plane; the wheelset pose in it is
    /// y' = y − y_m + θ (z − z_m), z' = z − z_m − θ (y − y_m), φ' = φ − θ, and what is left of
    /// each rail is its lateral offset from the mean and its own roll less θ. The contact point
    /// found there is turned back by θ. So a vertical or cross-level irregularity, which the
    /// wheelset follows, does not count as a deviation from the table's rigid constraint (the
    /// linearisation of [`Self::table_point`] is about the constraint, and a 3 mm vertical
    /// offset of both rails is no 3 mm interpenetration).
    pub fn table_point_on_track(
        &self,
        t: &GeometryTable,
        side: usize,
        pose: &WheelsetPose,
        own: &RailPose,
        ws: &MarkerState,
        other_motion: &RailPose,
    ) -> Option<Option<ContactPoint>> {
        // `own` is this side's rail; the other one from the offsets and its motion
        let other = add_pose(self.rail_pose(1 - side, ws), *other_motion);
        let (rl, rr) = if side == 0 {
            (*own, other)
        } else {
            (other, *own)
        };
        let b = 0.5 * (self.geometry.sides[0].rail_top + self.geometry.sides[1].rail_top);
        let theta = (rl.dz - rr.dz) / (2.0 * b);
        let (ym, zm) = (0.5 * (rl.dy + rr.dy), 0.5 * (rl.dz + rr.dz));
        let (st, ct) = theta.sin_cos();
        let (py, pz) = (pose.y - ym, pose.z - zm);
        let local = WheelsetPose {
            y: ct * py + st * pz,
            z: -st * py + ct * pz,
            roll: pose.roll - theta,
            yaw: pose.yaw,
        };
        let rail = RailPose {
            dy: own.dy - ym,
            dz: 0.0,
            roll: own.roll - theta,
        };
        let cp = match self.table_point(t, side, &local, &rail)? {
            Some(cp) => cp,
            None => return Some(None),
        };
        // back into the track frame: p = o + R(θ) p', n = R(θ) n'
        let turn = |v: [f64; 3]| [v[0], ct * v[1] - st * v[2], st * v[1] + ct * v[2]];
        let p = turn(cp.position);
        Some(Some(ContactPoint {
            position: [p[0], p[1] + ym, p[2] + zm],
            normal: turn(cp.normal),
            ..cp
        }))
    }

    /// Online geometry: the patches of one wheel and their Hertz input; returns their number.
    /// `hertz`: one strip-law patch per interpenetration region
    /// ([`ContactSearch::hertz_regions`]: force, energy, load centre and load-weighted lateral
    /// curvature), so that force and contact point are continuous in the pose where the deepest
    /// point of a flat gap jumps. `hertz_point` and BEM: the gap minima, regions that join as
    /// one patch at the deeper minimum ([`ContactSearch::penetrating_patches`]; the BEM resolves
    /// the region itself).
    fn online_points(
        &self,
        side: usize,
        pose: &WheelsetPose,
        rail: &RailPose,
        out: &mut [ContactPoint; MAX_CONTACTS],
        law: &mut [HertzInput; MAX_CONTACTS],
    ) -> usize {
        if let NormalStage::Hertz = self.normal {
            let mut reg = [RegionPatch::default(); MAX_CONTACTS];
            let strip = &self.strip;
            let k = |a: f64, b: f64| strip.k(a.max(1e-3), b.max(B_MIN));
            let n = self
                .search
                .hertz_regions(&self.geometry, side, pose, rail, &k, &mut reg);
            for i in 0..n {
                let (ca, _) = curvatures(&reg[i].point);
                out[i] = reg[i].point;
                law[i] = HertzInput {
                    ca,
                    cb: reg[i].curv_lat.max(B_MIN),
                    region: Some((reg[i].force, reg[i].energy)),
                };
            }
            return n;
        }
        let n = self
            .search
            .penetrating_patches(&self.geometry, side, pose, rail, None, out);
        for k in 0..n {
            law[k] = HertzInput::point(&out[k]);
        }
        n
    }

    /// Solve all patches of one wheel; calls `f` per patch in contact. Returns the number of patches.
    pub fn solve_side(
        &self,
        side: usize,
        ws: &MarkerState,
        tr: &MarkerState,
        f: impl FnMut(&PatchResult),
    ) -> usize {
        let mut sink = MapSink {
            opt: None,
            p: &mut [],
            w: &mut [],
        };
        self.solve_side_map(side, ws, tr, &mut sink, &RailMotion::default(), f)
    }

    fn solve_side_map(
        &self,
        side: usize,
        ws: &MarkerState,
        tr: &MarkerState,
        map: &mut MapSink,
        rails: &RailMotion,
        mut f: impl FnMut(&PatchResult),
    ) -> usize {
        let (pose, dx) = Self::pose(ws, tr);
        let rail = add_pose(self.rail_pose(side, ws), rails.pose[side]);
        // the rail head's material velocity as a rigid motion about the top of rail: the
        // track marker's velocity field plus (0, ẏ, ż) and the roll rate, for the creepages
        let rate = rails.rate[side];
        let moving;
        let tr = if rate == RailPose::default() {
            tr
        } else {
            let top = self.rail_top_point(side, tr);
            let wx = tr.rot * Vector3::new(rate.roll, 0.0, 0.0);
            moving = MarkerState {
                p: tr.p,
                rot: tr.rot,
                v: tr.v + tr.rot * Vector3::new(0.0, rate.dy, rate.dz) - wx.cross(&(top - tr.p)),
                w: tr.w + wx,
            };
            &moving
        };
        let mut pts = [ContactPoint::default(); MAX_CONTACTS];
        let mut curv = [HertzInput::default(); MAX_CONTACTS];
        let np = match &self.table {
            Some(t) => {
                match self.table_point_on_track(t, side, &pose, &rail, ws, &rails.pose[1 - side]) {
                    Some(Some(cp)) => {
                        pts[0] = cp;
                        curv[0] = HertzInput::point(&cp);
                        1
                    }
                    Some(None) => 0,
                    None => self.online_points(side, &pose, &rail, &mut pts, &mut curv),
                }
            }
            None => self.online_points(side, &pose, &rail, &mut pts, &mut curv),
        };
        if np == 0 {
            return 0;
        }
        let rt: Matrix3<f64> = tr.rot;
        let xt = rt.column(0).into_owned();
        // forward speed of the axle relative to the rails (rails at rest along the track)
        let v = ws.v.dot(&xt);
        let vr = (v * v + self.v_min * self.v_min).sqrt();
        let mut n = 0;
        let mut work = match self.normal {
            NormalStage::Bem(_) => Some(self.work.lock().unwrap_or_else(|e| e.into_inner())),
            NormalStage::Hertz | NormalStage::HertzPoint => None,
        };
        if let Some(w) = work.as_mut() {
            w.stamp += 1;
        }
        for (cp, &hl) in pts[..np].iter().zip(&curv[..np]) {
            let r = match (self.normal, work.as_mut()) {
                (NormalStage::Bem(o), Some(w)) => {
                    let slot = w.slot(side, cp.wheel_s);
                    match self.bem_patch(
                        &o,
                        slot,
                        side,
                        cp,
                        np > 1,
                        &pose,
                        &rail,
                        dx,
                        ws,
                        tr,
                        v,
                        vr,
                        map,
                    ) {
                        Ok(r) => Some(r),
                        // a patch the BEM cannot bound (e.g. conformal beyond ±max_half_width):
                        // Hertz + FASTSIM for this evaluation
                        Err(_e) => self.hertz_patch(
                            &CreepLaw::Fastsim(Fastsim::default()),
                            side,
                            cp,
                            HertzInput::point(cp),
                            dx,
                            ws,
                            tr,
                            v,
                            vr,
                            map,
                        ),
                    }
                }
                _ => self.hertz_patch(&self.law, side, cp, hl, dx, ws, tr, v, vr, map),
            };
            if let Some(r) = r {
                f(&r);
                n += 1;
            }
        }
        n
    }

    /// Hertz normal contact (`hi`) and a closed-form creep law at contact point `cp`.
    #[allow(clippy::too_many_arguments)]
    fn hertz_patch(
        &self,
        law: &CreepLaw,
        side: usize,
        cp: &ContactPoint,
        hi: HertzInput,
        dx: f64,
        ws: &MarkerState,
        tr: &MarkerState,
        v: f64,
        vr: f64,
        map: &mut MapSink,
    ) -> Option<PatchResult> {
        let h = match hi.region {
            Some((f, _)) => hertz::from_curvatures(hi.ca, hi.cb, f, &self.material).ok()?,
            None => hertz_at_approach(hi.ca, hi.cb, -cp.gap, &self.material)?,
        };
        let delta = h.approach;
        let rt: Matrix3<f64> = tr.rot;
        let nn = rt * v3(cp.normal);
        let pc_t = Vector3::new(dx + cp.position[0], cp.position[1], cp.position[2]);
        let pc = tr.p + rt * pc_t;
        let creep = creepage_at(ws, tr, &pc, &nn, vr);
        // running backwards: the laws assume rolling in +x; mirror x (ξ, φ, Fx, Mz change sign)
        let back = v < 0.0;
        let c = if back {
            Creepage {
                xi: -creep.xi,
                eta: creep.eta,
                phi: -creep.phi,
            }
        } else {
            creep
        };
        // map: lateral contact coordinate y (element frame, y_c) → rail u: the lateral tangent
        // towards the field side is σ·y_c, and du/ds = cos(δ − β) (β the rail inclination)
        let sigma = if side == 0 { 1.0 } else { -1.0 };
        let cu = sigma * (cp.contact_angle - self.geometry.sides[side].rail_angle).cos();
        let u_of = |y: f64| cp.rail_u + cu * y;
        if map.opt.is_some() {
            // maximum of the Hertz pressure p0·√(1 − x²/a² − y²/b²) over x, in each bin
            let (u0, u1) = (u_of(-h.b), u_of(h.b));
            if let Some((i0, i1, e0, du)) = map.range(u0.min(u1), u0.max(u1)) {
                for i in i0..=i1 {
                    let (ya, yb) = (
                        (e0 + i as f64 * du - cp.rail_u) / cu,
                        (e0 + (i + 1) as f64 * du - cp.rail_u) / cu,
                    );
                    let ys = 0.0f64.clamp(ya.min(yb), ya.max(yb));
                    let q = 1.0 - (ys / h.b).powi(2);
                    if q > 0.0 {
                        map.p[i] = map.p[i].max(h.p_max * q.sqrt());
                    }
                }
            }
        }
        let (mut fx, fy, mut mz) = match *law {
            CreepLaw::Fastsim(fs) => {
                let r = if map.w.is_empty() {
                    // no visitor: the point loop keeps only the totals
                    fs.solve_hertz(h.a, h.b, h.force, &c, self.mu, &self.material)
                } else {
                    let visit = |q: &FastsimPoint| {
                        let (u0, u1) = (u_of(q.y - 0.5 * q.dy), u_of(q.y + 0.5 * q.dy));
                        // energy per unit area left on the rail as it passes the strip:
                        // ∫ (−p·s) V dx / V
                        map.energy(u0.min(u1), u0.max(u1), q.power_per_speed() * q.dx);
                    };
                    fs.solve_hertz_field(h.a, h.b, h.force, &c, self.mu, &self.material, visit)
                };
                match r {
                    Ok(t) => (t.fx, t.fy, t.mz),
                    Err(_) => (0.0, 0.0, 0.0),
                }
            }
            CreepLaw::Polach(p) => {
                match p.forces(h.a, h.b, h.force, &c, self.mu, vr, &self.material) {
                    Ok((fx, fy)) => (fx, fy, 0.0),
                    Err(_) => (0.0, 0.0, 0.0),
                }
            }
            CreepLaw::KalkerLinear | CreepLaw::Exact => {
                KalkerLinear::default().forces(h.a, h.b, &c, &self.material)
            }
        };
        if back {
            fx = -fx;
            mz = -mz;
        }
        Some(PatchResult {
            fn_: h.force,
            fx,
            fy,
            mz,
            creep,
            delta,
            potential: hi.region.map_or(0.4 * h.force * delta, |(_, e)| e),
            pmax: h.p_max,
            a: h.a,
            b: h.b,
            point: [pc[0], pc[1], pc[2]],
            cp: *cp,
        })
    }

    /// Detailed stage at contact point `cp` (online geometry): BEM normal problem at the prescribed
    /// approach δ = −gap on a grid in the tangent plane of the first-contact point (the wheelset
    /// lifted by the vertical interpenetration), then Kalker's exact theory at the creepages of the
    /// reference point (the weighted centre, `wheelrail::reference_centre`). The grid keeps its
    /// shape while it covers the patch (≤ 6 elements too large), so that the influence kernels
    /// and the warm starts of both solvers are reused.
    #[allow(clippy::too_many_arguments)]
    fn bem_patch(
        &self,
        o: &BemOptions,
        w: &mut PatchWork,
        side: usize,
        cp: &ContactPoint,
        neighbours: bool,
        pose: &WheelsetPose,
        rail: &RailPose,
        dxo: f64,
        ws: &MarkerState,
        tr: &MarkerState,
        v: f64,
        vr: f64,
        map: &mut MapSink,
    ) -> Result<PatchResult, ContactError> {
        w.normal.tolerance = o.normal_tolerance;
        w.exact.tolerance = o.tangential_tolerance;
        let delta = -cp.gap;
        let lift = -cp.gap_vertical;
        let back = v < 0.0;
        let touch = WheelsetPose {
            z: pose.z + lift,
            ..*pose
        };
        let cpt = self
            .search
            .point_at(&self.geometry, side, &touch, rail, cp.wheel_s);
        let ca = (0.5 * cpt.wheel_curv_long).max(1e-3);
        let bound = o.headroom * delta;
        // lateral extent of the undeformed interpenetration at `bound` along the tangent
        let nl = 2 * (o.max_half_width / o.ds).ceil() as usize + 1;
        self.geometry
            .gap_grid(side, &touch, rail, &cpt, 1, nl, o.dx, o.ds, &mut w.line);
        let c = nl / 2;
        let (jlo, jhi) = match (
            own_extent(&w.line.h, c, bound, delta, -1, neighbours),
            own_extent(&w.line.h, c, bound, delta, 1, neighbours),
        ) {
            (Some(lo), Some(hi)) => (lo, hi),
            _ => {
                return Err(ContactError::InvalidInput(
                    "no bounded contact patch within max_half_width".into(),
                ))
            }
        };
        // rows of the grid (centred on the point like the line) outside this patch's own
        // extent are left out: a symmetric grid would otherwise reach into a neighbouring
        // patch's region, and both patches would carry it
        let (o_lo, o_hi) = (jlo as isize - c as isize, jhi as isize - c as isize);
        let half_s = (c - jlo).max(jhi - c) + 2;
        let half_x = ((bound / ca).sqrt() / o.dx).ceil() as usize + 2;
        let need = (2 * half_x, 2 * half_s + 1);
        let (px, ps) = w.shape;
        let mut shape = if px >= need.0 && ps >= need.1 && px <= need.0 + 6 && ps <= need.1 + 6 {
            w.shape
        } else {
            (need.0 + 2, need.1 + 2)
        };
        let mut solved = None;
        for _ in 0..4 {
            let (nx, ns) = shape;
            self.geometry
                .gap_grid(side, &touch, rail, &cpt, nx, ns, o.dx, o.ds, &mut w.g);
            // contact frame of wheelrail.rs: y = s towards the track centre (rows reversed)
            let mut gap = Vec::with_capacity(nx * ns);
            for jj in 0..ns {
                let j = ns - 1 - jj;
                let own = (o_lo..=o_hi).contains(&(j as isize - (ns / 2) as isize));
                for i in 0..nx {
                    // running backwards: the mirror image x → −x (the grid is symmetric in x)
                    let ii = if back { nx - 1 - i } else { i };
                    let h = w.g.h[j * nx + ii];
                    gap.push(if h.is_finite() && own { h } else { 1.0 });
                }
            }
            let y_first = -(w.g.s0 + (ns - 1) as f64 * o.ds);
            let grid = Grid::new(
                w.g.x0 - 0.5 * o.dx,
                y_first - 0.5 * o.ds,
                o.dx,
                o.ds,
                nx,
                ns,
            )?;
            let gg = GapGrid::new(grid, gap)?;
            match w
                .normal
                .solve_gap(&gg, NormalLoad::Approach(delta), &self.material)
            {
                Ok(sol) => {
                    solved = Some((gg, sol));
                    break;
                }
                Err(ContactError::GridTooSmall { .. }) => {
                    shape = ((3 * nx / 2 + 1) & !1, (3 * ns / 2) | 1);
                }
                Err(e) => return Err(e),
            }
        }
        let (gg, mut sol) = solved.ok_or(ContactError::GridTooSmall {
            side: "any".into(),
            count: 0,
        })?;
        w.shape = shape;
        let (grid, pn) = sol
            .field
            .take()
            .ok_or_else(|| ContactError::InvalidInput("BEM gave no field".into()))?;
        // reference point: CONTACT's weighted centre (as the `.inp` reader)
        let [xr, yr] = super::wheelrail::reference_centre(&grid, &gg.gap, delta)
            .ok_or_else(|| ContactError::NoContact("no interpenetration".into()))?;
        let t = w.g.lateral;
        let es = [-t[0], -t[1], -t[2]];
        let en = [-w.g.normal[0], -w.g.normal[1], -w.g.normal[2]];
        let patch = PatchSolution {
            point: cpt,
            gap: gg,
            normal: sol,
            pn,
            side,
            frame: [[1.0, 0.0, 0.0], es, en],
            centre: [xr, yr],
            ref_normal: en,
        };
        let mut rp = patch.reference_point();
        if back {
            // the grid's x is mirrored about the first-contact point (e_x = track x)
            rp[0] = 2.0 * cpt.position[0] - rp[0];
        }
        // the reference point on the wheel surface of the actual pose (as the Hertz path's
        // contact point): lowered by the lift
        let rt: Matrix3<f64> = tr.rot;
        let pc = tr.p + rt * Vector3::new(dxo + rp[0], rp[1], rp[2] - lift);
        let nn = rt * v3(cp.normal);
        let creep = creepage_at(ws, tr, &pc, &nn, vr);
        let sigma = if side == 0 { 1.0 } else { -1.0 };
        // running backwards: creepages of the mirror image (ξ, φ change sign), as the Hertz path
        let m = if back { -1.0 } else { 1.0 };
        let cw = Creepage {
            xi: -m * creep.xi,
            eta: sigma * creep.eta,
            phi: m * sigma * creep.phi,
        };
        w.exact.motion = TangentialMotion::SteadyRolling { reverse: false };
        let (tt, field) = solve_patch_exact(&patch, &cw, self.mu, &self.material, &mut w.exact)?;
        if map.opt.is_some() {
            // lateral grid coordinate y = s towards the track centre: the tangent towards the
            // field side is −y; du/ds = cos(δ − β)
            let cu = -(cpt.contact_angle - self.geometry.sides[side].rail_angle).cos();
            let fg = field.grid;
            for iy in 0..fg.ny {
                let y = fg.yc(iy);
                let (u0, u1) = (
                    cpt.rail_u + cu * (y - 0.5 * fg.dy),
                    cpt.rail_u + cu * (y + 0.5 * fg.dy),
                );
                let (lo, hi) = (u0.min(u1), u0.max(u1));
                let (mut pm, mut e) = (0.0f64, 0.0);
                for ix in 0..fg.nx {
                    let i = iy * fg.nx + ix;
                    pm = pm.max(field.pn[i]);
                    e -= (field.px[i] * field.sx[i] + field.py[i] * field.sy[i]) * fg.dx;
                }
                if pm > 0.0 {
                    map.pressure(lo, hi, pm);
                    map.energy(lo, hi, e);
                }
            }
        }
        let r_eq = (tt.area / std::f64::consts::PI).sqrt();
        Ok(PatchResult {
            fn_: tt.fn_,
            fx: -m * tt.fx,
            fy: sigma * tt.fy,
            mz: m * sigma * tt.mz,
            creep,
            delta,
            // Hertz's (2/5) Fn δ: the BEM's own ∫ p u dA / 2 differs little and is not formed
            potential: 0.4 * tt.fn_ * delta,
            pmax: tt.p_max,
            a: r_eq,
            b: r_eq,
            point: [pc[0], pc[1], pc[2]],
            cp: *cp,
        })
    }

    /// Number of channels per wheel.
    fn side_channels(&self) -> usize {
        CHANNELS.len() + self.map_bins().0 + self.map_bins().1
    }

    /// (pressure bins, energy bins) per wheel
    fn map_bins(&self) -> (usize, usize) {
        match self.map {
            Some(m) => (m.bins, if self.law.has_field() { m.bins } else { 0 }),
            None => (0, 0),
        }
    }
}

impl ForceElement for WheelRailContact {
    fn type_name(&self) -> &'static str {
        "wheel_rail_contact"
    }
    fn markers(&self) -> &[MarkerId] {
        &self.markers
    }
    fn channel_names(&self) -> Vec<String> {
        let mut v = Vec::new();
        let (np, nw) = self.map_bins();
        for side in self.sides.range() {
            let s = if side == 0 { "left" } else { "right" };
            for c in CHANNELS {
                v.push(format!("{s}.{c}"));
            }
            for i in 0..np {
                v.push(format!("{s}.map_p.{i}"));
            }
            for i in 0..nw {
                v.push(format!("{s}.map_wfa.{i}"));
            }
        }
        v
    }
    fn compute(&self, inp: &ForceInput, out: &mut ForceOutput) -> Energy {
        self.compute_all(inp, out, &RailMotion::default(), &mut RailLoads::default())
            .0
    }

    /// the contact is the expensive element: differenced on its own (2 × 12 + 1 evaluations)
    /// instead of once per colour of the system's coloured differences, the detailed stages
    /// through their cheap counterpart
    fn has_jacobian(&self) -> bool {
        true
    }
    fn jacobian(&self, inp: &ForceInput, out: &mut ForceJacobian) {
        let el = match (&self.jacobian_stages, &self.wheel_nodes) {
            (Some(cheap), None) => cheap.as_ref(),
            _ => self,
        };
        let n_channels = el.side_channels() * el.sides.range().len();
        jacobian_by_differences(el, inp, n_channels, out);
    }

    fn compute_checked(&self, inp: &ForceInput, out: &mut ForceOutput) -> Result<Energy, String> {
        let (e, deepest) =
            self.compute_all(inp, out, &RailMotion::default(), &mut RailLoads::default());
        match deepest {
            Some((side, d)) if d > MAX_APPROACH => Err(format!(
                "the {} wheel is {:.2} mm inside its rail (elastic contact ends at {} mm): derailed, or a state the motion cannot reach",
                if side == 0 { "left" } else { "right" },
                d * 1e3,
                MAX_APPROACH * 1e3
            )),
            _ => Ok(e),
        }
    }
}

impl WheelRailContact {
    /// The contact on rails that move beyond the track marker (an elastic track's, `rails`):
    /// wrenches on the markers (the track marker's is the rails' reaction, as on the rigid
    /// track), channels and energy as [`ForceElement::compute`], and the loads on each rail into
    /// `loads` (zeroed first). Returns the energy and the deepest approach (side, m).
    pub fn compute_on_rails(
        &self,
        inp: &ForceInput,
        out: &mut ForceOutput,
        rails: &RailMotion,
        loads: &mut RailLoads,
    ) -> (Energy, Option<(usize, f64)>) {
        self.compute_all(inp, out, rails, loads)
    }

    /// All patches of both wheels: wrenches, channels, energy, the loads on the rails, and the
    /// deepest approach (side, m) of any patch.
    fn compute_all(
        &self,
        inp: &ForceInput,
        out: &mut ForceOutput,
        rails: &RailMotion,
        loads: &mut RailLoads,
    ) -> (Energy, Option<(usize, f64)>) {
        *loads = RailLoads::default();
        let mut deepest: Option<(usize, f64)> = None;
        let (ws, tr) = (&inp.markers[0], &inp.markers[1]);
        let xt: Vector3<f64> = tr.rot.column(0).into_owned();
        let v = ws.v.dot(&xt);
        let vr = (v * v + self.v_min * self.v_min).sqrt();
        let stride = self.side_channels();
        let (np, _) = self.map_bins();
        let mut e = Energy::default();
        for (k, side) in self.sides.range().enumerate() {
            let block = &mut out.channels[k * stride..(k + 1) * stride];
            block.iter_mut().for_each(|c| *c = 0.0);
            let (ch, maps) = block.split_at_mut(CHANNELS.len());
            let (mp, mw) = maps.split_at_mut(np);
            // the maps only where the channels are recorded: their per-point binning would be
            // a fifth of the integrator's evaluations (the channels stay zero in those)
            let mut sink = if inp.record {
                MapSink {
                    opt: self.map,
                    p: mp,
                    w: mw,
                }
            } else {
                MapSink {
                    opt: None,
                    p: &mut [],
                    w: &mut [],
                }
            };
            let mut best = 0.0;
            let (mut sfn, mut sfx, mut sfy, mut smz) = (0.0, 0.0, 0.0, 0.0);
            let wr = &mut *out.wrenches;
            let (wsk, slot) = self.side_marker(side, inp.markers);
            let at = inp.markers[slot].p;
            let top = self.rail_top_point(side, tr);
            let (mut rail_f, mut rail_mx) = (Vector3::zeros(), 0.0);
            self.solve_side_map(side, &wsk, tr, &mut sink, rails, |r| {
                let nn = tr.rot * v3(r.cp.normal);
                let yc = nn.cross(&xt);
                let f = nn * r.fn_ + xt * r.fx + yc * r.fy;
                let m = nn * r.mz;
                let pc = v3(r.point);
                wr[slot].force += f;
                wr[slot].torque += (pc - at).cross(&f) + m;
                wr[1].force -= f;
                wr[1].torque -= (pc - tr.p).cross(&f) + m;
                rail_f -= f;
                rail_mx -= xt.dot(&((pc - top).cross(&f) + m));
                // frictional power −(F·Δv + Mz Δω_n), Δv = ξ V_r
                e.potential += r.potential;
                e.dissipated -= (r.fx * r.creep.xi + r.fy * r.creep.eta + r.mz * r.creep.phi) * vr;
                if deepest.is_none_or(|(_, d)| r.delta > d) {
                    deepest = Some((side, r.delta));
                }
                sfn += r.fn_;
                sfx += r.fx;
                sfy += r.fy;
                smz += r.mz;
                if r.fn_ > best {
                    best = r.fn_;
                    ch[4] = r.creep.xi;
                    ch[5] = r.creep.eta;
                    ch[6] = r.creep.phi;
                    ch[7] = r.delta;
                    ch[8] = r.cp.wheel_s;
                    ch[9] = r.cp.rail_u;
                    ch[10] = r.pmax;
                }
            });
            ch[0] = sfn;
            ch[1] = sfx;
            ch[2] = sfy;
            ch[3] = smz;
            loads.force[side] = tr.rot.transpose() * rail_f;
            loads.moment_x[side] = rail_mx;
        }
        (e, deepest)
    }
}

/// Rail inclination as `1:40`, a slope number, or 0.
#[derive(serde::Deserialize)]
#[serde(untagged)]
enum Inclination {
    Number(f64),
    Text(String),
}

/// A profile name; YAML reads an unquoted `60E1` as the number 600.
#[derive(serde::Deserialize)]
#[serde(untagged)]
enum Name {
    Text(String),
    Number(f64),
}

fn default_profile_wheel() -> Name {
    Name::Text("S1002".into())
}
fn default_profile_rail() -> Name {
    Name::Text("60E1".into())
}
fn default_side() -> Sides {
    Sides::Both
}
fn default_geometry() -> String {
    "online".into()
}
fn default_normal() -> String {
    "hertz".into()
}
fn default_tangential() -> String {
    "fastsim".into()
}
fn default_mu() -> f64 {
    0.35
}
fn default_young() -> f64 {
    2.1e11
}
fn default_poisson() -> f64 {
    0.28
}
fn default_radius() -> f64 {
    0.46
}
fn default_gauge() -> f64 {
    1.435
}
fn default_flange_back() -> f64 {
    1.360
}
fn default_v_min() -> f64 {
    0.1
}

/// Parameters of `wheel_rail_contact` (SI units).
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// marker at the axle centre, y along the axle
    pub wheelset: String,
    /// marker on the track centreline (rail-top plane), x along the track, z up
    pub track: String,
    #[serde(default = "default_side")]
    side: Sides,
    #[serde(default = "default_profile_wheel")]
    wheel: Name,
    #[serde(default = "default_profile_rail")]
    rail: Name,
    #[serde(default = "default_gauge")]
    gauge: f64,
    #[serde(default)]
    inclination: Option<Inclination>,
    #[serde(default = "default_flange_back")]
    flange_back_spacing: f64,
    #[serde(default = "default_geometry")]
    geometry: String,
    #[serde(default)]
    table: Option<TableOptions>,
    #[serde(default = "default_normal")]
    normal: String,
    #[serde(default)]
    bem: Option<BemOptions>,
    #[serde(default = "default_tangential")]
    tangential: String,
    #[serde(default = "default_mu")]
    mu: f64,
    #[serde(default = "default_young")]
    young: f64,
    #[serde(default = "default_poisson")]
    poisson: f64,
    #[serde(default = "default_radius")]
    rolling_radius: f64,
    #[serde(default = "default_v_min")]
    v_min: f64,
    #[serde(default)]
    fastsim_points: Option<[usize; 2]>,
    #[serde(default)]
    irregularity: Option<IrregularitySpec>,
    #[serde(default)]
    map: Option<MapOptions>,
    /// elastic wheelset: markers `[left, right]` on the treads, fixed in its non-rotating frame
    #[serde(default)]
    wheel_nodes: Option<[String; 2]>,
}

/// Settings of the element without the markers (for direct construction, e.g. in tests).
#[derive(Clone)]
pub struct Settings {
    /// wheels in contact
    pub sides: Sides,
    /// wheel profile (name or file)
    pub wheel: String,
    /// rail profile (name or file)
    pub rail: String,
    /// track parameters (gauge, inclination, flange back spacing, nominal rolling radius)
    pub track: TrackGeometry,
    /// geometry table (`geometry: table`); `None`: online contact search
    pub table: Option<TableOptions>,
    /// normal stage
    pub normal: NormalStage,
    /// creep law
    pub law: CreepLaw,
    /// friction coefficient [-]
    pub mu: f64,
    /// Young's modulus [Pa]
    pub young: f64,
    /// Poisson ratio [-]
    pub poisson: f64,
    /// speed regularisation [m/s]
    pub v_min: f64,
    /// rail offsets (irregularities) over the world x; `None`: ideal rails
    pub rails: Option<Arc<dyn RailOffsets>>,
    /// contact-map channels
    pub map: Option<MapOptions>,
}

impl std::fmt::Debug for Settings {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Settings")
            .field("sides", &self.sides)
            .field("wheel", &self.wheel)
            .field("rail", &self.rail)
            .field("track", &self.track)
            .field("table", &self.table)
            .field("normal", &self.normal)
            .field("law", &self.law)
            .field("mu", &self.mu)
            .field("young", &self.young)
            .field("poisson", &self.poisson)
            .field("v_min", &self.v_min)
            .field("rails", &self.rails.as_ref().map(|_| "RailOffsets"))
            .field("map", &self.map)
            .finish()
    }
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            sides: Sides::Both,
            wheel: "S1002".into(),
            rail: "60E1".into(),
            track: TrackGeometry::default(),
            table: None,
            normal: NormalStage::Hertz,
            law: CreepLaw::Fastsim(Fastsim::default()),
            mu: default_mu(),
            young: default_young(),
            poisson: default_poisson(),
            v_min: default_v_min(),
            rails: None,
            map: None,
        }
    }
}

/// Geometry tables built so far in this process (a coach has several identical wheelsets).
static TABLES: Mutex<Vec<(String, Arc<GeometryTable>)>> = Mutex::new(Vec::new());

/// The stage combination: `Err((parameter, message))` if invalid.
pub fn check_stages(
    table: bool,
    normal: &NormalStage,
    law: &CreepLaw,
) -> Result<(), (&'static str, String)> {
    match (normal, law) {
        (NormalStage::Bem(_), CreepLaw::Exact) => {}
        (NormalStage::Bem(_), _) => {
            return Err((
                "normal",
                "`bem` needs `tangential: exact` (the BEM pressure field feeds Kalker's exact theory); with fastsim, polach or kalker_linear use `normal: hertz`".into(),
            ))
        }
        (NormalStage::Hertz | NormalStage::HertzPoint, CreepLaw::Exact) => {
            return Err((
                "tangential",
                "`exact` needs `normal: bem` (a pressure field on a grid); with `normal: hertz` the available laws are fastsim, polach, kalker_linear".into(),
            ))
        }
        _ => {}
    }
    if table && matches!(normal, NormalStage::Bem(_)) {
        return Err((
            "geometry",
            "`table` goes with `normal: hertz` only (the BEM stage needs the profiles: use `geometry: online`)".into(),
        ));
    }
    Ok(())
}

impl WheelRailContact {
    /// Build from settings and the two markers `[wheelset, track]`.
    /// Take wheel `side`'s contact kinematics at node markers (`[left, right]`, material points on
    /// the treads of an elastic wheelset, fixed in its non-rotating frame) instead of the
    /// wheelset marker: each wheel moves locally as a rigid wheel carried by its node, and its
    /// contact wrench is applied at the node with the moment of the offset to the contact point.
    /// `offsets`: the nodes in the wheelset marker's axes (m).
    pub fn with_wheel_nodes(mut self, nodes: [MarkerId; 2], offsets: [Vector3<f64>; 2]) -> Self {
        self.markers.truncate(2);
        self.markers.extend(nodes);
        self.wheel_nodes = Some(offsets);
        self
    }

    /// The wheelset marker that wheel `side` sees (the virtual axle centre carried rigidly by its
    /// node, if any) and the marker slot its wrench goes to.
    fn side_marker(&self, side: usize, markers: &[MarkerState]) -> (MarkerState, usize) {
        match &self.wheel_nodes {
            None => (markers[0].clone(), 0),
            Some(off) => {
                let n = &markers[2 + side];
                let d = n.rot * off[side];
                (
                    MarkerState {
                        p: n.p - d,
                        rot: n.rot,
                        v: n.v - n.w.cross(&d),
                        w: n.w,
                    },
                    2 + side,
                )
            }
        }
    }

    pub fn new(s: &Settings, markers: [MarkerId; 2]) -> Result<Self, String> {
        let wheel = wheel_by_name(&s.wheel).map_err(|e| format!("wheel: {e}"))?;
        let rail = rail_by_name(&s.rail).map_err(|e| format!("rail: {e}"))?;
        let geometry =
            ContactGeometry::symmetric(s.track, &wheel, &rail).map_err(|e| e.to_string())?;
        let material = Material::from_young(s.young, s.poisson).map_err(|e| e.to_string())?;
        // the centred wheelset must touch both rails near its taping lines: a gauge or flange
        // back spacing that puts the wheels beside the rails is a model error, not a derailment
        let centred = ContactSearch::default()
            .rigid(&geometry, 0.0, 0.0, &[RailPose::default(); 2])
            .map_err(|e| {
                format!(
                    "the centred wheelset cannot stand on the rails (gauge {} m, flange back spacing {} m): {e}",
                    s.track.gauge, s.track.flange_back_spacing
                )
            })?;
        for (k, w) in centred.wheels.iter().enumerate() {
            let side = if k == 0 { "left" } else { "right" };
            match w.primary() {
                Some(p) if (p.rolling_radius - s.track.nominal_radius).abs() < 0.02 => {}
                Some(p) => {
                    return Err(format!(
                        "the centred wheelset touches the {side} rail {:.1} mm from the taping line (rolling radius {:.1} mm, nominal {:.1} mm): check gauge {} m, flange back spacing {} m and the profiles",
                        p.wheel_s * 1e3,
                        p.rolling_radius * 1e3,
                        s.track.nominal_radius * 1e3,
                        s.track.gauge,
                        s.track.flange_back_spacing
                    ))
                }
                None => {
                    return Err(format!(
                        "the centred wheelset does not touch the {side} rail: check gauge {} m and flange back spacing {} m",
                        s.track.gauge, s.track.flange_back_spacing
                    ))
                }
            }
        }
        if !(s.mu > 0.0 && s.mu.is_finite()) {
            return Err(format!("mu = {} must be positive", s.mu));
        }
        if !(s.v_min > 0.0 && s.v_min.is_finite()) {
            return Err(format!("v_min = {} m/s must be positive", s.v_min));
        }
        check_stages(s.table.is_some(), &s.normal, &s.law).map_err(|(k, m)| format!("{k}: {m}"))?;
        if let NormalStage::Bem(o) = &s.normal {
            let ok = |x: f64| x > 0.0 && x.is_finite();
            if !(ok(o.dx) && ok(o.ds) && o.headroom >= 1.0 && ok(o.max_half_width)) {
                return Err(format!(
                    "bem: dx, ds, max_half_width must be positive and headroom ≥ 1 (got {o:?})"
                ));
            }
            let tol_ok = |x: f64| x > 0.0 && x < 0.1;
            if !(tol_ok(o.normal_tolerance) && tol_ok(o.tangential_tolerance)) {
                return Err(format!(
                    "bem: normal_tolerance and tangential_tolerance must lie in (0, 0.1) (got {} and {})",
                    o.normal_tolerance, o.tangential_tolerance
                ));
            }
            if o.max_half_width / o.ds > 2000.0 {
                return Err(format!("bem: ds = {} m is too small", o.ds));
            }
        }
        if let Some(m) = &s.map {
            if m.bins < 2 || !(m.u_max > m.u_min) {
                return Err(format!(
                    "map: needs bins ≥ 2 and u_max > u_min (got {} bins, u {} … {} m)",
                    m.bins, m.u_min, m.u_max
                ));
            }
        }
        let search = ContactSearch::default();
        let table = match &s.table {
            None => None,
            Some(t) => {
                if !(t.dy > 0.0 && t.y_max >= t.dy && t.y_max.is_finite()) {
                    return Err(format!(
                        "table: needs 0 < dy ≤ y_max (got dy = {}, y_max = {})",
                        t.dy, t.y_max
                    ));
                }
                if t.y_max / t.dy > 1e5 {
                    return Err(format!("table: dy = {} m is too small", t.dy));
                }
                let n = t.yaw.len();
                if n > 2 {
                    let d = (t.yaw[n - 1] - t.yaw[0]) / (n - 1) as f64;
                    let uniform = d > 0.0
                        && t.yaw.iter().enumerate().all(|(k, y)| {
                            (y - (t.yaw[0] + k as f64 * d)).abs()
                                <= 1e-9 * d.abs().max(1e-12) + 1e-15
                        });
                    if !uniform {
                        return Err(format!(
                            "table: the yaw angles must be increasing and uniformly spaced (got {:?})",
                            t.yaw
                        ));
                    }
                } else if n == 2 && !(t.yaw[1] > t.yaw[0]) {
                    return Err(format!(
                        "table: the yaw angles must be increasing (got {:?})",
                        t.yaw
                    ));
                }
                let key = format!("{}|{}|{:?}|{:?}|{:?}", s.wheel, s.rail, s.track, t, search);
                let mut cache = TABLES.lock().unwrap_or_else(|e| e.into_inner());
                match cache.iter().find(|(k, _)| *k == key) {
                    Some((_, tab)) => Some(tab.clone()),
                    None => {
                        let yaws = if t.yaw.is_empty() {
                            vec![0.0]
                        } else {
                            t.yaw.clone()
                        };
                        let tab = GeometryTable::compute(&geometry, &search, t.y_max, t.dy, &yaws)
                            .map_err(|e| format!("table: {e}"))?;
                        let tab = Arc::new(tab);
                        cache.push((key, tab.clone()));
                        Some(tab)
                    }
                }
            }
        };
        Ok(Self {
            markers: markers.to_vec(),
            geometry,
            search,
            sides: s.sides,
            normal: s.normal,
            law: s.law,
            mu: s.mu,
            strip: hertz::StripStiffness::new(&material).map_err(|e| e.to_string())?,
            material,
            v_min: s.v_min,
            table,
            rails: s.rails.clone(),
            map: s.map,
            work: Mutex::new(Work::default()),
            wheel_nodes: None,
            jacobian_stages: Self::jacobian_stages(s, markers)?,
        })
    }

    /// The cheap counterpart (region Hertz + FASTSIM 20 × 20, same geometry and rails) of an
    /// element with detailed stages, or `None`: the iteration matrix only needs derivatives
    /// close to the true ones, and the detailed stages cost ≈ 10 ms per evaluation, 25 of them
    /// per jacobian — and their grid moves with the contact point, which makes differences of
    /// 1e-7 m rough.
    fn jacobian_stages(s: &Settings, markers: [MarkerId; 2]) -> Result<Option<Box<Self>>, String> {
        if !matches!(s.normal, NormalStage::Bem(_)) && !matches!(s.law, CreepLaw::Exact) {
            return Ok(None);
        }
        let cheap = Settings {
            normal: NormalStage::Hertz,
            law: CreepLaw::Fastsim(Fastsim {
                nx: 20,
                ny: 20,
                ..Fastsim::default()
            }),
            table: None,
            map: None,
            ..s.clone()
        };
        Ok(Some(Box::new(Self::new(&cheap, markers)?)))
    }
}

fn build(ctx: &BuildContext) -> embers_framework::Result<Box<dyn ForceElement>> {
    Ok(Box::new(build_contact(ctx)?))
}

/// The contact of a `wheel_rail_contact` entry (also of each entry of an `elastic_track`'s
/// `contacts`).
pub fn build_contact(ctx: &BuildContext) -> embers_framework::Result<WheelRailContact> {
    let p: Params = ctx.params()?;
    let markers = [
        ctx.marker("wheelset", &p.wheelset)?,
        ctx.marker("track", &p.track)?,
    ];
    let nodes = match &p.wheel_nodes {
        None => None,
        Some([l, r]) => {
            let ids = [ctx.marker("wheel_nodes", l)?, ctx.marker("wheel_nodes", r)?];
            let (p0, r0) = (
                ctx.initial_position(markers[0]),
                ctx.initial_rotation(markers[0]),
            );
            let off = ids.map(|id| r0.transpose() * (ctx.initial_position(id) - p0));
            for (k, o) in off.iter().enumerate() {
                let sigma = if k == 0 { 1.0 } else { -1.0 };
                if !(sigma * o.y > 0.0) {
                    return Err(ctx.error_at(
                        "wheel_nodes",
                        format!(
                            "wheel node {} lies at y = {:.4} m in the wheelset axes; the left node needs y > 0, the right y < 0",
                            k, o.y
                        ),
                    ));
                }
            }
            Some((ids, off))
        }
    };
    let table = match p.geometry.as_str() {
        "online" => {
            if p.table.is_some() {
                return Err(ctx.error_at(
                    "table",
                    "`table` settings apply to `geometry: table` only".into(),
                ));
            }
            None
        }
        "table" => Some(p.table.clone().unwrap_or_default()),
        g => {
            return Err(ctx.error_at(
                "geometry",
                format!("unknown geometry stage `{g}` (available: online, table)"),
            ))
        }
    };
    let normal = match p.normal.as_str() {
        "hertz" => {
            if p.bem.is_some() {
                return Err(
                    ctx.error_at("bem", "`bem` settings apply to `normal: bem` only".into())
                );
            }
            NormalStage::Hertz
        }
        "hertz_point" => {
            if p.bem.is_some() {
                return Err(
                    ctx.error_at("bem", "`bem` settings apply to `normal: bem` only".into())
                );
            }
            NormalStage::HertzPoint
        }
        "bem" => NormalStage::Bem(p.bem.unwrap_or_default()),
        n => {
            return Err(ctx.error_at(
                "normal",
                format!("unknown normal stage `{n}` (available: hertz, hertz_point, bem)"),
            ))
        }
    };
    let law = match p.tangential.as_str() {
        "fastsim" => {
            let mut f = Fastsim::default();
            if let Some([nx, ny]) = p.fastsim_points {
                if nx < 2 || ny < 2 {
                    return Err(ctx.error_at(
                        "fastsim_points",
                        format!("[{nx}, {ny}]: FASTSIM needs at least 2 points along and across"),
                    ));
                }
                f.nx = nx;
                f.ny = ny;
            }
            CreepLaw::Fastsim(f)
        }
        "polach" => CreepLaw::Polach(Polach::default()),
        "kalker_linear" | "linear" => CreepLaw::KalkerLinear,
        "exact" => CreepLaw::Exact,
        t => {
            return Err(ctx.error_at(
                "tangential",
                format!(
                    "unknown tangential stage `{t}` (available: fastsim, polach, kalker_linear; exact with normal: bem)"
                ),
            ))
        }
    };
    check_stages(table.is_some(), &normal, &law).map_err(|(k, m)| ctx.error_at(k, m))?;
    ctx.positive("mu", p.mu)?;
    ctx.positive("young", p.young)?;
    ctx.positive("v_min", p.v_min)?;
    let inclination = match &p.inclination {
        None => (1.0f64 / 40.0).atan(),
        Some(Inclination::Number(x)) => x.atan(),
        Some(Inclination::Text(t)) => {
            parse_inclination(t).map_err(|e| ctx.error_at("inclination", e.to_string()))?
        }
    };
    let track = TrackGeometry {
        gauge: p.gauge,
        inclination,
        flange_back_spacing: p.flange_back_spacing,
        nominal_radius: p.rolling_radius,
        ..TrackGeometry::default()
    };
    let name = |key: &str, n: Name| match n {
        Name::Text(t) => Ok(t),
        Name::Number(x) => Err(ctx.error_at(
            key,
            format!("the profile name was read as the number {x}: quote it (e.g. rail: \"60E1\")"),
        )),
    };
    let (wheel, rail) = (name("wheel", p.wheel)?, name("rail", p.rail)?);
    let rails: Option<Arc<dyn RailOffsets>> = match &p.irregularity {
        None => None,
        Some(spec) => {
            let irr = spec
                .build(&ctx.model_dir())
                .map_err(|e| ctx.error_at("irregularity", e))?;
            Some(Arc::new(irr))
        }
    };
    let s = Settings {
        sides: p.side,
        wheel,
        rail,
        track,
        table,
        normal,
        law,
        mu: p.mu,
        young: p.young,
        poisson: p.poisson,
        v_min: p.v_min,
        rails,
        map: p.map,
    };
    let key = |m: &str| {
        ["table", "bem", "map"]
            .into_iter()
            .find(|k| m.starts_with(&format!("{k}:")))
            .unwrap_or("")
    };
    let mut e = WheelRailContact::new(&s, markers).map_err(|m| ctx.error_at(key(&m), m))?;
    if let Some((ids, off)) = nodes {
        e = e.with_wheel_nodes(ids, off);
    }
    Ok(e)
}

inventory::submit! {
    TypeInfo {
        kind: Kind::Force,
        name: "wheel_rail_contact",
        description: "wheel-rail contact of a wheelset on a track: geometry (online contact search on the profiles, or a rigid-constraint table), normal contact (Hertz or boundary elements), creep forces (FASTSIM, Polach, Kalker's linear theory, or Kalker's exact theory on the BEM field); rail irregularities at the contact; contact-map channels",
        params: &[
            ParamDoc { name: "wheelset", unit: "", doc: "marker at the axle centre, y axis along the axle (need not spin)", default: None },
            ParamDoc { name: "track", unit: "", doc: "marker on the track centreline in the rail-top plane, x along the track, z up", default: None },
            ParamDoc { name: "side", unit: "", doc: "left | right | both", default: Some("both") },
            ParamDoc { name: "wheel_nodes", unit: "", doc: "elastic wheelset: [left, right] markers on the treads (fixed in its non-rotating frame) carrying the wheels' contact kinematics and forces", default: Some("none (rigid wheelset)") },
            ParamDoc { name: "wheel", unit: "", doc: "wheel profile: S1002 or a file", default: Some("S1002") },
            ParamDoc { name: "rail", unit: "", doc: "rail profile: 60E1, 60E2, 54E1 or a file", default: Some("60E1") },
            ParamDoc { name: "gauge", unit: "m", doc: "track gauge (14 mm below the rail top)", default: Some("1.435") },
            ParamDoc { name: "inclination", unit: "", doc: "rail inclination `1:n`, a slope, or 0", default: Some("1:40") },
            ParamDoc { name: "flange_back_spacing", unit: "m", doc: "distance between the wheels' inner faces", default: Some("1.360") },
            ParamDoc { name: "geometry", unit: "", doc: "geometry stage: online (contact search per evaluation, two-point contact) | table (rigid-constraint table built at start, primary contact only; normal approach from the deviation of z and roll from the rigid constraint)", default: Some("online") },
            ParamDoc { name: "table", unit: "m, rad", doc: "geometry: table only: {y_max [m], dy [m], yaw: [rad, uniformly spaced; empty = yaw ignored]}", default: Some("{y_max: 0.012, dy: 1.0e-4, yaw: []}") },
            ParamDoc { name: "normal", unit: "", doc: "normal stage: hertz (one equivalent Hertz patch per interpenetration region) | hertz_point (Hertz at each gap minimum) | bem (boundary elements at the prescribed approach; needs tangential: exact, geometry: online)", default: Some("hertz") },
            ParamDoc { name: "bem", unit: "m", doc: "normal: bem only: {dx, ds: element sizes [m], headroom: grid covers the interpenetration at headroom × approach, max_half_width [m], normal_tolerance, tangential_tolerance: relative solver tolerances [-] (1e-6 and 1e-5 are enough for a time integration)}", default: Some("{dx: 1.0e-3, ds: 1.0e-3, headroom: 1.6, max_half_width: 0.03, normal_tolerance: 1.0e-8, tangential_tolerance: 1.0e-7}") },
            ParamDoc { name: "tangential", unit: "", doc: "creep law: fastsim | polach | kalker_linear (with normal: hertz) | exact (Kalker's exact steady rolling on the BEM field, with normal: bem)", default: Some("fastsim") },
            ParamDoc { name: "mu", unit: "", doc: "friction coefficient", default: Some("0.35") },
            ParamDoc { name: "young", unit: "Pa", doc: "Young's modulus of wheel and rail", default: Some("2.1e11") },
            ParamDoc { name: "poisson", unit: "", doc: "Poisson ratio of wheel and rail", default: Some("0.28") },
            ParamDoc { name: "rolling_radius", unit: "m", doc: "wheel radius at the taping line", default: Some("0.46") },
            ParamDoc { name: "fastsim_points", unit: "", doc: "FASTSIM discretisation [points per strip, strips]", default: Some("[40, 40]") },
            ParamDoc { name: "v_min", unit: "m/s", doc: "speed regularisation of the creepages, V_r = sqrt(V^2 + v_min^2)", default: Some("0.1") },
            ParamDoc { name: "irregularity", unit: "", doc: "rail irregularities (track::irregularity spec; files relative to the model file): rail offsets at the world x of each wheel, applied in the contact geometry", default: None },
            ParamDoc { name: "map", unit: "m", doc: "contact-map channels <side>.map_p.<i> [Pa] (max pressure over the rolling direction) and <side>.map_wfa.<i> [J/m^2] (friction energy per unit rail area per passage; fastsim and exact only) in bins centred at u_min + i (u_max - u_min)/(bins - 1) of the rail profile coordinate u", default: Some("none; {bins: 71, u_min: -0.035, u_max: 0.035} when given") },
        ],
        builder: Builder::Force(build as ForceBuilder),
    }
}

#[cfg(test)]
mod tests {
    use super::own_extent;

    /// A gap line with two interpenetration regions (two gap minima, as S1002 on 60E1 1:40 in
    /// two-point contact): the patch at the first minimum ends at the ridge between them, not
    /// at the far edge of the second region — otherwise both patches' grids carry the second
    /// region (the wheel load doubled at the coach's first flange-root contact, t = 1.52 s).
    #[test]
    fn a_patch_ends_at_the_ridge_before_a_neighbouring_region() {
        // h = k (j − j_i)² (+ 20 µm) about minima at j = 50 and 70: the ridge at j = 60 is
        // 130 µm high, above the approach and below the bound, so the two regions are apart
        // at the approach and joined at the bound
        let (delta, bound) = (1.0e-4, 1.6e-4); // m: approach, headroom × approach
        let k = 1.3e-6; // m per index²
        let line: Vec<f64> = (0..121)
            .map(|j| {
                let j = j as f64;
                (k * (j - 50.0).powi(2)).min(k * (j - 70.0).powi(2) + 2.0e-5)
            })
            .collect();
        // the first minimum's own region towards the second ends at the ridge (j = 60)
        let hi = own_extent(&line, 50, bound, delta, 1, false).unwrap();
        assert_eq!(hi, 60, "ends at {hi}");
        // away from the second region: the last point below the bound
        let lo = own_extent(&line, 50, bound, delta, -1, false).unwrap();
        assert!(line[lo] < bound && line[lo - 1] >= bound, "lo {lo}");
        // seen from the second minimum, its own region ends at the same ridge
        assert_eq!(own_extent(&line, 70, bound, delta, -1, false).unwrap(), 60);
        // one region: the extent is where the line leaves the bound
        let single: Vec<f64> = (0..121).map(|j| k * (j as f64 - 60.0).powi(2)).collect();
        let hi = own_extent(&single, 60, bound, delta, 1, false).unwrap();
        assert!(single[hi] < bound && single[hi + 1] >= bound);
        // a ridge below the approach (one region by the line's distance): one patch carries
        // both minima — unless the search found two patches, which then part at the ridge
        let low: Vec<f64> = (0..121)
            .map(|j| {
                let j = j as f64;
                (0.7 * k * (j - 50.0).powi(2)).min(0.7 * k * (j - 70.0).powi(2) + 2.0e-5)
            })
            .collect();
        assert!(low[60] < delta);
        let far = own_extent(&low, 50, bound, delta, 1, false).unwrap();
        assert!(far > 70, "one patch ends at {far}");
        let ridge = (50..=70)
            .max_by(|&a, &b| low[a].total_cmp(&low[b]))
            .unwrap();
        assert_eq!(own_extent(&low, 50, bound, delta, 1, true).unwrap(), ridge);
        // a bound that reaches the end of the line: no bounded patch
        assert!(own_extent(&vec![0.0; 21], 10, bound, delta, 1, false).is_none());
    }
}
