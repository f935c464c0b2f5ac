//! The file formats of the ditch SPH-FE solver: VTU frames, PVD time series,
//! CSV histories and PNG plots, in a run folder.
//!
//! For: writing what a run produces in formats ParaView, spreadsheets and
//! people read, and reading CSV histories and reference data back; usable by
//! any program that has points, meshes and time series to write.
//! Not for: knowing particles, elements, case files or the solver: every
//! function takes plain data (`[f64; 3]` points, named `f64` slices), so this
//! crate depends on `ditch-math` alone; the application crate (`ditch-case`)
//! maps the scene's parts onto it.
//!
//! - [`vtu`]: point clouds (vertex cells) and meshes (lines, triangles, quads)
//!   with named scalar, vector and integer arrays, as VTK XML `.vtu`.
//! - [`pvd`]: the `.pvd` index of frames with their physical time.
//! - [`history`]: CSV histories with a `name [unit]` header; CSV reader.
//! - [`plot`]: PNG line plots of series against reference markers.
//! - [`output`]: the run folder, [`OutputDir`].
//!
//! Guards common to all writers: a value that is NaN or infinite is refused
//! with an [`Error`] naming the file, the array and the index, and nothing is
//! written; whole files (`.vtu`, `.pvd`, `.png`) are written to a hidden
//! temporary sibling and renamed into place, so a crash never leaves half a
//! file. Units are SI; a 2D run's (x, z) is written as (x, 0, z).
//!
//! ```
//! use ditch_io::{OutputDir, pvd::PvdWriter, vtu::{self, Field}, history::{HistoryWriter, read_csv},
//!                plot::{plot_series, Series}};
//! use ditch_math::DVec2;
//!
//! let root = std::env::temp_dir().join(format!("ditch-io-doc-{}", std::process::id()));
//! # let _ = std::fs::remove_dir_all(&root);
//! let out = OutputDir::create(&root, false)?;
//! let mut pvd = PvdWriter::new(out.pvd_path("run"));
//! let mut forces = HistoryWriter::create(out.history_path("forces"), &[("force_z", "N")], 100)?;
//!
//! let positions = [DVec2::new(0.0, 0.1), DVec2::new(0.01, 0.1)]; // 2D: (x, z)
//! let velocity = [DVec2::new(0.0, -1.0), DVec2::new(0.0, -1.1)];
//! let pressure = [1.0e3, 1.2e3];
//! for (frame, t) in [0.0, 1e-3].into_iter().enumerate() {
//!     let file = out.frame_path("fluid", frame);
//!     vtu::write_points(&file, &vtu::xyz(&positions), &[
//!         Field::vector("velocity", &vtu::xyz(&velocity)),
//!         Field::scalar("pressure", &pressure),
//!     ])?;
//!     pvd.add(t, 0, &file)?;
//!     forces.push(&[t, 10.0 * t])?;
//! }
//! forces.flush()?;
//!
//! let h = read_csv(&out.history_path("forces"))?;
//! plot_series(&out.plot_path("forces"), "Vertical force", "t [s]", "F_z [N]",
//!             &[Series::new("SPH", h.require("t")?, h.require("force_z")?)], None)?;
//! assert_eq!(pvd.entries()[1].file, "frames/fluid_000001.vtu");
//! # std::fs::remove_dir_all(&root).unwrap();
//! # Ok::<(), ditch_io::Error>(())
//! ```

pub mod error;
pub mod history;
pub mod output;
pub mod plot;
pub mod pvd;
pub mod vtu;

mod atomic;

pub use error::{Error, Result};
pub use output::OutputDir;

/// The README's examples, compiled and run as doc-tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
