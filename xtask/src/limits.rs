//! `validation/<case>/limits.ron`: what a case is held to, and the parameters of its
//! study, so that no limit and no reference value is typed into this program.
//!
//! ```ron
//! (
//!     limits: { "force_coefficient_error": AtMost(0.10) },   // gates `validate`
//!     full: { "front_rms_error_shifted": AtMost(0.04) },     // overrides in --full
//!     timing: { "mipps": AtLeast(2.0) },                     // gates `bench` only
//!     needs: ["wedge_entry_2d_30deg"],                       // cases whose runs it uses
//!     params: { "thickness": [0.003, 0.0008] },              // the study's own numbers
//! )
//! ```
//!
//! A case's [`Checks`] turns each measured value into a [`Metric`]: limited when the
//! file names it, reported otherwise; a limit the case never measured is an error, so
//! a misspelt name cannot leave a metric unchecked.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use anyhow::{Context, bail};
use serde::Deserialize;

use crate::Mode;
use crate::report::{Cmp, Metric};

/// A limit and its direction.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
pub enum Bound {
    /// Pass when value <= limit.
    AtMost(f64),
    /// Pass when value >= limit.
    AtLeast(f64),
}

impl Bound {
    fn split(self) -> (Cmp, f64) {
        match self {
            Bound::AtMost(l) => (Cmp::AtMost, l),
            Bound::AtLeast(l) => (Cmp::AtLeast, l),
        }
    }
}

/// The contents of a `limits.ron`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsFile {
    /// Limits of deterministic metrics, in every mode.
    #[serde(default)]
    pub limits: BTreeMap<String, Bound>,
    /// Limits in `--full` only (overriding `limits`).
    #[serde(default)]
    pub full: BTreeMap<String, Bound>,
    /// Limits of wall-clock figures, gated by `cargo xtask bench`.
    #[serde(default)]
    pub timing: BTreeMap<String, Bound>,
    /// Cases whose runs (in the same mode) this case compares with.
    #[serde(default)]
    pub needs: Vec<String>,
    /// Numbers of the study: variants, reference rows, ratios.
    #[serde(default)]
    pub params: BTreeMap<String, Vec<f64>>,
}

impl LimitsFile {
    /// Read `validation/<case>/limits.ron` (absent: no limits).
    pub fn load(root: &Path, case: &str) -> anyhow::Result<Self> {
        let path = root.join("validation").join(case).join("limits.ron");
        match std::fs::read_to_string(&path) {
            Err(_) => Ok(Self::default()),
            Ok(t) => ron::from_str(&t).with_context(|| path.display().to_string()),
        }
    }
}

/// The metrics of one case being measured, against its limits file.
pub struct Checks {
    case: String,
    file: LimitsFile,
    mode: Mode,
    metrics: Vec<Metric>,
}

impl Checks {
    /// The checks of `case` in `mode`, held to `file`.
    pub fn new(case: &str, file: LimitsFile, mode: Mode) -> Self {
        Self { case: case.into(), file, mode, metrics: Vec::new() }
    }

    /// The limit of metric `name` in this mode, and whether it is a timing figure.
    fn bound(&self, name: &str) -> Option<(Bound, bool)> {
        let full = (self.mode == Mode::Full).then(|| self.file.full.get(name)).flatten();
        let timing = self.file.timing.get(name).map(|b| (*b, true));
        full.or_else(|| self.file.limits.get(name)).map(|b| (*b, false)).or(timing)
    }

    /// Measured `value` of metric `name`: limited if the file names it, else reported.
    pub fn metric(&mut self, name: &str, value: f64, unit: &str, reference: &str) {
        let m = match self.bound(name) {
            Some((b, timing)) => {
                let (cmp, limit) = b.split();
                Metric { timing, ..Metric::new(name, value, Some(limit), cmp, unit, reference) }
            }
            None => Metric::report(name, value, unit, reference),
        };
        self.metrics.push(m);
    }

