//! Handler of the `embers stability` command: the critical (hunting) speed of a vehicle model,
//! linear (eigenvalues of the linearised model about the steady-rolling equilibrium, per speed,
//! and a bisection for the speed at which the least-damped mode becomes unstable) or nonlinear
//! (a decelerating run from a hunting state, or constant-speed runs: the limit-cycle amplitude of
//! the lateral displacement of wheelset 1 against speed). docs/stability.md.
//!
//! The model must expose the parameters `speed_kmh` (the running speed), `accel` (acceleration
//! of the moving vehicle frame), `kick` (a lateral force pulse on wheelset 1) and
//! `irregularity_scale` (0: ideal track), as models/coach/*.yaml do; they are set through the
//! same `--set` overrides as `embers run`.

use super::stability;
use embers_framework::engine::equilibrium::{static_equilibrium, EquilibriumOptions};
use embers_framework::engine::system::MultibodySystem;
use embers_framework::model::registry::Registry;
use embers_framework::model::Model;
use embers_framework::simulate::Recording;
use plotters::prelude::*;
use std::io::Write;
use std::path::{Path, PathBuf};

/// `embers stability`.
#[derive(Debug, Clone, clap::Args)]
pub struct StabilityArgs {
    /// Model file (YAML) with the parameters speed_kmh, accel, kick, irregularity_scale.
    pub model: PathBuf,
    /// eigen (linear: eigenvalues per speed, bisection), ramp (decelerating run),
    /// bifurcation (constant-speed runs).
    #[arg(long, default_value = "eigen")]
    pub method: String,
    /// Speeds [km/h] for eigen and bifurcation: `START:STOP:STEP` (STOP included) or a list
    /// `100,150,200`.
    #[arg(long, allow_hyphen_values = true)]
    pub speeds: Option<String>,
    /// ramp: start speed [km/h].
    #[arg(long, allow_hyphen_values = true)]
    pub from: Option<f64>,
    /// ramp: end speed [km/h].
    #[arg(long, allow_hyphen_values = true)]
    pub to: Option<f64>,
    /// ramp: deceleration [m/s²].
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
    pub decel: f64,
    /// ramp and bifurcation: lateral force pulse on wheelset 1 at 0.1–0.2 s [N] (parameter `kick`).
    #[arg(long, default_value_t = 20000.0, allow_hyphen_values = true)]
    pub kick: f64,
    /// bifurcation: duration of each constant-speed run [s].
    #[arg(long, default_value_t = 5.0, allow_hyphen_values = true)]
    pub duration: f64,
    /// ramp and bifurcation: window of the amplitude max |y| [s].
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub window: f64,
    /// ramp and bifurcation --follow: amplitude below which the limit cycle has died out [mm].
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
    pub threshold: f64,
    /// bifurcation: path following. The speeds run from the highest down; the first starts from
    /// the kick, every further one from the previous run's final state (its deviation from the
    /// steady rolling carried onto the steady rolling at the new speed), so the limit-cycle
    /// branch is followed down to where it ends: the nonlinear critical speed.
    #[arg(long)]
    pub follow: bool,
    /// ramp and bifurcation: the lateral displacement channel recorded.
    #[arg(long, default_value = "ws1.q.ty")]
    pub channel: String,
    /// eigen: bisection tolerance on the critical speed [km/h].
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
    pub tol: f64,
    /// Set `tangential: kalker_linear` on every wheel_rail_contact element (the standard
    /// practice for a linear stability analysis).
    #[arg(long)]
    pub linear_contact: bool,
    /// Override a model value, e.g. `parameters.mu=0.2` (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Output directory (PNG, CSV, manifest.json).
    #[arg(long, default_value = "stability_out")]
    pub out: PathBuf,
    /// Machine-readable results on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Parse `START:STOP:STEP` (STOP included when reached within round-off) or a comma list of
/// speeds [km/h]; every speed must be positive and finite.
pub fn parse_speeds(s: &str) -> anyhow::Result<Vec<f64>> {
    let s = s.trim();
    let num = |t: &str| -> anyhow::Result<f64> {
        t.trim()
            .parse::<f64>()
            .map_err(|_| anyhow::anyhow!("--speeds `{s}`: `{}` is not a number", t.trim()))
    };
    let v: Vec<f64> = if s.contains(':') {
        let p: Vec<&str> = s.split(':').collect();
        if p.len() != 3 {
            anyhow::bail!("--speeds `{s}`: expected START:STOP:STEP or a list a,b,c");
        }
        let (a, b, h) = (num(p[0])?, num(p[1])?, num(p[2])?);
        if !(h.is_finite() && h != 0.0) {
            anyhow::bail!("--speeds `{s}`: the step must be non-zero");
        }
        let h = if b >= a { h.abs() } else { -h.abs() };
        let n = ((b - a) / h + 1e-9).floor();
        if !(n.is_finite() && n < 1e5) {
            anyhow::bail!("--speeds `{s}`: too many speeds");
        }
        (0..=n as usize).map(|k| a + k as f64 * h).collect()
    } else {
        s.split(',')
            .filter(|t| !t.trim().is_empty())
            .map(num)
            .collect::<anyhow::Result<_>>()?
    };
    if v.is_empty() {
        anyhow::bail!("--speeds `{s}`: no speeds given");
    }
    if let Some(x) = v.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
        anyhow::bail!("--speeds `{s}`: speed {x} km/h — every speed must be positive");
    }
    Ok(v)
}

