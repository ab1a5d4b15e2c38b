//! Hertz's solution of the normal contact of two elastic bodies with a quadratic gap
//! h = A·x² + B·y² (Hertz 1882; formulas as in Johnson, Contact Mechanics, 1985, §4.2, eqs. 4.36–4.41).
//! The contact is an ellipse with semi-axes a (along x) and b (along y), the pressure
//! p = p₀ √(1 − x²/a² − y²/b²), p₀ = 3F/(2πab). With e² = 1 − (minor/major)² and the complete
//! elliptic integrals K(e), E(e):
//!
//! * C_major = 3F (K − E) / (2π E* a_major³ e²)  (curvature along the major axis),
//! * C_minor / C_major = (E/(1−e²) − K)/(K − E),
//! * approach δ = p₀ · b_minor · K(e) / E*,
//!
//! where E* = G/(1−ν) for elastically similar bodies. The approach–force law follows
//! F ∝ δ^{3/2}.

use super::{ContactError, Material, NormalContact, NormalGeometry, NormalLoad, NormalSolution};

/// Complete elliptic integrals of the first and second kind, K(m) and E(m), with parameter
/// m = e² ∈ [0, 1), by the arithmetic–geometric mean (Abramowitz & Stegun 17.6).
pub fn elliptic_k_e(m: f64) -> (f64, f64) {
    assert!(
        (0.0..1.0).contains(&m),
        "elliptic parameter m = {m} must be in [0, 1)"
    );
    let mut a = 1.0;
    let mut b = (1.0 - m).sqrt();
    let mut c = m.sqrt();
    let mut sum = 0.5 * c * c;
    let mut pow2 = 0.5;
    for _ in 0..40 {
        if c.abs() < 1e-17 {
            break;
        }
        let an = 0.5 * (a + b);
        let bn = (a * b).sqrt();
        c = 0.5 * (a - b);
        pow2 *= 2.0;
        sum += pow2 * c * c;
        a = an;
        b = bn;
    }
    let k = std::f64::consts::PI / (2.0 * a);
    (k, k * (1.0 - sum))
}

/// Hertz solution of one contact.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct HertzSolution {
    /// semi-axis along x (rolling direction) [m]
    pub a: f64,
    /// semi-axis along y (lateral) [m]
    pub b: f64,
    /// maximum pressure p₀ [Pa]
    pub p_max: f64,
    /// approach δ [m]
    pub approach: f64,
    /// normal force F [N]
    pub force: f64,
    /// curvature A along x [1/m]
    pub curv_a: f64,
    /// curvature B along y [1/m]
    pub curv_b: f64,
}

/// (C_minor/C_major, K, E) for eccentricity parameter m = e².
fn curvature_ratio(m: f64) -> (f64, f64, f64) {
    let (k, e) = elliptic_k_e(m);
    if m < 1e-7 {
        // series: (E/(1−m) − K)/(K − E) = 1 + (3/4) m + O(m²)
        return (1.0 + 0.75 * m, k, e);
    }
    ((e / (1.0 - m) - k) / (k - e), k, e)
}

/// Eccentricity parameter m = e² for a ratio of curvatures r = C_minor/C_major ≥ 1: a start from
/// a table of ln q over ln r (q = 1 − m), refined by the secant method on
/// ln ρ(q) − ln r to 1e-13 in ln q (3–4 elliptic integrals instead of the bisection's 50);
/// outside the table (r > 10⁸) the bisection.
fn eccentricity_for_ratio(r: f64) -> f64 {
    if r <= 1.0 + 1e-14 {
        return 0.0;
    }
    let lr = r.ln();
    let t = ratio_table();
    let u = lr / RATIO_STEP;
    if !(u < (t.len() - 1) as f64) {
        return eccentricity_bisection(r);
    }
    let i = u as usize;
    let f = u - i as f64;
    // ln q ≤ 0 (m ≥ 0) throughout
    let g = |lq: f64| curvature_ratio(1.0 - lq.min(0.0).exp()).0.ln() - lr;
    let mut x0 = (t[i] * (1.0 - f) + t[i + 1] * f).min(0.0);
    let mut x1 = x0 - 1e-6;
    let (mut g0, mut g1) = (g(x0), g(x1));
    for _ in 0..20 {
        if g1 == g0 || (x1 - x0).abs() < 1e-13 {
            break;
        }
        let x2 = x1 - g1 * (x1 - x0) / (g1 - g0);
        (x0, g0) = (x1, g1);
        x1 = x2.min(0.0);
        g1 = g(x1);
    }
    if !(x1.is_finite() && g1.abs() < 1e-10) {
        return eccentricity_bisection(r);
    }
    1.0 - x1.min(0.0).exp()
}

/// Step of the start table in ln r.
const RATIO_STEP: f64 = 0.05;

