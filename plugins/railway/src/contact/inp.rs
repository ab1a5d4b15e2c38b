//! Reader of the subset of Vollebregt's CONTACT `.inp` format used by the reference cases
//! (CONTACT user guide, doc/user-guide.tex, chapters "Input for module 3" and §5): MODULE 3 with
//! Hertzian (IPOTCN < 0) or quadratic non-Hertzian (IPOTCN = 1, 3; IBASE = 1) geometry,
//! the normal problem (N: force or approach), shifts (T = 1) and steady rolling (T = 3) with
//! creepages or prescribed forces (F), Coulomb friction (L = 0), the exact theory (M = 0) or
//! FASTSIM (M = 3, B = 2/3 Hertzian bounds). Control integers are read digit by digit from the
//! right, as CONTACT does. Everything else (falling friction L = 4, interface layers M = 4,
//! FaStrip M = 5, MODULE 1 wheel–rail geometry) is recognised and reported as unsupported for
//! that case. Units of the file: mm, N, N/mm²; converted to SI here.

use std::path::Path;

use super::exact::{ExactTangential, ForceTarget, TangentialMotion};
use super::fastsim::{Fastsim, SlopeReduction, TractionBound};
use super::friction::FallingFriction;
use super::grid::{GapGrid, Grid};
use super::normal::{BemNormal, NormalSolverKind};
use super::{hertz, ContactError, Creepage, Material, NormalLoad, TractionField};

/// One result line of a `.inp` run (CONTACT's units).
#[derive(Debug, Clone, serde::Serialize)]
pub struct InpResult {
    /// case number, from 1
    pub case: usize,
    /// module number
    pub module: u32,
    /// normal force [N]
    #[serde(rename = "fn")]
    pub fn_: f64,
    /// longitudinal force [N]
    pub fx: f64,
    /// lateral force [N] (module 3)
    pub fy: f64,
    /// spin moment [N·mm]
    pub mn: f64,
    /// maximum pressure [N/mm²]
    pub pmax: f64,
    /// approach [mm]
    pub pen: f64,
    /// elements in contact
    pub n_contact: usize,
    /// elements in adhesion
    pub n_adhesion: usize,
    /// elements in slip
    pub n_slip: usize,
    /// creepage ξ (or shift [mm]) used or found
    pub cksi: f64,
    /// creepage η (or shift [mm])
    pub ceta: f64,
    /// Fx/(μFn)
    pub fx_rel: f64,
    /// Fy/(μFn)
    pub fy_rel: f64,
    /// contact patch number (MODULE 1), from 1
    #[serde(skip_serializing_if = "Option::is_none")]
    pub patch: Option<usize>,
    /// lateral force in the contact frame, towards the track centre [N] (MODULE 1)
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fs: Option<f64>,
    /// spin creepage used [1/mm] (MODULE 1)
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cphi: Option<f64>,
    /// rolling speed [mm/s] (MODULE 1)
    #[serde(skip_serializing_if = "Option::is_none")]
    pub veloc: Option<f64>,
    /// contact reference point on the rail profile (CONTACT's YCP(R), mirrored for the left rail) [mm] (MODULE 1)
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ycp_rail: Option<f64>,
    /// lateral position of the patch reference point on the wheel profile (from the taping line, to the field side) [mm] (MODULE 1)
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ycp_wheel_ref: Option<f64>,
    /// contact angle [rad] (MODULE 1)
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delta: Option<f64>,
    /// the method used
    pub method: String,
    /// set when the case could not be computed
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unsupported: Option<String>,
    /// traction field (not serialised)
    #[serde(skip)]
    pub field: Option<TractionField>,
}

#[derive(Debug, Clone)]
struct State {
    digits: [u32; 24],
    maxgs: usize,
    eps: f64,
    fn_or_pen: f64,
    cksi: f64,
    ceta: f64,
    cphi: f64,
    fstat: f64,
    fkin: f64,
    chi: f64,
    g: f64,
    nu: f64,
    k0_mf: f64,
    alfa_mf: f64,
    beta_mf: f64,
    /// rolling speed VELOC [mm/s]
    veloc: f64,
    /// L = 4: exponential falling friction with memory (SI)
    falling: Option<FallingFriction>,
    /// M = 4: flexibility h₃/G₃ of the elastic interface layer [m/Pa]
    layer: f64,
    ipotcn: i32,
    grid_line: Vec<f64>,
    b: [f64; 6],
    unsupported_law: Option<String>,
}

