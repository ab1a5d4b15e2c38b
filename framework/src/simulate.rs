//! a simulation run: integrate a model over its scenario, sample the channels at the output
//! rate, stream them to CSV, show progress, write plots and the manifest. On failure the data
//! written so far stays on disk and the manifest says where and why the run stopped.

use crate::engine::system::MultibodySystem;
use crate::model::Model;
use crate::output::{channels::Channels, csv::CsvWriter, manifest::Manifest, plot};
use crate::{Error, Result};
use embers_integrators::{by_name, Advance, Integrator, OdeSystem};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of a run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// run directory (created)
    pub out_dir: PathBuf,
    /// show a progress bar on the terminal
    pub progress: bool,
    /// the command line, for the manifest
    pub command: Vec<String>,
    /// continue from `checkpoint.json` in the run directory instead of starting afresh
    pub resume: bool,
    /// threads for the force elements (0 or 1: one); results do not depend on it
    pub threads: usize,
}

/// What `checkpoint.json` holds: enough to continue a run where it stopped.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct RunCheckpoint {
    pub model_sha256: String,
    pub overrides: Vec<String>,
    /// index of the last sample written
    pub sample: usize,
    pub integrator: embers_integrators::Checkpoint,
}

/// What a run produced.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RunSummary {
    pub out_dir: PathBuf,
    pub t_reached: f64,
    pub wall_time_s: f64,
    pub real_time_factor: f64,
    pub samples: usize,
    pub stats: embers_integrators::Stats,
    /// final values of the channels
    pub final_values: Vec<(String, f64)>,
    /// state vector at `t_reached` (a later run can start from it, e.g. path following)
    pub final_state: Vec<f64>,
    /// how the static equilibrium search ended, when the scenario asks for one (as in the
    /// manifest)
    pub static_equilibrium: Option<crate::engine::equilibrium::EquilibriumReport>,
}

/// Recorded time series of a run (kept for plots and for callers).
pub struct Recording {
    pub names: Vec<String>,
    pub t: Vec<f64>,
    /// one vector per channel
    pub values: Vec<Vec<f64>>,
}

/// run `model` and write its outputs into `opts.out_dir`
pub fn run(model: &Model, opts: &RunOptions) -> Result<(RunSummary, Recording)> {
    let dir = &opts.out_dir;
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let channels = Channels::select(model, &model.outputs.channels);
    let mut manifest = Manifest {
        embers_version: env!("CARGO_PKG_VERSION").into(),
        status: "running".into(),
        error: None,
        command: opts.command.clone(),
        model_file: model.file.clone(),
        model_sha256: model.hash.clone(),
        model_name: model.name.clone(),
        overrides: model.overrides.clone(),
        integrator: model.integrator.clone(),
        scenario: model.scenario.clone(),
        outputs: model.outputs.clone(),
        n_bodies: model.bodies.len(),
        n_states: model.dim(),
        t_reached: model.scenario.t_start,
        wall_time_s: 0.0,
        real_time_factor: 0.0,
        samples: 0,
        channels: channels.names.len(),
        integrator_stats: Default::default(),
        model_evaluations: 0,
        static_equilibrium: None,
        files: vec!["timeseries.csv".into(), "channels.csv".into()],
    };
    let mut rec = Recording {
        names: channels.names.clone(),
        t: Vec::new(),
        values: vec![Vec::new(); channels.names.len()],
    };
    let csv_path = dir.join("timeseries.csv");
    let (mut csv, resume_from) = if opts.resume {
        let cp = read_checkpoint(model, dir)?;
        let (w, rows) = CsvWriter::reopen(&csv_path, channels.names.len(), cp.sample + 1)?;
        for r in rows {
            rec.t.push(r[0]);
            for (c, v) in rec.values.iter_mut().zip(&r[1..]) {
                c.push(*v);
            }
        }
        (w, Some(cp))
    } else {
        write_channel_list(dir, &channels)?;
        (CsvWriter::create(&csv_path, &channels.names)?, None)
    };
    manifest.write(dir)?;
    manifest.files.push("checkpoint.json".into());

    let start = Instant::now();
    let mut evaluations = 0u64;
    let result = integrate(
        model,
        &channels,
        &mut csv,
        &mut rec,
        opts.progress,
        start,
        dir,
        resume_from,
        &mut evaluations,
        &mut manifest.static_equilibrium,
        opts.threads,
    );
    csv.flush()?;
    let wall = start.elapsed().as_secs_f64();
    let (t_reached, stats, final_state, err) = match result {
        Ok((t, s, y)) => (t, s, y, None),
        Err((t, s, e)) => (t, s, Vec::new(), Some(e)),
    };
    manifest.t_reached = t_reached;
    manifest.wall_time_s = wall;
    manifest.real_time_factor = (t_reached - model.scenario.t_start) / wall.max(1e-12);
    manifest.samples = rec.t.len();
    manifest.integrator_stats = stats.clone();
    manifest.model_evaluations = evaluations;
    // plots also for a failed run: they show what happened up to the failure
    for p in &model.outputs.plots {
        let sel: Vec<(&str, &[f64])> = rec
            .names
            .iter()
            .zip(&rec.values)
            .filter(|(n, _)| {
                p.channels
                    .iter()
                    .any(|pat| crate::output::glob_match(pat, n))
            })
            .map(|(n, v)| (n.as_str(), v.as_slice()))
            .collect();
        if sel.is_empty() {
            continue;
        }
        let title = p.title.clone().unwrap_or_else(|| model.name.clone());
        if plot::time_plot(&dir.join(&p.file), &title, &rec.t, &sel).is_ok() {
            manifest.files.push(p.file.clone());
        }
    }
    #[cfg(feature = "arrow")]
    if crate::output::arrow::write(
        &dir.join("timeseries.arrow"),
        &rec.names,
        &rec.t,
        &rec.values,
    )
    .is_ok()
    {
        manifest.files.push("timeseries.arrow".into());
    }
    manifest.status = if err.is_some() {
        "failed".into()
    } else {
        "completed".into()
    };
    manifest.error = err.as_ref().map(|e| e.to_string());
    manifest.write(dir)?;
    if let Some(e) = err {
        return Err(e);
    }
    let final_values = rec
        .names
        .iter()
        .zip(&rec.values)
        .map(|(n, v)| (n.clone(), *v.last().unwrap_or(&f64::NAN)))
        .collect();
    Ok((
        RunSummary {
            out_dir: dir.clone(),
            t_reached,
            wall_time_s: wall,
            real_time_factor: manifest.real_time_factor,
            samples: rec.t.len(),
            stats,
            final_values,
            final_state,
            static_equilibrium: manifest.static_equilibrium.clone(),
        },
        rec,
    ))
}

