//! `embers modes BODY`: eigenmodes of the wheelset (solid of revolution, harmonics k, symmetric
//! and antisymmetric about the mid-plane) or of a rail (prismatic, wavenumbers κ); a frequency
//! table (harmonic, symmetry, frequency, modal mass), PNG pictures of the mode shapes, and the
//! modal data file (cached by a hash of the inputs).

use super::{rail, wheelset::WheelsetGeometry};
use embers_framework::fem::assembly::{assemble, symmetry_plane, Symmetry};
use embers_framework::fem::axisymmetric::{axis_constraints, Axisymmetric};
use embers_framework::fem::eigen::{solve, EigenOptions};
use embers_framework::fem::modal::{self, ModalData, Mode};
use embers_framework::fem::prismatic::Prismatic;
use embers_framework::fem::{plot, FemResult, Material};
use std::path::PathBuf;

/// Arguments of `embers modes`.
#[derive(Debug, clap::Args)]
pub struct ModesArgs {
    /// Body: `wheelset` (920 mm coach wheelset, S1002 rims), `60E1` or `60E2` (rails), or
    /// `track` (the elastic track: two rails on sleepers; its modes and receptances).
    pub body: String,
    /// Wheelset: circumferential harmonics k.
    #[arg(long, value_delimiter = ',', default_value = "0,1,2,3")]
    pub harmonics: Vec<u32>,
    /// Rail: wavenumbers κ [rad/m].
    #[arg(long, value_delimiter = ',', default_value = "0,2,10,30")]
    pub kappa: Vec<f64>,
    /// Modes per harmonic (and per symmetry).
    #[arg(long, default_value_t = 8)]
    pub modes: usize,
    /// Target element size [m] (default 0.02 for the wheelset, 0.005 for a rail).
    #[arg(long)]
    pub h: Option<f64>,
    /// Output directory for the mode pictures and the modal data file.
    #[arg(long, default_value = "modes-out")]
    pub out: PathBuf,
    /// Cache directory of modal data (keyed by a hash of the inputs).
    #[arg(long, default_value = ".embers-cache/modal")]
    pub cache: PathBuf,
    /// Print the table as JSON.
    #[arg(long)]
    pub json: bool,
    /// Do not write PNG pictures.
    #[arg(long)]
    pub no_plots: bool,
    /// Track: rail section, 60E1 or 60E2.
    #[arg(long, default_value = "60E1")]
    pub rail: String,
    /// Track: rail inclination (1:40, 1:20, 0).
    #[arg(long, default_value = "0")]
    pub inclination: String,
    /// Track: number of sleepers (the section is sleepers × spacing long).
    #[arg(long, default_value_t = 64)]
    pub sleepers: usize,
    /// Track: sleeper spacing [m].
    #[arg(long, default_value_t = 0.6)]
    pub spacing: f64,
    /// Track: cut-off of the track's own modes [Hz].
    #[arg(long, default_value_t = 1500.0)]
    pub cutoff: f64,
    /// Track: cut-off of the rail ring basis [Hz].
    #[arg(long, default_value_t = 3000.0)]
    pub rail_cutoff: f64,
    /// Track: receptance band [Hz], as f0,f1 (clipped to the track cut-off).
    #[arg(long, value_delimiter = ',', default_value = "20,3000")]
    pub band: Vec<f64>,
}

/// Wheelset modes: half model, harmonics `harmonics`, `n` modes per harmonic and symmetry.
pub fn wheelset_modes(
    geom: &WheelsetGeometry,
    h: f64,
    harmonics: &[u32],
    n: usize,
    mat: &Material,
    hash: String,
) -> FemResult<ModalData> {
    let mesh = geom.half_mesh(h)?;
    let mid: Vec<usize> = mesh.nodes_where(|x| x[1].abs() < 1e-9);
    let mut modes = Vec::new();
    for &k in harmonics {
        for sym in [Symmetry::Symmetric, Symmetry::Antisymmetric] {
            let mut c = axis_constraints(&mesh, k, 1e-9);
            c.extend(symmetry_plane(&mid, 1, sym));
            let sys = assemble(&mesh, &Axisymmetric { k }, mat, &c, &[])?;
            let e = solve(
                &sys,
                &EigenOptions {
                    modes: n,
                    ..Default::default()
                },
            )?;
            for i in 0..e.lambda.len() {
                modes.push(Mode::from_eigenvector(
                    k as f64,
                    Some(sym),
                    e.lambda[i],
                    &e.vectors[i],
                    &sys.dofs,
                    2.0,
                ));
            }
        }
    }
    let mass = 2.0 * mat.density * mesh.integrate(|x| 2.0 * std::f64::consts::PI * x[0]);
    Ok(ModalData::new(
        "axisymmetric",
        hash,
        *mat,
        mesh,
        mass,
        modes,
    ))
}

