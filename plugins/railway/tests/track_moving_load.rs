//! A load moving over the elastic track at 200 km/h (docs/track.md, "Elastic track"): the track's
//! modal equations η̈ + (ΦᵀCΦ) η̇ + Ω² η = Φ(x(t))ᵀ F integrated by the project's DOPRI5, with the
//! load's point evaluated by the moving-point shapes (`RailNode`). Checks: the deflection basin
//! under a constant load against the static one, the energy balance of the track (work of the
//! load = kinetic + strain energy + dissipated), and the sleeper-passing frequency v/a in the
//! contact force of a wheel mass rolling on a Hertzian spring.

use embers_integrators::{by_name, IntegratorError, OdeSystem, Settings};
use embers_railway::track::elastic::{ElasticTrack, RailNode, TrackParams};
use std::f64::consts::PI;

const SPEED: f64 = 200.0 / 3.6; // m/s
const LOAD: f64 = 100e3; // N, static wheel load

fn track() -> ElasticTrack {
    ElasticTrack::new(TrackParams {
        sleepers: 16,
        mesh_size: 0.008,
        ..Default::default()
    })
    .unwrap()
}

/// y = [η (n), η̇ (n), z_w, ż_w, W, D]: track modes, wheel displacement from its static rest
/// (with a wheel) and the work W of the load on the rail and the energy D dissipated in it.
struct MovingLoad<'a> {
    track: &'a ElasticTrack,
    node: RailNode,
    x0: f64,
    /// wheel mass [kg] and linearised contact stiffness [N/m]; None: a constant force
    wheel: Option<(f64, f64)>,
    shapes: Vec<[f64; 3]>,
    cv: Vec<f64>,
}

impl<'a> MovingLoad<'a> {
    fn new(track: &'a ElasticTrack, x0: f64, wheel: Option<(f64, f64)>) -> Self {
        let crown = track.nearest_node([0.0, 0.0]);
        let node = track.rail_node(0, crown);
        let n = node.n_modes();
        MovingLoad {
            track,
            node,
            x0,
            wheel,
            shapes: vec![[0.0; 3]; n],
            cv: vec![0.0; n],
        }
    }
    fn n(&self) -> usize {
        self.node.n_modes()
    }
    /// vertical displacement of the crown under the load [m] and the contact force [N]
    fn contact(&mut self, t: f64, y: &[f64]) -> (f64, f64) {
        let n = self.n();
        self.node
            .shapes(self.x0 + SPEED * t, &mut self.shapes, None);
        let w: f64 = (0..n).map(|m| self.shapes[m][2] * y[m]).sum();
        let f = match self.wheel {
            None => LOAD,
            Some((_, k)) => LOAD + k * (w - y[2 * n]),
        };
        (w, f)
    }
    /// static modal state under the load at x: Ω² η = Φ(x)ᵀ(−P e_z)
    fn static_state(&mut self, x: f64) -> Vec<f64> {
        let n = self.n();
        let mut y = vec![0.0; 2 * n + 4];
        self.node.shapes(x, &mut self.shapes, None);
        for m in 0..n {
            y[m] = -LOAD * self.shapes[m][2] / self.track.omega[m].powi(2);
        }
        let w: f64 = (0..n).map(|m| self.shapes[m][2] * y[m]).sum();
        y[2 * n] = w; // the wheel rests on the deflected rail
        y
    }
    fn energy(&self, y: &[f64]) -> f64 {
        let n = self.n();
        (0..n)
            .map(|m| 0.5 * y[n + m].powi(2) + 0.5 * (self.track.omega[m] * y[m]).powi(2))
            .sum()
    }
}

impl OdeSystem for MovingLoad<'_> {
    fn dim(&self) -> usize {
        2 * self.n() + 4
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), IntegratorError> {
        let n = self.n();
        let (_, f) = self.contact(t, y);
        let cm = &self.track.modal_damping;
        for i in 0..n {
            self.cv[i] = (0..n).map(|j| cm[(i, j)] * y[n + j]).sum();
        }
        let (mut power, mut diss) = (0.0, 0.0);
        for m in 0..n {
            // the force on the rail is −F e_z at the moving point
            let fm = -f * self.shapes[m][2];
            dy[m] = y[n + m];
            dy[n + m] = fm - self.cv[m] - self.track.omega[m].powi(2) * y[m];
            // work on the material under the load: F · (material velocity Φ(x) η̇)
            power += fm * y[n + m];
            diss += y[n + m] * self.cv[m];
        }
        match self.wheel {
            None => {
                dy[2 * n] = 0.0;
                dy[2 * n + 1] = 0.0;
            }
            Some((mw, _)) => {
                dy[2 * n] = y[2 * n + 1];
                dy[2 * n + 1] = (f - LOAD) / mw;
            }
        }
        dy[2 * n + 2] = power;
        dy[2 * n + 3] = diss;
        Ok(())
    }
}

fn settings() -> Settings {
    Settings {
        rtol: 1e-8,
        atol: 1e-14,
        ..Default::default()
    }
}