/// The model file's tree as JSON (before overrides and substitution).
fn model_tree(path: &Path) -> anyhow::Result<serde_json::Value> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow::anyhow!("cannot read '{}': {e}", path.display()))?;
    let root = embers_framework::model::node::parse(&text)
        .map_err(|(p, m)| anyhow::anyhow!("{}:{}:{}: {m}", path.display(), p.line, p.column))?;
    Ok(root.to_json())
}

/// Names of the `wheel_rail_contact` elements of a model tree (for `--linear-contact`).
fn contact_names(tree: &serde_json::Value) -> Vec<String> {
    tree["forces"]
        .as_array()
        .map(|f| {
            f.iter()
                .filter(|e| e["type"].as_str() == Some("wheel_rail_contact"))
                .filter_map(|e| e["name"].as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default()
}

/// What the runs of one command share: model file, user overrides (with the linear-contact
/// overrides), registry.
struct Setup {
    model: PathBuf,
    user: Vec<String>,
    registry: Registry,
    /// the file has an `outputs:` / `scenario:` mapping (a `--set` inside it needs it)
    has_outputs: bool,
    has_scenario: bool,
}

impl Setup {
    fn new(a: &StabilityArgs) -> anyhow::Result<Self> {
        let mut user = a.set.clone();
        let tree = model_tree(&a.model)?;
        if a.linear_contact {
            let names = contact_names(&tree);
            if names.is_empty() {
                anyhow::bail!(
                    "--linear-contact: no wheel_rail_contact element in '{}'",
                    a.model.display()
                );
            }
            user.extend(
                names
                    .iter()
                    .map(|n| format!("forces.{n}.tangential=kalker_linear")),
            );
        }
        Ok(Self {
            model: a.model.clone(),
            user,
            registry: Registry::builtin(),
            has_outputs: tree["outputs"].is_object(),
            has_scenario: tree["scenario"].is_object(),
        })
    }

    /// Load the model with `base` overrides (speed, ...) followed by the user's.
    fn load(&self, base: &[String]) -> embers_framework::Result<Model> {
        self.load_with(base, &[])
    }

    /// Load with `base`, then the user's overrides, then `last`.
    fn load_with(&self, base: &[String], last: &[String]) -> embers_framework::Result<Model> {
        let ov: Vec<String> = base.iter().chain(&self.user).chain(last).cloned().collect();
        embers_framework::model::load(&self.model, &ov, &self.registry)
    }

    /// Model on the ideal track at `kmh` and its steady-rolling equilibrium at t = 0.
    fn steady(&self, kmh: f64) -> embers_framework::Result<(Model, Vec<f64>)> {
        let model = self.load(&[
            format!("parameters.speed_kmh={kmh}"),
            "parameters.irregularity_scale=0".into(),
            "parameters.accel=0".into(),
            "parameters.kick=0".into(),
        ])?;
        let mut sys = MultibodySystem::new(&model);
        let mut y = model.y0.clone();
        static_equilibrium(&mut sys, 0.0, &mut y, &EquilibriumOptions::default())?;
        Ok((model, y))
    }
}

/// Least-damped mode at one speed.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct SpeedMode {
    pub speed_kmh: f64,
    pub real_part: f64,
    pub frequency_hz: f64,
    pub damping_ratio: f64,
}

/// Results of `--method eigen`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct EigenResult {
    pub modes: Vec<SpeedMode>,
    pub critical_speed_kmh: Option<f64>,
    pub note: Option<String>,
}

/// Results of `--method ramp`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RampResult {
    /// speed [km/h] at each sample
    pub speed_kmh: Vec<f64>,
    /// lateral displacement [mm]
    pub y_mm: Vec<f64>,
    /// amplitude max |y| over the sliding window [mm]
    pub amplitude_mm: Vec<f64>,
    pub critical_speed_kmh: Option<f64>,
    pub note: Option<String>,
}

/// Results of `--method bifurcation`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BifurcationResult {
    /// in the order run (descending with `--follow`)
    pub speed_kmh: Vec<f64>,
    /// max |y| over the last window of each run [mm]; NaN where the run stopped
    pub amplitude_mm: Vec<f64>,
    /// that amplitude over the one of the window before it [-]: about 1 on a limit cycle, below
    /// [`SETTLED`] for a motion still decaying (NaN where the run is shorter than two windows)
    pub trend: Vec<f64>,
    /// the runs that stopped: (speed [km/h], why); the set goes on without them
    pub failed: Vec<(f64, String)>,
    /// `--follow`: the lowest speed of the followed branch still above `--threshold` [km/h] and
    /// not decaying (the nonlinear critical speed lies between it and the next lower speed run)
    pub lowest_cycle_kmh: Option<f64>,
    pub note: Option<String>,
}

