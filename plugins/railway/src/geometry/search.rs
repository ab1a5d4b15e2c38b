//! Online contact search for a wheelset on two rails (see the parent module for the method).
//!
//! Allocation free: a scan over the wheel profile keeps a three-point window, local minima are
//! refined by Brent's method (Brent 1973, *Algorithms for Minimization without Derivatives*,
//! ch. 5) and stored in fixed-size arrays ([`WheelContacts`]).

use super::{ContactGeometry, GeometryError, SideGeometry};

/// Most contact points reported per wheel.
pub const MAX_CONTACTS: usize = 4;

/// One interpenetration region of a wheel under a strip law ([`ContactSearch::hertz_regions`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct RegionPatch {
    /// Contact quantities at the region's load centre (`gap` is the undeformed gap there).
    pub point: ContactPoint,
    /// Normal force ∫ k d ds [N].
    pub force: f64,
    /// Elastic energy (1/2) ∫ k d² ds [J].
    pub energy: f64,
    /// ∫ d ds: vertical interpenetration over the lateral coordinate [m²].
    pub strip_integral: f64,
    /// Load-weighted lateral gap curvature B̄ in the tangent plane [1/m] (h = B̄ l²; ≥ 0).
    pub curv_lat: f64,
    /// Width of the region along the wheel profile (lateral coordinate) [m].
    pub width: f64,
}

/// Wheelset position in the track frame (m, rad): lateral `y` (to the left), vertical `z` of the
/// axle centre above the top-of-rail plane, roll `roll` (positive lifts the left wheel), yaw `yaw`
/// (about the upward z axis).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct WheelsetPose {
    /// lateral displacement [m]
    pub y: f64,
    /// height of the axle centre [m]
    pub z: f64,
    /// roll angle [rad]
    pub roll: f64,
    /// yaw angle [rad]
    pub yaw: f64,
}

/// Rigid displacement of one rail (its cross-section) in the track frame: lateral `dy` (to the
/// left) [m], vertical `dz` [m], roll `roll` about the x axis through the top of rail [rad].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RailPose {
    /// lateral displacement [m]
    pub dy: f64,
    /// vertical displacement [m]
    pub dz: f64,
    /// roll [rad]
    pub roll: f64,
}

/// One contact point (or potential contact point: local minimum of the gap).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct ContactPoint {
    /// Undeformed distance along the contact normal [m] (negative: interpenetration).
    pub gap: f64,
    /// Vertical distance wheel–rail at this point [m].
    pub gap_vertical: f64,
    /// Contact point (on the wheel) in the track frame [m].
    pub position: [f64; 3],
    /// Position on the wheel profile: `s` from the taping line, positive to the field side [m].
    pub wheel_s: f64,
    /// Position on the rail profile: `u` in the upright rail profile coordinates, positive to the
    /// field side [m].
    pub rail_u: f64,
    /// Height on the rail profile `v` (upright rail coordinates) [m].
    pub rail_v: f64,
    /// Rolling radius (distance of the contact point from the axle) [m].
    pub rolling_radius: f64,
    /// Contact angle [rad] with respect to the track plane, positive when the contact normal leans
    /// towards the track centre (flange side), for both wheels.
    pub contact_angle: f64,
    /// Principal curvature of the wheel in the rolling direction [1/m] (`cos α / r`, convex > 0).
    pub wheel_curv_long: f64,
    /// Curvature of the wheel profile in the cross-section [1/m] (convex > 0, concave tread < 0).
    pub wheel_curv_lat: f64,
    /// Curvature of the rail profile in the cross-section [1/m] (convex > 0); the rail is straight
    /// along the track (longitudinal curvature 0).
    pub rail_curv_lat: f64,
    /// Unit contact normal, from the rail into the wheel, track frame.
    pub normal: [f64; 3],
    /// Angular position on the wheel circumference [rad] (0 = straight below the axle).
    pub wheel_theta: f64,
    /// True if the minimum lies at the end of the usable profile range (edge contact).
    pub edge: bool,
}

/// The contact points of one wheel, ordered by wheel profile coordinate.
#[derive(Debug, Clone, Copy, Default)]
pub struct WheelContacts {
    /// Number of valid entries.
    pub n: usize,
    /// Entries `0..n`.
    pub points: [ContactPoint; MAX_CONTACTS],
}

