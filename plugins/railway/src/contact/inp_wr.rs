//! MODULE 1 (wheel–rail contact with profiles) of CONTACT's `.inp` format (Vollebregt's user
//! guide, "Input for module 1"): the subset used by the Manchester benchmark cases
//! `mbench_a22_left.inp`, `mbench_a22_right.inp` — steady rolling (T = 3) with creepages from the wheelset kinematics
//! (F = 0), prescribed vertical force (N = 1), Coulomb friction (L = 0), exact theory (M = 0),
//! SIMPACK profiles (`.prw`, `.prr`, MIRRORY = 0, SCALE = 1, no smoothing) found relative to the
//! `.inp`, no cant, left (C = 0) or right (C = 1) wheel. Units of the file: mm, N, rad, mm/s.
//!
//! CONTACT's track frame has y to the right and z down; ours y to the left and z up (a rotation
//! by 180° about x): y = −Y, z = −Z, roll unchanged, yaw = −YAW; angular velocities likewise
//! (ω_x = VROLL, ω_y = −VPITCH, ω_z = −VYAW). The rail profile of the benchmark is already
//! inclined (1:40, see its file comment), so the rail is placed with inclination 0.
//!
//! Per case: the contact search on the wheel at the given lateral shift, roll and yaw; the BEM
//! normal problem on the gap of the real profiles, in CONTACT's contact frame (weighted centre
//! and weighted angle, [`super::wheelrail`]), at the normal force that gives the prescribed
//! vertical force FZ = Fn cos δ + Fs sin δ (iterated with the tangential solve); the creepages at
//! the reference point from the wheelset velocities; the exact tangential theory. When the loaded
//! wheel has separate interpenetration regions (farther apart than D_SEP), each is a patch,
//! solved at a common wheelset height. One result per case and patch; the right wheel in
//! CONTACT's right-side signs.

use std::path::{Path, PathBuf};

use crate::geometry::{ContactGeometry, ContactSearch, RailPose, TrackGeometry, WheelsetPose};
use crate::profile::io;

use super::exact::{ExactTangential, TangentialMotion};
use super::inp::{digits, InpResult, Lines};
use super::normal::{BemNormal, NormalSolverKind};
use super::wheelrail::{
    solve_patch_exact, solve_patch_normal, solve_patches_penetrated, PatchOptions, PatchSolution,
    WheelsetVelocity,
};
use super::{ContactError, ContactTotals, Creepage, Material, NormalLoad, TractionField};

/// Persistent MODULE 1 input state (values are kept between cases unless re-read).
#[derive(Default)]
pub(crate) struct WrState {
    config: u32,
    t: u32,
    n: u32,
    f: u32,
    b: u32,
    m: u32,
    l: u32,
    fstat: f64,
    fkin: f64,
    mat: Option<Material>,
    dx: f64,
    ds: f64,
    /// A_SEP [rad], D_SEP [mm] (patch separation; None: CONTACT's defaults 90°, 8 mm)
    sep: Option<(f64, f64)>,
    gaught: f64,
    gaugwd: f64,
    cant: f64,
    rail_file: Option<PathBuf>,
    rail_dev: [f64; 3],
    fbdist: f64,
    fbpos: f64,
    nomrad: f64,
    wheel_file: Option<PathBuf>,
    pos: [f64; 6],
    vel: [f64; 6],
    geo: Option<ContactGeometry>,
    unsupported: Option<String>,
    /// set: `solve` records each case's set-up here instead of solving it
    pub(crate) collect: Option<Vec<Module1Case>>,
}

/// The set-up of one MODULE 1 case, in the contact search's frame and SI units: what CONTACT
/// solves, for other contact models to be run on the same geometry.
#[derive(Debug, Clone)]
pub struct Module1Case {
    /// case number, from 1
    pub case: usize,
    /// profiles and track
    pub geometry: ContactGeometry,
    /// 0 left, 1 right wheel
    pub side: usize,
    /// wheelset pose (y, roll, yaw; `z` = 0, the height is found from the load)
    pub pose: WheelsetPose,
    /// rail displacement
    pub rail: RailPose,
    /// prescribed vertical force FZ on the rail [N]
    pub fz: f64,
    /// combined elastic constants (GG, POISS)
    pub material: Material,
}