/// Results of one `embers stability` command.
#[derive(Debug, Clone, serde::Serialize)]
#[serde(untagged)]
pub enum StabilityResult {
    Eigen(EigenResult),
    Ramp(RampResult),
    Bifurcation(BifurcationResult),
}

fn positive(name: &str, v: f64) -> anyhow::Result<()> {
    if !(v.is_finite() && v > 0.0) {
        anyhow::bail!("{name} = {v}: must be positive");
    }
    Ok(())
}

/// Check the arguments of `a` (no model is loaded).
pub fn validate(a: &StabilityArgs) -> anyhow::Result<()> {
    match a.method.as_str() {
        "eigen" | "bifurcation" => {
            let s = a.speeds.as_deref().ok_or_else(|| {
                anyhow::anyhow!("--method {} needs --speeds (e.g. 50:300:10)", a.method)
            })?;
            parse_speeds(s)?;
            if a.method == "eigen" {
                positive("--tol", a.tol)?;
            } else {
                positive("--duration", a.duration)?;
                positive("--threshold", a.threshold)?;
                positive("--window", a.window)?;
                if a.window > a.duration {
                    anyhow::bail!(
                        "--window = {} s is longer than --duration = {} s",
                        a.window,
                        a.duration
                    );
                }
            }
        }
        "ramp" => {
            let from = a
                .from
                .ok_or_else(|| anyhow::anyhow!("--method ramp needs --from (km/h)"))?;
            let to =
                a.to.ok_or_else(|| anyhow::anyhow!("--method ramp needs --to (km/h)"))?;
            positive("--from", from)?;
            positive("--to", to)?;
            if from <= to {
                anyhow::bail!(
                    "--from = {from} km/h must be above --to = {to} km/h (the ramp decelerates)"
                );
            }
            positive("--decel", a.decel)?;
            positive("--window", a.window)?;
            positive("--threshold", a.threshold)?;
        }
        m => anyhow::bail!("--method `{m}`: unknown (eigen, ramp or bifurcation)"),
    }
    if a.follow && a.method != "bifurcation" {
        anyhow::bail!("--follow is for --method bifurcation");
    }
    Ok(())
}

/// Compute the results of `a` (tables, no files).
pub fn compute(a: &StabilityArgs) -> anyhow::Result<StabilityResult> {
    validate(a)?;
    let setup = Setup::new(a)?;
    Ok(match a.method.as_str() {
        "eigen" => StabilityResult::Eigen(eigen(a, &setup)?),
        "ramp" => StabilityResult::Ramp(ramp(a, &setup)?),
        _ => StabilityResult::Bifurcation(bifurcation(a, &setup)?),
    })
}

fn eigen(a: &StabilityArgs, setup: &Setup) -> anyhow::Result<EigenResult> {
    let speeds = parse_speeds(a.speeds.as_deref().unwrap_or_default())?;
    let mut modes = Vec::with_capacity(speeds.len());
    for &v in &speeds {
        let (model, y) = setup
            .steady(v)
            .map_err(|e| anyhow::anyhow!("at {v} km/h: {e}"))?;
        let mut sys = MultibodySystem::new(&model);
        let m =
            stability::modes(&mut sys, 0.0, &y).map_err(|e| anyhow::anyhow!("at {v} km/h: {e}"))?;
        let first = m.first().ok_or_else(|| {
            anyhow::anyhow!("at {v} km/h: the linearised system has only rigid-body modes")
        })?;
        modes.push(SpeedMode {
            speed_kmh: v,
            real_part: first.eigenvalue.re,
            frequency_hz: first.frequency_hz(),
            damping_ratio: first.damping_ratio,
        });
    }
    // bracket: the last stable speed below the first unstable one (ascending order)
    let mut sorted = modes.clone();
    sorted.sort_by(|p, q| p.speed_kmh.total_cmp(&q.speed_kmh));
    let first_unstable = sorted.iter().position(|m| m.real_part >= 0.0);
    let (critical, note) = match first_unstable {
        None => (
            None,
            Some(format!(
                "stable at every speed up to {} km/h",
                sorted.last().map_or(0.0, |m| m.speed_kmh)
            )),
        ),
        Some(0) => (
            None,
            Some(format!(
                "unstable already at the lowest speed {} km/h",
                sorted[0].speed_kmh
            )),
        ),
        Some(i) => {
            let (lo, hi) = (sorted[i - 1].speed_kmh, sorted[i].speed_kmh);
            let vc = stability::critical_speed_linear(
                |v| setup.steady(v * 3.6),
                lo / 3.6,
                hi / 3.6,
                a.tol / 3.6,
            )
            .map_err(|e| anyhow::anyhow!("bisection between {lo} and {hi} km/h: {e}"))?;
            (Some(vc * 3.6), None)
        }
    };
    Ok(EigenResult {
        modes,
        critical_speed_kmh: critical,
        note,
    })
}