#[test]
fn constant_load_basin_and_energy_balance() {
    // a constant 100 kN load at 200 km/h, started from the static deflection at x0: after one
    // lap of the 9.6 m ring, the deflection under the load against the static deflection at
    // the same position (within 5 %: at 56 m/s the load is far below the track's critical
    // speed, ≈ 300–500 m/s for ballasted track after Dieterman & Metrikine 1996, Eur. J. Mech.
    // A 15, and the sleeper-passing excitation is weak); and the energy balance W = ΔE + D to
    // 1e-8 of W (W and D are integrated as states under the DOPRI5 tolerance 1e-8, so a
    // missing term — a convective Φ′ẋη in the load's power, a damping left out of D — shows
    // at the size of that term, not of the tolerance).
    let t = track();
    let len = t.params.length();
    let x0 = 0.5 * t.params.spacing;
    let mut sys = MovingLoad::new(&t, x0, None);
    let y0 = sys.static_state(x0);
    let e0 = sys.energy(&y0);
    let mut integ = by_name("dopri5", settings()).unwrap();
    integ.init(&mut sys, 0.0, &y0).unwrap();
    let n = sys.n();
    let t_lap = len / SPEED;
    let mut y = y0.clone();
    let mut worst = 0.0f64;
    let steps = 96;
    for k in 1..=2 * steps {
        let tk = 2.0 * t_lap * k as f64 / (2 * steps) as f64;
        integ.advance_to(&mut sys, tk, &mut y).unwrap();
        if k > steps {
            let (w, _) = sys.contact(tk, &y);
            let ys = sys.static_state(x0 + SPEED * tk);
            let ws: f64 = (0..n).map(|m| sys.shapes[m][2] * ys[m]).sum();
            worst = worst.max((w - ws).abs() / ws.abs());
        }
    }
    let (work, diss) = (y[2 * n + 2], y[2 * n + 3]);
    let de = sys.energy(&y) - e0;
    eprintln!(
        "second lap: deflection under the load within {:.2} % of the static one; W = {work:.4e} J, ΔE = {de:.4e} J, D = {diss:.4e} J, residual {:.2e} of W; {} steps",
        100.0 * worst,
        (work - de - diss).abs() / work.abs(),
        integ.stats().steps
    );
    assert!(
        worst < 0.05,
        "dynamic deflection off the static one by {worst}"
    );
    assert!(diss > 0.0 && work > 0.0);
    assert!(
        (work - de - diss).abs() < 1e-8 * work.abs(),
        "energy balance: W {work}, ΔE {de}, D {diss}"
    );
}

#[test]
fn wheel_on_hertz_spring_sees_the_sleeper_passing_frequency() {
    // a 900 kg wheel (half a wheelset's unsprung mass) pressed by 100 kN through a linearised
    // contact stiffness of 1.2e9 N/m (Hertz at ≈ 100 kN for S1002 on 60E1) rolls at 200 km/h:
    // the support stiffness varies over each bay, so the contact force oscillates at the
    // sleeper-passing frequency v/a = 92.6 Hz. Its spectrum over two laps (32 bays, after a
    // first lap of settling): the largest line above 20 Hz at v/a.
    let t = track();
    let len = t.params.length();
    let a = t.params.spacing;
    let x0 = 0.5 * a;
    let mut sys = MovingLoad::new(&t, x0, Some((900.0, 1.2e9)));
    let y0 = sys.static_state(x0);
    let mut integ = by_name("dopri5", settings()).unwrap();
    integ.init(&mut sys, 0.0, &y0).unwrap();
    let t_lap = len / SPEED;
    let samples = 1024;
    let mut y = y0.clone();
    integ.advance_to(&mut sys, t_lap, &mut y).unwrap();
    let mut force = Vec::with_capacity(samples);
    for k in 0..samples {
        let tk = t_lap + 2.0 * t_lap * k as f64 / samples as f64;
        integ.advance_to(&mut sys, tk, &mut y).unwrap();
        force.push(sys.contact(tk, &y).1);
    }
    let mean = force.iter().sum::<f64>() / samples as f64;
    let dt = 2.0 * t_lap / samples as f64;
    // DFT lines j / (2 t_lap); v/a is line 2·N_bays = 32
    let line = |j: usize| -> f64 {
        let (mut re, mut im) = (0.0, 0.0);
        for (k, f) in force.iter().enumerate() {
            let ph = 2.0 * PI * j as f64 * k as f64 / samples as f64;
            re += (f - mean) * ph.cos();
            im -= (f - mean) * ph.sin();
        }
        2.0 * (re * re + im * im).sqrt() / samples as f64
    };
    let df = 1.0 / (samples as f64 * dt);
    let lines: Vec<(f64, f64)> = (1..200)
        .map(|j| (j as f64 * df, line(j)))
        .filter(|l| l.0 > 20.0)
        .collect();
    let top = lines
        .iter()
        .copied()
        .fold((0.0, 0.0), |b, l| if l.1 > b.1 { l } else { b });
    let fp = SPEED / a;
    eprintln!(
        "contact force: mean {:.1} kN, largest line {:.3} kN at {:.1} Hz (v/a = {fp:.1} Hz); 2v/a line {:.3} kN",
        mean / 1e3,
        top.1 / 1e3,
        top.0,
        lines.iter().find(|l| (l.0 - 2.0 * fp).abs() < 0.5 * df).map_or(f64::NAN, |l| l.1) / 1e3
    );
    assert!(
        (top.0 - fp).abs() < 0.02 * fp,
        "largest force line at {} Hz, not v/a = {fp} Hz",
        top.0
    );
    assert!(
        (mean - LOAD).abs() < 0.01 * LOAD,
        "mean contact force {mean} N"
    );
}
