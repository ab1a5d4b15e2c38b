//! The elastic track: two rails as semi-analytic FE rings (the periodic modal basis of
//! `embers_framework::fem::periodic`, cross-section deformation included) on N rigid sleepers
//! (6 DoF each) through rail pads, the sleepers on ballast to rigid ground — the track of the
//! seed model (Kaiser 2024, after Ripke 1995: 64 sleepers per track section, identical
//! boundary conditions at both ends, pads and ballast as linear spring–dampers; docs/track.md).
//!
//! The track is linear, so it is assembled once (mass, stiffness and damping in the rail ring
//! coordinates and the sleeper coordinates) and replaced by its own eigenmodes up to a cut-off,
//! with modal damping ζ_m = φ_mᵀ C φ_m / (2 ω_m) (the diagonal of the damping projected onto
//! the undamped modes; Caughey & O'Kelly 1965, J. Appl. Mech. 32, for when the off-diagonal
//! terms may be dropped; checked here against the full damped system, docs/track.md).
//!
//! Frames: track x along the track, y to the left, z up (as `crate::geometry`). Each rail has
//! its own frame (x, y_r, z_r) with its origin at the top of the crown on the rail centreline,
//! turned about x by the inclination so that the head leans towards the track centre
//! (R_x(+α) for the left rail, R_x(−α) for the right). The section mesh of
//! `crate::structure::rail` is in (y_r, z_r); its nodal components (V, W, U) are (y_r, z_r, x).
//! Sleepers lie at x_k = (k + ½)a, so x = 0 is mid-span.
//!
//! Pads: per rail seat, springs and dampers in the rail frame (lateral y_r, normal z_r,
//! longitudinal x) between the nodes of the rail's foot bottom — weighted by their share of
//! the foot width, so a vertical pad also resists the rail's roll — and the coincident points
//! of the sleeper. Ballast: one six-component spring–damper per sleeper at the centre of its
//! base, translations 2 × the per-seat values, roll and yaw from the two rail seats' vertical
//! and longitudinal springs at ±s/2, pitch from the vertical stiffness spread over the sleeper
//! width b (2 k_z b²/12).

use crate::structure::rail::rail_mesh;
use embers_framework::fem::mesh::Mesh;
use embers_framework::fem::periodic::{PeriodicPrismatic, Phase, RingOptions};
use embers_framework::fem::shape::{self, GAUSS3};
use embers_framework::fem::{FemError, Material};
use faer::linalg::solvers::Solve;
use faer::{c64, Mat, Side};
use std::f64::consts::PI;

/// Errors of the elastic track; messages name the parameter.
#[derive(Debug, thiserror::Error)]
pub enum TrackError {
    /// a parameter out of its physical or supported range
    #[error("elastic track: {0}")]
    Parameter(String),
    /// the FE of the rail section or an eigen-solution failed
    #[error("elastic track: {0}")]
    Fem(#[from] FemError),
}

/// Spring–damper values in three directions of a frame.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Directional {
    /// lateral (y) [N/m] or [N s/m]
    pub lateral: f64,
    /// vertical (z; for a pad: normal to the rail seat) [N/m] or [N s/m]
    pub vertical: f64,
    /// longitudinal (x) [N/m] or [N s/m]
    pub longitudinal: f64,
}

impl Directional {
    fn check(&self, what: &str) -> Result<(), TrackError> {
        for (n, v) in [
            ("lateral", self.lateral),
            ("vertical", self.vertical),
            ("longitudinal", self.longitudinal),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(TrackError::Parameter(format!(
                    "{what}.{n} = {v} must be finite and not negative"
                )));
            }
        }
        Ok(())
    }
}

/// Parameters of one track section (SI units).
///
/// Defaults: rail 60E1 upright... see [`TrackParams::default`] for values and sources.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackParams {
    /// rail section: "60E1" or "60E2"
    pub rail: String,
    /// rail inclination [rad] (head towards the track centre; atan(1/40) for 1:40)
    pub inclination: f64,
    /// lateral distance between the two rail centrelines [m]
    pub rail_spacing: f64,
    /// number of sleepers N [-]; the section is N·a long
    pub sleepers: usize,
    /// sleeper spacing a [m]
    pub spacing: f64,
    /// pad stiffness per rail seat, in the rail frame [N/m]
    pub pad_stiffness: Directional,
    /// pad damping per rail seat, in the rail frame [N s/m]
    pub pad_damping: Directional,
    /// sleeper mass [kg]
    pub sleeper_mass: f64,
    /// sleeper inertia about its centre of mass: [roll (x), pitch (y), yaw (z)] [kg m²]
    pub sleeper_inertia: [f64; 3],
    /// sleeper height [m] (its centre lies half of it below the rail seats)
    pub sleeper_height: f64,
    /// sleeper width along the track [m] (for the ballast's pitch stiffness)
    pub sleeper_width: f64,
    /// ballast stiffness per rail seat, track frame [N/m]
    pub ballast_stiffness: Directional,
    /// ballast damping per rail seat, track frame [N s/m]
    pub ballast_damping: Directional,
    /// rail steel
    pub material: Material,
    /// target element size of the rail section mesh [m]
    pub mesh_size: f64,
    /// cut-off of the rail ring basis [Hz] (should lie well above `cutoff_hz`)
    pub rail_cutoff_hz: f64,
    /// cut-off of the track's own modes [Hz]
    pub cutoff_hz: f64,
}