/// The values of `channel` in a recording.
fn channel_of<'r>(rec: &'r Recording, channel: &str) -> anyhow::Result<&'r [f64]> {
    let k = rec.names.iter().position(|n| n == channel).ok_or_else(|| {
        anyhow::anyhow!("channel `{channel}` not recorded (give another with --channel)")
    })?;
    Ok(&rec.values[k])
}

/// The longitudinal velocity channel of the body whose lateral displacement is `channel`
/// (`ws1.q.ty` → `ws1.v.tx`): relative to the moving frame, when the body has that coordinate.
fn longitudinal_velocity_channel(channel: &str) -> Option<String> {
    channel
        .split_once(".q.")
        .map(|(body, _)| format!("{body}.v.tx"))
}

/// Overrides of a time run: recording only `channels`, no plots of the model file.
fn run_overrides(
    a: &StabilityArgs,
    setup: &Setup,
    kmh: f64,
    accel: f64,
    t_end: f64,
    channels: &[&str],
) -> Vec<String> {
    let list = channels
        .iter()
        .map(|c| serde_json::Value::from(*c).to_string())
        .collect::<Vec<_>>()
        .join(", ");
    let mut o = vec![
        format!("parameters.speed_kmh={kmh}"),
        format!("parameters.accel={accel}"),
        format!("parameters.kick={}", a.kick),
        "parameters.irregularity_scale=0".into(),
    ];
    if setup.has_scenario {
        o.push(format!("scenario.t_end={t_end}"));
    } else {
        o.push(format!("scenario={{t_end: {t_end}}}"));
    }
    if setup.has_outputs {
        o.push(format!("outputs.channels=[{list}]"));
        o.push("outputs.plots=[]".into());
    } else {
        o.push(format!("outputs={{channels: [{list}]}}"));
    }
    o
}

/// max |y| over the window [t − w/2, t + w/2] at every sample (clipped at the ends).
fn sliding_amplitude(t: &[f64], y: &[f64], w: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(t.len());
    let (mut lo, mut hi) = (0usize, 0usize);
    for i in 0..t.len() {
        while t[lo] < t[i] - 0.5 * w {
            lo += 1;
        }
        while hi + 1 < t.len() && t[hi + 1] <= t[i] + 0.5 * w {
            hi += 1;
        }
        out.push(y[lo..=hi].iter().fold(0.0f64, |m, v| m.max(v.abs())));
    }
    out
}

/// The kick ends at 0.2 s; amplitudes of windows that start before it has had one second to
/// decay are not used for the critical speed.
const SETTLE_T: f64 = 1.2;

