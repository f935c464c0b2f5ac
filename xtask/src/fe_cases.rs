//! The fe_ cases: structural verification of ditch-fe (issue 3). Each case has
//! `cases/fe_NAME.ron` (parameters, parsed by [`crate::fe_harness`] with
//! `deny_unknown_fields`) and `validation/fe_NAME/README.md` (reference, source, limits).

use std::path::Path;
use std::time::Instant;

use crate::report::{CaseRow, Metric};

/// Names of the fe_ cases.
pub const NAMES: &[&str] = crate::fe_harness::CASES;

/// Run an fe_ case; `None` when `case` is not one. `quick` shortens long runs.
pub fn run(case: &str, quick: bool, root: &Path) -> Option<Result<CaseRow, String>> {
    if !NAMES.contains(&case) {
        return None;
    }
    let path = root.join("cases").join(format!("{case}.ron"));
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) => return Some(Err(format!("{}: {e}", path.display()))),
    };
    let t0 = Instant::now();
    let outcome = crate::fe_harness::run_case(case, &text, quick)?;
    let wall = t0.elapsed().as_secs_f64();
    Some(outcome.map(|o| {
        let metrics = o
            .metrics
            .iter()
            .map(|m| match m.limit {
                Some(l) if m.at_most => Metric::at_most(&m.name, m.value, l, &m.unit, &m.reference),
                Some(l) => Metric::at_least(&m.name, m.value, l, &m.unit, &m.reference),
                None => Metric::report(&m.name, m.value, &m.unit, &m.reference),
            })
            .collect();
        CaseRow::new(case, o.dim, o.elements, o.steps, wall, metrics)
    }))
}
