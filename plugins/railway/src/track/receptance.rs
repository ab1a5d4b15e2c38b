//! `embers modes track`: the elastic track's own modes (frequency, damping, what moves) and its
//! point receptances at the crown, vertical and lateral, at mid-span and above a sleeper —
//! printed, written as CSV (`track_modes.csv`, `track_receptance.csv`) and plotted
//! (`track_receptance.png`). docs/track.md, "Elastic track".

use super::elastic::{ElasticTrack, RailPoint, TrackParams};
use faer::c64;
use plotters::prelude::*;
use std::f64::consts::PI;
use std::io::Write;
use std::path::Path;

/// What a track mode is made of: kinetic-energy shares [-] and the dominant rail harmonic.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct ModeSummary {
    /// natural frequency [Hz]
    pub frequency_hz: f64,
    /// modal damping ratio (ΦᵀCΦ)_mm/2ω [-]
    pub damping_ratio: f64,
    /// share of the modal mass in the rails [-]
    pub rails: f64,
    /// share in the sleepers [-]
    pub sleepers: f64,
    /// rails' share of lateral, vertical, longitudinal motion (section-node average) [-]
    pub rail_direction: [f64; 3],
    /// harmonic n with the largest share of the rails' energy (wavelength L/n) [-]
    pub harmonic: usize,
    /// wavelength of that harmonic L/n [m] (infinite for n = 0)
    pub wavelength_m: f64,
}

/// Summaries of all kept track modes.
pub fn mode_summaries(t: &ElasticTrack) -> Vec<ModeSummary> {
    let nr = t.rail.len();
    // direction shares of each section shape: nodal sums of squares
    let dir: Vec<[f64; 3]> = t
        .rail
        .sections
        .iter()
        .map(|s| {
            let mut d = [0.0; 3];
            for v in &s.shape {
                for c in 0..3 {
                    d[c] += v[c] * v[c];
                }
            }
            let tot = d[0] + d[1] + d[2];
            [d[0] / tot, d[1] / tot, d[2] / tot]
        })
        .collect();
    let nh = t.rail.highest_harmonic() + 1;
    (0..t.omega.len())
        .map(|m| {
            let phi = t.modes.col(m);
            let (mut rails, mut sleepers) = (0.0, 0.0);
            let mut rd = [0.0; 3];
            let mut by_n = vec![0.0; nh];
            for side in 0..2 {
                for r in 0..nr {
                    let e = phi[side * nr + r].powi(2);
                    rails += e;
                    let mode = &t.rail.modes[r];
                    by_n[mode.harmonic] += e;
                    for c in 0..3 {
                        rd[c] += e * dir[mode.section][c];
                    }
                }
            }
            for i in 2 * nr..t.coordinates() {
                sleepers += t.matrices.mass[i] * phi[i].powi(2);
            }
            let tot = rails + sleepers;
            let rs = rd[0] + rd[1] + rd[2];
            let harmonic = (0..nh)
                .max_by(|&a, &b| by_n[a].total_cmp(&by_n[b]))
                .unwrap_or(0);
            ModeSummary {
                frequency_hz: t.omega[m] / (2.0 * PI),
                damping_ratio: t.zeta[m],
                rails: rails / tot,
                sleepers: sleepers / tot,
                rail_direction: if rs > 0.0 {
                    [rd[0] / rs, rd[1] / rs, rd[2] / rs]
                } else {
                    [0.0; 3]
                },
                harmonic,
                wavelength_m: if harmonic == 0 {
                    f64::INFINITY
                } else {
                    t.rail.length / harmonic as f64
                },
            }
        })
        .collect()
}

