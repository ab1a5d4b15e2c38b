//! Wheel–rail contact mechanics: the normal and the tangential (frictional rolling) contact problem.
//!
//! The stages are interchangeable behind two small traits (DESIGN.md §5):
//!
//! * [`NormalContact`] — the normal problem: [`hertz::HertzNormal`] (Hertz 1882, semi-axes from the
//!   curvatures through complete elliptic integrals, Johnson 1985 §4.2) and
//!   [`normal::BemNormal`] (boundary elements on a rectangular grid with Love's 1929 closed form of
//!   the Boussinesq influence coefficients; projected Gauss–Seidel after Kalker's NORM, and the
//!   FFT-accelerated conjugate gradient of Polonsky & Keer 1999).
//! * [`TangentialContact`] — the tangential steady rolling problem with creepages ξ, η and spin φ:
//!   [`kalker_linear::KalkerLinear`] (Kalker 1967, coefficients of Kalker 1990 Table E.3),
//!   [`fastsim::Fastsim`] (Kalker 1982), [`polach::Polach`] (Polach 2005, with falling friction) and
//!   [`exact::ExactTangential`] (Kalker's exact theory on the BEM grid with the Cerruti influence
//!   coefficients, Coulomb bound μ·p, line Gauss–Seidel sweeps after Vollebregt's SteadyGS).
//!
//! Units are SI throughout (m, N, Pa, rad); the CONTACT `.inp` reader in [`inp`] converts from
//! CONTACT's mm, N, N/mm². Bodies are elastically similar ("quasi-identical", Kalker 1990 §1.5):
//! normal and tangential problems decouple (Johnson's process). Elastically dissimilar bodies are a
//! documented follow-up (docs/contact.md).

pub mod case;
pub mod element;
pub mod exact;
pub mod fastsim;
mod fftconv;
pub mod friction;
pub mod grid;
pub mod hertz;
pub mod influence;
pub mod inp;
mod inp_wr;
pub mod kalker_linear;
pub mod normal;
pub mod plot;
pub mod polach;
pub mod wheelrail;

pub use exact::{ExactTangential, TangentialMotion};
pub use fastsim::{Fastsim, SlopeReduction};
pub use friction::FallingFriction;
pub use grid::{ElementState, GapGrid, Grid};
pub use hertz::{HertzNormal, HertzSolution};
pub use influence::{InfluenceCache, InfluenceCoefficients};
pub use inp_wr::Module1Case;
pub use kalker_linear::KalkerLinear;
pub use normal::{BemNormal, NormalSolverKind};
pub use polach::Polach;

/// Errors of the contact solvers; each message names the culprit.
#[derive(Debug, thiserror::Error)]
pub enum ContactError {
    /// A non-physical or inconsistent input value.
    #[error("invalid contact input: {0}")]
    InvalidInput(String),
    /// The bodies do not touch (no element with positive pressure).
    #[error("no contact: {0}")]
    NoContact(String),
    /// Pressure at the border of the potential contact grid: the grid does not cover the contact.
    #[error("the contact area reaches the {side} border of the potential contact grid ({count} loaded border elements): enlarge the grid")]
    GridTooSmall {
        /// which border(s)
        side: String,
        /// number of border elements with pressure
        count: usize,
    },
    /// An iterative solver did not reach its tolerance.
    #[error("{solver} did not converge in {iterations} iterations (change {residual:.3e} > tolerance {tolerance:.1e})")]
    NotConverged {
        /// solver name
        solver: &'static str,
        /// iterations done
        iterations: usize,
        /// last relative change
        residual: f64,
        /// requested tolerance
        tolerance: f64,
    },
    /// A feature of the input is not supported (yet).
    #[error("unsupported: {0}")]
    Unsupported(String),
}

/// Combined elastic constants of two elastically similar bodies (Kalker 1990 eq. 1.5):
/// 1/G = (1/G₁ + 1/G₂)/2, ν/G = (ν₁/G₁ + ν₂/G₂)/2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// combined shear modulus G [Pa]
    pub shear_modulus: f64,
    /// combined Poisson ratio ν [-]
    pub poisson: f64,
}