    /// Study parameter `name` (a list in the file).
    pub fn params(&self, name: &str) -> anyhow::Result<&[f64]> {
        match self.file.params.get(name) {
            Some(v) if !v.is_empty() => Ok(v),
            _ => bail!("validation/{}/limits.ron: no params entry `{name}`", self.case),
        }
    }

    /// Study parameter `name`, a single number.
    pub fn param(&self, name: &str) -> anyhow::Result<f64> {
        self.params(name).map(|v| v[0])
    }

    /// The metrics; an error if the file limits a metric the case did not measure
    /// (those of `full` only count in `--full`).
    pub fn finish(self) -> anyhow::Result<Vec<Metric>> {
        let measured: BTreeSet<&str> = self.metrics.iter().map(|m| m.name.as_str()).collect();
        let mut limited: Vec<&String> = self.file.limits.keys().chain(self.file.timing.keys()).collect();
        if self.mode == Mode::Full {
            limited.extend(self.file.full.keys());
        }
        if let Some(n) = limited.iter().find(|n| !measured.contains(n.as_str())) {
            bail!("validation/{}/limits.ron limits `{n}`, which the case does not measure", self.case);
        }
        Ok(self.metrics)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(text: &str) -> LimitsFile {
        ron::from_str(text).unwrap()
    }

    #[test]
    fn limits_come_from_the_file_and_full_overrides_them() {
        let f = file(
            r#"(limits: {"err": AtMost(0.06)}, full: {"err": AtMost(0.04), "order": AtLeast(1.0)},
                        timing: {"mipps": AtLeast(2.0)}, params: {"h": [0.5, 0.25]})"#,
        );
        let mut q = Checks::new("c", f.clone(), Mode::Quick);
        q.metric("err", 0.05, "-", "ref");
        q.metric("mipps", 1.0, "MIPPS", "ref");
        q.metric("other", 7.0, "-", "ref");
        assert_eq!(q.params("h").unwrap(), &[0.5, 0.25]);
        assert!(q.param("nope").is_err());
        let m = q.finish().unwrap();
        assert!(m[0].pass && m[0].limit == Some(0.06) && !m[0].timing);
        assert!(!m[1].pass && m[1].timing && m[1].cmp == Cmp::AtLeast);
        assert!(m[2].pass && m[2].limit.is_none());
        let mut full = Checks::new("c", f.clone(), Mode::Full);
        full.metric("err", 0.05, "-", "ref");
        full.metric("mipps", 3.0, "MIPPS", "ref");
        let e = full.finish().unwrap_err().to_string();
        assert!(e.contains("`order`"), "a full-mode limit not measured: {e}");
        let mut full = Checks::new("c", f, Mode::Full);
        full.metric("err", 0.05, "-", "ref");
        full.metric("order", 2.0, "-", "ref");
        full.metric("mipps", 3.0, "MIPPS", "ref");
        let m = full.finish().unwrap();
        assert!(!m[0].pass && m[0].limit == Some(0.04));
    }

    #[test]
    fn a_limit_the_case_does_not_measure_is_an_error() {
        let c = Checks::new("c", file(r#"(limits: {"typo_error": AtMost(0.1)})"#), Mode::Quick);
        assert!(c.finish().unwrap_err().to_string().contains("typo_error"));
        assert!(ron::from_str::<LimitsFile>("(limit: {})").is_err(), "unknown fields are refused");
    }

    #[test]
    fn every_case_file_of_the_project_parses() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        for entry in std::fs::read_dir(root.join("validation")).unwrap() {
            let dir = entry.unwrap().path();
            if dir.is_dir() {
                let case = dir.file_name().unwrap().to_string_lossy().into_owned();
                let f = LimitsFile::load(&root, &case).unwrap();
                for n in &f.needs {
                    assert!(root.join("validation").join(n).is_dir(), "{case} needs {n}");
                }
            }
        }
    }
}
