//! Semi-analytic finite elements (DESIGN.md §3): a 2-D mesh of a cross-section and elements that
//! carry a Fourier harmonic in the third direction — in the circumferential angle θ for solids of
//! revolution ([`axisymmetric`], after Wilson 1965, "Structural analysis of axisymmetric solids",
//! AIAA J. 3(12), and Zienkiewicz & Taylor, *The Finite Element Method*, Vol. 1, ch. "Axisymmetric
//! solids with non-symmetric loading"), and as a travelling wave `sin/cos(κx)` along a prismatic
//! solid ([`prismatic`], the waveguide FE of Gavrić 1995, "Computation of propagative waves in free
//! rail using a finite element technique", J. Sound Vib. 185(3)). Each harmonic is assembled into
//! sparse K, M ([`assembly`]) and solved as a generalized symmetric eigenproblem ([`eigen`]);
//! [`modal`] exports the result in a versioned file format with a cache keyed by a hash of the
//! inputs; [`plot`] draws mode shapes. Linear isotropic elasticity, consistent mass, SI units.
//!
//! Nothing here is specific to any application: the railway plugin builds wheelset and rail
//! sections on top of it.

pub mod assembly;
pub mod axisymmetric;
pub mod eigen;
pub mod mesh;
pub mod modal;
pub mod periodic;
pub mod plot;
pub mod prestress;
pub mod prismatic;
pub mod shape;
#[cfg(test)]
mod validation;

/// Errors of the FE layer; each message names the culprit (element, node, parameter).
#[derive(Debug, thiserror::Error)]
pub enum FemError {
    /// a material parameter out of its physical range
    #[error("material: {0}")]
    Material(String),
    /// the section geometry or the mesh is unusable (self-intersection, inverted element, …)
    #[error("mesh: {0}")]
    Mesh(String),
    /// the eigen-solution failed (mass matrix not positive definite, no convergence, …)
    #[error("eigen-solution: {0}")]
    Eigen(String),
    /// reading or writing modal data
    #[error("modal data {path}: {msg}")]
    Io { path: String, msg: String },
}

/// Result with [`FemError`].
pub type FemResult<T> = std::result::Result<T, FemError>;

/// Linear isotropic elastic material.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Material {
    /// Young's modulus E [Pa]
    pub youngs_modulus: f64,
    /// Poisson's ratio ν [-], −1 < ν < 0.5
    pub poisson_ratio: f64,
    /// density ρ [kg/m³]
    pub density: f64,
}

impl Material {
    /// A checked material: E > 0 [Pa], −1 < ν < 0.5, ρ > 0 [kg/m³].
    pub fn new(youngs_modulus: f64, poisson_ratio: f64, density: f64) -> FemResult<Self> {
        let m = Material {
            youngs_modulus,
            poisson_ratio,
            density,
        };
        m.check()?;
        Ok(m)
    }

    /// Structural steel: E = 210 GPa, ν = 0.3, ρ = 7850 kg/m³.
    pub fn steel() -> Self {
        Material {
            youngs_modulus: 210e9,
            poisson_ratio: 0.3,
            density: 7850.0,
        }
    }

    /// Check the physical ranges (ν ≥ 0.5 would make the bulk modulus infinite).
    pub fn check(&self) -> FemResult<()> {
        let (e, nu, rho) = (self.youngs_modulus, self.poisson_ratio, self.density);
        if !(e.is_finite() && e > 0.0) {
            return Err(FemError::Material(format!(
                "Young's modulus E = {e} Pa must be positive and finite"
            )));
        }
        if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
            return Err(FemError::Material(format!(
                "Poisson's ratio ν = {nu} must lie in (−1, 0.5); ν ≥ 0.5 is incompressible and not supported"
            )));
        }
        if !(rho.is_finite() && rho > 0.0) {
            return Err(FemError::Material(format!(
                "density ρ = {rho} kg/m³ must be positive and finite"
            )));
        }
        Ok(())
    }

    /// Shear modulus G = E / (2(1+ν)) [Pa].
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// Lamé's first parameter λ = Eν / ((1+ν)(1−2ν)) [Pa].
    pub fn lame_lambda(&self) -> f64 {
        let nu = self.poisson_ratio;
        self.youngs_modulus * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    }
}