impl Default for TrackParams {
    /// Ballasted track with 60E1 rails (models/track/SOURCE.md):
    /// * pads and ballast: the Zhai, Wang & Lin 2004 row of
    ///   `models/track/track_parameters_ballasted.csv` (J. Sound Vib. 270): pad 6.5e7 N/m,
    ///   7.5e4 N s/m vertical; ballast 1.3775e8 N/m in series with the subgrade 7.75e7 N/m
    ///   (4.96e7 N/m per rail seat; the ballast mass of that model is not represented),
    ///   ballast damping 5.88e4 N s/m;
    /// * assumed (no value in the sources): pad lateral and longitudinal stiffness and damping
    ///   0.3 × the vertical ones (an elastomer pad is several times softer in shear than in
    ///   compression); ballast lateral and longitudinal 0.5 × vertical;
    /// * sleeper: 2 × the half-sleeper mass 125.5 kg of the same row = 251 kg; inertia of a
    ///   2.6 × 0.26 × 0.2 m box of that mass (a B70-like monoblock);
    /// * 64 sleepers at 0.6 m (the seed model), rails 1.507 m apart (1435 mm gauge + the 72 mm
    ///   head width of 60E1), upright.
    fn default() -> Self {
        let m = 251.0;
        let (l, b, h): (f64, f64, f64) = (2.6, 0.26, 0.2);
        TrackParams {
            rail: "60E1".into(),
            inclination: 0.0,
            rail_spacing: 1.507,
            sleepers: 64,
            spacing: 0.6,
            pad_stiffness: Directional {
                lateral: 0.3 * 6.5e7,
                vertical: 6.5e7,
                longitudinal: 0.3 * 6.5e7,
            },
            pad_damping: Directional {
                lateral: 0.3 * 7.5e4,
                vertical: 7.5e4,
                longitudinal: 0.3 * 7.5e4,
            },
            sleeper_mass: m,
            sleeper_inertia: [
                m * (l * l + h * h) / 12.0,
                m * (b * b + h * h) / 12.0,
                m * (l * l + b * b) / 12.0,
            ],
            sleeper_height: h,
            sleeper_width: b,
            ballast_stiffness: {
                let kz = 1.0 / (1.0 / 1.3775e8 + 1.0 / 7.75e7);
                Directional {
                    lateral: 0.5 * kz,
                    vertical: kz,
                    longitudinal: 0.5 * kz,
                }
            },
            ballast_damping: Directional {
                lateral: 0.5 * 5.88e4,
                vertical: 5.88e4,
                longitudinal: 0.5 * 5.88e4,
            },
            material: Material::steel(),
            mesh_size: 0.006,
            rail_cutoff_hz: 3000.0,
            cutoff_hz: 1500.0,
        }
    }
}

impl TrackParams {
    /// Check every parameter's range; the message names it.
    pub fn validate(&self) -> Result<(), TrackError> {
        let pos = |name: &str, v: f64| -> Result<(), TrackError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(TrackError::Parameter(format!(
                    "{name} = {v} must be positive and finite"
                )))
            }
        };
        if self.rail != "60E1" && self.rail != "60E2" {
            return Err(TrackError::Parameter(format!(
                "rail '{}': 60E1 and 60E2 have section data",
                self.rail
            )));
        }
        if !(self.inclination.is_finite() && self.inclination.abs() < 0.2) {
            return Err(TrackError::Parameter(format!(
                "inclination = {} rad outside (−0.2, 0.2)",
                self.inclination
            )));
        }
        if self.sleepers < 2 {
            return Err(TrackError::Parameter(format!(
                "sleepers = {}: at least 2",
                self.sleepers
            )));
        }
        pos("rail_spacing", self.rail_spacing)?;
        pos("spacing", self.spacing)?;
        pos("sleeper_mass", self.sleeper_mass)?;
        for (i, v) in self.sleeper_inertia.iter().enumerate() {
            pos(
                [
                    "sleeper_inertia.roll",
                    "sleeper_inertia.pitch",
                    "sleeper_inertia.yaw",
                ][i],
                *v,
            )?;
        }
        pos("sleeper_height", self.sleeper_height)?;
        pos("sleeper_width", self.sleeper_width)?;
        pos("mesh_size", self.mesh_size)?;
        pos("rail_cutoff_hz", self.rail_cutoff_hz)?;
        pos("cutoff_hz", self.cutoff_hz)?;
        self.pad_stiffness.check("pad_stiffness")?;
        self.pad_damping.check("pad_damping")?;
        self.ballast_stiffness.check("ballast_stiffness")?;
        self.ballast_damping.check("ballast_damping")?;
        pos("pad_stiffness.vertical", self.pad_stiffness.vertical)?;
        pos(
            "ballast_stiffness.vertical",
            self.ballast_stiffness.vertical,
        )?;
        if self.rail_cutoff_hz < self.cutoff_hz {
            return Err(TrackError::Parameter(format!(
                "rail_cutoff_hz = {} Hz lies below the track cut-off {} Hz: the rail basis must reach beyond the track modes kept",
                self.rail_cutoff_hz, self.cutoff_hz
            )));
        }
        self.material.check()?;
        Ok(())
    }

    /// Length of the section N·a [m].
    pub fn length(&self) -> f64 {
        self.sleepers as f64 * self.spacing
    }
}

/// Which rail: 0 = left (y > 0), 1 = right.
pub type Side2 = usize;

/// A node of the foot bottom with its share of the foot width.
#[derive(Debug, Clone, Copy)]
struct FootNode {
    node: usize,
    weight: f64,
    /// rail-frame section coordinates (y_r, z_r) [m]
    yz: [f64; 2],
}

/// Assembled track matrices in the rail-ring and sleeper coordinates: q = [left rail ring
/// coordinates, right rail ring coordinates, sleeper k: (x, y, z, roll, pitch, yaw) of its
/// centre of mass].
#[derive(Debug, Clone)]
pub struct TrackMatrices {
    /// mass (diagonal) [kg, kg m²]
    pub mass: Vec<f64>,
    /// stiffness [N/m]
    pub stiffness: Mat<f64>,
    /// damping [N s/m]
    pub damping: Mat<f64>,
}

/// The elastic track: rail basis, assembled matrices and the track's own modes.
#[derive(Debug, Clone)]
pub struct ElasticTrack {
    /// parameters
    pub params: TrackParams,
    /// ring basis of one rail (the same for both)
    pub rail: PeriodicPrismatic,
    /// matrices in the physical coordinates
    pub matrices: TrackMatrices,
    /// track natural frequencies ω_m [rad/s], ascending, up to the cut-off
    pub omega: Vec<f64>,
    /// modal damping ratios ζ_m = (ΦᵀCΦ)_mm / 2ω_m [-]
    pub zeta: Vec<f64>,
    /// the damping projected onto the modes, ΦᵀCΦ [1/s] (not diagonal: pad and ballast damping
    /// is local, and the diagonal alone misses the receptance by up to 2× near the
    /// pinned–pinned frequency, docs/track.md)
    pub modal_damping: Mat<f64>,
    /// mass-normalised track modes (columns) in the physical coordinates
    pub modes: Mat<f64>,
    /// symmetry block of each mode (Bloch class and mirror symmetry): modes of different
    /// blocks are not coupled by the damping either
    pub mode_block: Vec<usize>,
    /// Bloch class p of each block (its rail harmonics are n ≡ ±p mod N)
    pub block_class: Vec<usize>,
    /// the modes of each block, ascending
    pub block_modes: Vec<Vec<usize>>,
    foot: Vec<FootNode>,
}

