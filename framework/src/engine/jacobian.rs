//! the jacobian `∂f/∂y` for the implicit integrators: coloured finite differences of the
//! right-hand side *without* the force elements that provide analytic derivatives, plus their
//! analytic blocks mapped through the marker jacobians and the mass matrix,
//! `Δ(∂v̇/∂y) = M⁻¹ Σ_m J_mᵀ Σ_k (∂W_m/∂x_k)(∂x_k/∂y)` (the usual stiffness/damping assembly of
//! implicit multibody codes, e.g. Chrono's `KRMmatrices`).
//!
//! The analytic part keeps the stiffness and damping of the elements (`∂W/∂p`, `∂W/∂v`) and
//! leaves out the geometric terms — the change of the marker jacobians and of the mass matrix
//! with the positions multiplied by these elements' forces. So the result is exact for elements
//! at zero force or on translational joints, and an approximation otherwise, which the
//! integrators' Newton iterations tolerate (they re-evaluate the residual exactly). Elements
//! that are expensive to evaluate (contact) gain most: they are evaluated once per jacobian
//! instead of once per colour.

use super::dynamics::cholesky_back_solve;
use super::system::MultibodySystem;
use crate::force::{ForceInput, ForceJacobian};
use crate::joint::Rotation;
use crate::math::Vector3;
use crate::model::Owner;
use embers_integrators::{IntegratorError, OdeSystem, Stats};

/// the right-hand side without the analytic elements, for the finite-difference part
struct WithoutAnalytic<'s, 'm>(&'s mut MultibodySystem<'m>);

impl OdeSystem for WithoutAnalytic<'_, '_> {
    fn dim(&self) -> usize {
        self.0.model.dim()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), IntegratorError> {
        self.0
            .evaluate_with(t, y, dydt, true)
            .map_err(|e| IntegratorError::System(e.to_string()))
    }
}

/// value index of entry (row, col) in the CSC pattern
fn entry(sp: &embers_integrators::Sparsity, row: usize, col: usize) -> Option<usize> {
    let rows = sp.col(col);
    rows.binary_search(&row).ok().map(|i| sp.col_ptr[col] + i)
}

/// `values` ← the jacobian at (t, y); false when no element is analytic (the integrator then
/// uses plain coloured differences)
pub fn compute(
    sys: &mut MultibodySystem,
    t: f64,
    y: &[f64],
    values: &mut [f64],
) -> Result<bool, IntegratorError> {
    let model = sys.model;
    let analytic: Vec<usize> = (0..model.forces.len())
        .filter(|&i| model.force_is_analytic(&model.forces[i]))
        .collect();
    if analytic.is_empty() {
        return Ok(false);
    }
    let n = model.dim();
    let mut fd = sys.fd.take().unwrap_or_else(|| {
        embers_integrators::jacobian::FdJacobian::new(sys.sparsity().clone(), 1.0)
    });
    let mut f0 = std::mem::take(&mut sys.scratch_f0);
    f0.resize(n, 0.0);
    let mut stats = Stats::default();
    let r = (|| {
        WithoutAnalytic(sys).rhs(t, y, &mut f0)?;
        fd.compute(&mut WithoutAnalytic(sys), t, y, &f0, values, &mut stats)?;
        // the full evaluation leaves kinematics, marker states and the factored mass matrix
        sys.evaluate_with(t, y, &mut f0, false)
            .map_err(|e| IntegratorError::System(e.to_string()))?;
        add_analytic(sys, &analytic, y, values);
        Ok(true)
    })();
    sys.evaluations_fd += stats.rhs_evals;
    sys.fd = Some(fd);
    sys.scratch_f0 = f0;
    r
}