impl Default for State {
    fn default() -> Self {
        Self {
            digits: [0; 24],
            maxgs: 1000,
            eps: 1e-6,
            fn_or_pen: 0.0,
            cksi: 0.0,
            ceta: 0.0,
            cphi: 0.0,
            fstat: 0.3,
            fkin: 0.3,
            chi: 0.0,
            g: 82000.0,
            nu: 0.28,
            k0_mf: 1.0,
            alfa_mf: 1.0,
            beta_mf: 1.0,
            veloc: 1.0,
            falling: None,
            layer: 0.0,
            ipotcn: -1,
            grid_line: Vec::new(),
            b: [0.0; 6],
            unsupported_law: None,
        }
    }
}

pub(crate) struct Lines {
    pub(crate) lines: Vec<(usize, Vec<String>)>,
    pub(crate) pos: usize,
    pub(crate) file: String,
}

impl Lines {
    pub(crate) fn next(&mut self, what: &str) -> Result<(usize, Vec<String>), ContactError> {
        let l = self.lines.get(self.pos).cloned().ok_or_else(|| {
            ContactError::InvalidInput(format!(
                "{}: unexpected end of file, expected {what}",
                self.file
            ))
        })?;
        self.pos += 1;
        Ok(l)
    }
    pub(crate) fn nums(&mut self, what: &str, n: usize) -> Result<Vec<f64>, ContactError> {
        let (ln, toks) = self.next(what)?;
        let mut v = Vec::new();
        for t in &toks {
            match parse_num(t) {
                Some(x) => v.push(x),
                None => break,
            }
        }
        if v.len() < n {
            return Err(ContactError::InvalidInput(format!(
                "{}:{ln}: expected {n} numbers ({what}), found {}",
                self.file,
                v.len()
            )));
        }
        Ok(v)
    }
}

/// Parse a number, accepting Fortran `d` exponents and the CONTACT degree suffix (`180d`).
pub(crate) fn parse_num(t: &str) -> Option<f64> {
    if let Some(deg) = t.strip_suffix(['d', 'D']) {
        return deg.parse::<f64>().ok().map(f64::to_radians);
    }
    t.replace(['d', 'D'], "e").parse::<f64>().ok()
}

fn tokenize(text: &str) -> Vec<(usize, Vec<String>)> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('%').next().unwrap_or("");
        let mut toks = Vec::new();
        let mut rest = line.trim();
        while !rest.is_empty() {
            if let Some(r) = rest.strip_prefix('\'') {
                let end = r.find('\'').unwrap_or(r.len());
                toks.push(format!("'{}'", &r[..end]));
                rest = r.get(end + 1..).unwrap_or("").trim_start();
            } else {
                let end = rest.find(char::is_whitespace).unwrap_or(rest.len());
                toks.push(rest[..end].trim_end_matches(',').to_string());
                rest = rest[end..].trim_start();
            }
        }
        if !toks.is_empty() {
            out.push((i + 1, toks));
        }
    }
    out
}

/// Digits of a control integer from the right: d[0] is the last digit.
pub(crate) fn digits(t: &str) -> [u32; 8] {
    let mut d = [0; 8];
    for (k, c) in t
        .chars()
        .rev()
        .filter(|c| c.is_ascii_digit())
        .take(8)
        .enumerate()
    {
        d[k] = c.to_digit(10).unwrap_or(0);
    }
    d
}

/// Run all cases of a CONTACT `.inp` file; profiles of MODULE 1 would be found relative to `path`.
pub fn run_file(path: &Path) -> anyhow::Result<Vec<InpResult>> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    Ok(run_text_in(
        &text,
        &path.display().to_string(),
        path.parent(),
    )?)
}

/// The wheel–rail (MODULE 1) cases of a CONTACT input file, set up but not solved: profiles,
/// pose and load of each, to run other contact models on CONTACT's geometry. Cases that are
/// not MODULE 1 are skipped.
pub fn module1_cases(path: &Path) -> anyhow::Result<Vec<super::inp_wr::Module1Case>> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    let mut cases = Vec::new();
    walk(
        &text,
        &path.display().to_string(),
        path.parent(),
        Some(&mut cases),
    )?;
    Ok(cases)
}