/// Where a load acts or a response is read: a rail section node at a position along the track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RailPoint {
    /// 0 = left rail, 1 = right
    pub side: Side2,
    /// position along the track section [m]
    pub x: f64,
    /// node of the rail section mesh
    pub node: usize,
    /// unit direction in the track frame (x, y, z)
    pub direction: [f64; 3],
}

impl ElasticTrack {
    /// Number of ring coordinates of one rail.
    pub fn rail_coordinates(&self) -> usize {
        self.rail.len()
    }

    /// Number of physical coordinates.
    pub fn coordinates(&self) -> usize {
        self.matrices.mass.len()
    }

    /// Build: mesh the rail, build its ring basis, assemble and solve the track.
    pub fn new(params: TrackParams) -> Result<Self, TrackError> {
        params.validate()?;
        let mesh = rail_mesh(&params.rail, params.mesh_size)?;
        let foot = foot_nodes(&mesh)?;
        let rail = PeriodicPrismatic::new(
            mesh,
            params.material,
            params.length(),
            RingOptions {
                cutoff_hz: params.rail_cutoff_hz,
                ..Default::default()
            },
        )?;
        let matrices = assemble_track(&params, &rail, &foot);
        let (omega, modes, modal_damping, mode_block, block_class) =
            track_modes(&params, &rail, &matrices)?;
        let zeta = (0..omega.len())
            .map(|m| modal_damping[(m, m)] / (2.0 * omega[m]))
            .collect();
        Ok(ElasticTrack {
            params,
            rail,
            matrices,
            omega,
            zeta,
            modal_damping,
            modes,
            block_modes: {
                let mut b = vec![Vec::new(); block_class.len()];
                for (m, &k) in mode_block.iter().enumerate() {
                    b[k].push(m);
                }
                b
            },
            mode_block,
            block_class,
            foot,
        })
    }

    /// Rotation of rail `side` (rail frame → track frame), as a 3×3 matrix on (x, y, z).
    pub fn rail_rotation(&self, side: Side2) -> [[f64; 3]; 3] {
        rail_rotation(&self.params, side)
    }

    /// Track-frame position of the rail frame's origin (top of the crown) of rail `side` [m]
    /// (y, z).
    pub fn rail_origin(&self, side: Side2) -> [f64; 2] {
        [sigma(side) * 0.5 * self.params.rail_spacing, 0.0]
    }

    /// Generalized force vector (physical coordinates) of a unit force at `p` [N per N].
    pub fn load_vector(&self, p: &RailPoint) -> Vec<f64> {
        let n = self.coordinates();
        let mut f = vec![0.0; n];
        let r = self.rail_rotation(p.side);
        // direction in the rail frame: (x, y_r, z_r) = Rᵀ d
        let d = [
            r[0][0] * p.direction[0] + r[1][0] * p.direction[1] + r[2][0] * p.direction[2],
            r[0][1] * p.direction[0] + r[1][1] * p.direction[1] + r[2][1] * p.direction[2],
            r[0][2] * p.direction[0] + r[1][2] * p.direction[1] + r[2][2] * p.direction[2],
        ];
        let off = p.side * self.rail.len();
        for k in 0..self.rail.len() {
            let s = self.rail.node_shape(k, p.x, p.node); // (y_r, z_r, x)
            f[off + k] = s[0] * d[1] + s[1] * d[2] + s[2] * d[0];
        }
        f
    }

    /// Nearest section node to (y_r, z_r) [m] in the rail frame.
    pub fn nearest_node(&self, yz: [f64; 2]) -> usize {
        let mut best = (f64::INFINITY, 0);
        for (i, p) in self.rail.mesh.nodes.iter().enumerate() {
            let d = (p[0] - yz[0]).powi(2) + (p[1] - yz[1]).powi(2);
            if d < best.0 {
                best = (d, i);
            }
        }
        best.1
    }

    /// Modal participations φ_mᵀ f of unit forces at `loads` together [1/√kg].
    pub fn participation(&self, loads: &[RailPoint]) -> Vec<f64> {
        let mut f = vec![0.0; self.coordinates()];
        for l in loads {
            for (a, b) in f.iter_mut().zip(self.load_vector(l)) {
                *a += b;
            }
        }
        (0..self.omega.len())
            .map(|m| {
                let phi = self.modes.col(m);
                (0..f.len()).map(|i| phi[i] * f[i]).sum()
            })
            .collect()
    }

    /// Receptance [m/N] from a unit harmonic force at `load` to the displacement at
    /// `response` along its direction, at frequencies `freqs_hz`, from the track modes with
    /// the full projected damping ΦᵀCΦ (what the time integration uses).
    pub fn receptance(&self, load: &RailPoint, response: &RailPoint, freqs_hz: &[f64]) -> Vec<c64> {
        self.receptance_of(std::slice::from_ref(load), response, freqs_hz)
    }

    /// [`Self::receptance`] for unit forces at several points at once (in phase).
    pub fn receptance_of(
        &self,
        loads: &[RailPoint],
        response: &RailPoint,
        freqs_hz: &[f64],
    ) -> Vec<c64> {
        let (pl, pr) = (
            self.participation(loads),
            self.participation(std::slice::from_ref(response)),
        );
        freqs_hz
            .iter()
            .map(|&f| {
                let x = self.modal_response(2.0 * PI * f, std::slice::from_ref(&pl));
                (0..pr.len()).map(|i| x[0][i] * pr[i]).sum()
            })
            .collect()
    }

    /// Modal response η = (Ω² − ω² + iωΦᵀCΦ)⁻¹ f for each of `rhs` (modal forces) at ω
    /// [rad/s], block by symmetry block (the matrix is block-diagonal).
    pub fn modal_response(&self, w: f64, rhs: &[Vec<f64>]) -> Vec<Vec<c64>> {
        let nm = self.omega.len();
        let mut out = vec![vec![c64::new(0.0, 0.0); nm]; rhs.len()];
        for idx in &self.block_modes {
            if idx.is_empty() {
                continue;
            }
            let nb = idx.len();
            let a = Mat::<c64>::from_fn(nb, nb, |i, j| {
                let (mi, mj) = (idx[i], idx[j]);
                let k = if i == j {
                    self.omega[mi] * self.omega[mi] - w * w
                } else {
                    0.0
                };
                c64::new(k, w * self.modal_damping[(mi, mj)])
            });
            let r = Mat::<c64>::from_fn(nb, rhs.len(), |i, j| c64::new(rhs[j][idx[i]], 0.0));
            let x = a.partial_piv_lu().solve(&r);
            for (j, o) in out.iter_mut().enumerate() {
                for (i, &m) in idx.iter().enumerate() {
                    o[m] = x[(i, j)];
                }
            }
        }
        out
    }

