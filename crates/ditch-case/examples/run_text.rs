//! A case from text, run in memory: a small 2D dam break (a 0.1 x 0.2 m column in a
//! 0.4 m tank of ghost walls). `cargo run --release -p ditch-case --example run_text`
//! checks it, estimates it as `ditch check` does, runs it and prints the surge front.

use std::path::Path;

use ditch_case::estimate::estimate;
use ditch_case::{Case, RunOptions, run_case};

const CASE: &str = r#"(
    dim: 2, dx: 0.01, t_end: 0.2,
    water: (rho0: 1000.0, c0: 20.0, gamma: 7.0, p0: 0.0, p_min: -1e4),
    blocks: [(min: [0.0, 0.0], max: [0.1, 0.2])],
    tank: Some((min: [0.0, 0.0], max: [0.4, 0.4])),
    output: (frame_interval: 0.0, history_interval: 0.02),
)"#;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let case = Case::parse(Path::new("dam_break.ron"), CASE)?;
    let e = estimate(&case)?;
    println!("{} particles, dt {:.2e} s set by {}, about {:.0} steps", e.particles, e.dt, e.limit, e.steps);
    let o = run_case(&case, RunOptions::default())?;
    println!("{} steps in {:.2} s ({:.2} MIPPS)", o.steps, o.wall_s, o.mipps());
    let (t, front) = (o.column("t").expect("t"), o.column("x_max").expect("x_max"));
    for (t, x) in t.iter().zip(&front) {
        println!("  t = {t:.2} s  front {:.3} m", x + 0.5 * case.dx);
    }
    Ok(())
}
