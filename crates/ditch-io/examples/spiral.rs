//! The formats without the solver: a point cloud spiralling outwards written as a
//! VTU time series with its PVD index, one CSV history of its radius, and a PNG plot of
//! it. `cargo run -p ditch-io --example spiral` writes them under the system's temp
//! folder and prints where; open `spiral.pvd` in ParaView.

use ditch_io::OutputDir;
use ditch_io::history::{HistoryWriter, read_csv};
use ditch_io::plot::{Series, plot_series};
use ditch_io::pvd::PvdWriter;
use ditch_io::vtu::{self, Field};

fn main() -> Result<(), ditch_io::Error> {
    let root = std::env::temp_dir().join("ditch-io-spiral");
    let out = OutputDir::create(&root, true)?;
    let mut pvd = PvdWriter::new(out.pvd_path("spiral"));
    let mut history = HistoryWriter::create(out.history_path("radius"), &[("r_max", "m")], 10)?;
    for frame in 0..20 {
        let t = frame as f64 * 0.05;
        let points: Vec<[f64; 3]> = (0..200)
            .map(|k| {
                let (a, r) = (0.1 * k as f64 + 2.0 * t, 0.01 * k as f64 * (1.0 + t));
                [r * a.cos(), r * a.sin(), 0.0]
            })
            .collect();
        let radius: Vec<f64> = points.iter().map(|p| p[0].hypot(p[1])).collect();
        let file = out.frame_path("cloud", frame);
        vtu::write_points(&file, &points, &[Field::scalar("radius", &radius)])?;
        pvd.add(t, 0, &file)?;
        history.push(&[t, radius.iter().cloned().fold(0.0, f64::max)])?;
    }
    pvd.write()?;
    history.flush()?;
    let h = read_csv(&out.history_path("radius"))?;
    let plot = out.plot_path("radius");
    plot_series(
        &plot,
        "Spiral radius",
        "t [s]",
        "r_max [m]",
        &[Series::new("cloud", h.require("t")?, h.require("r_max")?)],
        None,
    )?;
    println!("{} frames, history {} rows; open {}", pvd.entries().len(), h.rows(), out.pvd_path("spiral").display());
    println!("plot: {}", plot.display());
    Ok(())
}
