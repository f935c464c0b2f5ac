//! `ditch`: run, check and inspect SPH-FE water-impact cases.
//!
//! `ditch` alone runs the default case (`cases/ditching_2d_6deg.ron`) into a new
//! folder under `out/`. `ditch run CASE.ron [--out DIR] [--threads N] [--force]`
//! runs a case; `ditch check CASE.ron` parses and checks it and estimates the run;
//! `ditch fill CASE.ron [--out DIR]` fills the case's `fills` regions and writes them
//! as VTU with their quality.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use ditch_case::estimate::estimate;
use ditch_case::{Case, RunOptions, run_case};
use ditch_io::OutputDir;
use ditch_io::history::read_csv;
use ditch_io::plot::{Series, plot_series};

#[derive(Parser)]
#[command(name = "ditch", version, about = "SPH-FE solver for violent water impact")]
struct Cli {
    #[command(subcommand)]
    cmd: Option<Cmd>,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run a case: frames (VTU + PVD), histories (CSV) and plots (PNG).
    Run {
        /// The case file.
        case: PathBuf,
        /// Output folder (default out/<case name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Replace the output of an earlier run in that folder.
        #[arg(long)]
        force: bool,
    },
    /// Parse and check a case, estimate its cost, run nothing.
    Check {
        /// The case file.
        case: PathBuf,
    },
    /// Fill the case's `fills` regions (EWVT + CGS) and write the particles as VTU.
    Fill {
        /// The case file.
        case: PathBuf,
        /// Output folder (default a new out/<case name>_fill).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.cmd {
        None => {
            let case = Path::new("cases/ditching_2d_6deg.ron");
            let out = free_folder(&Path::new("out").join("ditching_2d_6deg"));
            run(case, &out, None, false)
        }
        Some(Cmd::Run { case, out, threads, force }) => {
            let out = out.unwrap_or_else(|| Path::new("out").join(stem(&case)));
            run(&case, &out, threads, force)
        }
        Some(Cmd::Check { case }) => check(&case),
        Some(Cmd::Fill { case, out }) => {
            let out = out.unwrap_or_else(|| free_folder(&Path::new("out").join(format!("{}_fill", stem(&case)))));
            fill(&case, &out)
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn stem(p: &Path) -> String {
    p.file_stem().map_or("case".into(), |s| s.to_string_lossy().into_owned())
}

/// `base`, or `base-2`, `base-3`, ... whichever does not exist yet.
fn free_folder(base: &Path) -> PathBuf {
    let mut p = base.to_path_buf();
    let mut k = 2;
    while p.exists() {
        p = PathBuf::from(format!("{}-{k}", base.display()));
        k += 1;
    }
    p
}

fn check(path: &Path) -> Result<(), String> {
    let case = Case::load(path).map_err(|e| e.to_string())?;
    let e = estimate(&case).map_err(|e| e.to_string())?;
    let mut report = format!("{}: valid {}D case\n", path.display(), case.dim);
    let lines = [
        format!("particles      {}", e.particles),
        format!("dt (estimate)  {:.3e} s, set by {} (the water at up to {:.1} m/s)", e.dt, e.limit, e.speed),
        format!("steps          {:.0} to t_end = {} s", e.steps, case.t_end),
        format!("memory         {:.0} MB (estimate)", e.memory / 1e6),
        format!("run time       {:.0} s (estimate at {} MIPPS)", e.run_s, e.mipps),
    ];
    lines.iter().for_each(|l| report += &format!("  {l}\n"));
    // a reader that stops early (`ditch check case | head -3`) is no error
    match std::io::Write::write_all(&mut std::io::stdout(), report.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.to_string()),
        _ => Ok(()),
    }
}

fn fill(path: &Path, out: &Path) -> Result<(), String> {
    let case = Case::load(path).map_err(|e| e.to_string())?;
    if case.fills.is_empty() {
        return Err(format!("{}: the case has no `fills`", path.display()));
    }
    let dir = OutputDir::create(out, false).map_err(|e| e.to_string())?;
    for (k, q) in ditch_case::fill::fill_case(&case, &dir).map_err(|e| e.to_string())?.iter().enumerate() {
        println!(
            "fill {k}: {} particles, colour RMS {:.4} (interior {:.4}), volume error {:.1e}, min distance {:.2} local dx",
            q.particles, q.colour_rms, q.colour_rms_interior, q.volume_error, q.min_distance
        );
    }
    println!("  frames  {}", dir.frames().display());
    Ok(())
}

fn run(path: &Path, out: &Path, threads: Option<usize>, force: bool) -> Result<(), String> {
    let case = Case::load(path).map_err(|e| e.to_string())?;
    if let Some(t) = threads {
        rayon::ThreadPoolBuilder::new().num_threads(t).build_global().map_err(|e| e.to_string())?;
    }
    let dir = OutputDir::create(out, force).map_err(|e| e.to_string())?;
    eprintln!("ditch: {} -> {}", path.display(), out.display());
    let opts = RunOptions { out: Some(dir.clone()), progress: true, ..Default::default() };
    let outcome = run_case(&case, opts).map_err(|e| e.to_string())?;
    let t = outcome.column("t").unwrap_or_default();
    let mut plots = Vec::new();
    for (name, unit) in outcome.columns.iter().filter(|(n, _)| n.ends_with("_Fz") || n.ends_with("_p")) {
        let y = outcome.column(name).unwrap_or_default();
        let file = dir.plot_path(name);
        plot_series(&file, name, "t [s]", &format!("{name} [{unit}]"), &[Series::new("ditch", &t, &y)], None)
            .map_err(|e| e.to_string())?;
        plots.push(file);
    }
    for spec in &case.plots {
        let (unit, y) = match outcome.columns.iter().find(|(n, _)| *n == spec.column) {
            Some((_, u)) => (u.clone(), outcome.column(&spec.column).unwrap_or_default()),
            None => return Err(format!("{}: plots: no history column `{}`", path.display(), spec.column)),
        };
        let r = &spec.reference;
        let csv = path.parent().unwrap_or(Path::new(".")).join(&r.file);
        let table = read_csv(&csv).map_err(|e| e.to_string())?;
        let rx: Vec<f64> = table.require(&r.x).map_err(|e| e.to_string())?.iter().map(|v| v * r.x_scale).collect();
        let ry: Vec<f64> =
            table.require(&r.y).map_err(|e| e.to_string())?.iter().map(|v| v * r.y_scale + r.y_offset).collect();
        let file = dir.plot_path(&format!("{}_vs_reference", spec.column));
        let label = format!("{} [{unit}]", spec.column);
        plot_series(
            &file,
            &spec.column,
            "t [s]",
            &label,
            &[Series::new("ditch", &t, &y)],
            Some(&Series::new(&r.label, &rx, &ry)),
        )
        .map_err(|e| e.to_string())?;
        plots.push(file);
    }
    eprintln!("ditch: {} steps in {:.1} s ({:.2} MIPPS)", outcome.steps, outcome.wall_s, outcome.mipps());
    eprintln!("  dt set by  {}", outcome.dt_summary());
    eprintln!("  frames     {} (open in ParaView)", dir.pvd_path("run").display());
    eprintln!("  histories  {}", dir.history_path("history").display());
    for p in &plots {
        eprintln!("  plot       {}", p.display());
    }
    for w in &outcome.warnings {
        eprintln!("  warning    {w}");
    }
    match outcome.error {
        Some(e) => Err(format!("run stopped: {e} (frames written so far are kept)")),
        None => Ok(()),
    }
}