fn profile_line(
    lines: &mut Lines,
    dir: Option<&Path>,
    what: &str,
) -> Result<PathBuf, ContactError> {
    let (ln, toks) = lines.next(what)?;
    let name = toks[0].trim_matches('\'').to_string();
    let nums: Vec<f64> = toks[1..]
        .iter()
        .filter_map(|t| super::inp::parse_num(t))
        .collect();
    if nums.len() < 3 {
        return Err(ContactError::InvalidInput(format!(
            "{}:{ln}: expected name, MIRRORY, SCALE, SMOOTH ({what})",
            lines.file
        )));
    }
    if nums[0] != 0.0 || (nums[1] - 1.0).abs() > 1e-12 || nums[2] != 0.0 {
        return Err(ContactError::Unsupported(format!(
            "profile '{name}': MIRRORY = {}, SCALE = {}, SMOOTH = {} (only 0, 1, 0)",
            nums[0], nums[1], nums[2]
        )));
    }
    Ok(match dir {
        Some(d) => d.join(&name),
        None => PathBuf::from(&name),
    })
}

impl WrState {
    pub(crate) fn read_case(
        &mut self,
        lines: &mut Lines,
        dir: Option<&Path>,
    ) -> Result<(), ContactError> {
        let (_, t1) = lines.next("C-P-B-T-N-F-S digits")?;
        let d1 = digits(&t1[0]);
        let (_s, f, n, t, b, _p, c) = (d1[0], d1[1], d1[2], d1[3], d1[4], d1[5], d1[6]);
        let (_, t2) = lines.next("V-L-D-C-M-Z-E digits")?;
        let d2 = digits(&t2[0]);
        let (e, z, m, ci, d, l, _v) = (d2[0], d2[1], d2[2], d2[3], d2[4], d2[5], d2[6]);
        let (_, t3) = lines.next("H-G-I-A-O-W-R digits")?;
        let d3 = digits(&t3[0]);
        let g = d3[5];
        self.config = c;
        self.t = t;
        self.n = n;
        self.f = f;
        self.b = b;
        self.m = m;
        self.unsupported = None;
        if g != 1 {
            lines.nums("MAXGS, MAXIN, MAXNR, MAXOUT, EPS", 5)?;
        }
        match l {
            0 => {
                let v = lines.nums("FSTAT, FKIN", 2)?;
                self.fstat = v[0];
                self.fkin = v[1];
                self.l = 0;
            }
            1 => {}
            _ => {
                return Err(ContactError::Unsupported(format!(
                    "friction law L = {l} in MODULE 1"
                )))
            }
        }
        if ci >= 2 {
            let v = lines.nums("POISS 1,2, GG 1,2", 4)?;
            self.mat = Some(Material::combine(v[2] * 1e6, v[0], v[3] * 1e6, v[1])?);
        }
        if m != 0 {
            return Err(ContactError::Unsupported(format!(
                "material model M = {m} in MODULE 1"
            )));
        }
        if d >= 2 {
            let v = lines.nums("DX, DS, DQREL, A_SEP, D_SEP, D_COMB", 6)?;
            self.dx = v[0];
            self.ds = v[1];
            self.sep = Some((v[3], v[4]));
        }
        let mut new_geo = false;
        match z {
            0 => {}
            3 => {
                let v = lines.nums("GAUGHT, GAUGSQ, GAUGWD, CANT", 4)?;
                self.gaught = v[0];
                if v[1] != 0.0 {
                    self.unsupported = Some(format!("GAUGSQ = {}", v[1]));
                }
                self.gaugwd = v[2];
                self.cant = v[3];
                self.rail_file = Some(profile_line(lines, dir, "rail profile")?);
                let v = lines.nums("DY, DZ, ROLL, VY, VZ, VROLL", 6)?;
                self.rail_dev = [v[0], v[1], v[2]];
                if v[3] != 0.0 || v[4] != 0.0 || v[5] != 0.0 {
                    self.unsupported = Some("rail velocities VY, VZ, VROLL ≠ 0".into());
                }
                new_geo = true;
            }
            _ => {
                return Err(ContactError::Unsupported(format!(
                    "ZTRACK = {z} in MODULE 1"
                )))
            }
        }
        if e >= 3 {
            let v = lines.nums("FBDIST, FBPOS, NOMRAD", 3)?;
            self.fbdist = v[0];
            self.fbpos = v[1];
            self.nomrad = v[2];
            self.wheel_file = Some(profile_line(lines, dir, "wheel profile")?);
            new_geo = true;
        }
        if e >= 1 {
            let v = lines.nums("S, Y, FZ, ROLL, YAW, PITCH", 6)?;
            self.pos.copy_from_slice(&v[..6]);
        }
        if e >= 2 {
            let v = lines.nums("VS, VY, VZ, VROLL, VYAW, VPITCH", 6)?;
            self.vel.copy_from_slice(&v[..6]);
        }
        if new_geo || self.geo.is_none() {
            let (Some(rf), Some(wf)) = (&self.rail_file, &self.wheel_file) else {
                return Err(ContactError::InvalidInput(format!(
                    "{}: MODULE 1 case without rail or wheel profile",
                    lines.file
                )));
            };
            let rail = io::read_rail(rf).map_err(|e| {
                ContactError::InvalidInput(format!("rail profile {}: {e}", rf.display()))
            })?;
            let wheel = io::read_wheel(wf).map_err(|e| {
                ContactError::InvalidInput(format!("wheel profile {}: {e}", wf.display()))
            })?;
            let track = TrackGeometry {
                gauge: self.gaugwd * 1e-3,
                gauge_depth: self.gaught * 1e-3,
                inclination: 0.0,
                flange_back_spacing: self.fbdist * 1e-3,
                nominal_radius: self.nomrad * 1e-3,
                measuring_plane: self.fbpos.abs() * 1e-3,
                gauge_from_profile_origin: false,
            };
            self.geo = Some(
                ContactGeometry::symmetric(track, &wheel, &rail)
                    .map_err(|e| ContactError::InvalidInput(e.to_string()))?,
            );
        }
        Ok(())
    }