fn ramp(a: &StabilityArgs, setup: &Setup) -> anyhow::Result<RampResult> {
    let (from, to) = (a.from.unwrap_or_default(), a.to.unwrap_or_default());
    let t_end = (from - to) / 3.6 / a.decel;
    let vx_channel = longitudinal_velocity_channel(&a.channel);
    let mut channels = vec![a.channel.as_str()];
    channels.extend(vx_channel.as_deref());
    let base = run_overrides(a, setup, from, -a.decel, t_end, &channels);
    let mut model = setup.load(&base)?;
    if model.scenario.static_equilibrium {
        // a decelerating vehicle has no static equilibrium (its wheels' spin must slow down, its
        // bodies lean on the longitudinal creep forces): the run starts from the steady rolling
        // at the start speed, the user's own equilibrium overrides kept
        let mut eq: Vec<String> = model
            .scenario
            .equilibrium_overrides
            .iter()
            .map(|o| serde_json::Value::from(o.as_str()).to_string()) // a JSON string is YAML
            .collect();
        eq.push("\"parameters.accel=0\"".into());
        let last = [format!(
            "scenario.equilibrium_overrides=[{}]",
            eq.join(", ")
        )];
        model = setup.load_with(&base, &last)?;
    }
    let dir = a.out.join("ramp_run");
    let opts = embers_framework::simulate::RunOptions {
        out_dir: dir.clone(),
        ..Default::default()
    };
    let (_, rec) = embers_framework::simulate::run(&model, &opts)
        .map_err(|e| anyhow::anyhow!("run in '{}': {e}", dir.display()))?;
    let (t, y) = (&rec.t, channel_of(&rec, &a.channel)?);
    // the speed of the body itself: the frame's plus its own longitudinal velocity in the frame,
    // which it is only for a body jointed to a moving frame (not to a bogie). A vehicle that only
    // rolls on its wheels is not slowed down by the frame: without a force that decelerates it,
    // e.g. `gravity` with g_x = accel, it coasts on at the start speed.
    let on_frame = |c: &str| {
        let body = c.split_once(".v.").map_or(c, |(b, _)| b);
        model.bodies.iter().any(|b| {
            b.name == body
                && matches!(b.joint.parent, embers_framework::model::Owner::Frame(k) if k > 0)
        })
    };
    let vx: Option<(&str, &[f64])> = vx_channel
        .as_deref()
        .filter(|c| on_frame(c))
        .and_then(|c| Some((c, channel_of(&rec, c).ok()?)));
    let speed: Vec<f64> = t
        .iter()
        .enumerate()
        .map(|(i, t)| from - 3.6 * a.decel * t + vx.map_or(0.0, |(_, v)| 3.6 * v[i]))
        .collect();
    if let (Some(&v_end), Some((c, _))) = (speed.last(), vx) {
        if v_end - to > 0.25 * (from - to) {
            anyhow::bail!(
                "the vehicle did not follow its decelerating frame: with `{c}` it runs at \
                 {v_end:.1} km/h at the end of the ramp to {to} km/h. Its longitudinal motion has \
                 nothing that slows it down; apply the deceleration to the bodies, e.g. a \
                 `gravity` element with g = [accel, 0, -g] (as in models/coach/)"
            );
        }
    }
    let amp = sliding_amplitude(t, y, a.window);
    let thr = a.threshold * 1e-3;
    let usable = |i: usize| t[i] - 0.5 * a.window >= SETTLE_T;
    let last_above = (0..t.len()).rev().find(|&i| usable(i) && amp[i] >= thr);
    let any_usable = (0..t.len()).any(usable);
    let (critical, note) = match last_above {
        _ if !any_usable => (
            None,
            Some("ramp too short: no window after the kick has decayed".into()),
        ),
        None => (
            None,
            Some(format!(
                "no limit cycle above {} mm after the kick: stable at {from} km/h",
                a.threshold
            )),
        ),
        Some(i) if i + 1 == t.len() => (
            None,
            Some(format!(
                "still oscillating above {} mm at {to} km/h",
                a.threshold
            )),
        ),
        Some(i) => (Some(0.5 * (speed[i] + speed[i + 1])), None),
    };
    Ok(RampResult {
        speed_kmh: speed,
        y_mm: y.iter().map(|v| v * 1e3).collect(),
        amplitude_mm: amp.iter().map(|v| v * 1e3).collect(),
        critical_speed_kmh: critical,
        note,
    })
}

/// A run's amplitude counts as a limit cycle only when it has settled: its last window's max |y|
/// is at least this fraction of the window's before (a slowly decaying motion is not a cycle).
pub const SETTLED: f64 = 0.95;

/// max |y| over the last `w` seconds of a run, and its ratio to the max over the `w` seconds
/// before them (NaN when the run is shorter than 2w)
fn last_window_max(t: &[f64], y: &[f64], w: f64) -> (f64, f64) {
    let t_last = t.last().copied().unwrap_or(0.0);
    let t0 = t.first().copied().unwrap_or(0.0);
    let max_in = |a: f64, b: f64| {
        t.iter()
            .zip(y)
            .filter(|(t, _)| **t >= a && **t <= b)
            .fold(0.0f64, |m, (_, y)| m.max(y.abs()))
    };
    let last = max_in(t_last - w, t_last);
    let trend = if t_last - 2.0 * w >= t0 {
        let before = max_in(t_last - 2.0 * w, t_last - w);
        if before > 0.0 {
            last / before
        } else {
            f64::NAN
        }
    } else {
        f64::NAN
    };
    (last, trend)
}

/// The follow state: a run's final state and the steady rolling it deviates from.
type FollowState = (Vec<f64>, Vec<f64>);

/// One constant-speed run of a bifurcation set at `v` km/h, from the kick or (`from`) from a
/// previous run's final state: (amplitude [m], trend, its follow state when `a.follow`).
fn bifurcation_run(
    a: &StabilityArgs,
    setup: &Setup,
    v: f64,
    from: Option<&FollowState>,
) -> anyhow::Result<(f64, f64, Option<FollowState>)> {
    let mut o = run_overrides(a, setup, v, 0.0, a.duration, &[a.channel.as_str()]);
    let mut steady = None;
    let y0 = match from {
        Some((y_end, y_steady_old)) => {
            o.push("parameters.kick=0".into());
            let (_, y_steady) = setup.steady(v)?;
            // additive in the coordinates: exact for what does not change with the speed
            // (the lateral motion), the steady parts (spin rates, deflections) replaced
            let y0: Vec<f64> = y_steady
                .iter()
                .zip(y_end.iter().zip(y_steady_old))
                .map(|(s, (e, s_old))| s + (e - s_old))
                .collect();
            steady = Some(y_steady);
            Some(y0)
        }
        None => None,
    };
    let mut model = setup.load(&o)?;
    if let Some(y0) = y0 {
        model.y0 = y0;
        model.scenario.static_equilibrium = false;
    }
    let opts = embers_framework::simulate::RunOptions {
        out_dir: a.out.join(format!("run_{v}kmh")),
        ..Default::default()
    };
    let (summary, rec) = embers_framework::simulate::run(&model, &opts)?;
    let (m, r) = last_window_max(&rec.t, channel_of(&rec, &a.channel)?, a.window);
    let state = if a.follow {
        let y_steady = match steady {
            Some(s) => s,
            None => setup.steady(v)?.1,
        };
        Some((summary.final_state, y_steady))
    } else {
        None
    };
    Ok((m, r, state))
}

