//! The validation report: one row per case, one metric per compared quantity
//! (format in DESIGN.md, "Validation and benchmarks"), the verdict of each metric
//! against its limit and the known gaps, and the table printed at the end.

use serde::Serialize;

use crate::gaps::Gap;

/// How a metric's value is compared with its limit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Cmp {
    /// Pass when value <= limit (errors).
    AtMost,
    /// Pass when value >= limit (ratios, reduction factors).
    AtLeast,
    /// Reported, never fails.
    Report,
}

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
    /// A wall-clock figure: its limit gates `cargo xtask bench`, never `validate`.
    pub timing: bool,
    /// Unit of value and limit.
    pub unit: String,
    /// Where the reference comes from.
    pub reference: String,
    /// Value within limit (always true for report-only metrics; a NaN never passes).
    pub pass: bool,
}

impl Metric {
    /// A metric compared with `limit` by `cmp` (`Cmp::Report` ignores the limit).
    pub fn new(name: &str, value: f64, limit: Option<f64>, cmp: Cmp, unit: &str, reference: &str) -> Self {
        let pass = match (cmp, limit) {
            (Cmp::AtMost, Some(l)) => value.is_finite() && value <= l,
            (Cmp::AtLeast, Some(l)) => value.is_finite() && value >= l,
            _ => true,
        };
        let limit = if cmp == Cmp::Report { None } else { limit };
        Self {
            name: name.into(),
            value,
            limit,
            cmp,
            timing: false,
            unit: unit.into(),
            reference: reference.into(),
            pass,
        }
    }

    /// A report-only metric.
    pub fn report(name: &str, value: f64, unit: &str, reference: &str) -> Self {
        Self::new(name, value, None, Cmp::Report, unit, reference)
    }
}

/// What a run of the suite gates on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Gate {
    /// `cargo xtask validate`: every deterministic metric; timing figures are reported.
    Validate,
    /// `cargo xtask bench`: the timing figures.
    Bench,
}

/// The verdict on one metric.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Within its limit, or report-only.
    Ok,
    /// Outside its limit, recorded in `known_gaps.ron` and no worse than recorded.
    Gap,
    /// A timing figure outside its limit in `validate`: shown, never failing.
    Slow,
    /// Outside its limit: the suite fails.
    Miss,
}

impl Verdict {
    /// The word in the table.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Ok => "ok",
            Verdict::Gap => "gap",
            Verdict::Slow => "slow",
            Verdict::Miss => "MISS",
        }
    }
}

/// The verdict on `m` under `gate`, with the gap recorded for it, if any. A recorded gap
/// may not get worse by any amount: a deterministic result is the same bits for a given
/// build, and a timing gap records the worst value measured.
pub fn verdict(m: &Metric, gap: Option<&Gap>, gate: Gate) -> Verdict {
    if m.pass {
        return Verdict::Ok;
    }
    if m.timing && gate == Gate::Validate {
        return Verdict::Slow;
    }
    let not_worse = |g: &Gap| match m.cmp {
        Cmp::AtMost => m.value <= g.value,
        Cmp::AtLeast => m.value >= g.value,
        Cmp::Report => true,
    };
    match gap {
        Some(g) if not_worse(g) => Verdict::Gap,
        _ => Verdict::Miss,
    }
}

/// A series of a resolution study for the speed-against-error plot: label, wall times
/// [s], relative errors.
pub type Series = (String, Vec<f64>, Vec<f64>);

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
    /// Speed against error of a resolution study (`--full`), for the plot.
    #[serde(skip)]
    pub series: Vec<Series>,
}

impl CaseRow {
    /// A row from run totals and metrics; `pass` and `mipps` are derived.
    pub fn new(case: &str, dim: usize, particles: usize, steps: usize, wall_s: f64, metrics: Vec<Metric>) -> Self {
        let mipps = if wall_s > 0.0 { particles as f64 * steps as f64 / wall_s / 1e6 } else { 0.0 };
        let pass = metrics.iter().all(|m| m.pass);
        Self { case: case.into(), dim, particles, steps, wall_s, mipps, pass, metrics, series: Vec::new() }
    }
}

