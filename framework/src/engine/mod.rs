//! the engine: one pipeline stage per file, run in this order at every right-hand-side
//! evaluation — [`kinematics`] (frames, bodies, markers), [`passive`] (force elements),
//! [`dynamics`] (mass matrix and accelerations) — wrapped as an ODE system in [`system`];
//! [`energy`] reports kinetic and potential energy and power for balance checks.
//!
//! [`Data`] holds everything that changes during a run (the mutable counterpart of the
//! immutable [`crate::model::Model`], as MuJoCo's mjData is to mjModel); it is allocated once.

pub mod dynamics;
pub mod energy;
pub mod equilibrium;
pub mod jacobian;
pub mod kinematics;
pub mod linearize;
pub mod passive;
pub mod system;

use crate::force::{Energy, MarkerState, Wrench};
use crate::frame::FrameMotion;
use crate::math::{Matrix3, Vector3};
use crate::model::{Model, Owner};

/// World-frame kinematics of one body's origin, with its jacobian over the ancestor
/// velocities (`model.bodies[i].ancestors`) and the velocity-product accelerations.
#[derive(Clone, Debug)]
pub struct BodyKinematics {
    pub r: Vector3<f64>,
    pub rot: Matrix3<f64>,
    pub v: Vector3<f64>,
    pub w: Vector3<f64>,
    /// ∂v/∂u_k and ∂ω/∂u_k for each ancestor velocity u_k
    pub jv: Vec<Vector3<f64>>,
    pub jw: Vec<Vector3<f64>>,
    /// acceleration of the origin and angular acceleration at zero generalized acceleration
    pub gamma_a: Vector3<f64>,
    pub gamma_w: Vector3<f64>,
}

/// Per-component dense mass matrix and right-hand side.
#[derive(Clone, Debug)]
pub struct ComponentScratch {
    pub n: usize,
    pub mass: Vec<f64>,
    pub rhs: Vec<f64>,
}

/// Per flexible body: its field coefficients, inertia (world axes after the dynamics stage),
/// own generalized forces and energies.
pub struct FlexData {
    pub coef: crate::body::flexible::FlexCoefficients,
    pub inertia: crate::body::flexible::FlexInertia,
    /// generalized forces of the force elements on the own coordinates (N, N·m per unit)
    pub applied: Vec<f64>,
    /// internal forces (stiffness, material damping) on the own coordinates
    pub internal: Vec<f64>,
    /// strain energy (J) and power dissipated by material damping (W)
    pub strain: f64,
    pub dissipated: f64,
    /// own positions and velocities of the last evaluation
    pub q: Vec<f64>,
    pub u: Vec<f64>,
    /// M J_a for each ancestor column a (dynamics stage scratch)
    pub work: Vec<f64>,
}

/// The mutable simulation data.
pub struct Data {
    pub t: f64,
    /// the next evaluation's channels are recorded (`ForceInput::record`); the run loop clears
    /// it while the integrator steps and sets it for each output sample
    pub record: bool,
    pub frames: Vec<FrameMotion>,
    pub bodies: Vec<BodyKinematics>,
    pub markers: Vec<MarkerState>,
    /// total applied wrench per body, about the body origin, world axes
    pub applied: Vec<Wrench>,
    /// per force element: its markers' states, wrenches, channels and energy flows
    pub force_markers: Vec<Vec<MarkerState>>,
    pub force_wrenches: Vec<Vec<Wrench>>,
    pub force_channels: Vec<Vec<f64>>,
    pub force_energy: Vec<Energy>,
    /// per force element: its internal-state rates (copied into ż after the element stage, so
    /// that elements can be evaluated in parallel)
    pub force_zdot: Vec<Vec<f64>>,
    pub components: Vec<ComponentScratch>,
    /// generalized accelerations
    pub acc: Vec<f64>,
    /// per body: the flexible part's data (None for rigid bodies)
    pub flex: Vec<Option<FlexData>>,
    /// per marker on a flexible body: its local kinematics and world-axes partial velocities
    /// over the body's own velocities
    pub marker_flex: Vec<Option<crate::body::flexible::MarkerLocal>>,
}

impl Data {
    /// allocate everything a model needs, once
    pub fn new(model: &Model) -> Self {
        let bodies = model
            .bodies
            .iter()
            .map(|b| BodyKinematics {
                r: Vector3::zeros(),
                rot: Matrix3::identity(),
                v: Vector3::zeros(),
                w: Vector3::zeros(),
                jv: vec![Vector3::zeros(); b.ancestors.len()],
                jw: vec![Vector3::zeros(); b.ancestors.len()],
                gamma_a: Vector3::zeros(),
                gamma_w: Vector3::zeros(),
            })
            .collect();
        let components = model
            .components
            .iter()
            .map(|c| {
                let n = c.v_end - c.v_start;
                ComponentScratch {
                    n,
                    mass: vec![0.0; n * n],
                    rhs: vec![0.0; n],
                }
            })
            .collect();
        Data {
            record: true,
            t: f64::NAN,
            frames: vec![FrameMotion::identity(); model.frames.len()],
            bodies,
            markers: vec![MarkerState::default(); model.markers.len()],
            applied: vec![Wrench::default(); model.bodies.len()],
            force_markers: model
                .forces
                .iter()
                .map(|f| vec![MarkerState::default(); f.element.markers().len()])
                .collect(),
            force_wrenches: model
                .forces
                .iter()
                .map(|f| vec![Wrench::default(); f.element.markers().len()])
                .collect(),
            force_channels: model
                .forces
                .iter()
                .map(|f| vec![0.0; f.channels.len()])
                .collect(),
            force_energy: vec![Energy::default(); model.forces.len()],
            force_zdot: model
                .forces
                .iter()
                .map(|f| vec![0.0; f.element.n_states()])
                .collect(),
            components,
            acc: vec![0.0; model.n_v],
            flex: model
                .bodies
                .iter()
                .map(|b| {
                    b.body.flexible().map(|fb| FlexData {
                        coef: fb.new_coefficients(),
                        inertia: crate::body::flexible::FlexInertia::new(
                            fb.moments().n,
                            fb.n_coordinates(),
                        ),
                        applied: vec![0.0; b.n_e],
                        internal: vec![0.0; b.n_e],
                        strain: 0.0,
                        dissipated: 0.0,
                        q: vec![0.0; b.n_e],
                        u: vec![0.0; b.n_e],
                        work: vec![0.0; b.ancestors.len() * (6 + b.n_e)],
                    })
                })
                .collect(),
            marker_flex: model
                .markers
                .iter()
                .enumerate()
                .map(|(i, m)| match (m.owner, model.marker_shapes.get(i)) {
                    (Owner::Body(b), Some(Some(_))) => Some(crate::body::flexible::MarkerLocal {
                        jv: vec![Vector3::zeros(); model.bodies[b].n_e],
                        jw: vec![Vector3::zeros(); model.bodies[b].n_e],
                        ..Default::default()
                    }),
                    _ => None,
                })
                .collect(),
        }
    }
}