fn bifurcation(a: &StabilityArgs, setup: &Setup) -> anyhow::Result<BifurcationResult> {
    let mut speeds = parse_speeds(a.speeds.as_deref().unwrap_or_default())?;
    if a.follow {
        speeds.sort_by(|p, q| q.total_cmp(p));
    }
    // one run (and one run directory) per speed
    let mut seen = Vec::with_capacity(speeds.len());
    speeds.retain(|v| {
        let new = !seen.contains(v);
        seen.push(*v);
        new
    });
    let thr = a.threshold;
    let mut amp = Vec::with_capacity(speeds.len());
    let mut trend = Vec::with_capacity(speeds.len());
    let mut failed = Vec::new();
    // --follow: the last completed run's state (a stopped run leaves it for the next speed)
    let mut previous: Option<FollowState> = None;
    let mut lowest_cycle = None;
    // --follow: where the branch ended, and whether on a motion still decaying
    let mut branch_end: Option<(f64, f64, bool)> = None;
    for &v in &speeds {
        match bifurcation_run(a, setup, v, previous.as_ref()) {
            Ok((m, r, state)) => {
                let m = 1e3 * m;
                amp.push(m);
                trend.push(r);
                if a.follow && branch_end.is_none() {
                    // a decaying motion ends the branch (an unknown trend does not)
                    let decaying = r < SETTLED;
                    if m >= thr && !decaying {
                        lowest_cycle = Some(v);
                    } else {
                        branch_end = Some((v, r, m >= thr));
                    }
                }
                previous = state;
            }
            // a stopped run is reported and skipped, everything else goes on
            Err(e) => {
                amp.push(f64::NAN);
                trend.push(f64::NAN);
                failed.push((v, format!("{e}")));
            }
        }
    }
    let note = match (a.follow, lowest_cycle, branch_end) {
        (false, ..) => None,
        (true, None, _) => Some(format!(
            "no settled limit cycle above {thr} mm at the highest speed completed: nothing to \
             follow"
        )),
        (true, Some(v), None) => Some(format!(
            "the followed branch is still above {thr} mm (and not decaying) at the lowest speed \
             run ({v} km/h)"
        )),
        (true, Some(_), Some((v, r, true))) => Some(format!(
            "the followed branch ends at {v} km/h on a motion still decaying (trend {r:.3} < \
             {SETTLED}): a longer --duration tells whether it settles on a smaller cycle"
        )),
        (true, Some(_), Some((_, _, false))) => None,
    };
    Ok(BifurcationResult {
        speed_kmh: speeds,
        amplitude_mm: amp,
        trend,
        failed,
        lowest_cycle_kmh: if branch_end.is_some() {
            lowest_cycle
        } else {
            None
        },
        note,
    })
}

fn r6(x: f64) -> serde_json::Value {
    if x.is_finite() {
        serde_json::json!((x * 1e6).round() / 1e6)
    } else {
        serde_json::Value::Null
    }
}

/// The JSON summary of a result.
pub fn result_json(r: &StabilityResult) -> serde_json::Value {
    let v = |x: &[f64]| x.iter().map(|x| r6(*x)).collect::<Vec<_>>();
    match r {
        StabilityResult::Eigen(e) => serde_json::json!({
            "speed_kmh": e.modes.iter().map(|m| r6(m.speed_kmh)).collect::<Vec<_>>(),
            "damping_ratio": e.modes.iter().map(|m| r6(m.damping_ratio)).collect::<Vec<_>>(),
            "frequency_hz": e.modes.iter().map(|m| r6(m.frequency_hz)).collect::<Vec<_>>(),
            "real_part": e.modes.iter().map(|m| r6(m.real_part)).collect::<Vec<_>>(),
            "critical_speed_kmh": e.critical_speed_kmh.map(r6),
            "note": e.note,
        }),
        StabilityResult::Ramp(p) => serde_json::json!({
            "critical_speed_kmh": p.critical_speed_kmh.map(r6),
            "note": p.note,
            "samples": p.speed_kmh.len(),
        }),
        StabilityResult::Bifurcation(b) => serde_json::json!({
            "speed_kmh": v(&b.speed_kmh),
            "amplitude_mm": v(&b.amplitude_mm),
            "trend": v(&b.trend),
            "failed": b.failed.iter().map(|(s, e)| serde_json::json!({"speed_kmh": r6(*s), "error": e})).collect::<Vec<_>>(),
            "lowest_cycle_kmh": b.lowest_cycle_kmh.map(r6),
            "note": b.note,
        }),
    }
}