fn add_analytic(sys: &mut MultibodySystem, analytic: &[usize], y: &[f64], values: &mut [f64]) {
    let model = sys.model;
    let nq = model.n_q;
    let data = &sys.data;
    let sp = sys.sparsity();
    let mut dh = vec![0.0; model.n_v];
    for &fi in analytic {
        let f = &model.forces[fi];
        let ids = f.element.markers();
        let nm = ids.len();
        let mut blocks = vec![[[0.0; 12]; 6]; nm * nm];
        let mut dx = vec![[0.0f64; 12]; nm];
        let input = ForceInput {
            t: data.t,
            markers: &data.force_markers[fi],
            z: &[],
            record: false,
        };
        f.element.jacobian(
            &input,
            &mut ForceJacobian {
                blocks: &mut blocks,
            },
        );
        // the columns: positions and velocities of every joint above each marker's body
        let mut cols: Vec<(usize, bool, usize, Vector3<f64>)> = Vec::new(); // (column, is_velocity, v index, tangent weight)
        let mut seen = std::collections::BTreeSet::new();
        for &mk in ids {
            let Owner::Body(b) = model.markers[mk].owner else {
                continue;
            };
            for &k in &model.bodies[b].ancestors {
                if !seen.insert(k) {
                    continue;
                }
                let (ob, local) = sys.v_owner[k];
                let be = &model.bodies[ob];
                let spec = &be.joint.spec;
                let nt = spec.translations.len();
                cols.push((nq + k, true, k, Vector3::zeros()));
                match (&spec.rotation, local >= nt) {
                    (Rotation::Quaternion, true) => {
                        // δθ_C = 2 (w δu − δw u − u × δu) for q = (w, u): weights of the 4 components
                        let q = &y[be.q_off + nt..be.q_off + nt + 4];
                        let (w, u) = (q[0], Vector3::new(q[1], q[2], q[3]));
                        let r = local - nt;
                        let mut wts = [0.0; 4];
                        wts[0] = -2.0 * u[r];
                        for j in 0..3 {
                            let e = crate::math::unit(j);
                            wts[j + 1] = 2.0 * (w * e - u.cross(&e))[r];
                        }
                        for (j, wt) in wts.iter().enumerate() {
                            cols.push((be.q_off + nt + j, false, k, Vector3::new(*wt, 0.0, 0.0)));
                        }
                    }
                    _ => cols.push((be.q_off + local, false, k, Vector3::new(1.0, 0.0, 0.0))),
                }
            }
        }
        // group the quaternion columns: the same q column gets contributions from 3 tangent dofs
        cols.sort_by_key(|c| (c.0, c.2));
        let mut i = 0;
        while i < cols.len() {
            let col = cols[i].0;
            let is_v = cols[i].1;
            dh.iter_mut().for_each(|x| *x = 0.0);
            // δx_k for every marker k from this column
            dx.iter_mut().for_each(|x| *x = [0.0; 12]);
            while i < cols.len() && cols[i].0 == col {
                let (_, _, vk, wt) = cols[i];
                let weight = if is_v { 1.0 } else { wt.x };
                for (kk, &mk) in ids.iter().enumerate() {
                    let Owner::Body(b) = model.markers[mk].owner else {
                        continue;
                    };
                    let Some(a) = model.bodies[b].ancestors.iter().position(|&x| x == vk) else {
                        continue;
                    };
                    let bk = &data.bodies[b];
                    let jw = bk.jw[a];
                    let jp = bk.jv[a] + jw.cross(&(data.markers[mk].p - bk.r));
                    let off = if is_v { 6 } else { 0 };
                    for r in 0..3 {
                        dx[kk][off + r] += weight * jp[r];
                        dx[kk][off + 3 + r] += weight * jw[r];
                    }
                }
                i += 1;
            }
            // δW_m and δh = Σ_m J_mᵀ δW_m
            for (m, &mk) in ids.iter().enumerate() {
                let Owner::Body(b) = model.markers[mk].owner else {
                    continue;
                };
                let mut dwm = [0.0f64; 6];
                for (kk, dxk) in dx.iter().enumerate() {
                    let blk = &blocks[m * nm + kk];
                    for r in 0..6 {
                        dwm[r] += (0..12).map(|c| blk[r][c] * dxk[c]).sum::<f64>();
                    }
                }
                let df = Vector3::new(dwm[0], dwm[1], dwm[2]);
                let dt = Vector3::new(dwm[3], dwm[4], dwm[5]);
                let bk = &data.bodies[b];
                let lever = data.markers[mk].p - bk.r;
                for (a, &vk) in model.bodies[b].ancestors.iter().enumerate() {
                    let jp = bk.jv[a] + bk.jw[a].cross(&lever);
                    dh[vk] += jp.dot(&df) + bk.jw[a].dot(&dt);
                }
            }
            // δv̇ = M⁻¹ δh per component, into the column
            for (ci, comp) in model.components.iter().enumerate() {
                let seg = &mut dh[comp.v_start..comp.v_end];
                if seg.iter().all(|x| *x == 0.0) {
                    continue;
                }
                cholesky_back_solve(comp.v_end - comp.v_start, &data.components[ci].mass, seg);
                for (j, val) in seg.iter().enumerate() {
                    if *val != 0.0 {
                        if let Some(e) = entry(sp, nq + comp.v_start + j, col) {
                            values[e] += val;
                        }
                    }
                }
            }
        }
    }
}