/// Run all cases of `.inp` text (`file` names it in messages); MODULE 1 profiles are looked up
/// in the current directory.
pub fn run_text(text: &str, file: &str) -> Result<Vec<InpResult>, ContactError> {
    run_text_in(text, file, None)
}

/// Run all cases of `.inp` text; MODULE 1 profile files are found relative to `dir`.
pub fn run_text_in(
    text: &str,
    file: &str,
    dir: Option<&Path>,
) -> Result<Vec<InpResult>, ContactError> {
    walk(text, file, dir, None)
}

/// Read and solve (or with `collect`, only set up the MODULE 1 cases of) `.inp` text.
fn walk(
    text: &str,
    file: &str,
    dir: Option<&Path>,
    collect: Option<&mut Vec<super::inp_wr::Module1Case>>,
) -> Result<Vec<InpResult>, ContactError> {
    let mut lines = Lines {
        lines: tokenize(text),
        pos: 0,
        file: file.to_string(),
    };
    let mut st = State::default();
    let mut out = Vec::new();
    let mut normal = BemNormal::new(NormalSolverKind::Auto);
    let mut case = 0;
    let mut wr = super::inp_wr::WrState::default();
    let collecting = collect.is_some();
    if collecting {
        wr.collect = Some(Vec::new());
    }
    loop {
        let (ln, toks) = lines.next("MODULE line")?;
        let module: u32 = toks[0].parse().map_err(|_| {
            ContactError::InvalidInput(format!(
                "{file}:{ln}: expected a MODULE number, found '{}'",
                toks[0]
            ))
        })?;
        if module == 0 {
            break;
        }
        case += 1;
        if module == 1 {
            match wr.read_case(&mut lines, dir) {
                Ok(()) => {}
                Err(ContactError::Unsupported(m)) => {
                    skip_to_module(&mut lines);
                    out.push(unsupported(case, 1, &m));
                    continue;
                }
                Err(e) => return Err(e),
            }
            match wr.solve(case) {
                Ok(mut v) => out.append(&mut v),
                Err(ContactError::Unsupported(m)) => out.push(unsupported(case, 1, &m)),
                Err(e) => {
                    return Err(ContactError::InvalidInput(format!(
                        "{file}, case {case}: {e}"
                    )))
                }
            }
            continue;
        }
        if module != 3 {
            // skip to the next MODULE line: a line whose second token is MODULE
            while let Some((_, t)) = lines.lines.get(lines.pos) {
                if t.len() >= 2 && t[1].eq_ignore_ascii_case("MODULE") {
                    break;
                }
                lines.pos += 1;
            }
            out.push(unsupported(
                case,
                module,
                &format!("MODULE {module} is not supported by this reader"),
            ));
            continue;
        }
        match read_case(&mut lines, &mut st) {
            Ok(()) => {}
            Err(e) => return Err(e),
        }
        if collecting {
            continue;
        }
        out.push(match solve_case(&st, &mut normal, case) {
            Ok(r) => r,
            Err(ContactError::Unsupported(m)) => unsupported(case, 3, &m),
            Err(e) => {
                return Err(ContactError::InvalidInput(format!(
                    "{file}, case {case}: {e}"
                )))
            }
        });
    }
    if let (Some(c), Some(v)) = (collect, wr.collect.take()) {
        *c = v;
    }
    Ok(out)
}

fn skip_to_module(lines: &mut Lines) {
    while let Some((_, t)) = lines.lines.get(lines.pos) {
        if t.len() >= 2 && t[1].eq_ignore_ascii_case("MODULE") {
            break;
        }
        lines.pos += 1;
    }
}