    /// Point receptances [m/N] of several points at once (one factorisation per frequency
    /// for all of them): `out[i][f]` is the receptance of `points[i]` to itself.
    pub fn point_receptances(&self, points: &[RailPoint], freqs_hz: &[f64]) -> Vec<Vec<c64>> {
        let parts: Vec<Vec<f64>> = points
            .iter()
            .map(|p| self.participation(std::slice::from_ref(p)))
            .collect();
        let mut out = vec![Vec::with_capacity(freqs_hz.len()); points.len()];
        for &f in freqs_hz {
            let x = self.modal_response(2.0 * PI * f, &parts);
            for (j, o) in out.iter_mut().enumerate() {
                o.push((0..parts[j].len()).map(|i| x[j][i] * parts[j][i]).sum());
            }
        }
        out
    }

    /// The receptance with the diagonal modal damping ζ_m only (for comparison; docs/track.md).
    pub fn receptance_diagonal(
        &self,
        load: &RailPoint,
        response: &RailPoint,
        freqs_hz: &[f64],
    ) -> Vec<c64> {
        let (pl, pr) = (
            self.participation(std::slice::from_ref(load)),
            self.participation(std::slice::from_ref(response)),
        );
        let nm = self.omega.len();
        freqs_hz
            .iter()
            .map(|&f| {
                let w = 2.0 * PI * f;
                let mut h = c64::new(0.0, 0.0);
                for m in 0..nm {
                    let den = c64::new(
                        self.omega[m] * self.omega[m] - w * w,
                        2.0 * self.zeta[m] * self.omega[m] * w,
                    );
                    h += c64::new(pl[m] * pr[m], 0.0) / den;
                }
                h
            })
            .collect()
    }

    /// The same receptance from the full damped system in the physical coordinates
    /// ((K + iωC − ω²M) q = f, no modal truncation of the track, no damping approximation).
    pub fn receptance_full(
        &self,
        load: &RailPoint,
        response: &RailPoint,
        freqs_hz: &[f64],
    ) -> Vec<c64> {
        let fl = self.load_vector(load);
        let fr = self.load_vector(response);
        let n = fl.len();
        let (k, c, m) = (
            &self.matrices.stiffness,
            &self.matrices.damping,
            &self.matrices.mass,
        );
        freqs_hz
            .iter()
            .map(|&f| {
                let w = 2.0 * PI * f;
                let a = Mat::<c64>::from_fn(n, n, |i, j| {
                    let mm = if i == j { m[i] } else { 0.0 };
                    c64::new(k[(i, j)] - w * w * mm, w * c[(i, j)])
                });
                let b = Mat::<c64>::from_fn(n, 1, |i, _| c64::new(fl[i], 0.0));
                let x = a.partial_piv_lu().solve(&b);
                let mut h = c64::new(0.0, 0.0);
                for i in 0..n {
                    h += x[(i, 0)] * fr[i];
                }
                h
            })
            .collect()
    }

    /// Static displacement [m] at `response` under a unit force at each of `loads` [N] (from
    /// the stiffness in the physical coordinates, no truncation).
    pub fn static_deflection(
        &self,
        loads: &[RailPoint],
        response: &RailPoint,
    ) -> Result<f64, TrackError> {
        let n = self.coordinates();
        let mut f = vec![0.0; n];
        for l in loads {
            for (a, b) in f.iter_mut().zip(self.load_vector(l)) {
                *a += b;
            }
        }
        let llt = self.matrices.stiffness.llt(Side::Lower).map_err(|e| {
            TrackError::Parameter(format!(
                "track stiffness not positive definite ({e:?}): a direction without support"
            ))
        })?;
        let x = llt.solve(Mat::<f64>::from_fn(n, 1, |i, _| f[i]));
        let fr = self.load_vector(response);
        Ok((0..n).map(|i| x[(i, 0)] * fr[i]).sum())
    }

    /// Index of the first sleeper coordinate of sleeper `k`.
    pub fn sleeper_offset(&self, k: usize) -> usize {
        2 * self.rail.len() + 6 * k
    }

    /// Nodes of the rail foot bottom and their width shares (for inspection).
    pub fn foot_nodes(&self) -> Vec<(usize, f64)> {
        self.foot.iter().map(|f| (f.node, f.weight)).collect()
    }
}

/// A section node of one rail seen from a point that moves along the track (a wheel's
/// contact): the track-frame shapes of every track mode at any x as Fourier sums over the
/// rail's harmonics, precomputed once, so that the moving point costs one sine and cosine per
/// harmonic and a pass over the modes — no allocation. Forces at the point enter the modes as
/// Φ(x)ᵀF; the material velocity of the rail there is Φ(x) η̇ (not d/dt of Φ(x(t)) η, which adds
/// the convective term Φ′(x) ẋ η: [`Self::shapes`] gives Φ′ too).
#[derive(Debug, Clone)]
pub struct RailNode {
    /// 0 = left rail, 1 = right
    pub side: Side2,
    /// section node
    pub node: usize,
    n_modes: usize,
    /// per harmonic n: κ_n [rad/m] and the range of its entries in `modes`, `a`, `b`
    harmonics: Vec<(f64, std::ops::Range<usize>)>,
    /// the track modes a harmonic contributes to (those of its Bloch class)
    modes: Vec<usize>,
    /// per entry, per rail component (y_r, z_r, x): the coefficients of the cos-type (a) and
    /// sin-type (b) ring coordinates of that harmonic in that mode
    a: Vec<[f64; 3]>,
    b: Vec<[f64; 3]>,
    rot: [[f64; 3]; 3],
    kind: PointKind,
}

/// What a [`RailNode`] returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PointKind {
    /// the displacement (y_r, z_r, x) of one node, returned in the track frame (x, y, z)
    Node,
    /// the rigid in-plane motion of the rail head (lateral and vertical at the crown, roll),
    /// returned as (lateral y, vertical z, roll about x) in the track frame
    Head,
}