/// The four standard receptances at the left rail's crown: (name, load point).
pub fn standard_points(t: &ElasticTrack) -> Vec<(&'static str, RailPoint)> {
    let a = t.params.spacing;
    let crown = t.nearest_node([0.0, 0.0]);
    // mid-span at x = 0, a sleeper at a/2; lateral towards the field side (+y on the left rail,
    // as a flange pushes it)
    vec![
        (
            "vertical_midspan",
            RailPoint {
                side: 0,
                x: 0.0,
                node: crown,
                direction: [0.0, 0.0, 1.0],
            },
        ),
        (
            "vertical_sleeper",
            RailPoint {
                side: 0,
                x: 0.5 * a,
                node: crown,
                direction: [0.0, 0.0, 1.0],
            },
        ),
        (
            "lateral_midspan",
            RailPoint {
                side: 0,
                x: 0.0,
                node: crown,
                direction: [0.0, 1.0, 0.0],
            },
        ),
        (
            "lateral_sleeper",
            RailPoint {
                side: 0,
                x: 0.5 * a,
                node: crown,
                direction: [0.0, 1.0, 0.0],
            },
        ),
    ]
}

/// Logarithmically spaced frequencies from `f0` to `f1` [Hz], `per_decade` per decade.
pub fn log_frequencies(f0: f64, f1: f64, per_decade: usize) -> Vec<f64> {
    let n = ((f1 / f0).log10() * per_decade as f64).ceil() as usize;
    (0..=n)
        .map(|i| f0 * (f1 / f0).powf(i as f64 / n as f64))
        .collect()
}

/// Local maxima of |H| (frequency [Hz], |H| [m/N]), for the resonance table.
pub fn peaks(freqs: &[f64], h: &[c64]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for i in 1..h.len().saturating_sub(1) {
        let (a, b, c) = (h[i - 1].norm(), h[i].norm(), h[i + 1].norm());
        if b > a && b >= c {
            // parabola through the three points in log f
            let (x0, x1, x2) = (freqs[i - 1].ln(), freqs[i].ln(), freqs[i + 1].ln());
            let den = (x0 - x1) * (x0 - x2) * (x1 - x2);
            let pa = (x2 * (b - a) + x1 * (a - c) + x0 * (c - b)) / den;
            let pb = (x2 * x2 * (a - b) + x1 * x1 * (c - a) + x0 * x0 * (b - c)) / den;
            let xv = if pa < 0.0 { -pb / (2.0 * pa) } else { x1 };
            out.push((xv.exp(), b));
        }
    }
    out
}

/// Arguments of the track branch of `embers modes`.
#[derive(Debug, Clone)]
pub struct TrackModesArgs {
    /// track parameters
    pub params: TrackParams,
    /// output directory
    pub out: std::path::PathBuf,
    /// receptance band [Hz]
    pub band: (f64, f64),
    /// print JSON
    pub json: bool,
    /// write no PNG
    pub no_plots: bool,
}