pub(crate) fn unsupported(case: usize, module: u32, msg: &str) -> InpResult {
    InpResult {
        case,
        module,
        fn_: f64::NAN,
        fx: f64::NAN,
        fy: f64::NAN,
        mn: f64::NAN,
        pmax: f64::NAN,
        pen: f64::NAN,
        n_contact: 0,
        n_adhesion: 0,
        n_slip: 0,
        cksi: f64::NAN,
        ceta: f64::NAN,
        fx_rel: f64::NAN,
        fy_rel: f64::NAN,
        patch: None,
        fs: None,
        cphi: None,
        veloc: None,
        ycp_rail: None,
        ycp_wheel_ref: None,
        delta: None,
        method: String::new(),
        unsupported: Some(msg.to_string()),
        field: None,
    }
}

// digit slots in State::digits
const P: usize = 0;
const B: usize = 1;
const T: usize = 2;
const N: usize = 3;
const F: usize = 4;
const S: usize = 5;
const L: usize = 6;
const D: usize = 7;
const C: usize = 8;
const M: usize = 9;
const E: usize = 11;
const G: usize = 13;
const X: usize = 17;

fn read_case(lines: &mut Lines, st: &mut State) -> Result<(), ContactError> {
    let file = lines.file.clone();
    let (_, t1) = lines.next("P-B-T-N-F-S digits")?;
    let d1 = digits(&t1[0]);
    for (k, slot) in [S, F, N, T, B, P].into_iter().enumerate() {
        st.digits[slot] = d1[k];
    }
    let (_, t2) = lines.next("L-D-C-M-Z-E digits")?;
    let d2 = digits(&t2[0]);
    for (k, slot) in [E, 10, M, C, D, L].into_iter().enumerate() {
        st.digits[slot] = d2[k];
    }
    let (_, t3) = lines.next("H-G-I-A-O-W-R digits")?;
    let d3 = digits(&t3[0]);
    for (k, slot) in [18, 19, 20, 21, 22, G, 12, X].into_iter().enumerate() {
        st.digits[slot] = d3[k];
    }
    let dg = |k: usize| st.digits[k];
    if dg(X) >= 1 {
        lines.next("debug flags")?;
    }
    if dg(G) != 1 {
        let v = lines.nums("MAXGS, MAXIN, MAXNR, MAXOUT, EPS", 5)?;
        st.maxgs = v[0] as usize;
        st.eps = v[4];
    }
    let v = lines.nums("FN/PEN, CKSI/FX, CETA/FY, CPHI", 4)?;
    st.fn_or_pen = v[0];
    st.cksi = v[1];
    st.ceta = v[2];
    st.cphi = v[3];
    st.unsupported_law = None;
    match dg(L) {
        0 => {
            let v = lines.nums("FSTAT, FKIN", 2)?;
            st.fstat = v[0];
            st.fkin = v[1];
            st.falling = None;
        }
        1 => {}
        4 => {
            let v = lines.nums("FKIN, FEXP1, SABSH1, FEXP2, SABSH2", 5)?;
            let w = lines.nums("MEMDST, MEM_S0", 2)?;
            let mm = 1e-3;
            let law = FallingFriction {
                mu_kin: v[0],
                mu_exp: [v[1], v[3]],
                half_speed: [v[2] * mm, v[4] * mm],
                memory_distance: w[0] * mm,
                memory_speed: w[1] * mm,
            };
            // CONTACT reports F/(μ_stat Fn) with μ_stat = μ_s(0)
            st.fstat = law.mu_static();
            st.fkin = v[0];
            st.falling = Some(law);
        }
        l => {
            return Err(ContactError::Unsupported(format!(
                "{file}: friction law L = {l}"
            )))
        }
    }
    if dg(L) == 1 && st.unsupported_law.is_none() {
        // maintained
    }
    let t = dg(T);
    if dg(D) >= 1 && (t == 2 || t == 3) {
        let v = lines.nums("CHI, DQ, VELOC", 3)?;
        st.chi = v[0];
        st.veloc = v[2];
    }
    if dg(C) >= 1 {
        let v = lines.nums("POISS 1,2, GG 1,2", 4)?;
        let mat = Material::combine(v[2], v[0], v[3], v[1])?;
        st.g = mat.shear_modulus;
        st.nu = mat.poisson;
        match dg(M) {
            0 => {}
            3 | 5 => {
                let v = lines.nums("K0_MF, ALFAMF, BETAMF", 3)?;
                st.k0_mf = v[0];
                st.alfa_mf = v[1];
                st.beta_mf = v[2];
            }
            4 => {
                let v = lines.nums("GG3, LAYTHK, TAUCRT, GGPLST", 4)?;
                if !(v[0] > 0.0) || v[1] < 0.0 {
                    return Err(ContactError::InvalidInput(format!(
                        "{file}: interface layer GG3 = {} N/mm² must be > 0 and LAYTHK = {} mm ≥ 0",
                        v[0], v[1]
                    )));
                }
                if v[2] > 1e-10 {
                    return Err(ContactError::Unsupported(format!(
                        "{file}: plasticity of the interface layer (TAUCRT = {} > 0)",
                        v[2]
                    )));
                }
                // u = (h₃/G₃)·p: mm / (N/mm²) → m/Pa
                st.layer = v[1] * 1e-3 / (v[0] * 1e6);
            }
            m => {
                return Err(ContactError::Unsupported(format!(
                    "{file}: material model M = {m}"
                )))
            }
        }
    }
    if dg(D) >= 1 {
        let v = lines.nums("IPOTCN", 1)?;
        st.ipotcn = v[0] as i32;
        st.grid_line = lines.nums("potential contact (MX, MY, ...)", 5)?;
        if st.ipotcn > 0 {
            let v = lines.nums("IBASE, IPLAN", 2)?;
            let (ibase, iplan) = (v[0] as i32, v[1] as i32);
            if ibase != 1 {
                return Err(ContactError::Unsupported(format!(
                    "{file}: undeformed distance IBASE = {ibase}"
                )));
            }
            let b = lines.nums("B1..B6", 6)?;
            st.b.copy_from_slice(&b[..6]);
            if iplan != 1 {
                return Err(ContactError::Unsupported(format!(
                    "{file}: planform IPLAN = {iplan}"
                )));
            }
        }
    }
    if dg(E) == 9 {
        return Err(ContactError::Unsupported(format!(
            "{file}: extra rigid slip E = 9"
        )));
    }
    if dg(S) >= 1 {
        return Err(ContactError::Unsupported(format!(
            "{file}: subsurface stresses S ≥ 1"
        )));
    }
    Ok(())
}

