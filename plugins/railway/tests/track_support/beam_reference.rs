//! Independent reference model of a rail on discrete sleepers, for validating the SAFE track
//! model. It is written from beam theory only (nalgebra + std) and shares no code with the
//! crate's FE / track modules.
//!
//! Geometry: a *periodic ring* of track of length `L = N·a` (N bays of sleeper spacing `a`): the
//! beam end `x = L` is identified with `x = 0` (the last node is merged into the first). Rail
//! seats (sleepers) are at `x_k = (k + 0.5)·a`, `k = 0..N−1`. Each bay is cut into
//! `elements_per_bay` (even) two-node elements, so rail seats lie on nodes (node
//! `k·elements_per_bay + elements_per_bay/2`).
//!
//! * Vertical model ([`VerticalBeamTrack`]): Timoshenko beam, DoFs per node `(w, ψ)` with `w` the
//!   vertical (upward) displacement and `ψ ≈ dw/dx` the cross-section rotation. Element stiffness:
//!   exact two-node Timoshenko element with interdependent interpolation (Przemieniecki,
//!   *Theory of Matrix Structural Analysis*, 1968, §5.6 / eq. 5.115; Friedman & Kosmatka 1993,
//!   Comput. Struct. 47, eq. 13); consistent mass with rotary inertia ρI from the same
//!   interpolation (Friedman & Kosmatka 1993, eqs. 20–21). At each rail seat a pad
//!   spring–damper joins the rail node (w) to a sleeper mass, which sits on a ballast
//!   spring–damper to rigid ground (the classical discretely supported track of Knothe &
//!   Grassie 1993, Vehicle System Dynamics 22, §3).
//! * Lateral model ([`LateralBeamTrack`]): lateral Timoshenko bending of the shear-centre axis,
//!   DoFs `(v, φ)` (`φ ≈ dv/dx`), coupled with Vlasov torsion about the shear-centre axis, DoFs
//!   `(θ, θ')` with Hermite-cubic interpolation, St. Venant stiffness `GJ` and warping stiffness
//!   `E I_w` (Vlasov, *Thin-walled elastic beams*, 1961; Gere 1954, J. Appl. Mech. 21
//!   "Torsional vibrations of beams of thin-walled open section"). For a monosymmetric section
//!   (symmetric about its vertical axis) strain energy is uncoupled when `v` refers to the shear
//!   centre; the coupling is inertial, through the mass centre lying `e` above the shear centre
//!   (Gere & Lin 1958, J. Appl. Mech. 25 "Coupled vibrations of thin-walled beams of open
//!   cross section").
//!
//! **Sign convention (lateral):** x along the track, y lateral, z up, right-handed. The twist θ
//! is right-handed about +x. A point of the section at height `h` above the shear centre (and on
//! the symmetry axis) then moves laterally by `v − h·θ` (and vertically by `y·θ` for a point off
//! the axis). The kinetic energy per unit length is therefore
//! `T = ½ρ[A v̇² − 2 A e v̇ θ̇ + I_pS θ̇² + I_z φ̇² + I_w θ̇'²]`,
//! i.e. mass per unit length `ρ[[A, −A e], [−A e, I_pS]]` on `(v, θ)` (plus rotary `ρ I_z` on φ
//! and warping inertia `ρ I_w` on θ', both included). A lateral force F (+y) acting at height
//! `h` does virtual work `F (δv − h δθ)`: generalised forces `F` on v and `−F h` on θ (the torque
//! about +x of a +y force at height h is `−h F`). A lateral pad at height `h_p` is a spring on
//! `v − h_p θ`; the pad roll spring acts on θ.
//!
//! Solution: the dynamic stiffness `K + iωC − ω²M` is assembled in band storage, with the ring
//! "folded" (node order 0, 1, n−1, 2, n−2, …) so that the periodic wrap is banded too, and
//! solved by banded Gaussian elimination with partial pivoting. A dense nalgebra LU path is
//! kept for cross-checking. Free-ring eigenfrequencies use a dense Cholesky reduction and
//! symmetric eigen-solver (intended for small rings, ≲ 600 DoF).
#![allow(dead_code)]

use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;

/// Complex double.
pub type C64 = Complex<f64>;

/// Default number of elements per sleeper bay.
pub const DEFAULT_ELEMENTS_PER_BAY: usize = 16;

// ---------------------------------------------------------------------------------------------
// Track data
// ---------------------------------------------------------------------------------------------

/// Vertical track: Timoshenko rail on discrete pads, sleepers and ballast (periodic ring).
#[derive(Clone, Debug)]
pub struct VerticalBeamTrack {
    /// Young's modulus of the rail E [Pa].
    pub youngs_modulus: f64,
    /// Shear modulus of the rail G [Pa].
    pub shear_modulus: f64,
    /// Cross-section area A [m²].
    pub area: f64,
    /// Second moment of area for vertical bending I [m⁴].
    pub second_moment: f64,
    /// Timoshenko shear coefficient k [-] (shear area k·A).
    pub shear_coefficient: f64,
    /// Rail density ρ [kg/m³].
    pub density: f64,
    /// Number of sleeper bays N in the ring [-].
    pub bays: usize,
    /// Sleeper spacing a [m].
    pub spacing: f64,
    /// Rail-pad vertical stiffness per rail seat [N/m].
    pub pad_stiffness: f64,
    /// Rail-pad vertical viscous damping per rail seat [N s/m].
    pub pad_damping: f64,
    /// Sleeper mass per rail seat [kg].
    pub sleeper_mass: f64,
    /// Ballast vertical stiffness per rail seat [N/m].
    pub ballast_stiffness: f64,
    /// Ballast vertical viscous damping per rail seat [N s/m].
    pub ballast_damping: f64,
    /// Number of beam elements per bay [-] (even, ≥ 2).
    pub elements_per_bay: usize,
}

