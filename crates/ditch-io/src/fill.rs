//! `ditch fill`: the particle distributions of a case's `fills`, written as VTU for a
//! look before a run, with the filler's quality figures.

use ditch_filler::{FillDim, Quality, fill};
use ditch_math::{DVec2, DVec3};

use crate::OutputDir;
use crate::case::Case;
use crate::vtu::{self, Field};

/// Fill every region of `case` and write `frames/fill_00000k.vtu` (fields `h`, `volume`,
/// `colour`) for fill k into `out`; returns the quality of each fill.
pub fn fill_case(case: &Case, out: &OutputDir) -> Result<Vec<Quality>, String> {
    if case.dim == 2 { fill_all::<DVec2>(case, out) } else { fill_all::<DVec3>(case, out) }
}

fn fill_all<V: FillDim>(case: &Case, out: &OutputDir) -> Result<Vec<Quality>, String> {
    let mut q = Vec::new();
    for (k, f) in case.fills.iter().enumerate() {
        let filled = fill::<V>(&f.spec).map_err(|e| format!("fill {k}: {e}"))?;
        let path = out.frame_path("fill", k);
        let fields = [
            Field::scalar("h", &filled.h),
            Field::scalar("volume", &filled.volume),
            Field::scalar("colour", &filled.colour),
        ];
        vtu::write_points(&path, &vtu::xyz(&filled.pos), &fields).map_err(|e| e.to_string())?;
        q.push(filled.quality);
    }
    Ok(q)
}
