//! The validation report: one row per case, one metric per compared quantity
//! (format in DESIGN.md, "Validation and benchmarks").

use serde::Serialize;

/// One compared quantity of a case.
#[derive(Clone, Debug, Serialize)]
pub struct Metric {
    /// Metric name, e.g. `front_rms_error`.
    pub name: String,
    /// Measured value.
    pub value: f64,
    /// Bound the value is compared with; `None` for report-only quantities.
    pub limit: Option<f64>,
    /// How `value` is compared with `limit`.
    pub cmp: Cmp,
    /// Unit of value and limit.
    pub unit: String,
    /// Where the reference comes from.
    pub reference: String,
    /// value within limit (always true for report-only metrics).
    pub pass: bool,
}

/// Comparison of a metric with its limit.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum Cmp {
    /// Pass when value <= limit (errors).
    AtMost,
    /// Pass when value >= limit (speeds, reduction factors).
    AtLeast,
    /// Reported, never fails.
    Report,
}

impl Metric {
    /// A metric that passes when `value <= limit`.
    pub fn at_most(name: &str, value: f64, limit: f64, unit: &str, reference: &str) -> Self {
        Self::new(name, value, Some(limit), Cmp::AtMost, unit, reference)
    }
    /// A metric that passes when `value >= limit`.
    pub fn at_least(name: &str, value: f64, limit: f64, unit: &str, reference: &str) -> Self {
        Self::new(name, value, Some(limit), Cmp::AtLeast, unit, reference)
    }
    /// A report-only metric.
    pub fn report(name: &str, value: f64, unit: &str, reference: &str) -> Self {
        Self::new(name, value, None, Cmp::Report, unit, reference)
    }
    fn new(name: &str, value: f64, limit: Option<f64>, cmp: Cmp, unit: &str, reference: &str) -> Self {
        let pass = match (cmp, limit) {
            (Cmp::AtMost, Some(l)) => value.is_finite() && value <= l,
            (Cmp::AtLeast, Some(l)) => value.is_finite() && value >= l,
            _ => true,
        };
        Self { name: name.into(), value, limit, cmp, unit: unit.into(), reference: reference.into(), pass }
    }
}

/// One case's row of the report.
#[derive(Clone, Debug, Serialize)]
pub struct CaseRow {
    /// Case name (file stem in `cases/`).
    pub case: String,
    /// 2 or 3.
    pub dim: usize,
    /// Particles (or elements, for FE-only cases).
    pub particles: usize,
    /// Time steps run.
    pub steps: usize,
    /// Wall-clock seconds of the run(s) measured.
    pub wall_s: f64,
    /// particles x steps / wall_s / 1e6.
    pub mipps: f64,
    /// All metrics pass (known gaps are applied later, in the table and exit code).
    pub pass: bool,
    /// The compared quantities.
    pub metrics: Vec<Metric>,
}

impl CaseRow {
    /// A row from run totals and metrics; `pass` and `mipps` are derived.
    pub fn new(case: &str, dim: usize, particles: usize, steps: usize, wall_s: f64, metrics: Vec<Metric>) -> Self {
        let mipps = if wall_s > 0.0 { particles as f64 * steps as f64 / wall_s / 1e6 } else { 0.0 };
        let pass = metrics.iter().all(|m| m.pass);
        Self { case: case.into(), dim, particles, steps, wall_s, mipps, pass, metrics }
    }
}