impl VerticalBeamTrack {
    /// 60E1 rail (EN 13674-1: A = 76.70 cm², I_y = 3038.3 cm⁴) on typical ballasted-track data
    /// (pad 6.5e7 N/m, 7.5e4 N s/m; sleeper 125.5 kg per seat; ballast 4.96e7 N/m, 5.88e4 N s/m;
    /// k = 0.4, G = 80.8 GPa), 64 bays of 0.6 m.
    pub fn example_60e1() -> Self {
        Self {
            youngs_modulus: 210e9,
            shear_modulus: 80.8e9,
            area: 76.70e-4,
            second_moment: 3038.3e-8,
            shear_coefficient: 0.4,
            density: 7850.0,
            bays: 64,
            spacing: 0.6,
            pad_stiffness: 6.5e7,
            pad_damping: 7.5e4,
            sleeper_mass: 125.5,
            ballast_stiffness: 4.96e7,
            ballast_damping: 5.88e4,
            elements_per_bay: DEFAULT_ELEMENTS_PER_BAY,
        }
    }

    /// Ring length L = N·a [m].
    pub fn length(&self) -> f64 {
        self.bays as f64 * self.spacing
    }
}

/// Lateral track: lateral Timoshenko bending coupled with Vlasov torsion about the shear centre,
/// on discrete lateral + roll pad springs to rigid ground (periodic ring).
#[derive(Clone, Debug)]
pub struct LateralBeamTrack {
    /// Young's modulus E [Pa].
    pub youngs_modulus: f64,
    /// Shear modulus G [Pa].
    pub shear_modulus: f64,
    /// Cross-section area A [m²].
    pub area: f64,
    /// Second moment of area about the vertical axis I_z (lateral bending) [m⁴].
    pub second_moment_lateral: f64,
    /// Timoshenko shear coefficient for lateral shear [-].
    pub shear_coefficient_lateral: f64,
    /// St. Venant torsion constant J [m⁴].
    pub torsion_constant: f64,
    /// Warping constant I_w (about the shear centre) [m⁶].
    pub warping_constant: f64,
    /// Polar second moment of area about the shear centre I_pS [m⁴].
    pub polar_moment_shear_centre: f64,
    /// Height e of the centroid (mass centre) above the shear centre [m].
    pub centroid_above_shear_centre: f64,
    /// Density ρ [kg/m³].
    pub density: f64,
    /// Number of sleeper bays N [-].
    pub bays: usize,
    /// Sleeper spacing a [m].
    pub spacing: f64,
    /// Lateral pad stiffness per rail seat [N/m].
    pub pad_lateral_stiffness: f64,
    /// Lateral pad viscous damping per rail seat [N s/m].
    pub pad_lateral_damping: f64,
    /// Height above the shear centre at which the lateral pad acts [m] (negative: rail foot).
    pub pad_height_above_shear_centre: f64,
    /// Pad roll (rotational) stiffness per rail seat [N m/rad].
    pub pad_roll_stiffness: f64,
    /// Pad roll viscous damping per rail seat [N m s/rad].
    pub pad_roll_damping: f64,
    /// Number of elements per bay [-] (even, ≥ 2).
    pub elements_per_bay: usize,
}

impl LateralBeamTrack {
    /// Illustrative 60E1 data. A, I_y, I_z from EN 13674-1 (76.70 cm², 3038.3 cm⁴, 512.3 cm⁴);
    /// the shear centre ≈ 40 mm above the foot, centroid 80.9 mm above it (e ≈ 0.041 m; cf.
    /// AREMA 119RE: shear centre 1.51 in, neutral axis 3.13 in above base); J ≈ 2.1e-6 m⁴
    /// (AREMA 119RE: 5.11 in⁴); I_w ≈ 1.5e-8 m⁶ estimated from the two-flange formula
    /// I_w = I_head I_foot h²/(I_head + I_foot); I_pS = I_y + I_z + A e². Pad data illustrative.
    pub fn example_60e1() -> Self {
        let area = 76.70e-4;
        let e = 0.041;
        Self {
            youngs_modulus: 210e9,
            shear_modulus: 80.8e9,
            area,
            second_moment_lateral: 512.3e-8,
            shear_coefficient_lateral: 0.5,
            torsion_constant: 2.1e-6,
            warping_constant: 1.5e-8,
            polar_moment_shear_centre: 3038.3e-8 + 512.3e-8 + area * e * e,
            centroid_above_shear_centre: e,
            density: 7850.0,
            bays: 64,
            spacing: 0.6,
            pad_lateral_stiffness: 3.0e7,
            pad_lateral_damping: 5.0e4,
            pad_height_above_shear_centre: -0.040,
            pad_roll_stiffness: 1.2e5,
            pad_roll_damping: 140.0,
            elements_per_bay: DEFAULT_ELEMENTS_PER_BAY,
        }
    }

    /// Ring length L = N·a [m].
    pub fn length(&self) -> f64 {
        self.bays as f64 * self.spacing
    }
}

