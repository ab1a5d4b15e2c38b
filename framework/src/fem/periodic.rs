//! Modal basis of a prismatic solid closed into a ring of length L (identical — periodic —
//! boundary conditions at both ends), built from the waveguide FE of [`super::prismatic`]: the
//! section modes of each wavenumber κ_n = 2πn/L, in a cos/sin pair for n > 0, up to a cut-off
//! frequency. This is the natural modal basis of a track section whose ends are "identical"
//! (docs/track.md): every wave of the section is a standing wave of the ring, and the modes of
//! different n, of the two phases and of different section modes are mutually orthogonal in
//! mass and stiffness (Gavrić 1995, J. Sound Vib. 185(3); Gry 1996, J. Sound Vib. 195(3) for the
//! periodic rail; Ripke 1995, VDI-Fortschrittberichte 12/249, for the rail of the seed model).
//!
//! Field of mode r with section shape (V, W, U)(y, z) (the M-normalised SAFE eigenvector of κ_n
//! scaled by 1/√L, so that the ring's modal mass is 1 kg and its modal stiffness ω_r² [N/m]):
//!
//! ```text
//! phase Cos:      v, w = (V, W) cos κx,   u =  U sin κx
//! phase Sin:      v, w = (V, W) sin κx,   u = −U cos κx
//! phase Uniform:  v, w, u = V, W, U                      (n = 0)
//! ```
//!
//! (v lateral = mesh x0, w vertical = mesh x1, u axial along x; the SAFE matrices are averaged
//! over a wavelength with ½, so ∫₀ᴸ of the squared field is L times the section's quadratic form.)

use super::assembly::{assemble, Constraint};
use super::eigen::{solve, EigenOptions};
use super::mesh::Mesh;
use super::prismatic::Prismatic;
use super::{FemError, FemResult, Material};
use rayon::prelude::*;
use std::f64::consts::PI;

/// How a ring mode varies along the axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Phase {
    /// n = 0: constant along x
    Uniform,
    /// v, w ∝ cos κx, u ∝ sin κx
    Cos,
    /// v, w ∝ sin κx, u ∝ −cos κx
    Sin,
}

/// One mode of the ring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RingMode {
    /// harmonic number n (κ = 2πn/L) [-]
    pub harmonic: usize,
    /// wavenumber κ [rad/m]
    pub kappa: f64,
    /// axial variation
    pub phase: Phase,
    /// index into [`PeriodicPrismatic::sections`] (the shared section shape of the pair)
    pub section: usize,
    /// circular natural frequency ω [rad/s]
    pub omega: f64,
}

/// Section shape of one SAFE mode (shared by the cos and sin members of a pair).
#[derive(Debug, Clone, PartialEq)]
pub struct SectionShape {
    /// harmonic number n [-]
    pub harmonic: usize,
    /// index of the mode among those of its wavenumber, ascending frequency [-]
    pub order: usize,
    /// natural frequency [Hz]
    pub frequency_hz: f64,
    /// nodal (V, W, U), scaled for a ring modal mass of 1 kg [m per unit modal coordinate]
    pub shape: Vec<[f64; 3]>,
}

/// Options of [`PeriodicPrismatic::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RingOptions {
    /// keep the section modes up to this frequency [Hz]; the wavenumbers end where the lowest
    /// branch passes it
    pub cutoff_hz: f64,
    /// refuse a basis that would need more harmonics than this (memory and time guard) [-]
    pub max_harmonic: usize,
}

impl Default for RingOptions {
    fn default() -> Self {
        RingOptions {
            cutoff_hz: 3000.0,
            max_harmonic: 400,
        }
    }
}

/// The modal basis of a prismatic ring (immutable once built).
#[derive(Debug, Clone)]
pub struct PeriodicPrismatic {
    /// ring length L [m]
    pub length: f64,
    /// material
    pub material: Material,
    /// section mesh [m] (x0 lateral, x1 vertical)
    pub mesh: Mesh,
    /// cut-off frequency of the basis [Hz]
    pub cutoff_hz: f64,
    /// section shapes, by harmonic then ascending frequency
    pub sections: Vec<SectionShape>,
    /// ring modes (coordinates), by harmonic, section mode, then phase Cos before Sin
    pub modes: Vec<RingMode>,
}