/// Run `embers stability`: compute, print (table or --json), write the PNG, CSV (ramp) and
/// manifest.json into --out.
pub fn run_stability(a: &StabilityArgs) -> anyhow::Result<()> {
    let r = compute(a)?;
    std::fs::create_dir_all(&a.out)
        .map_err(|e| anyhow::anyhow!("cannot create '{}': {e}", a.out.display()))?;
    let mut files = Vec::new();
    let plot_err =
        |p: &Path, e: Box<dyn std::error::Error>| anyhow::anyhow!("plot {}: {e}", p.display());
    let title = format!(
        "{} — {}",
        a.model.file_stem().unwrap_or_default().to_string_lossy(),
        a.method
    );
    match &r {
        StabilityResult::Eigen(e) => {
            let p = a.out.join("damping_ratio.png");
            let mut pts: Vec<(f64, f64)> = e
                .modes
                .iter()
                .map(|m| (m.speed_kmh, m.damping_ratio))
                .collect();
            pts.sort_by(|p, q| p.0.total_cmp(&q.0));
            xy_plot(
                &p,
                &title,
                "speed [km/h]",
                "damping ratio of the least-damped mode [-]",
                &pts,
                true,
                e.critical_speed_kmh,
            )
            .map_err(|er| plot_err(&p, er))?;
            files.push(p);
        }
        StabilityResult::Ramp(p) => {
            let csv = a.out.join("ramp.csv");
            let mut f = std::io::BufWriter::new(
                std::fs::File::create(&csv)
                    .map_err(|e| anyhow::anyhow!("cannot write '{}': {e}", csv.display()))?,
            );
            writeln!(f, "speed_kmh,y_mm,amplitude_mm")?;
            for i in 0..p.speed_kmh.len() {
                writeln!(f, "{},{},{}", p.speed_kmh[i], p.y_mm[i], p.amplitude_mm[i])?;
            }
            f.flush()?;
            files.push(csv);
            let png = a.out.join("ramp.png");
            let pts: Vec<(f64, f64)> = p
                .speed_kmh
                .iter()
                .copied()
                .zip(p.y_mm.iter().copied())
                .collect();
            xy_plot(
                &png,
                &title,
                "speed [km/h]",
                &format!("{} [mm]", a.channel),
                &pts,
                false,
                p.critical_speed_kmh,
            )
            .map_err(|er| plot_err(&png, er))?;
            files.push(png);
        }
        StabilityResult::Bifurcation(b) => {
            let csv = a.out.join("bifurcation.csv");
            let mut f = std::io::BufWriter::new(
                std::fs::File::create(&csv)
                    .map_err(|e| anyhow::anyhow!("cannot write '{}': {e}", csv.display()))?,
            );
            writeln!(f, "speed_kmh,amplitude_mm,trend,completed")?;
            for ((v, m), r) in b.speed_kmh.iter().zip(&b.amplitude_mm).zip(&b.trend) {
                writeln!(f, "{v},{m},{r},{}", u8::from(m.is_finite()))?;
            }
            f.flush()?;
            files.push(csv);
            let png = a.out.join("bifurcation.png");
            // stopped runs (NaN) are left out of the line
            let mut pts: Vec<(f64, f64)> = b
                .speed_kmh
                .iter()
                .copied()
                .zip(b.amplitude_mm.iter().copied())
                .filter(|p| p.1.is_finite())
                .collect();
            pts.sort_by(|p, q| p.0.total_cmp(&q.0));
            xy_plot(
                &png,
                &title,
                "speed [km/h]",
                &format!("max |{}| over the last {} s [mm]", a.channel, a.window),
                &pts,
                true,
                None,
            )
            .map_err(|er| plot_err(&png, er))?;
            files.push(png);
        }
    }
    let summary = result_json(&r);
    let manifest = serde_json::json!({
        "embers_version": env!("CARGO_PKG_VERSION"),
        "command": std::env::args().collect::<Vec<_>>(),
        "method": a.method,
        "model_file": a.model.display().to_string(),
        "overrides": a.set,
        "linear_contact": a.linear_contact,
        "results": summary,
        "files": files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
    });
    let mp = a.out.join("manifest.json");
    std::fs::write(&mp, serde_json::to_string_pretty(&manifest)?)
        .map_err(|e| anyhow::anyhow!("cannot write '{}': {e}", mp.display()))?;
    files.push(mp);
    let mut o = std::io::stdout().lock();
    if a.json {
        writeln!(o, "{}", serde_json::to_string_pretty(&summary)?)?;
        return stopped_runs(&r);
    }
    match &r {
        StabilityResult::Eigen(e) => {
            writeln!(
                o,
                "least-damped mode per speed (ideal track, linearised about the steady state):"
            )?;
            writeln!(
                o,
                "{:>12} {:>14} {:>12} {:>14}",
                "speed km/h", "Re λ [1/s]", "freq [Hz]", "damping ratio"
            )?;
            for m in &e.modes {
                writeln!(
                    o,
                    "{:>12.1} {:>14.4} {:>12.4} {:>14.5}",
                    m.speed_kmh, m.real_part, m.frequency_hz, m.damping_ratio
                )?;
            }
            match e.critical_speed_kmh {
                Some(v) => writeln!(o, "linear critical speed: {v:.1} km/h")?,
                None => writeln!(
                    o,
                    "linear critical speed: none found ({})",
                    e.note.as_deref().unwrap_or("")
                )?,
            }
        }
        StabilityResult::Ramp(p) => match p.critical_speed_kmh {
            Some(v) => writeln!(
                o,
                "nonlinear critical speed (amplitude of {} below {} mm): {v:.1} km/h",
                a.channel, a.threshold
            )?,
            None => writeln!(
                o,
                "nonlinear critical speed: none found ({})",
                p.note.as_deref().unwrap_or("")
            )?,
        },
        StabilityResult::Bifurcation(b) => {
            writeln!(
                o,
                "{:>12} {:>16} {:>8}",
                "speed km/h", "amplitude mm", "trend"
            )?;
            for ((v, m), r) in b.speed_kmh.iter().zip(&b.amplitude_mm).zip(&b.trend) {
                match b.failed.iter().find(|(s, _)| s == v) {
                    Some((_, e)) => writeln!(o, "{v:>12.1} {:>16}  {e}", "stopped")?,
                    None if *r < SETTLED => writeln!(o, "{v:>12.1} {m:>16.4} {r:>8.3}  decaying")?,
                    None => writeln!(o, "{v:>12.1} {m:>16.4} {r:>8.3}")?,
                }
            }
            if let Some(v) = b.lowest_cycle_kmh {
                writeln!(
                    o,
                    "followed limit cycle (amplitude of {} above {} mm) down to {v:.1} km/h",
                    a.channel, a.threshold
                )?;
            }
            if let Some(n) = &b.note {
                writeln!(o, "{n}")?;
            }
        }
    }
    for f in &files {
        writeln!(o, "wrote {}", f.display())?;
    }
    stopped_runs(&r)
}