    pub(crate) fn solve(&mut self, case: usize) -> Result<Vec<InpResult>, ContactError> {
        if let Some(u) = &self.unsupported {
            return Err(ContactError::Unsupported(u.clone()));
        }
        if self.t != 3
            || self.f != 0
            || self.n != 1
            || self.b != 0
            || self.l != 0
            || self.cant != 0.0
        {
            return Err(ContactError::Unsupported(format!(
                "MODULE 1 subset is T = 3, F = 0, N = 1, B = 0, L = 0, CANT = 0 (got T = {}, F = {}, N = {}, B = {}, L = {}, CANT = {})",
                self.t, self.f, self.n, self.b, self.l, self.cant
            )));
        }
        if self.config > 1 {
            return Err(ContactError::Unsupported(format!(
                "CONFIG = {}",
                self.config
            )));
        }
        let geo = self.geo.as_ref().expect("geometry read");
        let mat = self.mat.ok_or_else(|| {
            ContactError::InvalidInput("MODULE 1 case without material (POISS, GG)".into())
        })?;
        let side = self.config as usize;
        let mm = 1e-3;
        let [_s, y, fz, roll, yaw, _pitch] = self.pos;
        let pose = WheelsetPose {
            y: -y * mm,
            z: 0.0,
            roll,
            yaw: -yaw,
        };
        let rail = RailPose {
            dy: -self.rail_dev[0] * mm,
            dz: -self.rail_dev[1] * mm,
            roll: self.rail_dev[2],
        };
        if let Some(c) = self.collect.as_mut() {
            c.push(Module1Case {
                case,
                geometry: geo.clone(),
                side,
                pose,
                rail,
                fz,
                material: mat,
            });
            return Ok(Vec::new());
        }
        let [vs, vy, vz, vroll, vyaw, vpitch] = self.vel;
        // VPITCH is the spin about the (yawed, rolled) axle
        let e2 = [
            -pose.yaw.sin() * roll.cos(),
            pose.yaw.cos() * roll.cos(),
            roll.sin(),
        ];
        let w = -vpitch;
        let vel = WheelsetVelocity {
            v: [vs * mm, -vy * mm, -vz * mm],
            omega: [vroll + w * e2[0], w * e2[1], -vyaw + w * e2[2]],
        };
        let search = ContactSearch::default();
        // neighbouring interpenetration regions closer than D_SEP (and within A_SEP in contact
        // angle) are one patch, as CONTACT combines (d ≤ D_COMB) or blends (D_COMB < d ≤ D_SEP)
        // them into one patch; farther ones are separate patches (CONTACT's "turning" of the
        // angles of nearby separate patches is not modelled)
        let (a_sep, d_sep) = self.sep.unwrap_or((std::f64::consts::FRAC_PI_2, 8.0));
        let opt = PatchOptions {
            dx: self.dx * mm,
            ds: self.ds * mm,
            join_distance: d_sep * mm,
            join_angle: a_sep,
            ..Default::default()
        };
        let mut normal = BemNormal::new(NormalSolverKind::Auto);
        normal.tolerance = 1e-9;
        let mut ex = ExactTangential::new(TangentialMotion::SteadyRolling { reverse: false });
        ex.tolerance = 1e-7;
        ex.max_iterations = 20000;
        let mu = self.fkin;
        // Fn from the prescribed vertical force: FZ = Fn cos δ + Fs sin δ, iterated with
        // Fs ∝ Fn (exact in full slip) from the previous pass: a plain fixed point on Fn has
        // the factor −(Fs/Fn) tan δ, which does not converge at the flange (δ ≈ 65°)
        let z0 = search
            .touch_height(geo, side, pose.y, pose.roll, pose.yaw, &rail)
            .map_err(|e| ContactError::NoContact(e.to_string()))?;
        let cp0 = *search
            .wheel(geo, side, &WheelsetPose { z: z0, ..pose }, &rail)
            .primary()
            .ok_or_else(|| ContactError::NoContact(format!("case {case}: no contact point")))?;
        let delta = cp0.contact_angle;
        let mut fn_target = fz / delta.cos();
        let mut passes = 0;
        let (patch, creep, speed, tt, field) = loop {
            let (patch, touch) = solve_patch_normal(
                geo,
                &search,
                side,
                &pose,
                &rail,
                NormalLoad::Force(fn_target),
                &mat,
                &opt,
                &mut normal,
            )?;
            let (creep, speed) = patch.creepage(&touch, &vel)?;
            ex.reset();
            let (tt, field) = solve_patch_exact(&patch, &creep, mu, &mat, &mut ex)?;
            // vertical force on the rail (down) of this pass, and the Fn that gives FZ when
            // Fs/Fn and Fx stay as they are: FZ = −(Fx e_x + Fs e_s + Fn e_n)·e_z
            let fz_now = -patch.force_on_rail(&tt).0[2];
            let [e_x, e_s, e_n] = patch.frame;
            let ratio = tt.fy / fn_target;
            let next = (fz + tt.fx * e_x[2]) / -(e_n[2] + ratio * e_s[2]);
            passes += 1;
            if (fz_now - fz).abs() <= 1e-6 * fz {
                break (patch, creep, speed, tt, field);
            }
            if passes == 12 {
                return Err(ContactError::NotConverged {
                    solver: "MODULE 1 vertical force balance FZ = Fn cos δ + Fs sin δ",
                    iterations: passes,
                    residual: (fz_now - fz).abs() / fz,
                    tolerance: 1e-6,
                });
            }
            fn_target = next;
        };
        // two-patch contact (tread and flange, or two tread patches): CONTACT treats them as
        // separate patches at a common wheelset position. If the penetrated pose of the single
        // solve has more than one penetrating patch, solve them all at a common height found by
        // a secant iteration on the vertical force.
        let dz0 = patch.normal.approach / delta.cos().max(0.2);
        let at = |dz: f64| WheelsetPose { z: z0 - dz, ..pose };
        let mut pts = [crate::geometry::ContactPoint::default(); crate::geometry::MAX_CONTACTS];
        if search.penetrating_patches(geo, side, &at(dz0), &rail, opt.join(), &mut pts) < 2 {
            return Ok(vec![inp_result(
                case, 1, &patch, &creep, speed, &tt, field, mu, side,
            )]);
        }
        let mut solve_all = |dz: f64| -> Result<(f64, Vec<SolvedPatch>), ContactError> {
            let patches = solve_patches_penetrated(
                geo,
                &search,
                side,
                &at(dz),
                &rail,
                &mat,
                &opt,
                &mut normal,
            )?;
            let mut fz_tot = 0.0;
            let mut out = Vec::with_capacity(patches.len());
            for (p, touch) in patches {
                let (creep, speed) = p.creepage(&touch, &vel)?;
                ex.reset();
                let (tt, field) = solve_patch_exact(&p, &creep, mu, &mat, &mut ex)?;
                // vertical force on the rail (CONTACT's FZ, downwards)
                fz_tot -= p.force_on_rail(&tt).0[2];
                out.push((p, creep, speed, tt, field));
            }
            Ok((fz_tot, out))
        };
        let (mut d0, mut d1) = (dz0, dz0 * 0.9);
        let (mut f0, _) = solve_all(d0)?;
        let (mut f1, mut sol) = solve_all(d1)?;
        for _ in 0..30 {
            if (f1 - fz).abs() <= 1e-6 * fz {
                break;
            }
            if f1 == f0 {
                break;
            }
            // Fz ∝ dz^{3/2} (Hertz): the secant on Fz^{2/3} converges in a few steps
            let (g0, g1, gt) = (
                f0.max(0.0).powf(2.0 / 3.0),
                f1.max(0.0).powf(2.0 / 3.0),
                fz.powf(2.0 / 3.0),
            );
            let d2 = (d1 + (gt - g1) * (d1 - d0) / (g1 - g0)).max(0.1 * d1);
            d0 = d1;
            f0 = f1;
            d1 = d2;
            (f1, sol) = solve_all(d1)?;
        }
        if (f1 - fz).abs() > 1e-4 * fz {
            return Err(ContactError::NotConverged {
                solver: "MODULE 1 vertical force of a multi-patch contact (secant)",
                iterations: 30,
                residual: (f1 - fz).abs() / fz,
                tolerance: 1e-4,
            });
        }
        Ok(sol
            .into_iter()
            .enumerate()
            .map(|(k, (p, creep, speed, tt, field))| {
                inp_result(case, k + 1, &p, &creep, speed, &tt, field, mu, side)
            })
            .collect())
    }
}