/// Run `embers modes track`.
pub fn run(a: &TrackModesArgs) -> anyhow::Result<()> {
    let t0 = std::time::Instant::now();
    if !a.json {
        eprintln!(
            "building the track: {} sleepers at {} m, rail {} basis to {} Hz, track modes to {} Hz …",
            a.params.sleepers, a.params.spacing, a.params.rail, a.params.rail_cutoff_hz, a.params.cutoff_hz
        );
    }
    let t = ElasticTrack::new(a.params.clone())?;
    let build_s = t0.elapsed().as_secs_f64();
    let modes = mode_summaries(&t);
    // above the track cut-off the kept modes do not describe the track
    let f1 = a.band.1.min(t.params.cutoff_hz);
    if f1 <= a.band.0 {
        anyhow::bail!(
            "receptance band {}–{} Hz lies above the track cut-off {} Hz",
            a.band.0,
            a.band.1,
            t.params.cutoff_hz
        );
    }
    if f1 < a.band.1 && !a.json {
        eprintln!(
            "receptance band clipped to the track cut-off: {}–{f1} Hz",
            a.band.0
        );
    }
    let freqs = log_frequencies(a.band.0, f1, 100);
    let pts = standard_points(&t);
    let rec: Vec<Vec<c64>> = pts
        .iter()
        .map(|(_, p)| t.receptance(p, p, &freqs))
        .collect();
    std::fs::create_dir_all(&a.out)
        .map_err(|e| anyhow::anyhow!("cannot create '{}': {e}", a.out.display()))?;
    write_atomic(&a.out.join("track_modes.csv"), |w| {
        writeln!(w, "mode,frequency_hz,damping_ratio,rails_share,sleepers_share,rail_lateral,rail_vertical,rail_longitudinal,harmonic,wavelength_m")?;
        for (i, m) in modes.iter().enumerate() {
            writeln!(
                w,
                "{i},{:.4},{:.5},{:.4},{:.4},{:.4},{:.4},{:.4},{},{}",
                m.frequency_hz,
                m.damping_ratio,
                m.rails,
                m.sleepers,
                m.rail_direction[0],
                m.rail_direction[1],
                m.rail_direction[2],
                m.harmonic,
                m.wavelength_m
            )?;
        }
        Ok(())
    })?;
    write_atomic(&a.out.join("track_receptance.csv"), |w| {
        write!(w, "frequency_hz")?;
        for (n, _) in &pts {
            write!(w, ",{n}_abs_m_per_n,{n}_phase_deg")?;
        }
        writeln!(w)?;
        for (i, f) in freqs.iter().enumerate() {
            write!(w, "{f:.4}")?;
            for r in &rec {
                write!(w, ",{:.6e},{:.3}", r[i].norm(), r[i].arg().to_degrees())?;
            }
            writeln!(w)?;
        }
        Ok(())
    })?;
    if !a.no_plots {
        let p = a.out.join("track_receptance.png");
        let series: Vec<(&str, Vec<(f64, f64)>)> = pts
            .iter()
            .zip(&rec)
            .map(|((n, _), r)| {
                (
                    *n,
                    freqs.iter().zip(r).map(|(f, h)| (*f, h.norm())).collect(),
                )
            })
            .collect();
        let title = format!(
            "Point receptance at the crown — {} on {} sleepers at {} m",
            t.params.rail, t.params.sleepers, t.params.spacing
        );
        receptance_plot(&p, &title, &series)
            .map_err(|e| anyhow::anyhow!("plot {}: {e}", p.display()))?;
        let p = a.out.join("track_modes.png");
        let title = format!(
            "Track modes by dominant rail wavenumber — {} on {} sleepers at {} m",
            t.params.rail, t.params.sleepers, t.params.spacing
        );
        modes_plot(&p, &title, &modes, t.params.length(), t.params.spacing)
            .map_err(|e| anyhow::anyhow!("plot {}: {e}", p.display()))?;
    }
    let pk: Vec<(&str, Vec<(f64, f64)>)> = pts
        .iter()
        .zip(&rec)
        .map(|((n, _), r)| (*n, peaks(&freqs, r)))
        .collect();
    let secs = t0.elapsed().as_secs_f64();
    if a.json {
        let peaks_json: serde_json::Map<String, serde_json::Value> = pk
            .iter()
            .map(|(n, v)| {
                (
                    n.to_string(),
                    serde_json::json!(v
                        .iter()
                        .map(|(f, h)| serde_json::json!({"frequency_hz": f, "abs_m_per_n": h}))
                        .collect::<Vec<_>>()),
                )
            })
            .collect();
        println!(
            "{}",
            serde_json::json!({
                "rail": t.params.rail, "sleepers": t.params.sleepers, "spacing_m": t.params.spacing,
                "length_m": t.params.length(), "rail_coordinates": t.rail_coordinates(),
                "highest_harmonic": t.rail.highest_harmonic(), "coordinates": t.coordinates(),
                "track_modes": modes.len(), "build_seconds": build_s, "seconds": secs,
                "modes": modes, "receptance_peaks": peaks_json,
                "files": ["track_modes.csv", "track_receptance.csv", "track_receptance.png", "track_modes.png"]
            })
        );
    } else {
        println!(
            "# elastic track: {} rails, {} sleepers at {} m (L = {} m); rail basis {} coordinates per rail (harmonics 0…{}, to {} Hz); {} track modes to {} Hz ({build_s:.1} s)",
            t.params.rail, t.params.sleepers, t.params.spacing, t.params.length(), t.rail_coordinates(),
            t.rail.highest_harmonic(), t.params.rail_cutoff_hz, modes.len(), t.params.cutoff_hz
        );
        println!(
            "{:>5} {:>10} {:>8} {:>7} {:>9} {:>24} {:>5} {:>9}",
            "mode", "freq_Hz", "zeta", "rails", "sleepers", "rail lat/vert/long", "n", "lambda_m"
        );
        for (i, m) in modes.iter().enumerate().take(40) {
            println!(
                "{i:>5} {:>10.2} {:>8.4} {:>7.3} {:>9.3} {:>8.2}/{:.2}/{:.2}       {:>5} {:>9.3}",
                m.frequency_hz,
                m.damping_ratio,
                m.rails,
                m.sleepers,
                m.rail_direction[0],
                m.rail_direction[1],
                m.rail_direction[2],
                m.harmonic,
                m.wavelength_m
            );
        }
        if modes.len() > 40 {
            println!("… {} more in track_modes.csv", modes.len() - 40);
        }
        println!("# receptance peaks (crown of the left rail) [Hz: m/N]");
        for (n, v) in &pk {
            let s: Vec<String> = v.iter().map(|(f, h)| format!("{f:.1}: {h:.3e}")).collect();
            println!("{n:>18}  {}", s.join(", "));
        }
        println!(
            "# wrote {}/track_modes.csv, track_receptance.csv{} ({secs:.1} s)",
            a.out.display(),
            if a.no_plots {
                ""
            } else {
                ", track_receptance.png, track_modes.png"
            }
        );
    }
    Ok(())
}

