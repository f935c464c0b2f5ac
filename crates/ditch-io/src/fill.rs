//! `ditch fill`: the particle distributions of a case's `fills`, written as VTU for a
//! look before a run, with the filler's quality figures; and the particle count of a
//! case (blocks and fills) without building it, for `ditch check`.

use ditch_filler::{FillDim, Quality, fill, particle_count};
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

/// The fluid particles `case` starts with: the lattice of each block plus what the filler
/// makes of each fill (its own count, [`ditch_filler::particle_count`], without filling).
pub fn case_particles(case: &Case) -> Result<usize, String> {
    let blocks: usize = case
        .blocks
        .iter()
        .map(|b| (0..case.dim).map(|a| ((b.max[a] - b.min[a]) / case.dx).round().max(1.0) as usize).product::<usize>())
        .sum();
    let mut fills = 0;
    for (k, f) in case.fills.iter().enumerate() {
        let n = if case.dim == 2 { particle_count::<DVec2>(&f.spec) } else { particle_count::<DVec3>(&f.spec) };
        fills += n.map_err(|e| format!("fill {k}: {e}"))?;
    }
    Ok(blocks + fills)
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
    fn the_count_holds_blocks_and_fills() {
        let case = Case::parse(Path::new("case.ron"), CASE).unwrap();
        let filled = fill::<DVec2>(&case.fills[0].spec).unwrap();
        // the block's 20 x 10 lattice and exactly the filler's particles
        assert_eq!(case_particles(&case).unwrap(), 200 + filled.pos.len());
        // integral of dx^-2 over the fill, dx = h / 1.5 = 0.01 (1 + (x - 0.2) / 0.3)
        let exact = 0.2 * 0.3 / (0.01f64.powi(2) * 2.0);
        assert!((filled.pos.len() as f64 / exact - 1.0).abs() < 0.05, "{} vs {exact}", filled.pos.len());
    }
}