// ---------------------------------------------------------------------------------------------
// Element matrices
// ---------------------------------------------------------------------------------------------

/// Shear-deformation parameter Φ = 12 EI / (kGA l²) [-].
pub fn timoshenko_phi(ei: f64, kga: f64, l: f64) -> f64 {
    12.0 * ei / (kga * l * l)
}

/// Exact two-node Timoshenko stiffness, DoFs `[w1, ψ1, w2, ψ2]` with ψ ≈ dw/dx
/// (Przemieniecki 1968, eq. 5.115):
/// `EI/((1+Φ) l³) [[12, 6l, −12, 6l], [6l, (4+Φ)l², −6l, (2−Φ)l²], …]`.
pub fn timoshenko_stiffness(ei: f64, kga: f64, l: f64) -> [[f64; 4]; 4] {
    let p = timoshenko_phi(ei, kga, l);
    let s = ei / ((1.0 + p) * l * l * l);
    let l2 = l * l;
    let m = [
        [12.0, 6.0 * l, -12.0, 6.0 * l],
        [6.0 * l, (4.0 + p) * l2, -6.0 * l, (2.0 - p) * l2],
        [-12.0, -6.0 * l, 12.0, -6.0 * l],
        [6.0 * l, (2.0 - p) * l2, -6.0 * l, (4.0 + p) * l2],
    ];
    scale4(m, s)
}

/// Consistent translational mass (ρA) of the interdependent-interpolation Timoshenko element
/// (Friedman & Kosmatka 1993, eq. 20; Przemieniecki 1968, eq. 11.41), DoFs `[w1, ψ1, w2, ψ2]`.
pub fn timoshenko_mass_translational(rho_a: f64, phi: f64, l: f64) -> [[f64; 4]; 4] {
    let p = phi;
    let s = rho_a * l / (210.0 * (1.0 + p).powi(2));
    let m11 = 70.0 * p * p + 147.0 * p + 78.0;
    let m12 = (35.0 * p * p + 77.0 * p + 44.0) * l / 4.0;
    let m13 = 35.0 * p * p + 63.0 * p + 27.0;
    let m14 = -(35.0 * p * p + 63.0 * p + 26.0) * l / 4.0;
    let m22 = (7.0 * p * p + 14.0 * p + 8.0) * l * l / 4.0;
    let m24 = -(7.0 * p * p + 14.0 * p + 6.0) * l * l / 4.0;
    let m = [
        [m11, m12, m13, m14],
        [m12, m22, -m14, m24],
        [m13, -m14, m11, -m12],
        [m14, m24, -m12, m22],
    ];
    scale4(m, s)
}

/// Consistent rotary-inertia mass (ρI) of the interdependent-interpolation Timoshenko element
/// (Friedman & Kosmatka 1993, eq. 21), DoFs `[w1, ψ1, w2, ψ2]`.
pub fn timoshenko_mass_rotary(rho_i: f64, phi: f64, l: f64) -> [[f64; 4]; 4] {
    let p = phi;
    let s = rho_i / (30.0 * (1.0 + p).powi(2) * l);
    let a = (3.0 - 15.0 * p) * l;
    let d = (10.0 * p * p + 5.0 * p + 4.0) * l * l;
    let o = (5.0 * p * p - 5.0 * p - 1.0) * l * l;
    let m = [
        [36.0, a, -36.0, a],
        [a, d, -a, o],
        [-36.0, -a, 36.0, -a],
        [a, o, -a, d],
    ];
    scale4(m, s)
}

/// Interdependent Timoshenko shape functions at ξ = x/l ∈ [0, 1] (Friedman & Kosmatka 1993,
/// eqs. 9–10): returns `(N_w, N_ψ)` with `w = N_w·q`, `ψ = N_ψ·q`, `q = [w1, ψ1, w2, ψ2]`.
/// They solve the homogeneous Timoshenko equations exactly (constant shear strain w' − ψ).
pub fn timoshenko_shape(xi: f64, l: f64, phi: f64) -> ([f64; 4], [f64; 4]) {
    let p = phi;
    let g = 1.0 / (1.0 + p);
    let x2 = xi * xi;
    let x3 = x2 * xi;
    let nw = [
        g * (2.0 * x3 - 3.0 * x2 - p * xi + 1.0 + p),
        g * l * (x3 - (2.0 + p / 2.0) * x2 + (1.0 + p / 2.0) * xi),
        -g * (2.0 * x3 - 3.0 * x2 - p * xi),
        g * l * (x3 - (1.0 - p / 2.0) * x2 - (p / 2.0) * xi),
    ];
    let np = [
        g * 6.0 / l * (x2 - xi),
        g * (3.0 * x2 - (4.0 + p) * xi + 1.0 + p),
        -g * 6.0 / l * (x2 - xi),
        g * (3.0 * x2 - (2.0 - p) * xi),
    ];
    (nw, np)
}

/// Hermite cubic shape functions at ξ = x/l for DoFs `[θ1, θ1', θ2, θ2']`.
pub fn hermite_shape(xi: f64, l: f64) -> [f64; 4] {
    let x2 = xi * xi;
    let x3 = x2 * xi;
    [
        1.0 - 3.0 * x2 + 2.0 * x3,
        l * (xi - 2.0 * x2 + x3),
        3.0 * x2 - 2.0 * x3,
        l * (x3 - x2),
    ]
}