impl RailNode {
    /// Number of track modes.
    pub fn n_modes(&self) -> usize {
        self.n_modes
    }

    /// Track-frame (x, y, z) displacement of each mode at x [m per unit modal coordinate]
    /// into `out` (length n_modes), and its slope ∂/∂x [1/m] into `slope` if given.
    pub fn shapes(&self, x: f64, out: &mut [[f64; 3]], mut slope: Option<&mut [[f64; 3]]>) {
        let nm = self.n_modes;
        out[..nm].fill([0.0; 3]);
        if let Some(s) = slope.as_deref_mut() {
            s[..nm].fill([0.0; 3]);
        }
        // the third output of a node is the axial displacement (sin-type for a Cos coordinate)
        let axial = self.kind == PointKind::Node;
        // accumulate in the rail frame: out[m] = (y_r, z_r, x) first
        for (n, (k, range)) in self.harmonics.iter().enumerate() {
            let (sn, cs) = (k * x).sin_cos();
            for e in range.clone() {
                let (m, a, b) = (self.modes[e], &self.a[e], &self.b[e]);
                let o = &mut out[m];
                if n == 0 {
                    o[0] += a[0];
                    o[1] += a[1];
                    o[2] += a[2];
                    continue;
                }
                o[0] += a[0] * cs + b[0] * sn;
                o[1] += a[1] * cs + b[1] * sn;
                if axial {
                    o[2] += a[2] * sn - b[2] * cs;
                } else {
                    o[2] += a[2] * cs + b[2] * sn;
                }
                if let Some(s) = slope.as_deref_mut() {
                    let d = &mut s[m];
                    d[0] += k * (b[0] * cs - a[0] * sn);
                    d[1] += k * (b[1] * cs - a[1] * sn);
                    if axial {
                        d[2] += k * (a[2] * cs + b[2] * sn);
                    } else {
                        d[2] += k * (b[2] * cs - a[2] * sn);
                    }
                }
            }
        }
        let r = &self.rot;
        let kind = self.kind;
        let to_track = |v: [f64; 3]| -> [f64; 3] {
            match kind {
                // rail components (y_r, z_r, x) → track (x, y, z): R · (x, y_r, z_r)
                PointKind::Node => {
                    let w = [v[2], v[0], v[1]];
                    [
                        r[0][0] * w[0] + r[0][1] * w[1] + r[0][2] * w[2],
                        r[1][0] * w[0] + r[1][1] * w[1] + r[1][2] * w[2],
                        r[2][0] * w[0] + r[2][1] * w[1] + r[2][2] * w[2],
                    ]
                }
                // (y_r, z_r) turned into (y, z); the roll about x is the same in both frames
                PointKind::Head => [
                    r[1][1] * v[0] + r[1][2] * v[1],
                    r[2][1] * v[0] + r[2][2] * v[1],
                    v[2],
                ],
            }
        };
        for o in out.iter_mut().take(nm) {
            *o = to_track(*o);
        }
        if let Some(s) = slope {
            for o in s.iter_mut().take(nm) {
                *o = to_track(*o);
            }
        }
    }
}

impl ElasticTrack {
    /// The moving-point evaluator of section node `node` of rail `side`: [`RailNode::shapes`]
    /// gives the node's displacement (x, y, z) in the track frame.
    pub fn rail_node(&self, side: Side2, node: usize) -> RailNode {
        let id = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        self.rail_functional(side, node, &[(node, id)], PointKind::Node)
    }

    /// The moving-point evaluator of the head of rail `side` as a rigid section: the
    /// least-squares in-plane rigid motion (translation and roll) of the head's nodes above
    /// the head's underside (51 mm below the crown), weighted by their share of the head's
    /// area. [`RailNode::shapes`] then gives per mode (lateral y and vertical z displacement
    /// of the crown point, roll about x) in the track frame [m, m, rad per unit coordinate]:
    /// the pose the contact geometry needs, and by the same functional (virtual work) the
    /// generalized forces of a contact force and moment on the head.
    pub fn rail_head(&self, side: Side2) -> RailNode {
        let mesh = &self.rail.mesh;
        let z_under = -0.051;
        // lumped area weights ∫N_i dA over the elements inside the head
        let mut w = vec![0.0; mesh.nodes.len()];
        for (ie, e) in mesh.elements.iter().enumerate() {
            if e[..4].iter().any(|&i| mesh.nodes[i][1] < z_under - 1e-9) {
                continue;
            }
            let xe = mesh.element_xy(ie);
            for (xi, wx) in GAUSS3.0.iter().zip(GAUSS3.1) {
                for (eta, wy) in GAUSS3.0.iter().zip(GAUSS3.1) {
                    let p = shape::point(&xe, *xi, *eta);
                    for i in 0..8 {
                        w[e[i]] += wx * wy * p.det_j * p.n[i];
                    }
                }
            }
        }
        let total: f64 = w.iter().sum();
        let c = [
            (0..w.len()).map(|i| w[i] * mesh.nodes[i][0]).sum::<f64>() / total,
            (0..w.len()).map(|i| w[i] * mesh.nodes[i][1]).sum::<f64>() / total,
        ];
        let polar: f64 = (0..w.len())
            .map(|i| w[i] * ((mesh.nodes[i][0] - c[0]).powi(2) + (mesh.nodes[i][1] - c[1]).powi(2)))
            .sum();
        // t = Σw u/Σw, θ = Σw (−(z−z_c) v + (y−y_c) w)/Σw r²; at the crown (0, 0):
        // dy = t_y + θ z_c, dz = t_z − θ y_c
        let weights: Vec<(usize, [[f64; 3]; 3])> = (0..w.len())
            .filter(|&i| w[i] != 0.0)
            .map(|i| {
                let (dy, dz) = (mesh.nodes[i][0] - c[0], mesh.nodes[i][1] - c[1]);
                let (tw, rw) = (w[i] / total, w[i] / polar);
                let roll = [-dz * rw, dy * rw, 0.0];
                (
                    i,
                    [
                        [tw + c[1] * roll[0], c[1] * roll[1], 0.0],
                        [-c[0] * roll[0], tw - c[0] * roll[1], 0.0],
                        roll,
                    ],
                )
            })
            .collect();
        self.rail_functional(side, 0, &weights, PointKind::Head)
    }

