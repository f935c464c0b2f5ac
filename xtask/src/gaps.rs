//! `validation/known_gaps.ron`: misses recorded with the value measured and a reason.

use std::path::Path;

use serde::Deserialize;

use crate::report::{Cmp, Metric};

/// One recorded miss.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gap {
    /// Case name.
    pub case: String,
    /// Metric name.
    pub metric: String,
    /// Value when recorded.
    pub value: f64,
    /// Best explanation, one line.
    pub reason: String,
}

/// Read the file (absent = no gaps).
pub fn load(path: &Path) -> Result<Vec<Gap>, String> {
    match std::fs::read_to_string(path) {
        Err(_) => Ok(Vec::new()),
        Ok(t) => ron::from_str(&t).map_err(|e| format!("{}:{}", path.display(), e)),
    }
}

/// The gap recorded for this case and metric.
pub fn find<'a>(gaps: &'a [Gap], case: &str, metric: &str) -> Option<&'a Gap> {
    gaps.iter().find(|g| g.case == case && g.metric == metric)
}

/// A miss no worse than when it was recorded (with a 2 % allowance for run-to-run scatter
/// of the recorded value itself, never of the limit).
pub fn not_worse(g: &Gap, m: &Metric) -> bool {
    match m.cmp {
        Cmp::AtMost => m.value <= g.value + 0.02 * g.value.abs(),
        Cmp::AtLeast => m.value >= g.value - 0.02 * g.value.abs(),
        Cmp::Report => true,
    }
}