/// Write a file through a temporary name and rename it when complete.
fn write_atomic(
    path: &Path,
    f: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> anyhow::Result<()> {
    let tmp = path.with_extension("tmp");
    let res = (|| -> std::io::Result<()> {
        let mut w = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        f(&mut w)?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all()
    })();
    res.map_err(|e| anyhow::anyhow!("cannot write '{}': {e}", path.display()))?;
    std::fs::rename(&tmp, path)
        .map_err(|e| anyhow::anyhow!("cannot write '{}': {e}", path.display()))
}

/// Log–log receptance plot, one curve per series.
pub fn receptance_plot(
    path: &Path,
    title: &str,
    series: &[(&str, Vec<(f64, f64)>)],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::new(path, (1000, 650)).into_drawing_area();
    root.fill(&WHITE)?;
    let all = series.iter().flat_map(|s| s.1.iter());
    let (f0, f1, h0, h1) = all.fold((f64::INFINITY, 0.0f64, f64::INFINITY, 0.0f64), |a, p| {
        (a.0.min(p.0), a.1.max(p.0), a.2.min(p.1), a.3.max(p.1))
    });
    let mut ch = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d((f0..f1).log_scale(), (0.7 * h0..1.4 * h1).log_scale())?;
    ch.configure_mesh()
        .x_desc("frequency [Hz]")
        .y_desc("receptance |u/F| [m/N]")
        .x_labels(8)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()?;
    let colours = [BLUE, RED, GREEN, MAGENTA, BLACK, CYAN];
    for (i, (name, pts)) in series.iter().enumerate() {
        let c = colours[i % colours.len()];
        ch.draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))?
            .label(name.replace('_', ", "))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    ch.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    root.present()?;
    Ok(())
}