/// `∫ N'ᵀN' dx` for Hermite cubics: `1/(30 l) [[36, 3l, −36, 3l], [3l, 4l², −3l, −l²], …]`.
fn hermite_first_derivative_gram(l: f64) -> [[f64; 4]; 4] {
    let l2 = l * l;
    let m = [
        [36.0, 3.0 * l, -36.0, 3.0 * l],
        [3.0 * l, 4.0 * l2, -3.0 * l, -l2],
        [-36.0, -3.0 * l, 36.0, -3.0 * l],
        [3.0 * l, -l2, -3.0 * l, 4.0 * l2],
    ];
    scale4(m, 1.0 / (30.0 * l))
}

/// `∫ N''ᵀN'' dx` for Hermite cubics (Euler–Bernoulli stiffness / EI).
fn hermite_second_derivative_gram(l: f64) -> [[f64; 4]; 4] {
    let l2 = l * l;
    let m = [
        [12.0, 6.0 * l, -12.0, 6.0 * l],
        [6.0 * l, 4.0 * l2, -6.0 * l, 2.0 * l2],
        [-12.0, -6.0 * l, 12.0, -6.0 * l],
        [6.0 * l, 2.0 * l2, -6.0 * l, 4.0 * l2],
    ];
    scale4(m, 1.0 / (l * l * l))
}

/// `∫ NᵀN dx` for Hermite cubics (consistent mass / ρA): `l/420 [[156, 22l, 54, −13l], …]`.
fn hermite_gram(l: f64) -> [[f64; 4]; 4] {
    let l2 = l * l;
    let m = [
        [156.0, 22.0 * l, 54.0, -13.0 * l],
        [22.0 * l, 4.0 * l2, 13.0 * l, -3.0 * l2],
        [54.0, 13.0 * l, 156.0, -22.0 * l],
        [-13.0 * l, -3.0 * l2, -22.0 * l, 4.0 * l2],
    ];
    scale4(m, l / 420.0)
}

/// Vlasov torsion element stiffness on `[θ1, θ1', θ2, θ2']`: `GJ ∫θ'² + E I_w ∫θ''²`.
pub fn torsion_stiffness(gj: f64, eiw: f64, l: f64) -> [[f64; 4]; 4] {
    add4(
        scale4(hermite_first_derivative_gram(l), gj),
        scale4(hermite_second_derivative_gram(l), eiw),
    )
}

/// Torsion element mass on `[θ1, θ1', θ2, θ2']`: polar inertia `ρ I_pS ∫θ²` plus warping
/// inertia `ρ I_w ∫θ'²`.
pub fn torsion_mass(rho_ips: f64, rho_iw: f64, l: f64) -> [[f64; 4]; 4] {
    add4(
        scale4(hermite_gram(l), rho_ips),
        scale4(hermite_first_derivative_gram(l), rho_iw),
    )
}

/// 5-point Gauss–Legendre rule on [0, 1] (exact for polynomials of degree ≤ 9).
fn gauss5_unit() -> [(f64, f64); 5] {
    let x = [
        0.0,
        -0.538_469_310_105_683_1,
        0.538_469_310_105_683_1,
        -0.906_179_845_938_664,
        0.906_179_845_938_664,
    ];
    let w = [
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_5,
        0.478_628_670_499_366_5,
        0.236_926_885_056_189_1,
        0.236_926_885_056_189_1,
    ];
    let mut r = [(0.0, 0.0); 5];
    for i in 0..5 {
        r[i] = (0.5 * (x[i] + 1.0), 0.5 * w[i]);
    }
    r
}

/// Coupling mass `−ρ A e ∫ N_vᵀ H_θ dx` between the Timoshenko lateral interpolation of v
/// (rows `[v1, φ1, v2, φ2]`) and the Hermite interpolation of θ (cols `[θ1, θ1', θ2, θ2']`).
fn lateral_coupling_mass(rho_a_e: f64, phi: f64, l: f64) -> [[f64; 4]; 4] {
    let mut m = [[0.0; 4]; 4];
    for (xi, w) in gauss5_unit() {
        let (nv, _) = timoshenko_shape(xi, l, phi);
        let h = hermite_shape(xi, l);
        for a in 0..4 {
            for b in 0..4 {
                m[a][b] -= rho_a_e * nv[a] * h[b] * w * l;
            }
        }
    }
    m
}

fn scale4(m: [[f64; 4]; 4], s: f64) -> [[f64; 4]; 4] {
    let mut r = m;
    for row in r.iter_mut() {
        for v in row.iter_mut() {
            *v *= s;
        }
    }
    r
}

