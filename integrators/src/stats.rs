//! step statistics, reported in every run manifest.

/// Counters of an integration.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Stats {
    /// accepted steps
    pub steps: u64,
    /// rejected steps (error test or Newton failure)
    pub rejected: u64,
    /// right-hand-side evaluations (including those for finite-difference jacobians)
    pub rhs_evals: u64,
    /// jacobian evaluations
    pub jacobian_evals: u64,
    /// LU factorisations of the iteration matrix
    pub factorizations: u64,
    /// Newton iterations
    pub newton_iters: u64,
    /// steps of a fixed-step method taken as sub-steps of a grid step Newton could not cross
    /// (included in `steps`)
    #[serde(default)]
    pub substeps: u64,
}