/// The track's modes as points (dominant rail wavenumber 2πn/L, frequency), coloured by what
/// moves most: the sleepers, or the rails laterally, vertically or longitudinally — the
/// track's dispersion diagram with the pinned–pinned wavenumber π/a marked.
pub fn modes_plot(
    path: &Path,
    title: &str,
    modes: &[ModeSummary],
    length: f64,
    spacing: f64,
) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::new(path, (1000, 650)).into_drawing_area();
    root.fill(&WHITE)?;
    let kap = |m: &ModeSummary| 2.0 * PI * m.harmonic as f64 / length;
    let kmax = modes.iter().map(kap).fold(1.0f64, f64::max) * 1.05;
    let fmax = modes.iter().map(|m| m.frequency_hz).fold(1.0f64, f64::max) * 1.05;
    let mut ch = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..kmax, 0.0..fmax)?;
    ch.configure_mesh()
        .x_desc("dominant rail wavenumber 2πn/L [rad/m]")
        .y_desc("frequency [Hz]")
        .draw()?;
    let groups: [(&str, RGBColor); 4] = [
        ("sleepers ≥ 50 %", BLACK),
        ("rails, lateral", BLUE),
        ("rails, vertical", RED),
        ("rails, longitudinal", GREEN),
    ];
    for (g, (name, colour)) in groups.iter().enumerate() {
        let c = *colour;
        let pts: Vec<(f64, f64)> = modes
            .iter()
            .filter(|m| {
                let which = if m.sleepers >= 0.5 {
                    0
                } else {
                    let d = m.rail_direction;
                    1 + (0..3).max_by(|&a, &b| d[a].total_cmp(&d[b])).unwrap_or(0)
                };
                which == g
            })
            .map(|m| (kap(m), m.frequency_hz))
            .collect();
        ch.draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))?
            .label(*name)
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
    }
    // the pinned–pinned wavenumber: half a wavelength per bay
    let kp = PI / spacing;
    if kp < kmax {
        ch.draw_series(LineSeries::new(
            vec![(kp, 0.0), (kp, fmax)],
            BLACK.mix(0.5).stroke_width(1),
        ))?
        .label("pinned–pinned wavenumber π/a")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.5)));
    }
    ch.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()?;
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modes_track_writes_tables_and_plots() {
        // a small track end to end: the CSV tables parse, with the header and one row per
        // mode / frequency, and both plots are written
        let out = std::env::temp_dir().join(format!("embers-track-modes-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let params = TrackParams {
            sleepers: 4,
            mesh_size: 0.012,
            rail_cutoff_hz: 1500.0,
            cutoff_hz: 1000.0,
            ..Default::default()
        };
        run(&TrackModesArgs {
            params,
            out: out.clone(),
            band: (20.0, 3000.0),
            json: true,
            no_plots: false,
        })
        .unwrap();
        let modes = std::fs::read_to_string(out.join("track_modes.csv")).unwrap();
        let mut lines = modes.lines();
        assert!(lines
            .next()
            .unwrap()
            .starts_with("mode,frequency_hz,damping_ratio"));
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect())
            .collect();
        assert!(
            rows.len() > 10
                && rows
                    .iter()
                    .all(|r| r.len() == 10 && r[1] > 0.0 && r[1] <= 1000.0)
        );
        let rec = std::fs::read_to_string(out.join("track_receptance.csv")).unwrap();
        let mut lines = rec.lines();
        assert_eq!(lines.next().unwrap().split(',').count(), 9);
        let f: Vec<f64> = lines
            .map(|l| l.split(',').next().unwrap().parse().unwrap())
            .collect();
        // the band is clipped to the 1000 Hz cut-off
        assert!(
            (f[0] - 20.0).abs() < 1e-9 && (f[f.len() - 1] - 1000.0).abs() < 1e-6,
            "{f:?}"
        );
        for png in ["track_receptance.png", "track_modes.png"] {
            assert!(
                std::fs::metadata(out.join(png)).unwrap().len() > 10_000,
                "{png}"
            );
        }
        let _ = std::fs::remove_dir_all(&out);
    }
}
