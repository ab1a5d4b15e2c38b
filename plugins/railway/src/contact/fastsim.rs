//! FASTSIM, Kalker's algorithm for the simplified theory of rolling contact (Kalker, "A fast
//! algorithm for the simplified theory of rolling contact", Vehicle System Dynamics 11 (1982) 1–13).
//!
//! The surface displacement is u = L·p with three flexibilities chosen so that the simplified
//! theory reproduces Kalker's linear theory for vanishing creepage:
//! L1 = 8a/(3 C11 G), L2 = 8a/(3 C22 G), L3 = π a √(a/b)/(4 C23 G).
//! In adhesion the tractions grow from the leading edge along each strip y = const:
//! ∂p_x/∂x = ξ/L1 − φy/L3, ∂p_y/∂x = η/L2 + φx/L3 (rolling in +x), and they are cut back to the
//! traction bound g = μ·p_n where they would exceed it (slip). The traction bound is Kalker's
//! parabolic one, p_n = 2Fn/(πab)·(1 − x²/a² − y²/b²), or the elliptic Hertz pressure.
//!
//! Two forms: [`Fastsim::solve_hertz`] on its own strip discretisation of the ellipse (midpoint
//! steps, nx points per strip), and [`Fastsim::solve_grid`] on the element centres of a
//! potential-contact grid, as CONTACT's M = 3 option does.

use super::grid::{ElementState, Grid};
use super::kalker_linear::creep_coefficients;
use super::{
    check_mu, ContactError, ContactTotals, Creepage, Material, TangentialContact, TangentialInput,
    TangentialSolution, TractionField,
};

/// Shape of the pressure that bounds the tractions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TractionBound {
    /// Kalker's parabolic bound (FASTSIM's original choice)
    Parabolic,
    /// the elliptic Hertz pressure
    Elliptic,
}

/// FASTSIM settings.
#[derive(Debug, Clone, Copy)]
pub struct Fastsim {
    /// points per strip (rolling direction)
    pub nx: usize,
    /// strips (lateral)
    pub ny: usize,
    /// traction bound shape
    pub bound: TractionBound,
    /// initial-slope factor k of the modified FASTSIM (Vollebregt's "slope reduction", CONTACT
    /// M = 3 with K0_MF, ALFAMF, BETAMF): the flexibilities become L/k ([`SlopeReduction`]);
    /// 1 = Kalker's FASTSIM
    pub slope: f64,
}

impl Default for Fastsim {
    fn default() -> Self {
        Self {
            nx: 40,
            ny: 40,
            bound: TractionBound::Parabolic,
            slope: 1.0,
        }
    }
}

/// Slope reduction of the modified FASTSIM (CONTACT user guide, M = 3; after Polach's reduction
/// of the initial slope of measured creep curves): k = k₀(α_∞ + (1 − α_∞)/(1 + β ε)) with the
/// gradient of the tangential stress in the area of adhesion
/// ε = G π a b k₀ C11 w / (4 μ Fn), w = √(ξ² + ν²), ν = η + φa (ν = η where that is smaller).
/// k₀ = α_∞ = β = 1 is Kalker's FASTSIM.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlopeReduction {
    /// k₀: initial slope factor [-]
    pub k0: f64,
    /// α_∞: fraction of the slope kept at large creepage [-]
    pub alpha_inf: f64,
    /// β: decay [-]
    pub beta: f64,
}

impl SlopeReduction {
    /// The factor k for semi-axes a, b [m], creepages, friction μ and normal force Fn [N].
    pub fn factor(
        &self,
        a: f64,
        b: f64,
        creep: &Creepage,
        mu: f64,
        fn_: f64,
        mat: &Material,
    ) -> f64 {
        let [c11, _, _] = creep_coefficients(a / b, mat.poisson);
        let nu_s = creep.eta + creep.phi * a;
        let nu = if nu_s.abs() < creep.eta.abs() {
            creep.eta
        } else {
            nu_s
        };
        let w = creep.xi.hypot(nu);
        let eps =
            mat.shear_modulus * std::f64::consts::PI * a * b * self.k0 * c11 * w / (4.0 * mu * fn_);
        self.k0 * (self.alpha_inf + (1.0 - self.alpha_inf) / (1.0 + self.beta * eps))
    }
}

