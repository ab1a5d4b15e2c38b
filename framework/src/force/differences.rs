//! the finite-difference fallback for [`ForceElement::jacobian`]: the 6 × 12 blocks of a
//! stateless element from its own force law, by one-sided differences in each motion component
//! of each marker (Chrono's "analytic jacobian or finite differences" per element).
//!
//! An element that opts in (`has_jacobian` true, `jacobian` forwarding here) is evaluated
//! 12 × (markers) + 1 times per jacobian instead of once per colour of the whole system's
//! coloured differences — worth it for expensive elements (wheel–rail contact: 25 evaluations
//! against the coach's 52 colours, and the colours then skip it).

use super::{ForceElement, ForceInput, ForceJacobian, ForceOutput, MarkerState, Wrench};
use crate::math::{Rotation3, Vector3};

/// increment of a marker position (m) and rotation (rad): absolute, because world positions
/// grow with the distance run (2 km: an ulp of 4.5e-13 m, so round-off stays below 1e-5 of
/// the difference) while the forces depend on relative positions of a tenth of a millimetre
const DELTA_POSE: f64 = 1e-7;

/// The blocks `∂[F_m; T_m]/∂[δp_k, δθ_k, δv_k, δω_k]` of `element` at `input` into `out`.
/// `n_channels` is the element's channel count (the channels of the perturbed evaluations are
/// discarded). Velocity increments are `√ε · max(|v_i|, 1)` (m/s, rad/s).
pub fn jacobian_by_differences(
    element: &dyn ForceElement,
    input: &ForceInput,
    n_channels: usize,
    out: &mut ForceJacobian,
) {
    let nm = input.markers.len();
    let mut markers: Vec<MarkerState> = input.markers.to_vec();
    let mut w0 = vec![Wrench::default(); nm];
    let mut w1 = vec![Wrench::default(); nm];
    let mut channels = vec![0.0; n_channels];
    let mut z_dot: [f64; 0] = [];
    let mut eval = |markers: &[MarkerState], w: &mut [Wrench]| {
        w.iter_mut().for_each(|x| *x = Wrench::default());
        channels.iter_mut().for_each(|c| *c = 0.0);
        element.compute(
            &ForceInput {
                t: input.t,
                markers,
                z: input.z,
                record: false,
            },
            &mut ForceOutput {
                wrenches: w,
                z_dot: &mut z_dot,
                channels: &mut channels,
            },
        );
    };
    eval(&markers, &mut w0);
    let sqrt_eps = f64::EPSILON.sqrt();
    for k in 0..nm {
        for c in 0..12 {
            let axis = Vector3::ith(c % 3, 1.0);
            let base = &input.markers[k];
            let d = match c / 3 {
                0 => {
                    markers[k].p += axis * DELTA_POSE;
                    DELTA_POSE
                }
                1 => {
                    // a small rotation of the marker in world axes
                    markers[k].rot =
                        Rotation3::from_scaled_axis(axis * DELTA_POSE).matrix() * base.rot;
                    DELTA_POSE
                }
                2 => {
                    let d = sqrt_eps * base.v[c % 3].abs().max(1.0);
                    markers[k].v[c % 3] += d;
                    d
                }
                _ => {
                    let d = sqrt_eps * base.w[c % 3].abs().max(1.0);
                    markers[k].w[c % 3] += d;
                    d
                }
            };
            eval(&markers, &mut w1);
            markers[k] = base.clone();
            for (m, (a, b)) in w0.iter().zip(&w1).enumerate() {
                let blk = &mut out.blocks[m * nm + k];
                for r in 0..3 {
                    blk[r][c] = (b.force[r] - a.force[r]) / d;
                    blk[3 + r][c] = (b.torque[r] - a.torque[r]) / d;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::force::spring_damper::SpringDamper;

    /// the differences reproduce the spring–damper's analytic blocks (its own closed form,
    /// `∂F_b/∂p_b = −k e eᵀ − f (I − e eᵀ)/l − c …`), to the one-sided difference error
    #[test]
    fn differences_match_the_spring_dampers_analytic_jacobian() {
        let sd = SpringDamper {
            markers: [0, 1],
            stiffness: 2.0e5, // N/m
            damping: 3.0e3,   // N s/m
            free_length: 0.4, // m
            preload: 50.0,    // N
        };
        let a = MarkerState {
            p: Vector3::new(0.1, -0.2, 0.05),
            v: Vector3::new(0.3, 0.1, -0.2),
            ..MarkerState::default()
        };
        let b = MarkerState {
            p: Vector3::new(0.45, 0.1, 0.3),
            v: Vector3::new(-0.1, 0.2, 0.4),
            ..MarkerState::default()
        };
        let markers = [a, b];
        let input = ForceInput {
            t: 0.0,
            markers: &markers,
            z: &[],
            record: true,
        };
        let mut exact = vec![[[0.0; 12]; 6]; 4];
        let mut fd = vec![[[0.0; 12]; 6]; 4];
        sd.jacobian(&input, &mut ForceJacobian { blocks: &mut exact });
        jacobian_by_differences(&sd, &input, 2, &mut ForceJacobian { blocks: &mut fd });
        let scale = 2.0e5;
        let mut worst: f64 = 0.0;
        for (e, f) in exact.iter().zip(&fd) {
            for r in 0..3 {
                // translations and velocities (the spring–damper's rotation columns are zero)
                for c in (0..3).chain(6..9) {
                    worst = worst.max((e[r][c] - f[r][c]).abs() / scale);
                }
            }
        }
        // one-sided differences: error ≈ δ |∂²F| / 2 ≈ 1e-7 m · k / l ≈ 1e-7 relative, plus round-off
        assert!(worst < 1e-5, "worst relative difference {worst:e}");
        // rotation of a point-like marker changes nothing
        assert!(fd
            .iter()
            .all(|b| (0..6).all(|r| (3..6).all(|c| b[r][c].abs() < 1e-6))));
    }
}