/// Print the table of `rows` and return whether any metric is a [`Verdict::Miss`];
/// known gaps are named on stderr.
pub fn print_table(rows: &[CaseRow], gaps: &[Gap], gate: Gate) -> bool {
    let mut failed = false;
    println!("\n{:<24} {:<34} {:>12} {:>12} {:>6}  {:<8} reference", "case", "metric", "value", "limit", "", "unit");
    for r in rows {
        let miss = if r.pass { "" } else { "  MISS" };
        println!(
            "{:<24} particles {} steps {} wall {:.1} s, {:.2} MIPPS{miss}",
            r.case, r.particles, r.steps, r.wall_s, r.mipps
        );
        for m in &r.metrics {
            let gap = crate::gaps::find(gaps, &r.case, &m.name);
            let v = verdict(m, gap, gate);
            if let (Verdict::Gap, Some(g)) = (v, gap) {
                eprintln!("known gap {}/{}: {}", r.case, m.name, g.reason);
            }
            failed |= v == Verdict::Miss;
            let limit = m.limit.map_or("-".to_string(), number);
            println!(
                "{:<24} {:<34} {:>12} {:>12} {:>6}  {:<8} {}",
                "",
                m.name,
                number(m.value),
                limit,
                v.word(),
                m.unit,
                m.reference
            );
        }
    }
    failed
}

/// A value for the table: four decimals, or four digits in exponent form where those
/// would hide it (below 1e-3 or from 1e7 up).
fn number(v: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e7) { format!("{v:.3e}") } else { format!("{v:.4}") }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_values_keep_their_digits_in_the_table() {
        assert_eq!(number(0.30281), "0.3028");
        assert_eq!(number(4.3e-8), "4.300e-8");
        assert_eq!(number(0.0), "0.0000");
        assert_eq!(number(3769272.4), "3769272.4000");
    }

    fn gap(value: f64) -> Gap {
        Gap { case: "c".into(), metric: "m".into(), value, reason: "r".into() }
    }

    #[test]
    fn a_nan_or_a_value_beyond_its_limit_fails() {
        assert!(Metric::new("m", 0.1, Some(0.2), Cmp::AtMost, "-", "").pass);
        assert!(!Metric::new("m", 0.3, Some(0.2), Cmp::AtMost, "-", "").pass);
        assert!(!Metric::new("m", f64::NAN, Some(0.2), Cmp::AtMost, "-", "").pass);
        assert!(!Metric::new("m", 1.0, Some(2.0), Cmp::AtLeast, "-", "").pass);
        assert!(!Metric::new("m", f64::INFINITY, Some(2.0), Cmp::AtLeast, "-", "").pass);
        assert!(Metric::report("m", f64::NAN, "-", "").pass);
        assert_eq!(Metric::new("m", 1.0, Some(2.0), Cmp::Report, "-", "").limit, None);
    }

    #[test]
    fn a_gap_may_not_get_worse_by_any_amount() {
        let m = Metric::new("m", 0.30, Some(0.15), Cmp::AtMost, "-", "");
        assert_eq!(verdict(&m, Some(&gap(0.30)), Gate::Validate), Verdict::Gap);
        assert_eq!(verdict(&m, Some(&gap(0.31)), Gate::Validate), Verdict::Gap);
        assert_eq!(verdict(&m, Some(&gap(0.2999999)), Gate::Validate), Verdict::Miss);
        assert_eq!(verdict(&m, None, Gate::Validate), Verdict::Miss);
        let r = Metric::new("r", 3.0, Some(5.0), Cmp::AtLeast, "-", "");
        assert_eq!(verdict(&r, Some(&gap(3.0)), Gate::Validate), Verdict::Gap);
        assert_eq!(verdict(&r, Some(&gap(3.0000001)), Gate::Validate), Verdict::Miss);
    }

    #[test]
    fn timing_never_fails_validate_and_gates_bench() {
        let mut m = Metric::new("mipps", 1.0, Some(2.0), Cmp::AtLeast, "MIPPS", "");
        m.timing = true;
        assert_eq!(verdict(&m, None, Gate::Validate), Verdict::Slow);
        assert_eq!(verdict(&m, None, Gate::Bench), Verdict::Miss);
        assert_eq!(verdict(&m, Some(&gap(0.9)), Gate::Bench), Verdict::Gap);
        m.value = 2.5;
        m.pass = true;
        assert_eq!(verdict(&m, None, Gate::Bench), Verdict::Ok);
    }

    #[test]
    fn a_row_fails_when_a_metric_does() {
        let ok = Metric::report("a", 1.0, "-", "");
        let bad = Metric::new("b", 1.0, Some(0.0), Cmp::AtMost, "-", "");
        assert!(CaseRow::new("c", 2, 10, 100, 1.0, vec![ok.clone()]).pass);
        let r = CaseRow::new("c", 2, 10, 100, 2.0, vec![ok, bad]);
        assert!(!r.pass);
        assert_eq!(r.mipps, 10.0 * 100.0 / 2.0 / 1e6);
        assert!(print_table(&[r], &[], Gate::Validate));
    }
}
