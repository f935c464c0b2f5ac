//! `cargo xtask validate [--quick|--full] [--case NAME]`: runs the cases of
//! `cases/` that have a `validation/<case>/` folder, compares each metric with
//! its reference and limit, prints a table and writes
//! `target/validation/report.json` (format in DESIGN.md). Exits non-zero on a
//! miss, except a miss recorded in `validation/known_gaps.ron` that has not got worse.

mod cases;
mod ditching;
mod fe_cases;
mod fe_harness;
mod fsi_cases;
mod gaps;
mod report;
mod search_cases;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use report::CaseRow;

/// How much to run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mode {
    /// CI: coarse resolutions, shortened runs.
    Quick,
    /// The reference resolutions.
    Full,
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) != Some("validate") {
        eprintln!("usage: cargo xtask validate [--quick|--full] [--case NAME]");
        return ExitCode::FAILURE;
    }
    let mode = if args.iter().any(|a| a == "--full") { Mode::Full } else { Mode::Quick };
    let only = args.iter().position(|a| a == "--case").and_then(|k| args.get(k + 1)).cloned();
    let root = workspace_root();
    let gaps = match gaps::load(&root.join("validation/known_gaps.ron")) {
        Ok(g) => g,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mut rows: Vec<CaseRow> = Vec::new();
    let mut failed = false;
    // The search timings first, in a fresh process: after the heavy cases the same builds
    // measured up to 1.5x slower (the allocator's state, not the search).
    for name in search_cases::NAMES
        .iter()
        .chain(cases::NAMES)
        .chain(fsi_cases::NAMES)
        .chain(ditching::ALL)
        .chain(fe_cases::NAMES)
    {
        if only.as_deref().is_some_and(|o| o != *name) || !root.join("validation").join(name).is_dir() {
            continue;
        }
        eprintln!("== {name} ({mode:?})");
        let result = fe_cases::run(name, mode == Mode::Quick, &root)
            .or_else(|| search_cases::run(name, &root))
            .unwrap_or_else(|| cases::run(name, mode, &root));
        match result {
            Ok(row) => rows.push(row),
            Err(e) => {
                eprintln!("error: {name}: {e}");
                failed = true;
            }
        }
    }
    println!("\n{:<24} {:<28} {:>12} {:>12} {:>6}  {:<8} reference", "case", "metric", "value", "limit", "", "unit");
    for r in &rows {
        println!(
            "{:<24} particles {} steps {} wall {:.1} s, {:.2} MIPPS{}",
            r.case,
            r.particles,
            r.steps,
            r.wall_s,
            r.mipps,
            if r.pass { "" } else { "  MISS" }
        );
        for m in &r.metrics {
            let verdict = match (m.pass, gaps::find(&gaps, &r.case, &m.name)) {
                (true, _) => "ok",
                (false, Some(g)) if gaps::not_worse(g, m) => {
                    eprintln!("known gap {}/{}: {}", r.case, m.name, g.reason);
                    "gap"
                }
                _ => {
                    failed = true;
                    "MISS"
                }
            };
            let limit = m.limit.map_or("-".to_string(), |l| format!("{l:.4}"));
            println!(
                "{:<24} {:<28} {:>12.4} {:>12} {:>6}  {:<8} {}",
                "", m.name, m.value, limit, verdict, m.unit, m.reference
            );
        }
    }
    let out = root.join("target/validation");
    if let Err(e) = ditching::plot_speed_vs_error(&out.join("speed_vs_error.png")) {
        eprintln!("error: speed_vs_error.png: {e}");
        failed = true;
    }
    let report = serde_json::json!({
        "mode": if mode == Mode::Full { "full" } else { "quick" },
        "git": git_sha(&root),
        "threads": std::thread::available_parallelism().map_or(1, |n| n.get()),
        "cases": rows,
    });
    if let Err(e) = std::fs::create_dir_all(&out)
        .and_then(|_| std::fs::write(out.join("report.json"), serde_json::to_string_pretty(&report).unwrap()))
    {
        eprintln!("error: writing the report: {e}");
        return ExitCode::FAILURE;
    }
    println!("\nreport: {}", out.join("report.json").display());
    if failed { ExitCode::FAILURE } else { ExitCode::SUCCESS }
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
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