fn read_checkpoint(model: &Model, dir: &Path) -> Result<RunCheckpoint> {
    let path = dir.join("checkpoint.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let cp: RunCheckpoint = serde_json::from_str(&text)
        .map_err(|e| Error::Simulation(format!("{}: {e}", path.display())))?;
    if cp.model_sha256 != model.hash || cp.overrides != model.overrides {
        return Err(Error::Simulation(format!(
            "{}: the model file or the --set overrides changed since the checkpoint; run again without --resume",
            path.display()
        )));
    }
    Ok(cp)
}

fn write_checkpoint(dir: &Path, cp: &RunCheckpoint) -> Result<()> {
    // write then rename: a crash while writing never leaves a broken checkpoint behind
    let tmp = dir.join("checkpoint.json.tmp");
    std::fs::write(
        &tmp,
        serde_json::to_string(cp).expect("checkpoint serialises"),
    )
    .map_err(|e| Error::io(&tmp, e))?;
    std::fs::rename(&tmp, dir.join("checkpoint.json")).map_err(|e| Error::io(dir, e))
}

fn write_channel_list(dir: &Path, ch: &Channels) -> Result<()> {
    let path = dir.join("channels.csv");
    let mut s = String::from("name,unit\ntime,s\n");
    for (n, u) in ch.names.iter().zip(&ch.units) {
        s.push_str(&format!("{n},{u}\n"));
    }
    std::fs::write(&path, s).map_err(|e| Error::io(&path, e))
}

type Failure = (f64, embers_integrators::Stats, Error);

#[allow(clippy::too_many_arguments)]
fn integrate(
    model: &Model,
    channels: &Channels,
    csv: &mut CsvWriter,
    rec: &mut Recording,
    progress: bool,
    start: Instant,
    dir: &Path,
    resume: Option<RunCheckpoint>,
    evaluations: &mut u64,
    equilibrium: &mut Option<crate::engine::equilibrium::EquilibriumReport>,
    threads: usize,
) -> std::result::Result<(f64, embers_integrators::Stats, Vec<f64>), Failure> {
    let sc = &model.scenario;
    let mut sys = MultibodySystem::new(model);
    sys.set_threads(threads)
        .map_err(|e| (sc.t_start, Default::default(), e))?;
    let mut integ: Box<dyn Integrator> =
        by_name(&model.integrator.method, model.integrator.settings()).map_err(|e| {
            (
                sc.t_start,
                Default::default(),
                Error::Simulation(e.to_string()),
            )
        })?;
    let mut y = model.y0.clone();
    if sc.static_equilibrium && resume.is_none() {
        let report = match &model.equilibrium_variant {
            // the equilibrium of the variant (same state layout) starts this model's run
            Some(v) => crate::engine::equilibrium::static_equilibrium(
                &mut MultibodySystem::new(v),
                sc.t_start,
                &mut y,
                &Default::default(),
            ),
            None => crate::engine::equilibrium::static_equilibrium(
                &mut sys,
                sc.t_start,
                &mut y,
                &Default::default(),
            ),
        }
        .map_err(|e| (sc.t_start, Default::default(), e))?;
        *equilibrium = Some(report);
    }
    let mut dydt = vec![0.0; y.len()];
    let mut values = vec![0.0; channels.names.len()];
    let fail = |t: f64, integ: &dyn Integrator, e: String| {
        (t, integ.stats().clone(), Error::Simulation(e))
    };
    integ
        .init(&mut sys, sc.t_start, &y)
        .map_err(|e| fail(sc.t_start, integ.as_ref(), e.to_string()))?;
    let dt = 1.0 / model.outputs.sample_rate;
    let n_samples = ((sc.t_end - sc.t_start) / dt).round() as usize;
    let mut first = 0;
    if let Some(cp) = &resume {
        integ
            .restore(&mut sys, &cp.integrator)
            .map_err(|e| fail(cp.integrator.t, integ.as_ref(), e.to_string()))?;
        y.copy_from_slice(&cp.integrator.y);
        first = cp.sample + 1;
    }
    // a checkpoint every 5 % of the run
    let checkpoint_stride = (n_samples / 20).max(1);
    let bar = progress.then(|| {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:40.cyan/blue} {msg} eta {eta}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let mut t_last = sc.t_start;
    for k in first..=n_samples {
        let t_out = if k == n_samples {
            sc.t_end
        } else {
            sc.t_start + k as f64 * dt
        };
        if k > 0 {
            match integ.advance_to(&mut sys, t_out, &mut y) {
                Ok(Advance::Reached) | Ok(Advance::Root { .. }) => {}
                Err(e) => {
                    if let Some(b) = &bar {
                        b.abandon();
                    }
                    return Err(fail(
                        integ.t(),
                        integ.as_ref(),
                        format!("integration stopped at t = {} s: {e}", integ.t()),
                    ));
                }
            }
        }
        *evaluations = sys.evaluations;
        // evaluate at the sample so that forces, energies and every channel (maps included)
        // belong to this state; the integrator's own evaluations skip what only channels need
        sys.data.record = true;
        let sampled = sys.rhs(t_out, &y, &mut dydt);
        sys.data.record = false;
        if let Err(e) = sampled {
            return Err(fail(t_out, integ.as_ref(), e.to_string()));
        }
        channels.sample(model, &sys.data, &y, &mut values);
        csv.row(t_out, &values)
            .map_err(|e| (t_out, integ.stats().clone(), e))?;
        rec.t.push(t_out);
        for (r, v) in rec.values.iter_mut().zip(&values) {
            r.push(*v);
        }
        t_last = t_out;
        if k % checkpoint_stride == 0 && k < n_samples {
            csv.flush().map_err(|e| (t_out, integ.stats().clone(), e))?;
            let cp = RunCheckpoint {
                model_sha256: model.hash.clone(),
                overrides: model.overrides.clone(),
                sample: k,
                integrator: integ.checkpoint(),
            };
            write_checkpoint(dir, &cp).map_err(|e| (t_out, integ.stats().clone(), e))?;
        }
        if let Some(b) = &bar {
            let frac = (t_out - sc.t_start) / (sc.t_end - sc.t_start);
            let wall = start.elapsed().as_secs_f64().max(1e-9);
            b.set_position((frac * 1000.0) as u64);
            b.set_message(format!(
                "t = {t_out:.3} s  rtf {:.3}",
                (t_out - sc.t_start) / wall
            ));
        }
    }
    if let Some(b) = &bar {
        b.finish();
    }
    Ok((t_last, integ.stats().clone(), y))
}