/// ln q at ln r = i · RATIO_STEP, 0 ≤ ln r ≤ ln 10⁸ (bisection, once per process).
fn ratio_table() -> &'static [f64] {
    static TABLE: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let n = (8.0 * std::f64::consts::LN_10 / RATIO_STEP).ceil() as usize + 1;
        (0..n)
            .map(|i| {
                let m = eccentricity_bisection((i as f64 * RATIO_STEP).exp());
                (1.0 - m).ln()
            })
            .collect()
    })
}

/// Eccentricity parameter m for a curvature ratio r ≥ 1 by bisection in ln(1 − m).
fn eccentricity_bisection(r: f64) -> f64 {
    if r <= 1.0 + 1e-14 {
        return 0.0;
    }
    // work in q = 1 − m (= (minor/major)²) on a log scale for very slender ellipses
    let (mut lo, mut hi) = (-60.0f64, 0.0f64); // ln q
                                               // ln q to 1e-13 (q to 1e-13 relative): 50 halvings of the bracket, not more
    while hi - lo > 1e-13 {
        let mid = 0.5 * (lo + hi);
        let m = 1.0 - mid.exp();
        let (rm, _, _) = curvature_ratio(m);
        if rm > r {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    1.0 - (0.5 * (lo + hi)).exp()
}

fn check_curv(a: f64, b: f64) -> Result<(), ContactError> {
    if !(a > 0.0 && b > 0.0 && a.is_finite() && b.is_finite()) {
        return Err(ContactError::InvalidInput(format!(
            "Hertz needs positive curvatures, got A = {a} 1/m, B = {b} 1/m"
        )));
    }
    Ok(())
}

/// Hertz solution for curvatures A, B [1/m] and normal force `force` [N].
pub fn from_curvatures(
    curv_a: f64,
    curv_b: f64,
    force: f64,
    mat: &Material,
) -> Result<HertzSolution, ContactError> {
    check_curv(curv_a, curv_b)?;
    NormalLoad::Force(force).check()?;
    let estar = mat.e_star();
    let (c_major, c_minor, x_is_major) = if curv_a <= curv_b {
        (curv_a, curv_b, true)
    } else {
        (curv_b, curv_a, false)
    };
    let m = eccentricity_for_ratio(c_minor / c_major);
    let (_, k, e) = curvature_ratio(m);
    let k_minus_e_over_m = if m < 1e-7 {
        std::f64::consts::PI / 4.0 * (1.0 + 0.375 * m)
    } else {
        (k - e) / m
    };
    let major =
        (3.0 * force * k_minus_e_over_m / (2.0 * std::f64::consts::PI * estar * c_major)).cbrt();
    let minor = major * (1.0 - m).sqrt();
    let p0 = 3.0 * force / (2.0 * std::f64::consts::PI * major * minor);
    let approach = p0 * minor * k / estar;
    let (a, b) = if x_is_major {
        (major, minor)
    } else {
        (minor, major)
    };
    Ok(HertzSolution {
        a,
        b,
        p_max: p0,
        approach,
        force,
        curv_a,
        curv_b,
    })
}

/// Hertz solution for curvatures A, B [1/m] and approach δ [m] (F ∝ δ^{3/2}).
pub fn from_approach(
    curv_a: f64,
    curv_b: f64,
    approach: f64,
    mat: &Material,
) -> Result<HertzSolution, ContactError> {
    NormalLoad::Approach(approach).check()?;
    let unit = from_curvatures(curv_a, curv_b, 1.0, mat)?;
    let force = (approach / unit.approach).powf(1.5);
    from_curvatures(curv_a, curv_b, force, mat)
}

/// Curvatures A, B [1/m] that give semi-axes a (x), b (y) [m] under force `force` [N]
/// (CONTACT's IPOTCN = −3 input), and the full solution.
pub fn from_semi_axes(
    a: f64,
    b: f64,
    force: f64,
    mat: &Material,
) -> Result<HertzSolution, ContactError> {
    if !(a > 0.0 && b > 0.0) {
        return Err(ContactError::InvalidInput(format!(
            "semi-axes must be positive, got a = {a}, b = {b}"
        )));
    }
    NormalLoad::Force(force).check()?;
    let (major, minor) = if a >= b { (a, b) } else { (b, a) };
    let m = 1.0 - (minor / major).powi(2);
    let (ratio, _, _) = curvature_ratio(m);
    let (k, e) = elliptic_k_e(m);
    let k_minus_e_over_m = if m < 1e-7 {
        std::f64::consts::PI / 4.0 * (1.0 + 0.375 * m)
    } else {
        (k - e) / m
    };
    let c_major = 3.0 * force * k_minus_e_over_m
        / (2.0 * std::f64::consts::PI * mat.e_star() * major.powi(3));
    let c_minor = c_major * ratio;
    let (ca, cb) = if a >= b {
        (c_major, c_minor)
    } else {
        (c_minor, c_major)
    };
    from_curvatures(ca, cb, force, mat)
}

/// Curvature B [1/m] such that the ellipse has aspect ratio a/b = `aob` for curvature A [1/m]
/// (CONTACT's IPOTCN = −2 input; the ratio does not depend on the force).
pub fn curvature_b_for_ratio(curv_a: f64, aob: f64) -> Result<f64, ContactError> {
    if !(aob > 0.0 && curv_a > 0.0) {
        return Err(ContactError::InvalidInput(format!(
            "need A > 0 and a/b > 0, got A = {curv_a}, a/b = {aob}"
        )));
    }
    let g = aob.min(1.0 / aob);
    let (ratio, _, _) = curvature_ratio(1.0 - g * g);
    // a < b: x is the minor axis, A is the larger curvature
    Ok(if aob <= 1.0 {
        curv_a / ratio
    } else {
        curv_a * ratio
    })
}

/// The Hertz normal stage: closed-form solution from curvatures.
#[derive(Debug, Clone, Default)]
pub struct HertzNormal;

impl NormalContact for HertzNormal {
    fn solve_normal(
        &mut self,
        geometry: NormalGeometry<'_>,
        load: NormalLoad,
        mat: &Material,
    ) -> Result<NormalSolution, ContactError> {
        let (ca, cb) = match geometry {
            NormalGeometry::Curvatures { a, b } => (a, b),
            NormalGeometry::Gap(_) => {
                return Err(ContactError::Unsupported(
                    "the Hertz stage needs curvatures; use the BEM stage for an explicit gap"
                        .into(),
                ))
            }
        };
        load.check()?;
        let h = match load {
            NormalLoad::Force(f) => from_curvatures(ca, cb, f, mat)?,
            NormalLoad::Approach(d) => from_approach(ca, cb, d, mat)?,
        };
        Ok(NormalSolution {
            force: h.force,
            approach: h.approach,
            p_max: h.p_max,
            area: std::f64::consts::PI * h.a * h.b,
            semi_axes: Some((h.a, h.b)),
            field: None,
            iterations: 0,
        })
    }
}

/// Strip stiffness k(A, B) [Pa] of the strip law F = ∫ k d dl of a contact region (d the
/// normal interpenetration of a lateral strip, l the lateral arc length): the k for which a
/// Hertzian gap d = δ − B l² gives Hertz's force, k = (3/4) K(A, B) √B with F = K δ^{3/2}
/// (∫ d dl = (4/3) δ^{3/2} / √B). By the scaling of Hertz's solution K(A, B) = K(1, B/A)/√A,
/// so k depends on B/A alone: tabulated once per material over 10⁻⁴ ≤ B/A ≤ 10⁴
/// (linear in log(B/A), 64 nodes per decade: the interpolation error is below 1e-4),
/// clamped outside.
#[derive(Debug, Clone)]
pub struct StripStiffness {
    table: Vec<f64>,
}

const STRIP_LOG_MIN: f64 = -4.0;
const STRIP_PER_DECADE: f64 = 64.0;

impl StripStiffness {
    /// The table for material `mat`.
    pub fn new(mat: &Material) -> Result<Self, ContactError> {
        let n = (8.0 * STRIP_PER_DECADE) as usize + 1;
        let mut table = Vec::with_capacity(n);
        for i in 0..n {
            let r = 10f64.powf(STRIP_LOG_MIN + i as f64 / STRIP_PER_DECADE);
            let u = from_curvatures(1.0, r, 1.0, mat)?;
            table.push(0.75 * u.approach.powf(-1.5) * r.sqrt());
        }
        Ok(Self { table })
    }

    /// k [Pa] at curvatures A (rolling), B (lateral) [1/m], both > 0.
    pub fn k(&self, curv_a: f64, curv_b: f64) -> f64 {
        let u = ((curv_b / curv_a).log10() - STRIP_LOG_MIN) * STRIP_PER_DECADE;
        let last = self.table.len() - 1;
        let u = u.clamp(0.0, last as f64);
        let i = (u as usize).min(last - 1);
        let t = u - i as f64;
        self.table[i] * (1.0 - t) + self.table[i + 1] * t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tabulated_start_and_secant_give_the_bisection() {
        // the secant refinement must land on the bisection's root across the ratios of
        // wheel–rail contact (1–10³) and beyond, to 10⁶: 1e-9 in ln q (the relative error of
        // the minor semi-axis); measured 1e-11 up to r = 1.5e4 and 1.2e-10 at 1.4e5, where ρ(q)
        // is flat in q and the elliptic integrals' round-off decides
        let mut worst = 0.0f64;
        for i in 0..267 {
            let r = 10f64.powf(i as f64 * 0.0225) * (1.0 + 1e-3 * (i % 7) as f64);
            // and the nearly circular contact just above r = 1
            let r = if i % 50 == 0 {
                1.0 + 1e-8 * (i + 1) as f64
            } else {
                r
            };
            let (a, b) = (eccentricity_for_ratio(r), eccentricity_bisection(r));
            let (qa, qb) = ((1.0 - a).ln(), (1.0 - b).ln());
            worst = worst.max((qa - qb).abs());
        }
        assert!(worst < 1e-9, "worst {worst}");
        assert_eq!(eccentricity_for_ratio(1e9), eccentricity_bisection(1e9));
    }
}