type SolvedPatch = (PatchSolution, Creepage, f64, ContactTotals, TractionField);

/// One JSON row of a MODULE 1 case: patch `patch_no` (from 1).
#[allow(clippy::too_many_arguments)]
fn inp_result(
    case: usize,
    patch_no: usize,
    patch: &PatchSolution,
    creep: &Creepage,
    speed: f64,
    tt: &ContactTotals,
    field: TractionField,
    mu: f64,
    side: usize,
) -> InpResult {
    let mm = 1e-3;
    let (nc, na, ns) = field.counts();
    let fn_ = patch.normal.force;
    // our right-wheel frame is the mirror image of the left (s towards the track centre);
    // CONTACT's right-wheel output keeps s pointing the other way: FS, MN, η, φ and δ change sign
    // (checked against CONTACT's mbench_a22_right.ref_out)
    let sg = if side == 1 { -1.0 } else { 1.0 };
    InpResult {
        case,
        module: 1,
        fn_,
        fx: tt.fx,
        fy: sg * tt.fy,
        mn: sg * tt.mz / mm,
        pmax: patch.normal.p_max * 1e-6,
        pen: patch.normal.approach / mm,
        n_contact: nc,
        n_adhesion: na,
        n_slip: ns,
        cksi: creep.xi,
        ceta: sg * creep.eta,
        fx_rel: tt.fx / (mu * fn_),
        fy_rel: sg * tt.fy / (mu * fn_),
        patch: Some(patch_no),
        fs: Some(sg * tt.fy),
        cphi: Some(sg * creep.phi * mm),
        veloc: Some(speed / mm),
        ycp_rail: Some((patch.point.rail_u - patch.centre[1]) / mm),
        ycp_wheel_ref: Some((patch.point.wheel_s - patch.centre[1]) / mm),
        delta: Some(sg * patch.point.contact_angle),
        method: format!(
            "profiles + BEM normal + exact theory ({} wheel)",
            if side == 0 { "left" } else { "right" }
        ),
        unsupported: None,
        field: Some(field),
    }
}