fn solve_case(st: &State, normal: &mut BemNormal, case: usize) -> Result<InpResult, ContactError> {
    let dg = |k: usize| st.digits[k];
    if let Some(l) = &st.unsupported_law {
        return Err(ContactError::Unsupported(l.clone()));
    }
    match dg(M) {
        0 | 3 | 4 => {}
        5 => return Err(ContactError::Unsupported("FaStrip (M = 5)".into())),
        m => return Err(ContactError::Unsupported(format!("M = {m}"))),
    }
    let mat = Material::new(st.g * 1e6, st.nu)?;
    let mm = 1e-3;
    let force_given = dg(N) == 1;
    let load = if force_given {
        NormalLoad::Force(st.fn_or_pen)
    } else {
        NormalLoad::Approach(st.fn_or_pen * mm)
    };
    let gl = &st.grid_line;
    let (mx, my) = (gl[0] as usize, gl[1] as usize);
    // geometry
    let (gap, hz) = if st.ipotcn < 0 {
        let hz = match st.ipotcn {
            -1 => {
                let (a1, b1) = (gl[2] / mm, gl[3] / mm);
                match load {
                    NormalLoad::Force(f) => hertz::from_curvatures(a1, b1, f, &mat)?,
                    NormalLoad::Approach(d) => hertz::from_approach(a1, b1, d, &mat)?,
                }
            }
            -2 => {
                let a1 = gl[2] / mm;
                let b1 = hertz::curvature_b_for_ratio(a1, gl[3])?;
                match load {
                    NormalLoad::Force(f) => hertz::from_curvatures(a1, b1, f, &mat)?,
                    NormalLoad::Approach(d) => hertz::from_approach(a1, b1, d, &mat)?,
                }
            }
            -3 => {
                let NormalLoad::Force(f) = load else {
                    return Err(ContactError::Unsupported(
                        "IPOTCN = −3 with prescribed approach".into(),
                    ));
                };
                hertz::from_semi_axes(gl[2] * mm, gl[3] * mm, f, &mat)?
            }
            i => return Err(ContactError::Unsupported(format!("IPOTCN = {i}"))),
        };
        let scale = gl[4];
        let grid = Grid::centred(scale * hz.a, scale * hz.b, mx, my)?;
        (GapGrid::quadratic(grid, hz.curv_a, hz.curv_b), Some(hz))
    } else {
        let (dx, dy) = (gl[4] * mm, gl[5] * mm);
        let (x0, y0) = match st.ipotcn {
            1 => (gl[2] * mm, gl[3] * mm),
            3 => (gl[2] * mm - 0.5 * dx, gl[3] * mm - 0.5 * dy),
            i => return Err(ContactError::Unsupported(format!("IPOTCN = {i}"))),
        };
        let grid = Grid::new(x0, y0, dx, dy, mx, my)?;
        let b = st.b;
        // h = b1 x² + b2 xy + b3 y² + b4 x + b5 y + b6 (x, y, h in mm)
        let gap = GapGrid::from_fn(grid, |x, y| {
            let (x, y) = (x / mm, y / mm);
            (b[0] * x * x + b[1] * x * y + b[2] * y * y + b[3] * x + b[4] * y + b[5]) * mm
        })?;
        (gap, None)
    };
    let grid = gap.grid;
    // normal problem
    let bound = dg(B);
    let (pn, approach) = if bound == 2 || bound == 3 {
        let hz = hz.ok_or_else(|| {
            ContactError::Unsupported("prescribed pressure B = 2/3 needs Hertzian input".into())
        })?;
        let fn_ = hz.force;
        let mut p = vec![0.0; grid.len()];
        for iy in 0..grid.ny {
            for ix in 0..grid.nx {
                let q = 1.0 - (grid.xc(ix) / hz.a).powi(2) - (grid.yc(iy) / hz.b).powi(2);
                if q > 0.0 {
                    p[iy * grid.nx + ix] = if bound == 3 {
                        2.0 * fn_ / (std::f64::consts::PI * hz.a * hz.b) * q
                    } else {
                        1.5 * fn_ / (std::f64::consts::PI * hz.a * hz.b) * q.sqrt()
                    };
                }
            }
        }
        (p, hz.approach)
    } else if bound == 0 {
        normal.tolerance = 1e-9;
        let ns = normal.solve_gap(&gap, load, &mat)?;
        (ns.field.expect("BEM field").1, ns.approach)
    } else {
        return Err(ContactError::Unsupported(format!(
            "traction bound B = {bound}"
        )));
    };
    let area = grid.element_area();
    let fn_: f64 = pn.iter().sum::<f64>() * area;
    let mu = st.fkin;
    let t = dg(T);
    let reverse = (st.chi - std::f64::consts::PI).abs() < 0.1;
    if t == 3 && !(reverse || st.chi.abs() < 0.1) {
        return Err(ContactError::Unsupported(format!(
            "rolling direction χ = {} rad (only 0 and π)",
            st.chi
        )));
    }
    let mut r = InpResult {
        case,
        module: 3,
        fn_,
        fx: 0.0,
        fy: 0.0,
        mn: 0.0,
        pmax: pn.iter().cloned().fold(0.0, f64::max) * 1e-6,
        pen: approach / mm,
        n_contact: pn.iter().filter(|&&p| p > 0.0).count(),
        n_adhesion: 0,
        n_slip: 0,
        cksi: st.cksi,
        ceta: st.ceta,
        fx_rel: 0.0,
        fy_rel: 0.0,
        patch: None,
        fs: None,
        cphi: None,
        veloc: None,
        ycp_rail: None,
        ycp_wheel_ref: None,
        delta: None,
        method: String::new(),
        unsupported: None,
        field: None,
    };
    if t == 0 {
        r.method = "normal (BEM)".into();
        r.n_adhesion = r.n_contact;
        return Ok(r);
    }
    if t != 1 && t != 3 {
        return Err(ContactError::Unsupported(format!(
            "tangential problem T = {t}"
        )));
    }
    let f_digit = dg(F);
    // creepages in SI: rolling dimensionless and φ [1/m]; shifts [m] and [rad]
    let (cx, cy) = if t == 1 {
        (st.cksi * mm, st.ceta * mm)
    } else {
        (st.cksi, st.ceta)
    };
    let cphi = if t == 1 { st.cphi } else { st.cphi / mm };
    let creep = Creepage {
        xi: cx,
        eta: cy,
        phi: cphi,
    };
    let (totals, field) = if dg(M) == 3 {
        if t != 3 {
            return Err(ContactError::Unsupported("FASTSIM for shifts".into()));
        }
        let hz =
            hz.ok_or_else(|| ContactError::Unsupported("FASTSIM needs Hertzian input".into()))?;
        // modified FASTSIM (CONTACT user guide, M = 3): one friction coefficient for the patch,
        // μ_s at the slip velocity V·√(ξ² + η²) of the rigid slip (no friction memory), and the
        // slope factor k from that μ; K0_MF = ALFAMF = 1 is Kalker's FASTSIM
        let mu_eff = match &st.falling {
            Some(law) => law.mu_steady(st.veloc * mm * creep.xi.hypot(creep.eta)),
            None => mu,
        };
        let slope = SlopeReduction {
            k0: st.k0_mf,
            alpha_inf: st.alfa_mf,
            beta: st.beta_mf,
        }
        .factor(hz.a, hz.b, &creep, mu_eff, fn_, &mat);
        let fs = Fastsim {
            nx: 0,
            ny: 0,
            bound: if bound == 2 {
                TractionBound::Elliptic
            } else {
                TractionBound::Parabolic
            },
            slope,
        };
        r.method = format!(
            "{}FASTSIM on the grid ({:?} bound{})",
            if (slope - 1.0).abs() > 1e-12 {
                "modified "
            } else {
                ""
            },
            fs.bound,
            if st.falling.is_some() {
                ", falling friction"
            } else {
                ""
            }
        );
        let (tt, f) = fs.solve_grid(&grid, &pn, hz.a, hz.b, &creep, mu_eff, &mat, reverse)?;
        (tt, f)
    } else {
        let motion = if t == 1 {
            TangentialMotion::Shift
        } else {
            TangentialMotion::SteadyRolling { reverse }
        };
        let mut ex = ExactTangential::new(motion);
        ex.tolerance = (st.eps * 0.1).clamp(1e-9, 1e-5);
        ex.max_iterations = 20000;
        if dg(M) == 4 {
            ex.layer_flexibility = st.layer;
        }
        r.method = format!(
            "exact theory ({}{}{})",
            if t == 1 { "shift" } else { "steady rolling" },
            if dg(M) == 4 {
                ", elastic interface layer"
            } else {
                ""
            },
            if st.falling.is_some() {
                ", falling friction"
            } else {
                ""
            }
        );
        let tt = if let Some(law) = &st.falling {
            if f_digit != 0 {
                return Err(ContactError::Unsupported(
                    "falling friction with prescribed forces (F ≥ 1)".into(),
                ));
            }
            ex.solve_field_falling(&grid, &pn, &creep, law, st.veloc * mm, &mat)?
                .0
        } else if f_digit == 0 {
            ex.solve_field(&grid, &pn, &creep, mu, &mat)?.0
        } else {
            let target = ForceTarget {
                fx: Some(st.cksi * st.fstat * fn_),
                fy: if f_digit == 2 {
                    Some(st.ceta * st.fstat * fn_)
                } else {
                    None
                },
            };
            let mut c = creep;
            if f_digit >= 1 {
                c.xi = 0.0;
            }
            if f_digit == 2 {
                c.eta = 0.0;
            }
            let tt = ex
                .solve_force_target(&grid, &pn, &c, target, mu, &mat, 1e-6)?
                .0;
            let lc = ex.last_creepage;
            let back = if t == 1 { 1.0 / mm } else { 1.0 };
            r.cksi = lc.xi * back;
            r.ceta = if f_digit == 2 { lc.eta * back } else { r.ceta };
            tt
        };
        (tt, ex.field(&pn).expect("field"))
    };
    let (_, na, ns) = field.counts();
    r.fx = totals.fx;
    r.fy = totals.fy;
    r.mn = totals.mz / mm;
    r.n_adhesion = na;
    r.n_slip = ns;
    r.fx_rel = totals.fx / (st.fstat * fn_);
    r.fy_rel = totals.fy / (st.fstat * fn_);
    r.field = Some(field);
    Ok(r)
}