/// Section modes of one wavenumber: (frequency [Hz], nodal (V, W, U)), ascending.
type SectionModes = Vec<(f64, Vec<[f64; 3]>)>;

/// Section modes of wavenumber κ below `cutoff_hz`, ascending; at least the lowest one (so
/// the caller sees where the branch is). Asks the eigensolver for more modes until one lies
/// above the cut-off or the section has no more.
fn section_modes(
    mesh: &Mesh,
    mat: &Material,
    kappa: f64,
    cutoff_hz: f64,
) -> FemResult<SectionModes> {
    if kappa != 0.0 {
        return section_modes_constrained(mesh, mat, kappa, cutoff_hz, &[]);
    }
    // κ = 0: the in-plane (V, W) and the axial (U) families decouple, and their rigid-body
    // modes share λ = 0; solved apart, every mode belongs to one family (a mirror-symmetric
    // and a mirror-antisymmetric field along x, which the track's symmetry needs)
    let nodes = mesh.nodes.len();
    let fix = |comps: &[usize]| -> Vec<Constraint> {
        (0..nodes)
            .flat_map(|node| {
                comps
                    .iter()
                    .map(move |&comp| Constraint::Fix { node, comp })
            })
            .collect()
    };
    let mut all = section_modes_constrained(mesh, mat, 0.0, cutoff_hz, &fix(&[2]))?;
    all.extend(section_modes_constrained(
        mesh,
        mat,
        0.0,
        cutoff_hz,
        &fix(&[0, 1]),
    )?);
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(all)
}

fn section_modes_constrained(
    mesh: &Mesh,
    mat: &Material,
    kappa: f64,
    cutoff_hz: f64,
    constraints: &[Constraint],
) -> FemResult<SectionModes> {
    let sys = assemble(mesh, &Prismatic { kappa }, mat, constraints, &[])?;
    let ndof = sys.dofs.len();
    let mut want = 12usize.min(ndof);
    loop {
        // shift below the rigid-body modes of κ = 0 (λ = 0)
        let e = solve(
            &sys,
            &EigenOptions {
                modes: want,
                shift: -1.0,
                ..Default::default()
            },
        )?;
        let nf = e.lambda.len();
        let top = e.frequency_hz(nf - 1);
        if top > cutoff_hz || nf >= ndof {
            let mut out = Vec::new();
            for i in 0..nf {
                let f = e.frequency_hz(i);
                if i > 0 && f > cutoff_hz {
                    break;
                }
                out.push((f, sys.dofs.expand(&e.vectors[i])));
            }
            return Ok(out);
        }
        want = (2 * want).min(ndof);
    }
}

