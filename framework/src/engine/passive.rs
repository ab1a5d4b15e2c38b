//! stage 2: force elements. Gather each element's marker states, evaluate it, move its
//! marker wrenches to the owning bodies' origins, collect internal-state rates and energy.
//!
//! The elements are independent: with a thread pool they are evaluated in parallel (each
//! writes only its own slots of [`Data`]), then their wrenches are summed on the bodies in
//! element order on one thread — so the result is bit-identical whatever the thread count.

use super::Data;
use crate::force::{evaluate, Energy, ForceInput, ForceOutput, MarkerState, Wrench};
use crate::model::{ForceEntry, Model, Owner};
use crate::Error;
use rayon::prelude::*;

#[allow(clippy::too_many_arguments)]
fn evaluate_one(
    f: &ForceEntry,
    t: f64,
    record: bool,
    markers: &[MarkerState],
    z: &[f64],
    slots: &mut Vec<MarkerState>,
    wrenches: &mut [Wrench],
    channels: &mut [f64],
    z_dot: &mut [f64],
) -> Result<Energy, Error> {
    for (slot, &m) in slots.iter_mut().zip(f.element.markers()) {
        *slot = markers[m].clone();
    }
    let nz = f.element.n_states();
    let input = ForceInput {
        t,
        markers: slots,
        z: &z[f.z_off..f.z_off + nz],
        record,
    };
    let mut out = ForceOutput {
        wrenches,
        z_dot,
        channels,
    };
    evaluate(&f.name, f.element.as_ref(), &input, &mut out).map_err(Error::Simulation)
}

/// evaluate every force element; `z` internal states, `z_dot` their rates (written).
/// With `skip_analytic`, elements that provide analytic jacobians are left out (for the
/// finite-difference part of the jacobian). With a `pool`, the elements run in parallel.
pub fn forces(
    model: &Model,
    data: &mut Data,
    z: &[f64],
    z_dot: &mut [f64],
    skip_analytic: bool,
    pool: Option<&rayon::ThreadPool>,
) -> Result<(), Error> {
    for w in data.applied.iter_mut() {
        *w = Wrench::default();
    }
    for fd in data.flex.iter_mut().flatten() {
        fd.applied.iter_mut().for_each(|x| *x = 0.0);
    }
    let (t, record) = (data.t, data.record);
    let markers = &data.markers;
    let analytic = |f: &ForceEntry| model.force_is_analytic(f);
    let skip = |f: &ForceEntry| skip_analytic && analytic(f);
    let work = |(((((f, slots), wr), ch), zd), en): (
        (
            (
                ((&ForceEntry, &mut Vec<MarkerState>), &mut Vec<Wrench>),
                &mut Vec<f64>,
            ),
            &mut Vec<f64>,
        ),
        &mut Energy,
    )|
     -> Result<(), Error> {
        if skip(f) {
            *en = Energy::default();
            return Ok(());
        }
        *en = evaluate_one(f, t, record, markers, z, slots, wr, ch, zd)?;
        Ok(())
    };
    match pool {
        Some(pool) => pool.install(|| {
            model
                .forces
                .par_iter()
                .zip(data.force_markers.par_iter_mut())
                .zip(data.force_wrenches.par_iter_mut())
                .zip(data.force_channels.par_iter_mut())
                .zip(data.force_zdot.par_iter_mut())
                .zip(data.force_energy.par_iter_mut())
                .with_max_len(1)
                .try_for_each(work)
        })?,
        None => model
            .forces
            .iter()
            .zip(data.force_markers.iter_mut())
            .zip(data.force_wrenches.iter_mut())
            .zip(data.force_channels.iter_mut())
            .zip(data.force_zdot.iter_mut())
            .zip(data.force_energy.iter_mut())
            .try_for_each(work)?,
    }
    for (fi, f) in model.forces.iter().enumerate() {
        if skip(f) {
            continue;
        }
        let nz = f.element.n_states();
        z_dot[f.z_off..f.z_off + nz].copy_from_slice(&data.force_zdot[fi]);
        for (w, &m) in data.force_wrenches[fi].iter().zip(f.element.markers()) {
            if let Owner::Body(b) = model.markers[m].owner {
                let lever = data.markers[m].p - data.bodies[b].r;
                let acc = &mut data.applied[b];
                acc.force += w.force;
                acc.torque += w.torque + lever.cross(&w.force);
                if let (Some(ml), Some(fd)) = (&data.marker_flex[m], data.flex[b].as_mut()) {
                    // virtual work on the own coordinates: F·∂v/∂u_j + T·∂ω/∂u_j
                    let rt = data.bodies[b].rot.transpose();
                    let (fb, tb) = (rt * w.force, rt * w.torque);
                    for (j, a) in fd.applied.iter_mut().enumerate() {
                        *a += fb.dot(&ml.jv[j]) + tb.dot(&ml.jw[j]);
                    }
                }
            }
        }
    }
    Ok(())
}