impl WheelContacts {
    /// Valid points.
    pub fn as_slice(&self) -> &[ContactPoint] {
        &self.points[..self.n]
    }
    /// The point with the smallest gap.
    pub fn primary(&self) -> Option<&ContactPoint> {
        self.as_slice()
            .iter()
            .min_by(|a, b| a.gap_vertical.total_cmp(&b.gap_vertical))
    }
    /// Points within `tol` [m] of the smallest gap (two-point contact when more than one).
    pub fn within(&self, tol: f64) -> impl Iterator<Item = &ContactPoint> {
        let g = self.primary().map(|p| p.gap_vertical).unwrap_or(0.0);
        self.as_slice()
            .iter()
            .filter(move |p| p.gap_vertical <= g + tol)
    }
}

/// Result for the wheelset: the pose used and the contacts on `[left, right]`.
#[derive(Debug, Clone, Copy, Default)]
pub struct WheelsetContact {
    /// Pose (with `z`, `roll` from the rigid constraint when solved).
    pub pose: WheelsetPose,
    /// Contacts `[left, right]`.
    pub wheels: [WheelContacts; 2],
}

impl WheelsetContact {
    /// Rolling radius difference `r_left − r_right` of the primary contacts [m].
    pub fn delta_r(&self) -> Option<f64> {
        Some(self.wheels[0].primary()?.rolling_radius - self.wheels[1].primary()?.rolling_radius)
    }
}

/// Precomputed frame of a wheelset pose.
#[derive(Debug, Clone, Copy)]
struct Frame {
    c: [f64; 3],
    e1: [f64; 3],
    e2: [f64; 3],
    e3: [f64; 3],
    rho: f64,
    alpha: f64,
    c_coef: f64,
}

impl Frame {
    fn new(p: &WheelsetPose) -> Self {
        let (sp, cp) = p.yaw.sin_cos();
        let (sf, cf) = p.roll.sin_cos();
        let e1 = [cp, sp, 0.0];
        let e2 = [-sp * cf, cp * cf, sf];
        let e3 = [sp * sf, -cp * sf, cf];
        let (a, b) = (cp, sp * sf);
        Self {
            c: [0.0, p.y, p.z],
            e1,
            e2,
            e3,
            rho: a.hypot(b),
            alpha: b.atan2(a),
            c_coef: sp * cf,
        }
    }
}

/// Wheel locus point for side σ at profile coordinate s: (Ỹ, Z, θ, r, F', F'', point, normal).
#[derive(Debug, Clone, Copy)]
struct LocusPoint {
    yt: f64,
    z: f64,
    theta: f64,
    r: f64,
    df: f64,
    d2f: f64,
    p: [f64; 3],
}

#[inline]
fn locus(side: &SideGeometry, sigma: f64, fr: &Frame, s: f64) -> Option<LocusPoint> {
    let (f, df, d2f) = side.wheel.eval(s)?;
    let a = sigma * (side.a0 + s);
    let r = side.r0 + f;
    let dra = sigma * df;
    let q = (dra * fr.c_coef / fr.rho).clamp(-1.0, 1.0);
    let theta = q.asin() - fr.alpha;
    let (st, ct) = theta.sin_cos();
    let u = [
        -(st * fr.e1[0] + ct * fr.e3[0]),
        -(st * fr.e1[1] + ct * fr.e3[1]),
        -(st * fr.e1[2] + ct * fr.e3[2]),
    ];
    let p = [
        fr.c[0] + a * fr.e2[0] + r * u[0],
        fr.c[1] + a * fr.e2[1] + r * u[1],
        fr.c[2] + a * fr.e2[2] + r * u[2],
    ];
    Some(LocusPoint {
        yt: sigma * p[1],
        z: p[2],
        theta,
        r,
        df,
        d2f,
        p,
    })
}

/// Transform a mirrored-frame point into the displaced rail's frame.
#[inline]
fn to_rail(side: &SideGeometry, sigma: f64, rp: &RailPose, yt: f64, z: f64) -> (f64, f64, f64) {
    let th = sigma * rp.roll;
    let (dy, dz) = (yt - sigma * rp.dy - side.rail_top, z - rp.dz);
    let (s, c) = th.sin_cos();
    (c * dy + s * dz + side.rail_top, -s * dy + c * dz, th)
}