/// A set with stopped runs keeps its results (written above) and still ends with an error.
fn stopped_runs(r: &StabilityResult) -> anyhow::Result<()> {
    if let StabilityResult::Bifurcation(b) = r {
        if let Some((v, e)) = b.failed.first() {
            anyhow::bail!(
                "{} of {} runs stopped (`failed` in manifest.json), the first at {v} km/h: {e}",
                b.failed.len(),
                b.speed_kmh.len()
            );
        }
    }
    Ok(())
}

type Res = Result<(), Box<dyn std::error::Error>>;

/// y over x (line, optionally with markers), a zero line and an optional vertical line at `xv`.
fn xy_plot(
    path: &Path,
    title: &str,
    xd: &str,
    yd: &str,
    pts: &[(f64, f64)],
    markers: bool,
    xv: Option<f64>,
) -> Res {
    let root = BitMapBackend::new(path, (1200, 800)).into_drawing_area();
    root.fill(&WHITE)?;
    let fin = pts.iter().filter(|p| p.0.is_finite() && p.1.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = fin.fold(
        (f64::INFINITY, f64::NEG_INFINITY, 0.0f64, 0.0f64),
        |a, p| (a.0.min(p.0), a.1.max(p.0), a.2.min(p.1), a.3.max(p.1)),
    );
    if x1 <= x0 {
        x0 = if x0.is_finite() { x0 - 1.0 } else { 0.0 };
        x1 = x0 + 2.0;
    }
    if y1 <= y0 {
        y0 -= 1.0;
        y1 += 1.0;
    }
    let pad = 0.05 * (y1 - y0);
    let (y0, y1) = (y0 - pad, y1 + pad);
    let mut ch = ChartBuilder::on(&root)
        .margin(15)
        .caption(title, ("sans-serif", 20))
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    ch.configure_mesh().x_desc(xd).y_desc(yd).draw()?;
    ch.draw_series(LineSeries::new(
        vec![(x0, 0.0), (x1, 0.0)],
        BLACK.mix(0.4).stroke_width(1),
    ))?;
    ch.draw_series(LineSeries::new(pts.iter().copied(), BLUE.stroke_width(2)))?;
    if markers {
        ch.draw_series(pts.iter().map(|&p| Circle::new(p, 4, BLUE.filled())))?;
    }
    if let Some(v) = xv {
        ch.draw_series(LineSeries::new(vec![(v, y0), (v, y1)], RED.stroke_width(2)))?;
    }
    root.present()?;
    Ok(())
}
