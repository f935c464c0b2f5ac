//! `ditch fill`: the particle distributions of a case's `fills`, written as VTU for a
//! look before a run, with the filler's quality figures.

use ditch_filler::{FillDim, Quality, fill};
use ditch_io::OutputDir;
use ditch_io::vtu::{self, Field};
use ditch_math::{DVec2, DVec3};

use crate::case::Case;
use crate::error::{BuildError, RunError};

/// Fill every region of `case` and write `frames/fill_00000k.vtu` (fields `h`, `volume`,
/// `colour`) for fill k into `out`; returns the quality of each fill.
pub fn fill_case(case: &Case, out: &OutputDir) -> Result<Vec<Quality>, RunError> {
    if case.dim == 2 { fill_all::<DVec2>(case, out) } else { fill_all::<DVec3>(case, out) }
}

fn fill_all<V: FillDim>(case: &Case, out: &OutputDir) -> Result<Vec<Quality>, RunError> {
    let mut q = Vec::new();
    for (k, f) in case.fills.iter().enumerate() {
        let filled = fill::<V>(&f.spec).map_err(|source| BuildError::Fill { index: k, source })?;
        let path = out.frame_path("fill", k);
        let fields = [
            Field::scalar("h", &filled.h),
            Field::scalar("volume", &filled.volume),
            Field::scalar("colour", &filled.colour),
        ];
        vtu::write_points(&path, &vtu::xyz(&filled.pos), &fields)?;
        q.push(filled.quality);
    }
    Ok(q)
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    const CASE: &str = r#"(
        dim: 2,
        dx: 0.01,
        t_end: 0.1,
        water: (rho0: 1000.0, c0: 20.0, gamma: 7.0, p0: 0.0, p_min: -1e5),
        blocks: [(min: [0.0, 0.0], max: [0.2, 0.1])],
        fills: [(spec: (
            domain: Box(min: [0.2, 0.0], max: [0.5, 0.2]),
            size: Ramp(from: 0.015, to: 0.03, origin: [0.2, 0.0], direction: [1.0, 0.0], length: 0.3),
        ))],
        tank: Some((min: [0.0, 0.0], max: [0.5, 0.3])),
    )"#;

    #[test]
    fn the_estimate_counts_blocks_and_fills() {
        let case = Case::parse(Path::new("case.ron"), CASE).unwrap();
        let filled = fill::<DVec2>(&case.fills[0].spec).unwrap();
        // the block's 20 x 10 lattice and exactly the filler's particles
        assert_eq!(crate::estimate::estimate(&case).unwrap().particles, 200 + filled.pos.len());
        // integral of dx^-2 over the fill, dx = h / 1.5 = 0.01 (1 + (x - 0.2) / 0.3)
        let exact = 0.2 * 0.3 / (0.01f64.powi(2) * 2.0);
        assert!((filled.pos.len() as f64 / exact - 1.0).abs() < 0.05, "{} vs {exact}", filled.pos.len());
    }
}