impl PeriodicPrismatic {
    /// Build the basis of a ring of length `length` [m] of the section `mesh` in `mat`.
    /// Harmonics n = 0, 1, … are added until the lowest section mode of κ_n exceeds the
    /// cut-off (the lowest branch of a prismatic solid rises with κ); each harmonic keeps its
    /// section modes up to the cut-off.
    pub fn new(mesh: Mesh, mat: Material, length: f64, opt: RingOptions) -> FemResult<Self> {
        mat.check()?;
        if !(length.is_finite() && length > 0.0) {
            return Err(FemError::Mesh(format!(
                "ring length L = {length} m must be positive and finite"
            )));
        }
        if !(opt.cutoff_hz.is_finite() && opt.cutoff_hz > 0.0) {
            return Err(FemError::Eigen(format!(
                "cut-off frequency {} Hz must be positive and finite",
                opt.cutoff_hz
            )));
        }
        let scale = 1.0 / length.sqrt();
        let mut sections = Vec::new();
        let mut modes = Vec::new();
        // batches of harmonics in parallel, in order
        let batch = rayon::current_num_threads().max(1) * 2;
        let mut n0 = 0usize;
        'outer: loop {
            if n0 > opt.max_harmonic {
                return Err(FemError::Eigen(format!(
                    "the ring basis needs more than {} harmonics below {} Hz (L = {length} m): lower the cut-off",
                    opt.max_harmonic, opt.cutoff_hz
                )));
            }
            let ns: Vec<usize> = (n0..n0 + batch).collect();
            let sols: Vec<FemResult<SectionModes>> = ns
                .par_iter()
                .map(|&n| section_modes(&mesh, &mat, 2.0 * PI * n as f64 / length, opt.cutoff_hz))
                .collect();
            for (&n, sol) in ns.iter().zip(sols) {
                let sol = sol?;
                // n = 0 always has its rigid-body modes (0 Hz)
                if n > 0 && sol[0].0 > opt.cutoff_hz {
                    break 'outer;
                }
                let kappa = 2.0 * PI * n as f64 / length;
                for (order, (f, mut shape)) in sol.into_iter().enumerate() {
                    if f > opt.cutoff_hz {
                        continue;
                    }
                    for v in &mut shape {
                        for c in v.iter_mut() {
                            *c *= scale;
                        }
                    }
                    let section = sections.len();
                    sections.push(SectionShape {
                        harmonic: n,
                        order,
                        frequency_hz: f,
                        shape,
                    });
                    let omega = 2.0 * PI * f;
                    let phases: &[Phase] = if n == 0 {
                        &[Phase::Uniform]
                    } else {
                        &[Phase::Cos, Phase::Sin]
                    };
                    for &phase in phases {
                        modes.push(RingMode {
                            harmonic: n,
                            kappa,
                            phase,
                            section,
                            omega,
                        });
                    }
                }
            }
            n0 += batch;
        }
        if modes.is_empty() {
            return Err(FemError::Eigen(format!(
                "no ring mode below {} Hz",
                opt.cutoff_hz
            )));
        }
        Ok(PeriodicPrismatic {
            length,
            material: mat,
            mesh,
            cutoff_hz: opt.cutoff_hz,
            sections,
            modes,
        })
    }

    /// Number of ring modes (coordinates).
    pub fn len(&self) -> usize {
        self.modes.len()
    }

    /// Whether the basis is empty (never, once built).
    pub fn is_empty(&self) -> bool {
        self.modes.is_empty()
    }

    /// Highest harmonic number in the basis [-].
    pub fn highest_harmonic(&self) -> usize {
        self.modes.iter().map(|m| m.harmonic).max().unwrap_or(0)
    }

    /// Axial factors (a_vw, a_u) of mode `r` at x [m]: v, w = (V, W)·a_vw and u = U·a_u.
    #[inline]
    pub fn axial_factors(&self, r: usize, x: f64) -> (f64, f64) {
        let m = &self.modes[r];
        match m.phase {
            Phase::Uniform => (1.0, 1.0),
            Phase::Cos => {
                let (s, c) = (m.kappa * x).sin_cos();
                (c, s)
            }
            Phase::Sin => {
                let (s, c) = (m.kappa * x).sin_cos();
                (s, -c)
            }
        }
    }

    /// Derivative of [`Self::axial_factors`] with respect to x [1/m].
    #[inline]
    pub fn axial_factor_slopes(&self, r: usize, x: f64) -> (f64, f64) {
        let m = &self.modes[r];
        let k = m.kappa;
        match m.phase {
            Phase::Uniform => (0.0, 0.0),
            Phase::Cos => {
                let (s, c) = (k * x).sin_cos();
                (-k * s, k * c)
            }
            Phase::Sin => {
                let (s, c) = (k * x).sin_cos();
                (k * c, k * s)
            }
        }
    }

    /// Mode shape of coordinate `r` at node `node` and axial position x [m]: (v, w, u) [m per
    /// unit coordinate].
    #[inline]
    pub fn node_shape(&self, r: usize, x: f64, node: usize) -> [f64; 3] {
        let (a, b) = self.axial_factors(r, x);
        let s = self.sections[self.modes[r].section].shape[node];
        [s[0] * a, s[1] * a, s[2] * b]
    }

    /// Displacement (v, w, u) [m] of node `node` at x [m] for coordinates `q` [-].
    pub fn node_displacement(&self, x: f64, node: usize, q: &[f64]) -> [f64; 3] {
        let mut d = [0.0; 3];
        for (r, &qr) in q.iter().enumerate().take(self.modes.len()) {
            let s = self.node_shape(r, x, node);
            for c in 0..3 {
                d[c] += s[c] * qr;
            }
        }
        d
    }

    /// Natural frequencies of the ring modes [Hz], in coordinate order.
    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.modes.iter().map(|m| m.omega / (2.0 * PI)).collect()
    }
}