    /// Evaluator of a linear functional of the section nodes' (V, W, U): output o =
    /// Σ_i W_i[o] · u_i.
    fn rail_functional(
        &self,
        side: Side2,
        node: usize,
        weights: &[(usize, [[f64; 3]; 3])],
        kind: PointKind,
    ) -> RailNode {
        let nm = self.omega.len();
        let nh = self.rail.highest_harmonic() + 1;
        let nsl = self.params.sleepers;
        let class = |n: usize| {
            let q = n % nsl;
            q.min(nsl - q)
        };
        let mode_class: Vec<usize> = self
            .mode_block
            .iter()
            .map(|&b| self.block_class[b])
            .collect();
        let off = side * self.rail.len();
        // the functional of every section shape
        let section_value: Vec<[f64; 3]> = self
            .rail
            .sections
            .iter()
            .map(|sec| {
                let mut o = [0.0; 3];
                for (i, wi) in weights {
                    let sh = sec.shape[*i];
                    for r in 0..3 {
                        o[r] += wi[r][0] * sh[0] + wi[r][1] * sh[1] + wi[r][2] * sh[2];
                    }
                }
                o
            })
            .collect();
        let mut harmonics = Vec::with_capacity(nh);
        let (mut modes, mut a, mut b) = (Vec::new(), Vec::new(), Vec::new());
        for n in 0..nh {
            let start = modes.len();
            let ring: Vec<usize> = (0..self.rail.len())
                .filter(|&r| self.rail.modes[r].harmonic == n)
                .collect();
            for m in (0..nm).filter(|&m| mode_class[m] == class(n)) {
                let (mut am, mut bm) = ([0.0; 3], [0.0; 3]);
                for &r in &ring {
                    let mode = &self.rail.modes[r];
                    let sh = section_value[mode.section];
                    let phi = self.modes[(off + r, m)];
                    let dst = if mode.phase == Phase::Sin {
                        &mut bm
                    } else {
                        &mut am
                    };
                    for c in 0..3 {
                        dst[c] += sh[c] * phi;
                    }
                }
                if am.iter().chain(&bm).any(|v| *v != 0.0) {
                    modes.push(m);
                    a.push(am);
                    b.push(bm);
                }
            }
            harmonics.push((2.0 * PI * n as f64 / self.rail.length, start..modes.len()));
        }
        RailNode {
            side,
            node,
            n_modes: nm,
            harmonics,
            modes,
            a,
            b,
            rot: self.rail_rotation(side),
            kind,
        }
    }
}

fn sigma(side: Side2) -> f64 {
    if side == 0 {
        1.0
    } else {
        -1.0
    }
}

fn rail_rotation(p: &TrackParams, side: Side2) -> [[f64; 3]; 3] {
    let a = sigma(side) * p.inclination;
    let (s, c) = a.sin_cos();
    // R_x(a): columns are the rail axes (x, y_r, z_r) in the track frame
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}

/// Foot-bottom nodes (the lowest boundary edges, z_r = min) with Simpson weights of the
/// quadratic edges, normalised to sum 1.
fn foot_nodes(mesh: &Mesh) -> Result<Vec<FootNode>, TrackError> {
    let zmin = mesh
        .nodes
        .iter()
        .map(|p| p[1])
        .fold(f64::INFINITY, f64::min);
    let tol = 1e-7;
    let mut w: std::collections::BTreeMap<usize, f64> = Default::default();
    for e in mesh.boundary_edges() {
        if e.iter().all(|&i| (mesh.nodes[i][1] - zmin).abs() < tol) {
            let len = (mesh.nodes[e[2]][0] - mesh.nodes[e[0]][0]).abs();
            *w.entry(e[0]).or_default() += len / 6.0;
            *w.entry(e[1]).or_default() += 4.0 * len / 6.0;
            *w.entry(e[2]).or_default() += len / 6.0;
        }
    }
    let total: f64 = w.values().sum();
    if w.is_empty() || total <= 0.0 {
        return Err(TrackError::Parameter(
            "rail section has no flat foot bottom".into(),
        ));
    }
    Ok(w.into_iter()
        .map(|(node, x)| FootNode {
            node,
            weight: x / total,
            yz: mesh.nodes[node],
        })
        .collect())
}

/// Track-frame position (y, z) of a rail-frame section point of rail `side`.
fn to_track(p: &TrackParams, side: Side2, yz: [f64; 2]) -> [f64; 2] {
    let r = rail_rotation(p, side);
    [
        sigma(side) * 0.5 * p.rail_spacing + r[1][1] * yz[0] + r[1][2] * yz[1],
        r[2][1] * yz[0] + r[2][2] * yz[1],
    ]
}

/// Height of the sleeper's centre of mass [m]: half its height below the mean rail seat.
fn sleeper_centre_z(p: &TrackParams) -> f64 {
    let seat = to_track(p, 0, [0.0, -0.172])[1];
    seat - 0.5 * p.sleeper_height
}