impl Material {
    /// Material of two identical bodies with shear modulus `g` [Pa] and Poisson ratio `nu` [-].
    pub fn new(g: f64, nu: f64) -> Result<Self, ContactError> {
        if !(g > 0.0 && g.is_finite()) {
            return Err(ContactError::InvalidInput(format!(
                "shear modulus G = {g} Pa must be positive"
            )));
        }
        if !(0.0..0.5).contains(&nu) {
            return Err(ContactError::InvalidInput(format!(
                "Poisson ratio ν = {nu} must be in [0, 0.5)"
            )));
        }
        Ok(Self {
            shear_modulus: g,
            poisson: nu,
        })
    }
    /// From Young's modulus `e` [Pa] and Poisson ratio `nu` [-] of identical bodies: G = E/(2(1+ν)).
    pub fn from_young(e: f64, nu: f64) -> Result<Self, ContactError> {
        Self::new(e / (2.0 * (1.0 + nu)), nu)
    }
    /// Combine two bodies (G₁, ν₁), (G₂, ν₂) [Pa, -]. Dissimilar bodies (Kalker's difference
    /// parameter K ≠ 0) are refused: the normal–tangential coupling is not modelled.
    pub fn combine(g1: f64, nu1: f64, g2: f64, nu2: f64) -> Result<Self, ContactError> {
        let k =
            0.25 * ((1.0 - 2.0 * nu1) / g1 - (1.0 - 2.0 * nu2) / g2) * 2.0 / (1.0 / g1 + 1.0 / g2);
        if k.abs() > 1e-3 {
            return Err(ContactError::Unsupported(format!(
                "elastically dissimilar bodies (difference parameter K = {k:.3}); only quasi-identical bodies are modelled"
            )));
        }
        let g = 2.0 / (1.0 / g1 + 1.0 / g2);
        let nu = 0.5 * g * (nu1 / g1 + nu2 / g2);
        Self::new(g, nu)
    }
    /// Combined plane-strain modulus E* [Pa] of Hertz theory, 1/E* = Σ(1−νᵢ²)/Eᵢ = (1−ν)/G.
    pub fn e_star(&self) -> f64 {
        self.shear_modulus / (1.0 - self.poisson)
    }
}

/// Creepages of steady rolling (Kalker's definition, relative to the rolling speed V):
/// rigid slip w = (ξ − φ·y, η + φ·x).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Creepage {
    /// longitudinal creepage ξ [-]
    pub xi: f64,
    /// lateral creepage η [-]
    pub eta: f64,
    /// spin creepage φ [1/m]
    pub phi: f64,
}

/// Totals of one contact patch (the results every tangential model gives).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct ContactTotals {
    /// normal force Fn [N]
    pub fn_: f64,
    /// longitudinal tangential force Fx on body 1 [N]
    pub fx: f64,
    /// lateral tangential force Fy on body 1 [N]
    pub fy: f64,
    /// spin moment Mz about the contact reference point [N·m]
    pub mz: f64,
    /// approach (maximum interpenetration of the undeformed surfaces) [m]
    pub approach: f64,
    /// contact area [m²]
    pub area: f64,
    /// maximum pressure [Pa]
    pub p_max: f64,
    /// frictional power per unit rolling speed, ∫ −p_t·s dA [N] (×V gives W)
    pub friction_power_per_speed: f64,
}

/// The normal problem's load: prescribed total force or prescribed approach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NormalLoad {
    /// total normal force [N]
    Force(f64),
    /// approach of the two bodies [m] (h − δ is the undeformed distance)
    Approach(f64),
}

impl NormalLoad {
    fn check(&self) -> Result<(), ContactError> {
        match *self {
            NormalLoad::Force(f) if !(f > 0.0 && f.is_finite()) => {
                Err(ContactError::InvalidInput(format!("normal force {f} N must be positive")))
            }
            NormalLoad::Approach(d) if !(d > 0.0 && d.is_finite()) => Err(ContactError::InvalidInput(format!(
                "approach (penetration) {d} m must be positive: a negative or zero penetration gives no contact"
            ))),
            _ => Ok(()),
        }
    }
}

/// Result of a normal contact stage: totals and, for grid methods, the pressure field.
#[derive(Debug, Clone)]
pub struct NormalSolution {
    /// total normal force [N]
    pub force: f64,
    /// approach [m]
    pub approach: f64,
    /// maximum pressure [Pa]
    pub p_max: f64,
    /// contact area [m²]
    pub area: f64,
    /// Hertz semi-axes (a along x, b along y) [m] where the method is Hertzian
    pub semi_axes: Option<(f64, f64)>,
    /// pressure field [Pa] on the grid, where the method is a grid method
    pub field: Option<(Grid, Vec<f64>)>,
    /// iterations used (0 for closed forms)
    pub iterations: usize,
}

/// Geometry of a normal problem: Hertzian curvatures or an undeformed gap on a grid.
#[derive(Debug, Clone, Copy)]
pub enum NormalGeometry<'a> {
    /// gap h = A·x² + B·y² with curvatures A, B [1/m] (A = ½(1/R₁ₓ + 1/R₂ₓ), ...)
    Curvatures {
        /// A [1/m], rolling direction x
        a: f64,
        /// B [1/m], lateral direction y
        b: f64,
    },
    /// explicit undeformed gap on a rectangular grid
    Gap(&'a GapGrid),
}

