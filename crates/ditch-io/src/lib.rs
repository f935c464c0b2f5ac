//! Output of the ditch SPH-FE solver: VTU frames, PVD series, CSV histories, PNG plots.
mod atomic;
pub mod error;
pub mod history;
pub mod output;
pub mod plot;
pub mod pvd;
pub mod vtu;
pub use error::{Error, Result};
pub use output::OutputDir;