fn assemble_track(p: &TrackParams, rail: &PeriodicPrismatic, foot: &[FootNode]) -> TrackMatrices {
    let nr = rail.len();
    let n = 2 * nr + 6 * p.sleepers;
    let mut mass = vec![1.0; n];
    let mut k = Mat::<f64>::zeros(n, n);
    let mut c = Mat::<f64>::zeros(n, n);
    for (r, m) in rail.modes.iter().enumerate() {
        for side in 0..2 {
            let i = side * nr + r;
            k[(i, i)] = m.omega * m.omega;
        }
    }
    let zc = sleeper_centre_z(p);
    // local columns: the rail's ring coordinates then the sleeper's six
    let nl = nr + 6;
    let rows = 3 * foot.len();
    let mut g = Mat::<f64>::zeros(rows, nl);
    let mut gk = Mat::<f64>::zeros(rows, nl);
    let mut gc = Mat::<f64>::zeros(rows, nl);
    let kd = [
        p.pad_stiffness.lateral,
        p.pad_stiffness.vertical,
        p.pad_stiffness.longitudinal,
    ];
    let cd = [
        p.pad_damping.lateral,
        p.pad_damping.vertical,
        p.pad_damping.longitudinal,
    ];
    for s in 0..p.sleepers {
        let xk = (s as f64 + 0.5) * p.spacing;
        let so = 2 * nr + 6 * s;
        for side in 0..2 {
            let rot = rail_rotation(p, side);
            // rows: (foot node i, rail direction d ∈ {y_r, z_r, x}) of δ = u_rail − Rᵀ u_sleeper
            for (fi, fnode) in foot.iter().enumerate() {
                let pt = to_track(p, side, fnode.yz);
                // lever from the sleeper centre to the point (x, y, z)
                let lever = [0.0, pt[0], pt[1] - zc];
                for d in 0..3 {
                    let row = 3 * fi + d;
                    for r in 0..nr {
                        g[(row, r)] = rail.node_shape(r, xk, fnode.node)[d];
                    }
                    // rail-frame axis of direction d in the track frame
                    let axis = match d {
                        0 => [rot[0][1], rot[1][1], rot[2][1]],
                        1 => [rot[0][2], rot[1][2], rot[2][2]],
                        _ => [1.0, 0.0, 0.0],
                    };
                    // sleeper point displacement t + θ × lever, projected on the axis
                    for a in 0..3 {
                        g[(row, nr + a)] = -axis[a];
                    }
                    // axis · (θ × l) = θ · (l × axis)
                    let lx = cross(lever, axis);
                    for a in 0..3 {
                        g[(row, nr + 3 + a)] = -lx[a];
                    }
                    let (wk, wc) = (fnode.weight * kd[d], fnode.weight * cd[d]);
                    for col in 0..nl {
                        gk[(row, col)] = wk * g[(row, col)];
                        gc[(row, col)] = wc * g[(row, col)];
                    }
                }
            }
            let kl = g.transpose() * &gk;
            let cl = g.transpose() * &gc;
            let map = |i: usize| if i < nr { side * nr + i } else { so + (i - nr) };
            for j in 0..nl {
                for i in 0..nl {
                    k[(map(i), map(j))] += kl[(i, j)];
                    c[(map(i), map(j))] += cl[(i, j)];
                }
            }
        }
        // sleeper mass and ballast bushing at the base centre
        let m = [
            p.sleeper_mass,
            p.sleeper_mass,
            p.sleeper_mass,
            p.sleeper_inertia[0],
            p.sleeper_inertia[1],
            p.sleeper_inertia[2],
        ];
        mass[so..so + 6].copy_from_slice(&m);
        let half = 0.5 * p.rail_spacing;
        let lever_z = -0.5 * p.sleeper_height;
        let (kb, cb) = (&p.ballast_stiffness, &p.ballast_damping);
        let bw2 = p.sleeper_width * p.sleeper_width / 12.0;
        // translational springs [x, y, z] at the base, rotational [roll, pitch, yaw]
        let kt = [2.0 * kb.longitudinal, 2.0 * kb.lateral, 2.0 * kb.vertical];
        let ct = [2.0 * cb.longitudinal, 2.0 * cb.lateral, 2.0 * cb.vertical];
        let kr = [
            2.0 * kb.vertical * half * half,
            2.0 * kb.vertical * bw2,
            2.0 * kb.longitudinal * half * half,
        ];
        let cr = [
            2.0 * cb.vertical * half * half,
            2.0 * cb.vertical * bw2,
            2.0 * cb.longitudinal * half * half,
        ];
        let lever = [0.0, 0.0, lever_z];
        for a in 0..3 {
            // δ_a = t_a + (θ × l)_a = t_a + θ · (l × e_a)
            let mut e = [0.0; 3];
            e[a] = 1.0;
            let lx = cross(lever, e);
            let mut row = [0.0; 6];
            row[a] = 1.0;
            row[3..6].copy_from_slice(&lx);
            for i in 0..6 {
                for j in 0..6 {
                    k[(so + i, so + j)] += kt[a] * row[i] * row[j];
                    c[(so + i, so + j)] += ct[a] * row[i] * row[j];
                }
            }
            k[(so + 3 + a, so + 3 + a)] += kr[a];
            c[(so + 3 + a, so + 3 + a)] += cr[a];
        }
    }
    TrackMatrices {
        mass,
        stiffness: k,
        damping: c,
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// A column of the symmetry-adapted basis: a ring coordinate of one rail, or a sleeper
/// coordinate a ∈ 0..6 with the pattern cos κ_p x_k or sin κ_p x_k over the sleepers.
#[derive(Debug, Clone, Copy)]
enum BlockColumn {
    Rail(usize),
    Sleeper { coord: usize, cos: bool },
}

/// The symmetry blocks of the track: the track is invariant under a shift by one bay (the
/// pads repeat every a) and under the mirror x → −x (sleepers at (k + ½)a), so its matrices
/// are block-diagonal in a basis of Bloch classes p = 0 … N/2 (rail harmonics n ≡ ±p mod N and
/// the sleeper patterns cos/sin κ_p x_k) split into mirror-symmetric and antisymmetric fields
/// (the periodic-structure decomposition: Mead 1996, J. Sound Vib. 190(3); Thompson 2009,
/// *Railway Noise and Vibration*, §3.5 for the periodic track). Each block is small (≈ 40 for
/// 64 sleepers); the double frequencies of the ring (the two members of a class p) fall into
/// different blocks. Returns, per block, its class p and columns.
fn symmetry_blocks(p: &TrackParams, rail: &PeriodicPrismatic) -> Vec<(usize, Vec<BlockColumn>)> {
    let nsl = p.sleepers;
    let nr = rail.len();
    let class = |n: usize| {
        let q = n % nsl;
        q.min(nsl - q)
    };
    let mut blocks = Vec::new();
    for c in 0..=nsl / 2 {
        for sym in [true, false] {
            let mut cols = Vec::new();
            for side in 0..2 {
                for (r, m) in rail.modes.iter().enumerate() {
                    if class(m.harmonic) != c {
                        continue;
                    }
                    let symmetric = match m.phase {
                        Phase::Cos => true,
                        Phase::Sin => false,
                        // n = 0: the in-plane family is even along x, the axial one odd
                        Phase::Uniform => {
                            rail.sections[m.section].shape.iter().all(|v| v[2] == 0.0)
                        }
                    };
                    if symmetric == sym {
                        cols.push(BlockColumn::Rail(side * nr + r));
                    }
                }
            }
            // (ty, tz, roll) are even under the mirror, (tx, pitch, yaw) odd
            for coord in 0..6 {
                let even = (1..=3).contains(&coord);
                let cos = even == sym;
                if pattern_norm(p, c, cos) > 1e-9 {
                    cols.push(BlockColumn::Sleeper { coord, cos });
                }
            }
            if !cols.is_empty() {
                blocks.push((c, cols));
            }
        }
    }
    blocks
}

/// Σ_k pattern(x_k)² of the sleeper pattern cos/sin κ_c x_k.
fn pattern_norm(p: &TrackParams, c: usize, cos: bool) -> f64 {
    (0..p.sleepers)
        .map(|k| sleeper_pattern(p, c, cos, k).powi(2))
        .sum()
}

fn sleeper_pattern(p: &TrackParams, c: usize, cos: bool, k: usize) -> f64 {
    let ph = 2.0 * PI * c as f64 * (k as f64 + 0.5) / p.sleepers as f64;
    if cos {
        ph.cos()
    } else {
        ph.sin()
    }
}

/// The column as a sparse vector of the physical coordinates (orthonormal columns).
fn column_entries(p: &TrackParams, nr: usize, c: usize, col: BlockColumn) -> Vec<(usize, f64)> {
    match col {
        BlockColumn::Rail(i) => vec![(i, 1.0)],
        BlockColumn::Sleeper { coord, cos } => {
            let nrm = pattern_norm(p, c, cos).sqrt();
            (0..p.sleepers)
                .map(|k| (2 * nr + 6 * k + coord, sleeper_pattern(p, c, cos, k) / nrm))
                .collect()
        }
    }
}

/// Tᵀ A T of one block for a dense physical matrix A, with the block's sparse columns.
fn project(a: &Mat<f64>, cols: &[Vec<(usize, f64)>]) -> Mat<f64> {
    let n = a.nrows();
    let nb = cols.len();
    let mut at = Mat::<f64>::zeros(n, nb);
    for (j, cj) in cols.iter().enumerate() {
        for &(i, t) in cj {
            for r in 0..n {
                at[(r, j)] += a[(r, i)] * t;
            }
        }
    }
    let mut out = Mat::<f64>::zeros(nb, nb);
    for (i, ci) in cols.iter().enumerate() {
        for j in 0..nb {
            out[(i, j)] = ci.iter().map(|&(r, t)| t * at[(r, j)]).sum();
        }
    }
    out
}

/// Undamped track modes below `cutoff_hz` and the damping projected onto them, block by
/// symmetry block: per block the standard symmetric problem A = M^{-½} K M^{-½} (the mass is
/// diagonal in the block basis too), φ = T M^{-½} y mass-normalised. Returns ω (ascending),
/// the modes (columns, physical coordinates), ΦᵀCΦ and each mode's block.
#[allow(clippy::type_complexity)]
fn track_modes(
    p: &TrackParams,
    rail: &PeriodicPrismatic,
    m: &TrackMatrices,
) -> Result<(Vec<f64>, Mat<f64>, Mat<f64>, Vec<usize>, Vec<usize>), TrackError> {
    let n = m.mass.len();
    let nr = rail.len();
    let wc = 2.0 * PI * p.cutoff_hz;
    // (ω, block, column in the physical coordinates)
    let mut found: Vec<(f64, usize, Vec<f64>)> = Vec::new();
    let mut lowest = f64::INFINITY;
    let mut largest = 0.0f64;
    let blocks = symmetry_blocks(p, rail);
    let mut covered = 0;
    for (b, (c, cols)) in blocks.iter().enumerate() {
        let entries: Vec<Vec<(usize, f64)>> = cols
            .iter()
            .map(|&col| column_entries(p, nr, *c, col))
            .collect();
        covered += entries.len();
        let kb = project(&m.stiffness, &entries);
        let mb: Vec<f64> = entries
            .iter()
            .map(|e| e.iter().map(|&(i, t)| t * t * m.mass[i]).sum::<f64>())
            .collect();
        let nb = entries.len();
        let s: Vec<f64> = mb.iter().map(|x| 1.0 / x.sqrt()).collect();
        let a = Mat::<f64>::from_fn(nb, nb, |i, j| 0.5 * (kb[(i, j)] + kb[(j, i)]) * s[i] * s[j]);
        let evd = a
            .self_adjoint_eigen(Side::Lower)
            .map_err(|e| TrackError::Parameter(format!("track eigen-solution: {e:?}")))?;
        let lam = evd.S().column_vector();
        let u = evd.U();
        for k in 0..nb {
            lowest = lowest.min(lam[k]);
            largest = largest.max(lam[k].abs());
            if lam[k].max(0.0).sqrt() > wc {
                continue;
            }
            let mut phi = vec![0.0; n];
            for (j, e) in entries.iter().enumerate() {
                let y = u[(j, k)] * s[j];
                for &(i, t) in e {
                    phi[i] += t * y;
                }
            }
            found.push((lam[k].max(0.0).sqrt(), b, phi));
        }
    }
    // every physical coordinate in exactly one block column (orthonormal basis)
    debug_assert_eq!(covered, n, "symmetry blocks do not span the track");
    if covered != n {
        return Err(TrackError::Parameter(format!(
            "symmetry blocks span {covered} of {n} coordinates"
        )));
    }
    if found.is_empty() {
        return Err(TrackError::Parameter(format!(
            "no track mode below the cut-off {} Hz (lowest {:.1} Hz)",
            p.cutoff_hz,
            lowest.max(0.0).sqrt() / (2.0 * PI)
        )));
    }
    // a free direction: λ at round-off of the largest (the pads and ballast hold everything)
    if lowest <= 1e-12 * largest {
        return Err(TrackError::Parameter(format!(
            "the track has a mode of zero stiffness (λ = {lowest:.3e}): a direction without support"
        )));
    }
    found.sort_by(|a, b| a.0.total_cmp(&b.0));
    let nm = found.len();
    let omega: Vec<f64> = found.iter().map(|f| f.0).collect();
    let block: Vec<usize> = found.iter().map(|f| f.1).collect();
    let modes = Mat::<f64>::from_fn(n, nm, |i, j| found[j].2[i]);
    // ΦᵀCΦ: zero between blocks; within a block from the physical damping
    let cphi = &m.damping * &modes;
    let mut cm = Mat::<f64>::zeros(nm, nm);
    for i in 0..nm {
        for j in 0..nm {
            if block[i] == block[j] {
                cm[(i, j)] = (0..n).map(|r| modes[(r, i)] * cphi[(r, j)]).sum();
            }
        }
    }
    let classes = blocks.iter().map(|b| b.0).collect();
    Ok((omega, modes, cm, block, classes))
}