/// The normal contact stage.
pub trait NormalContact {
    /// Solve the normal problem for `geometry` under `load` with material `mat`.
    fn solve_normal(
        &mut self,
        geometry: NormalGeometry<'_>,
        load: NormalLoad,
        mat: &Material,
    ) -> Result<NormalSolution, ContactError>;
}

/// Input of a tangential stage: the solved normal problem, friction and kinematics.
#[derive(Debug, Clone, Copy)]
pub struct TangentialInput<'a> {
    /// normal solution (Hertzian semi-axes or a pressure field)
    pub normal: &'a NormalSolution,
    /// creepages
    pub creepage: Creepage,
    /// friction coefficient μ [-] (static; models with falling friction take theirs from their parameters)
    pub mu: f64,
    /// rolling speed V [m/s] (for velocity-dependent friction and the frictional power)
    pub speed: f64,
}

/// Fields of a grid tangential solution.
#[derive(Debug, Clone)]
pub struct TractionField {
    /// grid
    pub grid: Grid,
    /// pressure [Pa]
    pub pn: Vec<f64>,
    /// tangential traction x [Pa] on body 1
    pub px: Vec<f64>,
    /// tangential traction y [Pa] on body 1
    pub py: Vec<f64>,
    /// relative slip velocity x (per unit rolling speed; for shifts: slip distance [m])
    pub sx: Vec<f64>,
    /// relative slip velocity y
    pub sy: Vec<f64>,
    /// element state (exterior, adhesion, slip)
    pub state: Vec<ElementState>,
}

impl TractionField {
    /// Frictional power density per element, −p_t·s·V [W/m²], for rolling speed `speed` [m/s].
    pub fn friction_power_density(&self, speed: f64) -> Vec<f64> {
        (0..self.px.len())
            .map(|i| -(self.px[i] * self.sx[i] + self.py[i] * self.sy[i]) * speed)
            .collect()
    }
    /// Number of elements in contact, in adhesion, in slip.
    pub fn counts(&self) -> (usize, usize, usize) {
        let a = self
            .state
            .iter()
            .filter(|s| **s == ElementState::Adhesion)
            .count();
        let s = self
            .state
            .iter()
            .filter(|s| **s == ElementState::Slip)
            .count();
        (a + s, a, s)
    }
}

/// Result of a tangential stage.
#[derive(Debug, Clone)]
pub struct TangentialSolution {
    /// totals (Fn, Fx, Fy, Mz, ...)
    pub totals: ContactTotals,
    /// fields, where the method works on a grid
    pub field: Option<TractionField>,
    /// iterations used
    pub iterations: usize,
}

/// The tangential contact stage.
pub trait TangentialContact {
    /// Solve the tangential steady-rolling problem.
    fn solve_tangential(
        &mut self,
        input: &TangentialInput<'_>,
        mat: &Material,
    ) -> Result<TangentialSolution, ContactError>;
}

pub(crate) fn check_mu(mu: f64) -> Result<(), ContactError> {
    if !(mu > 0.0 && mu.is_finite()) {
        return Err(ContactError::InvalidInput(format!(
            "friction coefficient μ = {mu} must be positive"
        )));
    }
    Ok(())
}

/// Solve a scalar monotone equation f(x) = target by secant steps on a bracket-free sequence,
/// starting from x0, x1. Returns x. Used by the prescribed-force outer loops.
pub(crate) fn secant<F: FnMut(f64) -> Result<f64, ContactError>>(
    mut f: F,
    target: f64,
    x0: f64,
    x1: f64,
    tol: f64,
    max_iter: usize,
    what: &'static str,
) -> Result<f64, ContactError> {
    let (mut xa, mut xb) = (x0, x1);
    let mut fa = f(xa)? - target;
    if fa.abs() <= tol {
        return Ok(xa);
    }
    let mut fb = f(xb)? - target;
    for _ in 0..max_iter {
        if fb.abs() <= tol {
            return Ok(xb);
        }
        let denom = fb - fa;
        let xn = if denom.abs() < 1e-300 {
            xb * 1.01
        } else {
            xb - fb * (xb - xa) / denom
        };
        xa = xb;
        fa = fb;
        xb = xn;
        fb = f(xb)? - target;
    }
    if fb.abs() <= 10.0 * tol {
        return Ok(xb);
    }
    Err(ContactError::NotConverged {
        solver: what,
        iterations: max_iter,
        residual: fb.abs(),
        tolerance: tol,
    })
}