fn add4(a: [[f64; 4]; 4], b: [[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut r = a;
    for i in 0..4 {
        for j in 0..4 {
            r[i][j] += b[i][j];
        }
    }
    r
}

// ---------------------------------------------------------------------------------------------
// Ring mesh, DoF numbering and assembly
// ---------------------------------------------------------------------------------------------

/// Ring mesh: `nodes = N·elements_per_bay` nodes at `x_i = i·h`, element i joins nodes i and
/// (i+1) mod nodes.
#[derive(Clone, Debug)]
struct Ring {
    bays: usize,
    elements_per_bay: usize,
    nodes: usize,
    /// Element length h [m].
    h: f64,
    /// Ring length L [m].
    length: f64,
}

impl Ring {
    fn new(bays: usize, spacing: f64, elements_per_bay: usize) -> Self {
        assert!(bays >= 1, "at least one bay");
        assert!(
            elements_per_bay >= 2 && elements_per_bay % 2 == 0,
            "elements_per_bay must be even and ≥ 2 so that rail seats lie on nodes"
        );
        assert!(spacing > 0.0);
        let nodes = bays * elements_per_bay;
        Self {
            bays,
            elements_per_bay,
            nodes,
            h: spacing / elements_per_bay as f64,
            length: bays as f64 * spacing,
        }
    }

    /// Node at position x (rounded; must coincide with a node within 1e-9·L).
    fn node_at(&self, x: f64) -> usize {
        let r = (x / self.h).round();
        assert!(
            (x - r * self.h).abs() <= 1e-9 * self.length,
            "x = {x} m is not on a node (node spacing {} m)",
            self.h
        );
        (r as i64).rem_euclid(self.nodes as i64) as usize
    }

    /// Node of rail seat k, at x = (k + 0.5)·a.
    fn seat_node(&self, k: usize) -> usize {
        k * self.elements_per_bay + self.elements_per_bay / 2
    }

    /// Position of node i in the folded order 0, 1, n−1, 2, n−2, … (neighbours on the ring are
    /// at most two positions apart, so the periodic system is banded).
    fn folded_position(&self, i: usize) -> usize {
        let n = self.nodes;
        if i == 0 {
            0
        } else if i <= n - i {
            2 * i - 1
        } else {
            2 * (n - i)
        }
    }

    /// DoF numbering: `dofs_per_node` DoFs per node followed by `extra(node)` extra DoFs, in
    /// folded node order. Returns (first DoF of each node, first extra DoF of each node, total).
    fn number(
        &self,
        dofs_per_node: usize,
        extra: impl Fn(usize) -> usize,
    ) -> (Vec<usize>, Vec<usize>, usize) {
        let n = self.nodes;
        let mut order = vec![usize::MAX; n];
        for i in 0..n {
            let p = self.folded_position(i);
            assert!(order[p] == usize::MAX, "folded order is not a bijection");
            order[p] = i;
        }
        let mut base = vec![0; n];
        let mut extra_base = vec![0; n];
        let mut next = 0;
        for &i in &order {
            base[i] = next;
            next += dofs_per_node;
            extra_base[i] = next;
            next += extra(i);
        }
        (base, extra_base, next)
    }
}

/// Element-level contribution: DoF list and real K, C, M blocks.
struct Block {
    dofs: Vec<usize>,
    k: DMatrix<f64>,
    c: DMatrix<f64>,
    m: DMatrix<f64>,
}

/// Assembled linear system as a list of blocks.
struct System {
    ndof: usize,
    blocks: Vec<Block>,
}

impl System {
    fn half_bandwidth(&self) -> usize {
        let mut b = 0;
        for blk in &self.blocks {
            let lo = *blk.dofs.iter().min().unwrap();
            let hi = *blk.dofs.iter().max().unwrap();
            b = b.max(hi - lo);
        }
        b
    }

    fn for_each_dynamic(&self, omega: f64, mut f: impl FnMut(usize, usize, C64)) {
        let w2 = omega * omega;
        for blk in &self.blocks {
            for (a, &r) in blk.dofs.iter().enumerate() {
                for (b, &c) in blk.dofs.iter().enumerate() {
                    let v = C64::new(blk.k[(a, b)] - w2 * blk.m[(a, b)], omega * blk.c[(a, b)]);
                    if v != C64::new(0.0, 0.0) {
                        f(r, c, v);
                    }
                }
            }
        }
    }

    fn band_dynamic(&self, omega: f64) -> BandMatrix {
        let b = self.half_bandwidth();
        let mut a = BandMatrix::new(self.ndof, b, b);
        self.for_each_dynamic(omega, |r, c, v| a.add(r, c, v));
        a
    }

    fn dense_dynamic(&self, omega: f64) -> DMatrix<C64> {
        let mut a = DMatrix::<C64>::zeros(self.ndof, self.ndof);
        self.for_each_dynamic(omega, |r, c, v| a[(r, c)] += v);
        a
    }

    fn dense_k_m(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let mut k = DMatrix::<f64>::zeros(self.ndof, self.ndof);
        let mut m = DMatrix::<f64>::zeros(self.ndof, self.ndof);
        for blk in &self.blocks {
            for (a, &r) in blk.dofs.iter().enumerate() {
                for (b, &c) in blk.dofs.iter().enumerate() {
                    k[(r, c)] += blk.k[(a, b)];
                    m[(r, c)] += blk.m[(a, b)];
                }
            }
        }
        (k, m)
    }
}

fn dm4(a: [[f64; 4]; 4]) -> DMatrix<f64> {
    DMatrix::from_fn(4, 4, |i, j| a[i][j])
}

fn dm2(a: [[f64; 2]; 2]) -> DMatrix<f64> {
    DMatrix::from_fn(2, 2, |i, j| a[i][j])
}

/// Band matrix with `kl` sub- and `ku` super-diagonals, stored by rows with room for the
/// `kl` extra super-diagonals created by partial pivoting (as LAPACK `gbtrf`, row-wise): row r
/// holds columns `r − kl ..= r + ku + kl`.
struct BandMatrix {
    n: usize,
    kl: usize,
    ku: usize,
    w: usize,
    a: Vec<C64>,
}

impl BandMatrix {
    fn new(n: usize, kl: usize, ku: usize) -> Self {
        let w = 2 * kl + ku + 1;
        Self {
            n,
            kl,
            ku,
            w,
            a: vec![C64::new(0.0, 0.0); n * w],
        }
    }

    #[inline]
    fn idx(&self, r: usize, c: usize) -> usize {
        debug_assert!(c + self.kl >= r && c <= r + self.kl + self.ku);
        r * self.w + c + self.kl - r
    }

    fn add(&mut self, r: usize, c: usize, v: C64) {
        assert!(
            c + self.kl >= r && c <= r + self.ku,
            "entry ({r}, {c}) outside the band"
        );
        let i = self.idx(r, c);
        self.a[i] += v;
    }

    /// Gaussian elimination with partial pivoting, then back substitution.
    fn solve(mut self, mut b: Vec<C64>) -> Vec<C64> {
        let n = self.n;
        assert_eq!(b.len(), n);
        let zero = C64::new(0.0, 0.0);
        for i in 0..n {
            let last_row = (i + self.kl).min(n - 1);
            let last_col = (i + self.kl + self.ku).min(n - 1);
            let mut p = i;
            let mut best = self.a[self.idx(i, i)].norm();
            for r in i + 1..=last_row {
                let v = self.a[self.idx(r, i)].norm();
                if v > best {
                    best = v;
                    p = r;
                }
            }
            assert!(
                best > 0.0 && best.is_finite(),
                "singular matrix at column {i}"
            );
            if p != i {
                for c in i..=last_col {
                    let (ia, ib) = (self.idx(i, c), self.idx(p, c));
                    self.a.swap(ia, ib);
                }
                b.swap(i, p);
            }
            let pivot = self.a[self.idx(i, i)];
            for r in i + 1..=last_row {
                let ir = self.idx(r, i);
                let f = self.a[ir] / pivot;
                if f == zero {
                    continue;
                }
                self.a[ir] = zero;
                for c in i + 1..=last_col {
                    let (ic, rc) = (self.idx(i, c), self.idx(r, c));
                    let t = self.a[ic];
                    self.a[rc] -= f * t;
                }
                let bi = b[i];
                b[r] -= f * bi;
            }
        }
        let mut x = vec![zero; n];
        for i in (0..n).rev() {
            let last_col = (i + self.kl + self.ku).min(n - 1);
            let mut s = b[i];
            for c in i + 1..=last_col {
                s -= self.a[self.idx(i, c)] * x[c];
            }
            x[i] = s / self.a[self.idx(i, i)];
        }
        x
    }
}

/// Harmonic response `Σ_r resp_r · x_r` to the load `Σ_l load_l e_l` at each frequency.
fn harmonic(
    sys: &System,
    load: &[(usize, f64)],
    resp: &[(usize, f64)],
    freqs_hz: &[f64],
    dense: bool,
) -> Vec<C64> {
    freqs_hz
        .iter()
        .map(|&f| {
            let omega = 2.0 * PI * f;
            let mut b = vec![C64::new(0.0, 0.0); sys.ndof];
            for &(d, v) in load {
                b[d] += v;
            }
            let x: Vec<C64> = if dense {
                let a = sys.dense_dynamic(omega);
                let sol = a
                    .lu()
                    .solve(&DVector::from_vec(b))
                    .expect("singular dynamic stiffness");
                sol.iter().copied().collect()
            } else {
                sys.band_dynamic(omega).solve(b)
            };
            resp.iter().map(|&(d, v)| x[d] * v).sum()
        })
        .collect()
}

/// Lowest `n_modes` undamped natural frequencies [Hz] of `K φ = ω² M φ` (dense; M by Cholesky).
fn natural_frequencies(sys: &System, n_modes: usize) -> Vec<f64> {
    let (k, m) = sys.dense_k_m();
    let chol = nalgebra::Cholesky::new(m).expect("mass matrix must be positive definite");
    let l = chol.l();
    let y = l.solve_lower_triangular(&k).expect("L⁻¹K");
    let a = l.solve_lower_triangular(&y.transpose()).expect("L⁻¹KL⁻ᵀ");
    let a = (&a + a.transpose()) * 0.5;
    let eig = nalgebra::SymmetricEigen::new(a);
    let mut f: Vec<f64> = eig
        .eigenvalues
        .iter()
        .map(|&lam| lam.max(0.0).sqrt() / (2.0 * PI))
        .collect();
    f.sort_by(|a, b| a.partial_cmp(b).unwrap());
    f.truncate(n_modes);
    f
}

// ---------------------------------------------------------------------------------------------
// Vertical model
// ---------------------------------------------------------------------------------------------

struct VerticalModel {
    ring: Ring,
    sys: System,
    /// First DoF (w; ψ follows) of each node.
    node_base: Vec<usize>,
}

fn vertical_model(t: &VerticalBeamTrack, supports: bool) -> VerticalModel {
    let ring = Ring::new(t.bays, t.spacing, t.elements_per_bay);
    let ne = t.elements_per_bay;
    let is_seat = |i: usize| i % ne == ne / 2;
    let (base, extra, ndof) = ring.number(2, |i| usize::from(supports && is_seat(i)));
    let ei = t.youngs_modulus * t.second_moment;
    let kga = t.shear_coefficient * t.shear_modulus * t.area;
    let h = ring.h;
    let phi = timoshenko_phi(ei, kga, h);
    let ke = dm4(timoshenko_stiffness(ei, kga, h));
    let me = dm4(add4(
        timoshenko_mass_translational(t.density * t.area, phi, h),
        timoshenko_mass_rotary(t.density * t.second_moment, phi, h),
    ));
    let ce = DMatrix::<f64>::zeros(4, 4);
    let mut blocks = Vec::new();
    for e in 0..ring.nodes {
        let (i, j) = (e, (e + 1) % ring.nodes);
        blocks.push(Block {
            dofs: vec![base[i], base[i] + 1, base[j], base[j] + 1],
            k: ke.clone(),
            c: ce.clone(),
            m: me.clone(),
        });
    }
    if supports {
        let (kp, cp, kb, cb) = (
            t.pad_stiffness,
            t.pad_damping,
            t.ballast_stiffness,
            t.ballast_damping,
        );
        for s in 0..ring.bays {
            let i = ring.seat_node(s);
            assert!(is_seat(i));
            blocks.push(Block {
                dofs: vec![base[i], extra[i]],
                k: dm2([[kp, -kp], [-kp, kp + kb]]),
                c: dm2([[cp, -cp], [-cp, cp + cb]]),
                m: dm2([[0.0, 0.0], [0.0, t.sleeper_mass]]),
            });
        }
    }
    VerticalModel {
        ring,
        sys: System { ndof, blocks },
        node_base: base,
    }
}

fn vertical_receptance_impl(
    t: &VerticalBeamTrack,
    x_force: f64,
    x_response: f64,
    freqs_hz: &[f64],
    dense: bool,
) -> Vec<C64> {
    let m = vertical_model(t, true);
    let f = m.node_base[m.ring.node_at(x_force)];
    let r = m.node_base[m.ring.node_at(x_response)];
    harmonic(&m.sys, &[(f, 1.0)], &[(r, 1.0)], freqs_hz, dense)
}

/// Vertical receptance `w(x_response)/F` [m/N] for a harmonic unit vertical force at `x_force`
/// (both on nodes, within 1e-9·L; x in [0, L), periodic), at each frequency [Hz]; banded solve.
pub fn vertical_receptance(
    t: &VerticalBeamTrack,
    x_force: f64,
    x_response: f64,
    freqs_hz: &[f64],
) -> Vec<C64> {
    vertical_receptance_impl(t, x_force, x_response, freqs_hz, false)
}

/// As [`vertical_receptance`] but by a dense nalgebra LU (for cross-checking; small rings only).
pub fn vertical_receptance_dense(
    t: &VerticalBeamTrack,
    x_force: f64,
    x_response: f64,
    freqs_hz: &[f64],
) -> Vec<C64> {
    vertical_receptance_impl(t, x_force, x_response, freqs_hz, true)
}

/// Static vertical flexibility `w(x_response)/F` [m/N] of the supported ring (pads and ballast
/// in series under every rail seat).
pub fn vertical_static_deflection(t: &VerticalBeamTrack, x_force: f64, x_response: f64) -> f64 {
    let m = vertical_model(t, true);
    let f = m.node_base[m.ring.node_at(x_force)];
    let r = m.node_base[m.ring.node_at(x_response)];
    let mut b = vec![C64::new(0.0, 0.0); m.sys.ndof];
    b[f] = C64::new(1.0, 0.0);
    let x = m.sys.band_dynamic(0.0).solve(b);
    x[r].re
}

/// Lowest `n_modes` natural frequencies [Hz] of the free vertical ring (rail only: no pads,
/// sleepers or ballast). The first is the rigid-body translation (≈ 0 Hz); flexural modes come
/// in cos/sin pairs. Dense eigen-solve: keep `2·N·elements_per_bay` ≲ 600.
pub fn vertical_free_ring_frequencies(t: &VerticalBeamTrack, n_modes: usize) -> Vec<f64> {
    natural_frequencies(&vertical_model(t, false).sys, n_modes)
}

/// Maximum deflection [m] of an infinite Euler–Bernoulli beam on a continuous Winkler
/// foundation under a point load: `w0 = F β / (2k)`, `β = (k / (4 EI))^{1/4}`
/// (Hetényi, *Beams on Elastic Foundation*, 1946, §2; Zimmermann, *Die Berechnung des
/// Eisenbahnoberbaues*, 1888). `ei` [N m²], `foundation_modulus` k [N/m²], `force` [N].
pub fn winkler_deflection(ei: f64, foundation_modulus: f64, force: f64) -> f64 {
    let beta = (foundation_modulus / (4.0 * ei)).powf(0.25);
    force * beta / (2.0 * foundation_modulus)
}

// ---------------------------------------------------------------------------------------------
// Lateral model
// ---------------------------------------------------------------------------------------------

struct LateralModel {
    ring: Ring,
    sys: System,
    /// First DoF of each node; order per node `[v, φ, θ, θ']`.
    node_base: Vec<usize>,
}

/// Lateral element on `[v1, φ1, θ1, θ1', v2, φ2, θ2, θ2']`.
fn lateral_element(t: &LateralBeamTrack, h: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let e = t.youngs_modulus;
    let ei = e * t.second_moment_lateral;
    let kga = t.shear_coefficient_lateral * t.shear_modulus * t.area;
    let phi = timoshenko_phi(ei, kga, h);
    let rho = t.density;
    let kb = timoshenko_stiffness(ei, kga, h);
    let mb = add4(
        timoshenko_mass_translational(rho * t.area, phi, h),
        timoshenko_mass_rotary(rho * t.second_moment_lateral, phi, h),
    );
    let kt = torsion_stiffness(
        t.shear_modulus * t.torsion_constant,
        e * t.warping_constant,
        h,
    );
    let mt = torsion_mass(
        rho * t.polar_moment_shear_centre,
        rho * t.warping_constant,
        h,
    );
    let mc = lateral_coupling_mass(rho * t.area * t.centroid_above_shear_centre, phi, h);
    let bend = [0, 1, 4, 5];
    let tors = [2, 3, 6, 7];
    let mut k = DMatrix::<f64>::zeros(8, 8);
    let mut m = DMatrix::<f64>::zeros(8, 8);
    for a in 0..4 {
        for b in 0..4 {
            k[(bend[a], bend[b])] += kb[a][b];
            m[(bend[a], bend[b])] += mb[a][b];
            k[(tors[a], tors[b])] += kt[a][b];
            m[(tors[a], tors[b])] += mt[a][b];
            m[(bend[a], tors[b])] += mc[a][b];
            m[(tors[b], bend[a])] += mc[a][b];
        }
    }
    (k, m)
}

fn lateral_model(t: &LateralBeamTrack, supports: bool) -> LateralModel {
    let ring = Ring::new(t.bays, t.spacing, t.elements_per_bay);
    let (base, _, ndof) = ring.number(4, |_| 0);
    let (ke, me) = lateral_element(t, ring.h);
    let ce = DMatrix::<f64>::zeros(8, 8);
    let mut blocks = Vec::new();
    for el in 0..ring.nodes {
        let (i, j) = (el, (el + 1) % ring.nodes);
        let mut dofs: Vec<usize> = (0..4).map(|d| base[i] + d).collect();
        dofs.extend((0..4).map(|d| base[j] + d));
        blocks.push(Block {
            dofs,
            k: ke.clone(),
            c: ce.clone(),
            m: me.clone(),
        });
    }
    if supports {
        let hp = t.pad_height_above_shear_centre;
        // Spring on (v − h_p θ): stiffness k [1, −h_p]ᵀ[1, −h_p]; roll spring on θ.
        let pad = |ky: f64, kr: f64| dm2([[ky, -ky * hp], [-ky * hp, ky * hp * hp + kr]]);
        for s in 0..ring.bays {
            let i = ring.seat_node(s);
            blocks.push(Block {
                dofs: vec![base[i], base[i] + 2],
                k: pad(t.pad_lateral_stiffness, t.pad_roll_stiffness),
                c: pad(t.pad_lateral_damping, t.pad_roll_damping),
                m: DMatrix::zeros(2, 2),
            });
        }
    }
    LateralModel {
        ring,
        sys: System { ndof, blocks },
        node_base: base,
    }
}

fn lateral_receptance_impl(
    t: &LateralBeamTrack,
    x_force: f64,
    force_height: f64,
    x_response: f64,
    response_height: f64,
    freqs_hz: &[f64],
    dense: bool,
) -> Vec<C64> {
    let m = lateral_model(t, true);
    let f = m.node_base[m.ring.node_at(x_force)];
    let r = m.node_base[m.ring.node_at(x_response)];
    // Virtual work F(δv − h δθ): F on v, −F h on θ; response v − h θ.
    harmonic(
        &m.sys,
        &[(f, 1.0), (f + 2, -force_height)],
        &[(r, 1.0), (r + 2, -response_height)],
        freqs_hz,
        dense,
    )
}

/// Lateral receptance [m/N]: lateral displacement `v − h_r θ` at `x_response`, height
/// `response_height_above_shear_centre` = h_r, per unit harmonic lateral (+y) force applied at
/// `x_force` and height `force_height_above_shear_centre` = h_f (generalised load: F on v,
/// −F h_f on θ). Positions on nodes (within 1e-9·L); banded solve.
pub fn lateral_receptance(
    t: &LateralBeamTrack,
    x_force: f64,
    force_height_above_shear_centre: f64,
    x_response: f64,
    response_height_above_shear_centre: f64,
    freqs_hz: &[f64],
) -> Vec<C64> {
    lateral_receptance_impl(
        t,
        x_force,
        force_height_above_shear_centre,
        x_response,
        response_height_above_shear_centre,
        freqs_hz,
        false,
    )
}

/// As [`lateral_receptance`] but by a dense nalgebra LU (cross-checking; small rings only).
pub fn lateral_receptance_dense(
    t: &LateralBeamTrack,
    x_force: f64,
    force_height_above_shear_centre: f64,
    x_response: f64,
    response_height_above_shear_centre: f64,
    freqs_hz: &[f64],
) -> Vec<C64> {
    lateral_receptance_impl(
        t,
        x_force,
        force_height_above_shear_centre,
        x_response,
        response_height_above_shear_centre,
        freqs_hz,
        true,
    )
}

/// Lowest `n_modes` natural frequencies [Hz] of the free lateral/torsional ring (no pads). The
/// first two are rigid-body (uniform v and uniform θ, ≈ 0 Hz); the others come in cos/sin pairs.
/// Dense eigen-solve: keep `4·N·elements_per_bay` ≲ 600.
pub fn lateral_free_ring_frequencies(t: &LateralBeamTrack, n_modes: usize) -> Vec<f64> {
    natural_frequencies(&lateral_model(t, false).sys, n_modes)
}