/// Rail modes per unit length at wavenumbers `kappa` [rad/m].
pub fn rail_modes(
    name: &str,
    h: f64,
    kappa: &[f64],
    n: usize,
    mat: &Material,
    hash: String,
) -> FemResult<ModalData> {
    let mesh = rail::rail_mesh(name, h)?;
    let mut modes = Vec::new();
    for &q in kappa {
        let sys = assemble(&mesh, &Prismatic { kappa: q }, mat, &[], &[])?;
        let e = solve(
            &sys,
            &EigenOptions {
                modes: n,
                shift: -1.0,
                ..Default::default()
            },
        )?;
        for i in 0..e.lambda.len() {
            modes.push(Mode::from_eigenvector(
                q,
                None,
                e.lambda[i],
                &e.vectors[i],
                &sys.dofs,
                1.0,
            ));
        }
    }
    let mass = mat.density * mesh.section_properties().area;
    Ok(ModalData::new("prismatic", hash, *mat, mesh, mass, modes))
}

/// Run `embers modes`.
pub fn run_modes(a: &ModesArgs) -> anyhow::Result<()> {
    if a.body.eq_ignore_ascii_case("track") {
        return run_track(a);
    }
    let mat = Material::steel();
    let is_wheelset = a.body.eq_ignore_ascii_case("wheelset");
    if !is_wheelset && a.body != "60E1" && a.body != "60E2" {
        anyhow::bail!(
            "unknown body '{}': use wheelset, 60E1, 60E2 or track",
            a.body
        );
    }
    let h = a.h.unwrap_or(if is_wheelset { 0.02 } else { 0.005 });
    let key = format!(
        "{}|h={h}|k={:?}|kappa={:?}|n={}|{mat:?}|{}",
        a.body,
        a.harmonics,
        a.kappa,
        a.modes,
        if is_wheelset {
            super::wheelset::WHEELSET_920
        } else {
            ""
        }
    );
    let hash = modal::inputs_hash(key.as_bytes());
    let t0 = std::time::Instant::now();
    let (data, hit) = modal::cached(&a.cache, &hash, || {
        if is_wheelset {
            wheelset_modes(
                &WheelsetGeometry::coach_920(),
                h,
                &a.harmonics,
                a.modes,
                &mat,
                hash.clone(),
            )
        } else {
            rail_modes(&a.body, h, &a.kappa, a.modes, &mat, hash.clone())
        }
    })?;
    let secs = t0.elapsed().as_secs_f64();
    std::fs::create_dir_all(&a.out)?;
    modal::write(&a.out.join(format!("{}-modal.json", a.body)), &data)?;
    if !a.no_plots {
        let mut count = std::collections::HashMap::new();
        for (i, m) in data.modes.iter().enumerate() {
            if m.frequency_hz < 1.0 {
                continue;
            }
            let c = count
                .entry((m.harmonic.to_bits(), m.symmetry.map(|s| s.to_string())))
                .or_insert(0);
            *c += 1;
            if *c > 3 {
                continue;
            }
            let tag = match m.symmetry {
                Some(s) => format!("k{}-{s}-{i}", m.harmonic),
                None => format!("kappa{}-{i}", m.harmonic),
            };
            let title = format!("{} mode {i}: {} {:.1} Hz", a.body, tag, m.frequency_hz);
            let p = a.out.join(format!("{}-{tag}.png", a.body));
            plot::section_mode(&p, &data.mesh, &m.shape, &title, 0.08)
                .map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?;
            if is_wheelset && m.harmonic >= 1.0 {
                let p = a.out.join(format!("{}-{tag}-3d.png", a.body));
                plot::revolution_mode(&p, &data.mesh, &m.shape, m.harmonic as u32, &title, 0.05)
                    .map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?;
            }
        }
    }
    // rail: section properties with the shear centre (Trefftz, from the warping function)
    let section = if is_wheelset {
        None
    } else {
        let p = data.mesh.section_properties();
        let (t, _) = embers_framework::fem::prismatic::warping(&data.mesh)?;
        Some(serde_json::json!({
            "area_cm2": p.area * 1e4, "i_horizontal_axis_cm4": p.i_about_x0 * 1e8, "i_vertical_axis_cm4": p.i_about_x1 * 1e8,
            "centroid_mm": [p.centroid[0] * 1e3, p.centroid[1] * 1e3], "shear_centre_mm": [t.shear_centre[0] * 1e3, t.shear_centre[1] * 1e3],
            "torsion_constant_cm4": t.j * 1e8, "warping_constant_cm6": t.warping_constant * 1e12,
            "axes": "y lateral, z up from the crown [mm]"
        }))
    };
    if a.json {
        let rows: Vec<serde_json::Value> = data
            .modes
            .iter()
            .map(|m| serde_json::json!({"harmonic": m.harmonic, "symmetry": m.symmetry.map(|s| s.to_string()), "frequency_hz": m.frequency_hz, "modal_mass_kg": m.modal_mass}))
            .collect();
        println!(
            "{}",
            serde_json::json!({"body": a.body, "nodes": data.mesh.nodes.len(), "elements": data.mesh.elements.len(), "mass_kg": data.mass, "cached": hit, "seconds": secs, "section": section, "modes": rows})
        );
    } else {
        println!(
            "# {}: {} nodes, {} elements, mass {:.1} kg{}; {} ({secs:.2} s)",
            a.body,
            data.mesh.nodes.len(),
            data.mesh.elements.len(),
            data.mass,
            if is_wheelset { "" } else { "/m" },
            if hit { "from cache" } else { "computed" }
        );
        if let Some(sec) = &section {
            println!(
                "# section: A {:.2} cm², I_h {:.1} cm⁴, I_v {:.1} cm⁴, centroid z {:.2} mm, shear centre z {:.2} mm (from the crown), J {:.1} cm⁴, I_ω {:.0} cm⁶",
                sec["area_cm2"].as_f64().unwrap_or(f64::NAN), sec["i_horizontal_axis_cm4"].as_f64().unwrap_or(f64::NAN), sec["i_vertical_axis_cm4"].as_f64().unwrap_or(f64::NAN),
                sec["centroid_mm"][1].as_f64().unwrap_or(f64::NAN), sec["shear_centre_mm"][1].as_f64().unwrap_or(f64::NAN), sec["torsion_constant_cm4"].as_f64().unwrap_or(f64::NAN), sec["warping_constant_cm6"].as_f64().unwrap_or(f64::NAN)
            );
        }
        println!(
            "{:>10} {:>9} {:>12} {:>14}",
            if is_wheelset { "k" } else { "kappa_rad/m" },
            "symmetry",
            "freq_Hz",
            "modal_mass_kg"
        );
        for m in &data.modes {
            println!(
                "{:>10} {:>9} {:>12.2} {:>14.3}",
                m.harmonic,
                m.symmetry.map_or("-".into(), |s| s.to_string()),
                m.frequency_hz,
                m.modal_mass
            );
        }
    }
    Ok(())
}

