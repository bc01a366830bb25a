//! What a build reports: [`Progress`] while it runs, the [`HistoryRow`]s of the paper's
//! Figures 3 and 5, and the finished [`BuildOutput`].

use crate::rule::RuleSet;

/// What the builder reports while it runs: lights placed so far, the target, the current
/// largest ‖B_i‖.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    /// Directions placed so far.
    pub n: usize,
    /// Target N (M·N for interleaved rules counts the initial rule only).
    pub target: usize,
    /// Largest ‖B_i‖ of the current rule.
    pub max_weight: f64,
}

/// One row of the construction history: the data of the paper's Figures 3 and 5.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct HistoryRow {
    /// Number of directions (per rule).
    pub n: usize,
    /// Lloyd rounds spent at this n (incremental), the iteration (Lloyd), or the round k
    /// of alternating steps (interleaved).
    pub iteration: usize,
    /// Largest ‖B_i‖ (interleaved: over all separate rules).
    pub max_weight: f64,
    /// Largest decentration, degrees (interleaved: over all separate rules).
    pub max_decentration_deg: f64,
    /// Interleaved only: largest composite weight ‖B̃_{j,i}‖.
    pub composite_max_weight: Option<f64>,
    /// Interleaved only: largest decentration in the composite tessellation, degrees.
    pub composite_max_decentration_deg: Option<f64>,
    /// The map the row was measured on: 0 for the map itself, ℓ for the map halved ℓ times
    /// (the incremental scheme steers its early insertions on halvings, see
    /// [`crate::construct::kollig_keller::steering_levels::STEERING_PIXELS_PER_CELL`]).
    pub steering_level: u32,
}

impl HistoryRow {
    /// CSV header matching [`HistoryRow::csv`].
    pub const CSV_HEADER: &'static str = "n,iteration,max_weight,max_decentration_deg,composite_max_weight,composite_max_decentration_deg,steering_level";
    /// One CSV line (no newline).
    pub fn csv(&self) -> String {
        let opt = |v: Option<f64>| v.map(|x| format!("{x:.9e}")).unwrap_or_default();
        format!(
            "{},{},{:.9e},{:.9e},{},{},{}",
            self.n,
            self.iteration,
            self.max_weight,
            self.max_decentration_deg,
            opt(self.composite_max_weight),
            opt(self.composite_max_decentration_deg),
            self.steering_level
        )
    }
}

/// A built rule set and its construction history.
#[derive(Clone, Debug)]
pub struct BuildOutput {
    /// The rules, ready to write.
    pub rules: RuleSet,
    /// Per-n history (incremental and Lloyd: one row per n reached; interleaved: one row per round).
    pub history: Vec<HistoryRow>,
}
