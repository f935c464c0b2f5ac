//! `validation/known_gaps.ron`: misses recorded with the value measured and a reason.
//! The rule for them ([`crate::report::verdict`]): a gap fails the suite only if its
//! value gets worse than the one recorded.

use std::path::Path;

use anyhow::Context;
use serde::Deserialize;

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
pub fn load(path: &Path) -> anyhow::Result<Vec<Gap>> {
    match std::fs::read_to_string(path) {
        Err(_) => Ok(Vec::new()),
        Ok(t) => ron::from_str(&t).with_context(|| path.display().to_string()),
    }
}

/// The gap recorded for this case and metric.
pub fn find<'a>(gaps: &'a [Gap], case: &str, metric: &str) -> Option<&'a Gap> {
    gaps.iter().find(|g| g.case == case && g.metric == metric)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_project_gaps_parse_and_name_each_pair_once() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let gaps = load(&root.join("validation/known_gaps.ron")).unwrap();
        assert!(!gaps.is_empty());
        for (k, g) in gaps.iter().enumerate() {
            assert!(root.join("validation").join(&g.case).is_dir(), "{}: no such case", g.case);
            assert!(
                !gaps[..k].iter().any(|h| h.case == g.case && h.metric == g.metric),
                "{}/{} twice",
                g.case,
                g.metric
            );
            assert!(!g.reason.is_empty());
        }
        assert!(find(&gaps, &gaps[0].case, &gaps[0].metric).is_some());
        assert!(find(&gaps, "no_case", "no_metric").is_none());
    }

    #[test]
    fn a_malformed_file_is_an_error_naming_it() {
        let path = std::env::temp_dir().join(format!("xtask-gaps-{}.ron", std::process::id()));
        std::fs::write(&path, "[(case: \"a\", metric: \"b\", value: 1.0)]").unwrap();
        let e = format!("{:#}", load(&path).unwrap_err());
        assert!(e.contains(&path.display().to_string()) && e.contains("reason"), "{e}");
        std::fs::remove_file(&path).unwrap();
    }
}