/// Kalker's three flexibilities (L1, L2, L3) [m/Pa] for semi-axes a, b [m].
pub fn flexibilities(a: f64, b: f64, mat: &Material) -> (f64, f64, f64) {
    let [c11, c22, c23] = creep_coefficients(a / b, mat.poisson);
    let g = mat.shear_modulus;
    (
        8.0 * a / (3.0 * c11 * g),
        8.0 * a / (3.0 * c22 * g),
        std::f64::consts::PI * a * (a / b).sqrt() / (4.0 * c23 * g),
    )
}

fn bound_pressure(bound: TractionBound, fn_: f64, a: f64, b: f64, x: f64, y: f64) -> f64 {
    let q = 1.0 - (x / a).powi(2) - (y / b).powi(2);
    if q <= 0.0 {
        return 0.0;
    }
    match bound {
        TractionBound::Parabolic => 2.0 * fn_ / (std::f64::consts::PI * a * b) * q,
        TractionBound::Elliptic => 1.5 * fn_ / (std::f64::consts::PI * a * b) * q.sqrt(),
    }
}

/// One point of [`Fastsim::solve_hertz_field`]'s strip discretisation (frame of the contact, forces
/// on body 1, rolling in +x).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FastsimPoint {
    /// position along the rolling direction [m]
    pub x: f64,
    /// lateral position (centre of the strip) [m]
    pub y: f64,
    /// point spacing along the strip [m] (the point's area is dx·dy)
    pub dx: f64,
    /// strip width [m]
    pub dy: f64,
    /// step from the previous point (dx/2 at the leading edge) [m]
    pub step: f64,
    /// traction on body 1 [Pa]
    pub px: f64,
    /// lateral traction on body 1 [Pa]
    pub py: f64,
    /// slip velocity of body 1 relative to body 2 per unit rolling speed [-] (0 in adhesion)
    pub sx: f64,
    /// lateral slip per unit rolling speed [-]
    pub sy: f64,
    /// true where the traction is at the bound (slip)
    pub slip: bool,
}

impl FastsimPoint {
    /// Frictional power density per unit rolling speed, −p·s [Pa] (× V gives W/m²).
    pub fn power_per_speed(&self) -> f64 {
        -(self.px * self.sx + self.py * self.sy)
    }
}

impl Fastsim {
    /// The flexibilities L/k used [m/Pa] (checks the slope factor).
    fn flexibilities(
        &self,
        a: f64,
        b: f64,
        mat: &Material,
    ) -> Result<(f64, f64, f64), ContactError> {
        if !(self.slope > 0.0 && self.slope.is_finite()) {
            return Err(ContactError::InvalidInput(format!(
                "FASTSIM slope factor k = {} must be positive",
                self.slope
            )));
        }
        let (l1, l2, l3) = flexibilities(a, b, mat);
        Ok((l1 / self.slope, l2 / self.slope, l3 / self.slope))
    }

    /// FASTSIM on a Hertzian ellipse with semi-axes a (x), b (y) [m], normal force `fn_` [N].
    pub fn solve_hertz(
        &self,
        a: f64,
        b: f64,
        fn_: f64,
        creep: &Creepage,
        mu: f64,
        mat: &Material,
    ) -> Result<ContactTotals, ContactError> {
        self.solve_hertz_field(a, b, fn_, creep, mu, mat, |_| {})
    }

