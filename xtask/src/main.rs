//! `cargo xtask`: the ditch validation suite and benchmarks.
//!
//! - `cargo xtask validate [--quick|--full] [--case NAME]...`: runs the cases of
//!   `cases/` that have a `validation/<case>/` folder, compares each metric with its
//!   limit (`validation/<case>/limits.ron`) and reference data, prints a table, writes
//!   `target/validation/report.json` (format in DESIGN.md) and, in `--full`,
//!   `target/validation/speed_vs_error.png`. Exits non-zero on a miss, except a miss
//!   recorded in `validation/known_gaps.ron` that has not got worse; wall-clock figures
//!   are reported and never fail it.
//! - `cargo xtask bench [--case NAME]... [--criterion]`: the cases with timing limits,
//!   gated on them, into `target/bench/report.json`; with `--criterion` the crates'
//!   criterion benches too.
//!
//! Thin: the physics is in the solver crates, the case files in `cases/`, the limits and
//! reference data in `validation/`.

mod analysis;
mod cases;
mod gaps;
mod limits;
mod report;
mod suite;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{Parser, Subcommand};

use report::{CaseRow, Gate};
use suite::Suite;

/// How much to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// CI: coarse resolutions, shortened runs.
    Quick,
    /// The reference resolutions and the convergence studies.
    Full,
}

#[derive(Parser)]
#[command(name = "cargo xtask", about = "The ditch validation suite and benchmarks")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run the validation cases against theory and experiment.
    Validate {
        /// Coarse resolutions and shortened runs, as CI runs them (the default).
        #[arg(long, conflicts_with = "full")]
        quick: bool,
        /// The reference resolutions and the convergence studies.
        #[arg(long)]
        full: bool,
        /// Only these cases (and the cases they need).
        #[arg(long = "case", value_name = "NAME")]
        cases: Vec<String>,
    },
    /// Run the timing cases gated on their limits, and optionally the criterion benches.
    Bench {
        /// Only these cases.
        #[arg(long = "case", value_name = "NAME")]
        cases: Vec<String>,
        /// Also run `cargo bench --workspace` (criterion; takes many minutes).
        #[arg(long)]
        criterion: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask sits in the workspace").to_path_buf();
    let result = match cli.cmd {
        Cmd::Validate { full, cases, .. } => validate(&root, if full { Mode::Full } else { Mode::Quick }, &cases),
        Cmd::Bench { cases, criterion } => bench(&root, &cases, criterion),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// Run `selected` (all cases when empty) in `mode`; the rows and whether none failed to run.
fn run_suite(root: &Path, mode: Mode, selected: &[String]) -> anyhow::Result<(Vec<CaseRow>, bool)> {
    let names: Vec<String> = if selected.is_empty() {
        Suite::names().filter(|n| root.join("validation").join(n).is_dir()).map(String::from).collect()
    } else {
        selected.to_vec()
    };
    let mut suite = Suite::new(root, mode);
    for n in &names {
        suite.run(n)?;
    }
    Ok((suite.rows, suite.errors.is_empty()))
}

fn validate(root: &Path, mode: Mode, selected: &[String]) -> anyhow::Result<bool> {
    let gaps = gaps::load(&root.join("validation/known_gaps.ron"))?;
    let (rows, ran) = run_suite(root, mode, selected)?;
    let failed = report::print_table(&rows, &gaps, Gate::Validate);
    let out = root.join("target/validation");
    cases::plot_speed_vs_error(&rows, &out.join("speed_vs_error.png"))?;
    let mode = if mode == Mode::Full { "full" } else { "quick" };
    write_report(root, &out.join("report.json"), mode, &rows)?;
    Ok(ran && !failed)
}

fn bench(root: &Path, selected: &[String], criterion: bool) -> anyhow::Result<bool> {
    let gaps = gaps::load(&root.join("validation/known_gaps.ron"))?;
    let timed: Vec<String> = if selected.is_empty() {
        Suite::names()
            .filter(|n| limits::LimitsFile::load(root, n).is_ok_and(|f| !f.timing.is_empty()))
            .map(String::from)
            .collect()
    } else {
        selected.to_vec()
    };
    let (rows, ran) = run_suite(root, Mode::Quick, &timed)?;
    let failed = report::print_table(&rows, &gaps, Gate::Bench);
    write_report(root, &root.join("target/bench/report.json"), "bench", &rows)?;
    let mut ok = ran && !failed;
    if criterion {
        let status = std::process::Command::new(env!("CARGO"))
            .args(["bench", "--workspace"])
            .current_dir(root)
            .status()
            .context("cargo bench")?;
        ok &= status.success();
    }
    Ok(ok)
}

fn write_report(root: &Path, path: &PathBuf, mode: &str, rows: &[CaseRow]) -> anyhow::Result<()> {
    let report = serde_json::json!({
        "mode": mode,
        "git": git_sha(root),
        "threads": std::thread::available_parallelism().map_or(1, |n| n.get()),
        "cases": rows,
    });
    std::fs::create_dir_all(path.parent().expect("a report folder")).context("report folder")?;
    std::fs::write(path, serde_json::to_string_pretty(&report)?).with_context(|| path.display().to_string())?;
    println!("\nreport: {}", path.display());
    Ok(())
}

fn git_sha(root: &Path) -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .current_dir(root)
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn arguments_are_parsed_by_clap_and_unknown_ones_refused() {
        Cli::command().debug_assert();
        let ok = Cli::try_parse_from(["xtask", "validate", "--quick", "--case", "dam_break_2d", "--case", "x"]);
        assert!(matches!(ok.unwrap().cmd, Cmd::Validate { ref cases, full: false, .. } if cases.len() == 2));
        assert!(Cli::try_parse_from(["xtask", "validate", "--bogus"]).is_err());
        assert!(Cli::try_parse_from(["xtask", "validate", "--quick", "--full"]).is_err());
        assert!(Cli::try_parse_from(["xtask", "bench", "--criterion"]).is_ok());
        assert!(Cli::try_parse_from(["xtask"]).is_err());
    }
}