#[inline]
fn vgap(side: &SideGeometry, sigma: f64, rp: &RailPose, fr: &Frame, s: f64) -> f64 {
    match locus(side, sigma, fr, s) {
        Some(lp) => {
            let (y, z, _) = to_rail(side, sigma, rp, lp.yt, lp.z);
            match side.rail.eval(y) {
                Some((zr, _, _)) => z - zr,
                None => f64::INFINITY,
            }
        }
        None => f64::INFINITY,
    }
}

/// Brent's minimisation of `f` on `[a, b]` (tolerance `tol`), returns (x, f(x)).
fn brent_min(mut f: impl FnMut(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> (f64, f64) {
    const CG: f64 = 0.381_966_011_250_105;
    let mut x = a + CG * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = f(x);
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..100 {
        let xm = 0.5 * (a + b);
        let tol1 = tol + 1e-12 * x.abs();
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            if p.abs() < (0.5 * q * e).abs() && p > q * (a - x) && p < q * (b - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = if xm >= x { tol1 } else { -tol1 };
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= xm { a - x } else { b - x };
            d = CG * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + if d > 0.0 { tol1 } else { -tol1 }
        };
        let fu = f(u);
        if fu <= fx {
            if u >= x {
                a = x
            } else {
                b = x
            }
            v = w;
            fv = fw;
            w = x;
            fw = fx;
            x = u;
            fx = fu;
        } else {
            if u < x {
                a = u
            } else {
                b = u
            }
            if fu <= fw || w == x {
                v = w;
                fv = fw;
                w = u;
                fw = fu;
            } else if fu <= fv || v == x || v == w {
                v = u;
                fv = fu;
            }
        }
    }
    (x, fx)
}

/// Contact search with its settings. Reusable; holds no per-call allocations.
#[derive(Debug, Clone)]
pub struct ContactSearch {
    /// Scan step over the wheel profile [m] (default 0.25 mm). Features narrower than this may be
    /// missed.
    pub scan_step: f64,
    /// Report local minima whose vertical gap exceeds the smallest one by at most this [m]
    /// (default 1 mm): potential contact points for elastic contact models.
    pub report_gap: f64,
    /// Position tolerance of the refinement [m] (default 1e-9 m).
    pub tol: f64,
    /// Tolerance of the rigid constraint on the gap difference [m] (default 1e-10 m).
    pub constraint_tol: f64,
}

impl Default for ContactSearch {
    fn default() -> Self {
        Self {
            scan_step: 2.5e-4,
            report_gap: 1e-3,
            tol: 1e-9,
            constraint_tol: 1e-10,
        }
    }
}

impl ContactSearch {
    /// Contacts of one wheel (`side` 0 left, 1 right) at a given pose and rail displacement.
    pub fn wheel(
        &self,
        geo: &ContactGeometry,
        side: usize,
        pose: &WheelsetPose,
        rail: &RailPose,
    ) -> WheelContacts {
        let fr = Frame::new(pose);
        let mut out = WheelContacts::default();
        self.scan(geo, side, &fr, rail, &mut out);
        out
    }

    /// Contacts of both wheels at a fully given pose (elastic contact: gaps may be negative).
    pub fn at_pose(
        &self,
        geo: &ContactGeometry,
        pose: &WheelsetPose,
        rails: &[RailPose; 2],
    ) -> WheelsetContact {
        let fr = Frame::new(pose);
        let mut res = WheelsetContact {
            pose: *pose,
            ..Default::default()
        };
        for side in 0..2 {
            self.scan(geo, side, &fr, &rails[side], &mut res.wheels[side]);
        }
        res
    }

    /// The penetrating contact patches of one wheel at a given (penetrated) pose: the gap minima
    /// with a negative gap, ordered along the wheel profile; two neighbours whose
    /// interpenetration regions join (the vertical gap stays negative between them) are one
    /// patch, represented by the deeper minimum. With `join = Some((d, α))` also neighbours whose
    /// regions are less than `d` [m] apart (straight distance between the facing region edges on
    /// the rail, as CONTACT measures D_SEP) and whose contact angles differ by at most `α` [rad].
    /// Returns their number, the points in `out`.
    pub fn penetrating_patches(
        &self,
        geo: &ContactGeometry,
        side: usize,
        pose: &WheelsetPose,
        rail: &RailPose,
        join: Option<(f64, f64)>,
        out: &mut [ContactPoint; MAX_CONTACTS],
    ) -> usize {
        let wc = self.wheel(geo, side, pose, rail);
        let mut keep = [false; MAX_CONTACTS];
        let pts = wc.as_slice();
        let mut last: Option<usize> = None;
        for (i, cp) in pts.iter().enumerate() {
            if cp.gap.is_nan() || cp.gap >= 0.0 {
                last = None;
                continue;
            }
            keep[i] = true;
            if let Some(j) = last {
                let (s0, s1) = (pts[j].wheel_s, cp.wheel_s);
                let m = ((s1 - s0).abs() / self.scan_step).ceil().max(1.0) as usize;
                let at = |k: usize| s0 + (s1 - s0) * k as f64 / m as f64;
                let inside = |k: usize| self.vertical_gap_at(geo, side, pose, rail, at(k)) < 0.0;
                let touching = (1..m).all(inside);
                let near = !touching
                    && join.is_some_and(|(d, alpha)| {
                        if (pts[j].contact_angle - cp.contact_angle).abs() > alpha {
                            return false;
                        }
                        // facing edges: the last penetrating locus point after j, the first
                        // before i (both exist: the regions do not touch)
                        let e0 = (1..m).find(|&k| !inside(k)).map_or(0, |k| k - 1);
                        let e1 = (1..m).rev().find(|&k| !inside(k)).map_or(m, |k| k + 1);
                        let p0 = self.point_at(geo, side, pose, rail, at(e0)).position;
                        let p1 = self.point_at(geo, side, pose, rail, at(e1)).position;
                        (p0[1] - p1[1]).hypot(p0[2] - p1[2]) < d
                    });
                let joined = touching || near;
                if joined {
                    if pts[j].gap <= cp.gap {
                        keep[i] = false;
                        continue; // `last` stays at the deeper one
                    }
                    keep[j] = false;
                }
            }
            last = Some(i);
        }
        let mut n = 0;
        for (i, cp) in pts.iter().enumerate() {
            if keep[i] && (-cp.gap).is_finite() {
                out[n] = *cp;
                n += 1;
            }
        }
        n
    }

    /// The interpenetration regions of one wheel at a given (penetrated) pose, each as one
    /// strip-law patch ([`RegionPatch`]); ordered along the wheel profile. Returns their number,
    /// the patches in `out`.
    ///
    /// A region is a connected stretch of the wheel's contact locus with a negative vertical gap
    /// g(s), found from the penetrating gap minima and sampled on a fixed grid of half the scan
    /// step (integrals of the piecewise-linear interpolant, to the zero crossings). Each strip
    /// carries the normal force k d per unit width, d = −g the interpenetration: the integral of
    /// the normal
    /// interpenetration over the arc length equals that of the vertical one over the lateral
    /// coordinate (g_n = g cos δ, dl = ds / cos δ). The strip stiffness `k(A, B)` [Pa] comes from
    /// the caller at the strip's own curvatures: A = cos α / 2r of the wheel there, B the
    /// lateral gap curvature (second differences of the samples, turned into the tangent plane
    /// by cos³ α, negative values counted as 0) — both fixed on the wheel profile, so a vertical
    /// motion does work exactly against the strip energy (1/2) ∫ k d_n² dl = (1/2) ∫ k d² cos α ds.
    /// With
    /// k = (3/4) K(A, B) √B (K of Hertz's F = K δ^{3/2}) a Hertzian gap gives Hertz's force to
    /// the quadrature (≈ (h/2b)²). Every quantity is an integral over the region, so the force
    /// and the load centre move continuously where the deepest point of a flat gap jumps: S1002
    /// on 60E1 1:40 has such a double tread contact near the centred position, where a
    /// point-Hertz patch at the deepest minimum halves the normal force in one step.
    pub fn hertz_regions(
        &self,
        geo: &ContactGeometry,
        side: usize,
        pose: &WheelsetPose,
        rail: &RailPose,
        stiffness: &dyn Fn(f64, f64) -> f64,
        out: &mut [RegionPatch; MAX_CONTACTS],
    ) -> usize {
        let fr = Frame::new(pose);
        let sg = &geo.sides[side];
        let sigma = if side == 0 { 1.0 } else { -1.0 };
        let mut wc = WheelContacts::default();
        self.scan_minima(geo, side, &fr, rail, &mut wc, false);
        let (lo, hi) = sg.wheel.range();
        let h = 0.5 * self.scan_step;
        let kmax = ((hi - lo) / h).floor() as i64;
        let gap = |k: i64| -> f64 {
            if k < 0 || k > kmax {
                f64::INFINITY
            } else {
                vgap(sg, sigma, rail, &fr, lo + k as f64 * h)
            }
        };
        // each sample once: a window of the grid around the region's first minimum
        const W: usize = 1024;
        let mut memo = [f64::NAN; W];
        let mut n = 0;
        let mut last_end = i64::MIN;
        for m in wc.as_slice() {
            if !(m.gap_vertical < 0.0) || n == MAX_CONTACTS {
                continue;
            }
            let k0 = ((m.wheel_s - lo) / h).round() as i64;
            if k0 <= last_end {
                continue; // inside the region already found
            }
            memo.fill(f64::NAN);
            let base = k0 - (W / 2) as i64;
            let memo = std::cell::RefCell::new(&mut memo);
            let g = |k: i64| -> f64 {
                let i = k - base;
                if !(0..W as i64).contains(&i) {
                    return gap(k);
                }
                let mut m = memo.borrow_mut();
                let v = m[i as usize];
                if v.is_nan() {
                    let v = gap(k);
                    m[i as usize] = v;
                    v
                } else {
                    v
                }
            };
            let (mut kl, mut kr) = (k0, k0);
            if !(g(k0) < 0.0) {
                // the minimum lies between grid nodes: start at the deeper neighbour
                let k1 = if g(k0 - 1) < g(k0 + 1) {
                    k0 - 1
                } else {
                    k0 + 1
                };
                if !(g(k1) < 0.0) {
                    continue; // narrower than the grid step
                }
                (kl, kr) = (k1, k1);
            }
            while g(kl - 1) < 0.0 {
                kl -= 1;
            }
            while g(kr + 1) < 0.0 {
                kr += 1;
            }
            last_end = kr + 1;
            // integrals of the piecewise-linear interpolant d⁺ of the node values (to the
            // interpolated zero crossings), stiffness k and cos α constant per segment (means
            // of its nodes inside): F = Σ k I_seg and V = ½ Σ k cos α J_seg with J_seg = ∫ d⁺²,
            // so that −∂V/∂z = Σ k cos α I_seg, the vertical force of the strips, holds exactly
            // for a vertical motion, nodes entering or leaving included
            let node = |k: i64| -> (f64, f64, f64, f64) {
                // (d, k, B, cos α) at node k; d ≤ 0 outside (−∞ where the rail ends)
                let (gm, gc, gp) = (g(k - 1), g(k), g(k + 1));
                if !(gc < 0.0) {
                    return (-gc, 0.0, 0.0, 1.0);
                }
                let s = lo + k as f64 * h;
                let (cos_a, radius) =
                    locus(sg, sigma, &fr, s).map_or((1.0, 1.0), |l| (1.0 / l.df.hypot(1.0), l.r));
                let curv_v = if gm.is_finite() && gp.is_finite() {
                    ((gm - 2.0 * gc + gp) / (2.0 * h * h)).max(0.0)
                } else {
                    0.0
                };
                let b = curv_v * cos_a * cos_a * cos_a;
                (-gc, stiffness(0.5 * cos_a / radius, b), b, cos_a)
            };
            let mut r = RegionPatch::default();
            let (mut s_mom, mut b_mom) = (0.0, 0.0);
            let mut n0 = node(kl - 1);
            for k in kl - 1..=kr {
                let n1 = node(k + 1);
                let ((d0, k0, b0, c0), (d1, k1, b1, c1)) = (n0, n1);
                let s0 = lo + k as f64 * h;
                // (∫ d, ∫ d², centroid offset from s0, k, B, cos α) of the segment [s0, s0 + h]
                let seg = if d0 > 0.0 && d1 > 0.0 {
                    let i = 0.5 * h * (d0 + d1);
                    let j = h * (d0 * d0 + d0 * d1 + d1 * d1) / 3.0;
                    let xc = h * (d0 + 2.0 * d1) / (3.0 * (d0 + d1));
                    Some((i, j, xc, 0.5 * (k0 + k1), 0.5 * (b0 + b1), 0.5 * (c0 + c1)))
                } else if d0 > 0.0 {
                    let c = if d1.is_finite() { d0 / (d0 - d1) } else { 0.0 };
                    Some((
                        0.5 * d0 * c * h,
                        d0 * d0 * c * h / 3.0,
                        c * h / 3.0,
                        k0,
                        b0,
                        c0,
                    ))
                } else if d1 > 0.0 {
                    let c = if d0.is_finite() { d1 / (d1 - d0) } else { 0.0 };
                    Some((
                        0.5 * d1 * c * h,
                        d1 * d1 * c * h / 3.0,
                        h - c * h / 3.0,
                        k1,
                        b1,
                        c1,
                    ))
                } else {
                    None
                };
                if let Some((i, j, xc, ks, bs, cs)) = seg {
                    r.strip_integral += i;
                    r.force += ks * i;
                    // ½ ∫ k d_n² dl = ½ ∫ k d² cos α ds (d_n = d cos α, dl = ds / cos α)
                    r.energy += 0.5 * ks * cs * j;
                    s_mom += ks * i * (s0 + xc);
                    b_mom += ks * i * bs;
                }
                n0 = n1;
            }
            if !(r.force > 0.0) {
                continue;
            }
            s_mom /= r.force;
            r.curv_lat = b_mom / r.force;
            r.point = contact_point(sg, sigma, rail, &fr, s_mom, false);
            r.width = (kr - kl) as f64 * h;
            out[n] = r;
            n += 1;
        }
        n
    }

    /// Vertical gap [m] between the wheel's potential-contact locus at profile coordinate `s` and
    /// the rail (`+∞` where the rail does not reach), at a given pose (gaps may be negative).
    pub fn vertical_gap_at(
        &self,
        geo: &ContactGeometry,
        side: usize,
        pose: &WheelsetPose,
        rail: &RailPose,
        s: f64,
    ) -> f64 {
        let sigma = if side == 0 { 1.0 } else { -1.0 };
        vgap(&geo.sides[side], sigma, rail, &Frame::new(pose), s)
    }

    /// All contact quantities (position on wheel and rail, radius, angle, curvatures) of the
    /// locus point at wheel profile coordinate `s`, whether or not it is a gap minimum.
    pub fn point_at(
        &self,
        geo: &ContactGeometry,
        side: usize,
        pose: &WheelsetPose,
        rail: &RailPose,
        s: f64,
    ) -> ContactPoint {
        let sigma = if side == 0 { 1.0 } else { -1.0 };
        contact_point(&geo.sides[side], sigma, rail, &Frame::new(pose), s, false)
    }

    /// Smallest vertical gap on one wheel (full scan with refinement of the minima).
    fn min_gap(&self, geo: &ContactGeometry, side: usize, fr: &Frame, rail: &RailPose) -> f64 {
        let mut w = WheelContacts::default();
        self.scan_minima(geo, side, fr, rail, &mut w, false);
        w.as_slice()
            .iter()
            .map(|p| p.gap_vertical)
            .fold(f64::INFINITY, f64::min)
    }

    /// Height `z` of the wheelset such that one wheel (`side`) touches its rail, for given
    /// `y`, `roll`, `yaw` (the vertical gap is linear in `z` with slope 1).
    pub fn touch_height(
        &self,
        geo: &ContactGeometry,
        side: usize,
        y: f64,
        roll: f64,
        yaw: f64,
        rail: &RailPose,
    ) -> Result<f64, GeometryError> {
        let fr = Frame::new(&WheelsetPose {
            y,
            z: 0.0,
            roll,
            yaw,
        });
        let g = self.min_gap(geo, side, &fr, rail);
        if !g.is_finite() {
            return Err(GeometryError::NoContact {
                side: side_name(side),
                y_mm: y * 1e3,
                why: "the wheel profile does not overlap the rail laterally".into(),
            });
        }
        Ok(-g)
    }

    /// Rigid constraint: given lateral displacement `y` and yaw `yaw`, find `z` and `roll` such
    /// that both wheels touch their (possibly displaced) rails, and return all contact points.
    pub fn rigid(
        &self,
        geo: &ContactGeometry,
        y: f64,
        yaw: f64,
        rails: &[RailPose; 2],
    ) -> Result<WheelsetContact, GeometryError> {
        self.rigid_roll(geo, y, yaw, rails, None)
    }

    /// As [`Self::rigid`], but with the roll angle prescribed (`Some(φ)`); then only `z` is solved
    /// from the left wheel and the right wheel's gap is whatever results.
    pub fn rigid_roll(
        &self,
        geo: &ContactGeometry,
        y: f64,
        yaw: f64,
        rails: &[RailPose; 2],
        roll: Option<f64>,
    ) -> Result<WheelsetContact, GeometryError> {
        let d = |phi: f64| -> Result<(f64, f64), GeometryError> {
            let fr = Frame::new(&WheelsetPose {
                y,
                z: 0.0,
                roll: phi,
                yaw,
            });
            let gl = self.min_gap(geo, 0, &fr, &rails[0]);
            let gr = self.min_gap(geo, 1, &fr, &rails[1]);
            if !gl.is_finite() || !gr.is_finite() {
                let side = if gl.is_finite() { 1 } else { 0 };
                return Err(GeometryError::NoContact {
                    side: side_name(side),
                    y_mm: y * 1e3,
                    why: "the wheel profile does not overlap the rail laterally".into(),
                });
            }
            Ok((gl - gr, gl))
        };
        let (phi, gl) = match roll {
            Some(p) => (p, d(p)?.1),
            None => {
                // D(φ) = g_L − g_R increases with φ (slope ≈ distance between the contacts)
                let l2 = 2.0 * geo.sides[0].a0;
                let (d0, g0) = d(0.0)?;
                if d0.abs() <= self.constraint_tol {
                    (0.0, g0)
                } else {
                    let mut a = 0.0;
                    let mut fa = d0;
                    let mut step = -d0 / l2;
                    let mut b = a + step;
                    let mut fb = d(b)?.0;
                    let mut k = 0;
                    while fa.signum() == fb.signum() {
                        step *= 2.0;
                        a = b;
                        fa = fb;
                        b = a + step;
                        fb = d(b)?.0;
                        k += 1;
                        if k > 40 {
                            return Err(GeometryError::NoContact {
                                side: "left/right",
                                y_mm: y * 1e3,
                                why: "no roll angle brings both wheels into contact".into(),
                            });
                        }
                    }
                    // Illinois (modified regula falsi)
                    let mut side = 0;
                    let mut x = b;
                    let mut fx = fb;
                    for _ in 0..100 {
                        x = (a * fb - b * fa) / (fb - fa);
                        fx = d(x)?.0;
                        if fx.abs() <= self.constraint_tol || (b - a).abs() < 1e-15 {
                            break;
                        }
                        if fx.signum() == fb.signum() {
                            b = x;
                            fb = fx;
                            if side == -1 {
                                fa *= 0.5;
                            }
                            side = -1;
                        } else {
                            a = x;
                            fa = fx;
                            if side == 1 {
                                fb *= 0.5;
                            }
                            side = 1;
                        }
                    }
                    let _ = fx;
                    (x, d(x)?.1)
                }
            }
        };
        let pose = WheelsetPose {
            y,
            z: -gl,
            roll: phi,
            yaw,
        };
        Ok(self.at_pose(geo, &pose, rails))
    }

    fn scan(
        &self,
        geo: &ContactGeometry,
        side: usize,
        fr: &Frame,
        rail: &RailPose,
        out: &mut WheelContacts,
    ) {
        self.scan_minima(geo, side, fr, rail, out, true);
    }

    /// Scan the wheel profile, find and refine local minima of the vertical gap; with `full`
    /// compute all contact quantities, else only `gap_vertical` and `wheel_s`.
    fn scan_minima(
        &self,
        geo: &ContactGeometry,
        side: usize,
        fr: &Frame,
        rail: &RailPose,
        out: &mut WheelContacts,
        full: bool,
    ) {
        let sg = &geo.sides[side];
        let sigma = if side == 0 { 1.0 } else { -1.0 };
        let (lo, hi) = sg.wheel.range();
        let n = ((hi - lo) / self.scan_step).ceil() as usize;
        let h = (hi - lo) / n as f64;
        let g = |s: f64| vgap(sg, sigma, rail, fr, s);
        // candidates: (s, g, edge)
        let mut cand = [(0.0f64, f64::INFINITY, false); 8];
        let mut nc = 0usize;
        let push = |c: (f64, f64, bool), cand: &mut [(f64, f64, bool); 8], nc: &mut usize| {
            if *nc < cand.len() {
                cand[*nc] = c;
                *nc += 1;
            } else {
                // replace the worst
                let (iw, _) = cand
                    .iter()
                    .enumerate()
                    .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
                    .unwrap();
                if c.1 < cand[iw].1 {
                    cand[iw] = c;
                }
            }
        };
        let mut g_prev2 = f64::INFINITY;
        let mut s_prev = lo;
        let mut g_prev = g(lo);
        for k in 1..=n {
            let s = lo + k as f64 * h;
            let gc = g(s);
            if k == 1 && g_prev.is_finite() && g_prev < gc {
                push((lo, g_prev, true), &mut cand, &mut nc);
            }
            if k >= 2 && g_prev.is_finite() && g_prev < g_prev2 && g_prev <= gc {
                let (sm, gm) = brent_min(g, s_prev - h, s, self.tol);
                let (sm, gm) = if gm <= g_prev {
                    (sm, gm)
                } else {
                    (s_prev, g_prev)
                };
                push((sm, gm, false), &mut cand, &mut nc);
            }
            if k == n && gc.is_finite() && gc < g_prev {
                push((s, gc, true), &mut cand, &mut nc);
            }
            g_prev2 = g_prev;
            s_prev = s;
            g_prev = gc;
        }
        // also a minimum right after an infinite stretch (rail edge): handled as the first finite
        // sample being smaller than its successor
        let gmin = cand[..nc].iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
        let c = &mut cand[..nc];
        c.sort_by(|a, b| a.0.total_cmp(&b.0));
        out.n = 0;
        for &(s, gv, edge) in c.iter() {
            if gv > gmin + self.report_gap || out.n == MAX_CONTACTS {
                continue;
            }
            let cp = if full {
                contact_point(sg, sigma, rail, fr, s, edge)
            } else {
                ContactPoint {
                    gap_vertical: gv,
                    wheel_s: s,
                    edge,
                    ..Default::default()
                }
            };
            out.points[out.n] = cp;
            out.n += 1;
        }
    }
}

fn side_name(side: usize) -> &'static str {
    if side == 0 {
        "left"
    } else {
        "right"
    }
}

/// All contact quantities at wheel profile coordinate `s`.
fn contact_point(
    sg: &SideGeometry,
    sigma: f64,
    rail: &RailPose,
    fr: &Frame,
    s: f64,
    edge: bool,
) -> ContactPoint {
    let lp = match locus(sg, sigma, fr, s) {
        Some(l) => l,
        None => {
            return ContactPoint {
                gap: f64::INFINITY,
                gap_vertical: f64::INFINITY,
                ..Default::default()
            }
        }
    };
    let (yr, zr_pt, th) = to_rail(sg, sigma, rail, lp.yt, lp.z);
    let (zr, dzr, d2zr) = sg.rail.eval(yr).unwrap_or((f64::NAN, f64::NAN, f64::NAN));
    let gv = zr_pt - zr;
    let delta = dzr.atan() + th;
    let loc = {
        // rail point (directly below the wheel point in the rail frame) back to upright rail coords
        sg.rail_local(yr, zr)
    };
    let alpha = lp.df.atan();
    let nt = [-delta.sin(), delta.cos()]; // mirrored frame
    ContactPoint {
        gap: gv * dzr.atan().cos(),
        gap_vertical: gv,
        position: lp.p,
        wheel_s: s,
        rail_u: loc[0],
        rail_v: loc[1],
        rolling_radius: lp.r,
        contact_angle: delta,
        wheel_curv_long: alpha.cos() / lp.r,
        wheel_curv_lat: -lp.d2f / (1.0 + lp.df * lp.df).powf(1.5),
        rail_curv_lat: -d2zr / (1.0 + dzr * dzr).powf(1.5),
        normal: [0.0, sigma * nt[0], nt[1]],
        wheel_theta: lp.theta,
        edge,
    }
}

/// Internal access for the gap grid: wheel surface radius function and frame.
pub(crate) fn pose_axes(pose: &WheelsetPose) -> ([f64; 3], [f64; 3], [f64; 3], [f64; 3]) {
    let f = Frame::new(pose);
    (f.c, f.e1, f.e2, f.e3)
}

/// Internal: rail frame transform for the gap grid.
pub(crate) fn rail_frame(
    side: &SideGeometry,
    sigma: f64,
    rp: &RailPose,
    yt: f64,
    z: f64,
) -> (f64, f64) {
    let (y, z, _) = to_rail(side, sigma, rp, yt, z);
    (y, z)
}