/// `embers modes track`: the elastic track with the command line's parameters.
fn run_track(a: &ModesArgs) -> anyhow::Result<()> {
    use crate::track::elastic::TrackParams;
    let inclination = crate::geometry::track::parse_inclination(&a.inclination)
        .map_err(|e| anyhow::anyhow!("--inclination: {e}"))?;
    let [f0, f1] = a.band[..] else {
        anyhow::bail!("--band takes two frequencies f0,f1 [Hz], got {:?}", a.band);
    };
    if !(f0 > 0.0 && f1 > f0 && f1.is_finite()) {
        anyhow::bail!("--band {f0},{f1}: need 0 < f0 < f1 [Hz]");
    }
    let params = TrackParams {
        rail: a.rail.clone(),
        inclination,
        sleepers: a.sleepers,
        spacing: a.spacing,
        cutoff_hz: a.cutoff,
        rail_cutoff_hz: a.rail_cutoff,
        mesh_size: a.h.unwrap_or(TrackParams::default().mesh_size),
        ..Default::default()
    };
    crate::track::receptance::run(&crate::track::receptance::TrackModesArgs {
        params,
        out: a.out.clone(),
        band: (f0, f1),
        json: a.json,
        no_plots: a.no_plots,
    })
}

#[cfg(test)]
mod tests;
