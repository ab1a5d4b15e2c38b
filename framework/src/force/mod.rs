//! force elements: massless elements acting between markers, with forces from the relative
//! kinematics, optional internal states `z` (friction, hysteresis), output channels, and the
//! potential energy and dissipated power they report (the basis of energy-balance tests).
//!
//! Implementations provide [`ForceElement::compute`]; the engine calls only [`evaluate`],
//! the one public entry, which clears the outputs, forwards, and checks what came back
//! (as Drake's `ForceElement` forwards its public non-virtual calls).

pub mod characteristic;
pub mod differences;
pub mod friction;
pub mod gravity;
pub mod prescribed;
pub mod spring_damper;

use crate::math::{Matrix3, Vector3};

/// Index of a marker in the model.
pub type MarkerId = usize;

/// World-frame kinematics of one marker: position (m), rotation (marker axes → world),
/// velocity (m/s) and angular velocity (rad/s).
#[derive(Clone, Debug)]
pub struct MarkerState {
    pub p: Vector3<f64>,
    pub rot: Matrix3<f64>,
    pub v: Vector3<f64>,
    pub w: Vector3<f64>,
}

impl Default for MarkerState {
    fn default() -> Self {
        MarkerState {
            p: Vector3::zeros(),
            rot: Matrix3::identity(),
            v: Vector3::zeros(),
            w: Vector3::zeros(),
        }
    }
}

/// Force (N) and torque (N·m) in world axes, applied at a marker's point.
#[derive(Clone, Copy, Debug, Default)]
pub struct Wrench {
    pub force: Vector3<f64>,
    pub torque: Vector3<f64>,
}

/// Energy flows of an element at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energy {
    /// potential energy stored in the element (J)
    pub potential: f64,
    /// power dissipated by the element (W, ≥ 0)
    pub dissipated: f64,
    /// power fed into the system by a prescribed load (W)
    pub external: f64,
}

/// What an element sees: time (s), its markers' kinematics (in the order of
/// [`ForceElement::markers`]), its internal states, and whether its channels are recorded.
pub struct ForceInput<'a> {
    pub t: f64,
    pub markers: &'a [MarkerState],
    pub z: &'a [f64],
    /// true when the channels are recorded (an output sample); false in the integrator's
    /// own evaluations, where an element may leave out channels that cost (contact maps).
    /// Forces, state rates and energies must not depend on it.
    pub record: bool,
}

/// What an element writes: one wrench per marker, the rates of its internal states and
/// its output channels. All are zero on entry.
pub struct ForceOutput<'a> {
    pub wrenches: &'a mut [Wrench],
    pub z_dot: &'a mut [f64],
    pub channels: &'a mut [f64],
}

/// Analytic derivatives of a stateless element's wrenches with respect to the motion of its
/// markers: `blocks[m * n + k]` is the 6 × 12 matrix `∂[F_m; T_m] / ∂[δp_k, δθ_k, δv_k, δω_k]`
/// (N/m, N/rad, N·s/m, N·s/rad and the N·m counterparts; rows force then torque, world axes;
/// δθ a small rotation of marker k in world axes), for `n` markers. All zero on entry.
pub struct ForceJacobian<'a> {
    pub blocks: &'a mut [[[f64; 12]; 6]],
}

/// A force element.
pub trait ForceElement: Send + Sync {
    /// registered type name
    fn type_name(&self) -> &'static str;

    /// the markers it acts on
    fn markers(&self) -> &[MarkerId];

    /// number of internal states
    fn n_states(&self) -> usize {
        0
    }

    /// initial values of the internal states
    fn initial_states(&self, _z: &mut [f64]) {}

    /// true when the wrench on each marker depends only on that marker's own motion
    /// (gravity, prescribed loads): the element then couples nothing in the jacobian
    fn independent_markers(&self) -> bool {
        false
    }

    /// true for elements whose forces change fast with the state (springs, contact):
    /// they need implicit integration; false for slow ones (prescribed loads)
    fn is_stiff(&self) -> bool {
        true
    }

    /// names of the output channels (without the element's name)
    fn channel_names(&self) -> Vec<String> {
        Vec::new()
    }

    /// the force law
    fn compute(&self, input: &ForceInput, out: &mut ForceOutput) -> Energy;

    /// true if [`ForceElement::jacobian`] is implemented (only for elements without states)
    fn has_jacobian(&self) -> bool {
        false
    }

    /// analytic derivatives of the wrenches (see [`ForceJacobian`]); elements that provide
    /// them are left out of the finite differences, which saves their evaluations there
    fn jacobian(&self, _input: &ForceInput, _out: &mut ForceJacobian) {}

    /// the force law for elements that can fail (plugins behind a C ABI, iterative solvers):
    /// an error message instead of a result; the default forwards to `compute`
    fn compute_checked(&self, input: &ForceInput, out: &mut ForceOutput) -> Result<Energy, String> {
        Ok(self.compute(input, out))
    }
}

/// Evaluate one element: clears its outputs, calls `compute`, and rejects non-finite results
/// with a message naming the element.
pub fn evaluate(
    name: &str,
    element: &dyn ForceElement,
    input: &ForceInput,
    out: &mut ForceOutput,
) -> Result<Energy, String> {
    out.wrenches.iter_mut().for_each(|w| *w = Wrench::default());
    out.z_dot.iter_mut().for_each(|z| *z = 0.0);
    out.channels.iter_mut().for_each(|c| *c = 0.0);
    let e = element.compute_checked(input, out).map_err(|m| {
        format!(
            "force element `{name}` ({}) at t = {} s: {m}",
            element.type_name(),
            input.t
        )
    })?;
    let finite = out
        .wrenches
        .iter()
        .all(|w| w.force.iter().chain(w.torque.iter()).all(|x| x.is_finite()))
        && out.z_dot.iter().all(|x| x.is_finite())
        && e.potential.is_finite()
        && e.dissipated.is_finite();
    if !finite {
        return Err(format!(
            "force element `{name}` ({}) returned a non-finite force or state rate at t = {} s",
            element.type_name(),
            input.t
        ));
    }
    Ok(e)
}

/// Kinematics of the line from marker `a` to marker `b`: vector `d` (m), length `l` (m), unit
/// direction `e` (zero at zero length, where a point-to-point element has no direction) and
/// the length rate `l̇` (m/s).
#[inline]
pub(crate) fn line_kinematics(
    a: &MarkerState,
    b: &MarkerState,
) -> (Vector3<f64>, f64, Vector3<f64>, f64) {
    let d = b.p - a.p;
    let l = d.norm();
    let e = if l > 0.0 { d / l } else { Vector3::zeros() };
    (d, l, e, e.dot(&(b.v - a.v)))
}

/// The force `f` (world axes) acting on marker `j` at `p_j`, with `-f` acting on marker `i`
/// at the same point: the reaction on `i` includes the lever arm `p_j - p_i`.
#[inline]
pub(crate) fn action_reaction(
    out: &mut ForceOutput,
    f: Vector3<f64>,
    t: Vector3<f64>,
    lever: Vector3<f64>,
) {
    out.wrenches[1].force += f;
    out.wrenches[1].torque += t;
    out.wrenches[0].force -= f;
    out.wrenches[0].torque -= t + lever.cross(&f);
}