    /// [`Self::solve_hertz`], calling `visit` for every point of the strip discretisation with
    /// its traction and slip ([`FastsimPoint`]); the totals are the same as `solve_hertz`'s.
    /// No allocation.
    #[allow(clippy::too_many_arguments)]
    pub fn solve_hertz_field(
        &self,
        a: f64,
        b: f64,
        fn_: f64,
        creep: &Creepage,
        mu: f64,
        mat: &Material,
        mut visit: impl FnMut(&FastsimPoint),
    ) -> Result<ContactTotals, ContactError> {
        check_mu(mu)?;
        if !(a > 0.0 && b > 0.0 && fn_ > 0.0) {
            return Err(ContactError::InvalidInput(format!(
                "FASTSIM needs a > 0, b > 0, Fn > 0 (a={a}, b={b}, Fn={fn_})"
            )));
        }
        let flex = self.flexibilities(a, b, mat)?;
        let mut t = ContactTotals {
            fn_,
            ..Default::default()
        };
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports the enabled feature (checked above)
                (t.fx, t.fy, t.mz) =
                    unsafe { self.march_avx2(a, b, fn_, creep, mu, flex, &mut visit) };
            } else {
                (t.fx, t.fy, t.mz) = self.march(a, b, fn_, creep, mu, flex, &mut visit);
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            (t.fx, t.fy, t.mz) = self.march(a, b, fn_, creep, mu, flex, &mut visit);
        }
        let p0 = bound_pressure(self.bound, fn_, a, b, 0.0, 0.0);
        t.area = std::f64::consts::PI * a * b;
        t.p_max = p0;
        t.friction_power_per_speed = -(t.fx * creep.xi + t.fy * creep.eta + t.mz * creep.phi);
        Ok(t)
    }

    /// [`Self::march`] compiled for AVX2 (the four lanes in one register)
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn march_avx2(
        &self,
        a: f64,
        b: f64,
        fn_: f64,
        creep: &Creepage,
        mu: f64,
        flex: (f64, f64, f64),
        visit: &mut impl FnMut(&FastsimPoint),
    ) -> (f64, f64, f64) {
        self.march(a, b, fn_, creep, mu, flex, visit)
    }

    /// The strip march of [`Self::solve_hertz_field`]: (Fx, Fy, Mz) [N, N, N·m].
    ///
    /// Strips are independent: `LANES` of them march side by side, branch-free (the slip
    /// correction is computed in every lane and selected), so that the compiler keeps the lanes
    /// in one vector register and one strip's latency chain (traction → bound → saturation, with
    /// a root and a division) overlaps the others'. This loop is most of a table-geometry
    /// coach's right-hand side.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn march(
        &self,
        a: f64,
        b: f64,
        fn_: f64,
        creep: &Creepage,
        mu: f64,
        (l1, l2, l3): (f64, f64, f64),
        visit: &mut impl FnMut(&FastsimPoint),
    ) -> (f64, f64, f64) {
        const LANES: usize = 4;
        let (cx, cy, cphi) = (creep.xi / l1, creep.eta / l2, creep.phi / l3);
        let dyy = 2.0 * b / self.ny as f64;
        // the traction bound μ·p(x, y) of `bound_pressure`, hoisted out of the point loop
        let peak = mu * bound_pressure(self.bound, fn_, a, b, 0.0, 0.0);
        let elliptic = self.bound == TractionBound::Elliptic;
        let inv_a2 = 1.0 / (a * a);
        let (mut fx, mut fy, mut mz) = ([0.0f64; LANES], [0.0f64; LANES], [0.0f64; LANES]);
        let mut j0 = 0;
        while j0 < self.ny {
            // lanes past the last strip stay at zero width: no traction, no contribution
            let mut y = [0.0; LANES];
            let mut qy2 = [0.0; LANES];
            let mut ay = [0.0; LANES];
            let mut dx = [0.0; LANES];
            let lanes = LANES.min(self.ny - j0);
            for l in 0..lanes {
                y[l] = -b + ((j0 + l) as f64 + 0.5) * dyy;
                qy2[l] = 1.0 - (y[l] / b).powi(2);
                ay[l] = a * qy2[l].max(0.0).sqrt();
                dx[l] = 2.0 * ay[l] / self.nx as f64;
            }
            let mut px = [0.0f64; LANES];
            let mut py = [0.0f64; LANES];
            let mut xprev = ay;
            for k in 0..self.nx {
                let mut pt = [FastsimPoint::default(); LANES];
                for l in 0..LANES {
                    let x = ay[l] - (k as f64 + 0.5) * dx[l];
                    let step = xprev[l] - x;
                    let xm = 0.5 * (xprev[l] + x);
                    let qx = px[l] - step * (cx - cphi * y[l]);
                    let qy = py[l] - step * (cy + cphi * xm);
                    let q = (qy2[l] - x * x * inv_a2).max(0.0);
                    let g = peak * if elliptic { q.sqrt() } else { q };
                    // saturate to the bound where the traction exceeds it (slip)
                    let m2 = qx * qx + qy * qy;
                    let slip = m2 > g * g;
                    let f = if slip { g / m2.sqrt() } else { 1.0 };
                    px[l] = qx * f;
                    py[l] = qy * f;
                    let da = dx[l] * dyy;
                    fx[l] += px[l] * da;
                    fy[l] += py[l] * da;
                    mz[l] += (x * py[l] - y[l] * px[l]) * da;
                    // slip per unit speed of the simplified theory, s = w + L·(p − p_upstream)/step:
                    // zero in adhesion (p = q), L·(p − q)/step in slip
                    pt[l] = FastsimPoint {
                        x,
                        y: y[l],
                        dx: dx[l],
                        dy: dyy,
                        step,
                        px: px[l],
                        py: py[l],
                        sx: l1 * (px[l] - qx) / step,
                        sy: l2 * (py[l] - qy) / step,
                        slip,
                    };
                    xprev[l] = x;
                }
                for p in &pt[..lanes] {
                    visit(p);
                }
            }
            j0 += LANES;
        }
        let sum = |v: [f64; LANES]| (v[0] + v[1]) + (v[2] + v[3]);
        (sum(fx), sum(fy), sum(mz))
    }

    /// FASTSIM on the element centres of `grid` with pressure `pn` [Pa] (the traction bound is
    /// μ·pn), flexibilities from the semi-axes a, b [m]; `reverse` = rolling in −x.
    #[allow(clippy::too_many_arguments)]
    pub fn solve_grid(
        &self,
        grid: &Grid,
        pn: &[f64],
        a: f64,
        b: f64,
        creep: &Creepage,
        mu: f64,
        mat: &Material,
        reverse: bool,
    ) -> Result<(ContactTotals, TractionField), ContactError> {
        check_mu(mu)?;
        let (l1, l2, l3) = self.flexibilities(a, b, mat)?;
        let (cx, cy, cphi) = (creep.xi / l1, creep.eta / l2, creep.phi / l3);
        let (nx, ny) = (grid.nx, grid.ny);
        let n = grid.len();
        let mut f = TractionField {
            grid: *grid,
            pn: pn.to_vec(),
            px: vec![0.0; n],
            py: vec![0.0; n],
            sx: vec![0.0; n],
            sy: vec![0.0; n],
            state: vec![ElementState::Exterior; n],
        };
        let da = grid.element_area();
        let sgn = if reverse { -1.0 } else { 1.0 };
        let mut t = ContactTotals::default();
        for iy in 0..ny {
            let y = grid.yc(iy);
            let (mut px, mut py) = (0.0f64, 0.0f64);
            // leading edge of the ellipse in this strip (Kalker 1982: integrate from the edge)
            let x_lead = sgn * a * (1.0 - (y / b).powi(2)).max(0.0).sqrt();
            let mut inside = false;
            for step in 0..nx {
                let ix = if reverse { step } else { nx - 1 - step };
                let i = iy * nx + ix;
                if pn[i] <= 0.0 {
                    px = 0.0;
                    py = 0.0;
                    inside = false;
                    continue;
                }
                let x = grid.xc(ix);
                // first element of the strip: from the leading edge; then one element per step
                let h = if inside {
                    grid.dx
                } else {
                    (sgn * (x_lead - x)).clamp(0.0, grid.dx)
                };
                inside = true;
                let xm = x + sgn * 0.5 * h;
                // s = w + (u_I − u_upstream)/δx = 0 with u = L·p
                let qx = px - h * (cx - cphi * y);
                let qy = py - h * (cy + cphi * xm);
                let g = mu * pn[i];
                let m = (qx * qx + qy * qy).sqrt();
                if m > g {
                    px = qx * g / m;
                    py = qy * g / m;
                    f.state[i] = ElementState::Slip;
                    // slip direction opposite to the traction, magnitude from the simplified theory
                    let sm = (m - g) / h.max(1e-12 * grid.dx);
                    f.sx[i] = -qx / m * sm * l1.min(l2);
                    f.sy[i] = -qy / m * sm * l1.min(l2);
                } else {
                    px = qx;
                    py = qy;
                    f.state[i] = ElementState::Adhesion;
                }
                f.px[i] = px;
                f.py[i] = py;
                t.fn_ += pn[i] * da;
                t.fx += px * da;
                t.fy += py * da;
                t.mz += (x * py - y * px) * da;
                t.area += da;
                t.p_max = t.p_max.max(pn[i]);
                t.friction_power_per_speed -= (px * f.sx[i] + py * f.sy[i]) * da;
            }
        }
        Ok((t, f))
    }
}

impl TangentialContact for Fastsim {
    fn solve_tangential(
        &mut self,
        input: &TangentialInput<'_>,
        mat: &Material,
    ) -> Result<TangentialSolution, ContactError> {
        let n = input.normal;
        let (a, b) = n.semi_axes.ok_or_else(|| {
            ContactError::Unsupported(
                "FASTSIM needs the semi-axes of a Hertzian normal solution".into(),
            )
        })?;
        let mut totals = self.solve_hertz(a, b, n.force, &input.creepage, input.mu, mat)?;
        totals.approach = n.approach;
        Ok(TangentialSolution {
            totals,
            field: None,
            iterations: 0,
        })
    }
}
