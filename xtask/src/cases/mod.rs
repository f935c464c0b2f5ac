//! The validation cases, one module per family: how each is run and measured. Limits and
//! reference data are read from `validation/<case>/`, case parameters from the case file.

pub mod dam_break;
pub mod ditching;
pub mod ditching_3d;
pub mod ditching_elastic;
pub mod energy;
pub mod fe;
mod fe_harness;
pub mod fe_speed;
pub mod floating_box;
pub mod guided;
pub mod hydrostatic;
pub mod lobovsky;
pub mod plate_slam;
pub mod search;
pub mod shell_hold;
pub mod strip;
pub mod tied_column;
pub mod wedge;

use std::path::Path;

use anyhow::Context;
use ditch_case::Case;
use ditch_case::structure::ModelSpec;

use crate::report::CaseRow;

/// The period of a case's periodic y axis [m]: the width a 2D case is made 3D across.
pub fn periodic_width(case: &Case) -> anyhow::Result<f64> {
    let d = case.domain.as_ref().context("the case needs a domain")?;
    let y = d.periodic.iter().find(|p| p.axis == 1).context("the case needs a periodic y axis")?;
    Ok(y.length())
}

/// `case` at `f` times its dx, its first structure's `Plate` elements along and across
/// divided by `f`.
pub fn refined_plate(case: &Case, f: f64) -> anyhow::Result<Case> {
    let mut c = case.clone();
    c.dx *= f;
    let st = c.structures.first_mut().context("the case needs a structure")?;
    let ModelSpec::Plate { nx, ny, .. } = &mut st.model else { anyhow::bail!("the case needs a Plate structure") };
    (*nx, *ny) = ((*nx as f64 / f).round() as usize, (*ny as f64 / f).round() as usize);
    Ok(c)
}

/// Plot the speed-against-error series of the rows' resolution studies to `path`
/// (nothing when there is none, as in --quick).
pub fn plot_speed_vs_error(rows: &[CaseRow], path: &Path) -> anyhow::Result<()> {
    let series: Vec<ditch_io::plot::Series> =
        rows.iter().flat_map(|r| &r.series).map(|(l, x, y)| ditch_io::plot::Series::new(l, x, y)).collect();
    if series.is_empty() {
        return Ok(());
    }
    std::fs::create_dir_all(path.parent().unwrap_or(Path::new(".")))?;
    ditch_io::plot::plot_series(
        path,
        "2D ditching: error against wall time",
        "wall time [s]",
        "relative error [-]",
        &series,
        None,
    )?;
    Ok(())
}
