//! The water's pressure on an FE part's cells, from the contact's nodal reactions: what
//! a frame shows as `contact_pressure`.

use ditch_fe::{CellNodes, FieldFrame};
use ditch_math::DVec3;

/// Area and unit normal of a surface cell (a 3D quad, normal `(x3 - x1) x (x4 - x2)`;
/// a 2D line in the x-z plane, per unit width, normal to the left of a -> b), `None`
/// for a hex or a degenerate cell.
fn area_normal(c: &CellNodes, x: &[[f64; 3]]) -> Option<(f64, DVec3)> {
    let p = |i: usize| DVec3::from_array(x[i]);
    let n = match c {
        CellNodes::Quad([a, b, c, d]) => 0.5 * (p(*c) - p(*a)).cross(p(*d) - p(*b)),
        CellNodes::Line([a, b]) => (p(*b) - p(*a)).cross(DVec3::Y),
        CellNodes::Hex(_) => return None,
    };
    let area = n.length();
    (area > 0.0).then(|| (area, n / area))
}

/// The net contact pressure on each cell [Pa]: each node's reaction `node_force`
/// (xyz) over its tributary area (an equal share of each surface cell it belongs to)
/// along its mean normal, then averaged over the cell's nodes. Positive when the water
/// pushes against the cell's normal (from the side the normal points to); for a shell
/// wetted on both sides, the difference of the two sides. 0 on hexes.
pub fn cell_contact_pressures(fr: &FieldFrame, node_force: &[[f64; 3]]) -> Vec<f64> {
    let n = fr.points.len();
    let (mut area, mut normal) = (vec![0.0; n], vec![DVec3::ZERO; n]);
    let ids = |c: &CellNodes| -> Vec<usize> {
        match c {
            CellNodes::Line(v) => v.to_vec(),
            CellNodes::Quad([a, b, c, d]) if c == d => vec![*a, *b, *c],
            CellNodes::Quad(v) => v.to_vec(),
            CellNodes::Hex(_) => Vec::new(),
        }
    };
    for c in &fr.cells {
        let (Some((a, nc)), nodes) = (area_normal(c, &fr.points), ids(c)) else { continue };
        for &i in &nodes {
            area[i] += a / nodes.len() as f64;
            normal[i] += nc * (a / nodes.len() as f64);
        }
    }
    let node_p: Vec<f64> = (0..n)
        .map(|i| {
            let nn = normal[i].normalize_or_zero();
            if area[i] > 0.0 { -DVec3::from_array(node_force[i]).dot(nn) / area[i] } else { 0.0 }
        })
        .collect();
    fr.cells
        .iter()
        .map(|c| {
            let nodes = ids(c);
            if nodes.is_empty() { 0.0 } else { nodes.iter().map(|&i| node_p[i]).sum::<f64>() / nodes.len() as f64 }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A uniform pressure p on a 2 x 3 quad mesh, as consistent nodal forces (p times
    /// each node's share of the area, against the normal), reads p on every cell; a 2D
    /// line strip likewise; the sign follows the side the water pushes from.
    #[test]
    fn a_uniform_load_reads_its_pressure_on_every_cell() {
        let (nx, ny, d, p) = (2, 3, 0.1, 2500.0);
        let points: Vec<[f64; 3]> =
            (0..(nx + 1) * (ny + 1)).map(|k| [(k % (nx + 1)) as f64 * d, (k / (nx + 1)) as f64 * d, 0.3]).collect();
        let node = |i: usize, j: usize| j * (nx + 1) + i;
        let cells: Vec<CellNodes> = (0..nx * ny)
            .map(|e| {
                let (i, j) = (e % nx, e / nx);
                CellNodes::Quad([node(i, j), node(i + 1, j), node(i + 1, j + 1), node(i, j + 1)])
            })
            .collect();
        let mut force = vec![[0.0; 3]; points.len()];
        for c in &cells {
            let CellNodes::Quad(q) = c else { unreachable!() };
            // normal +z: water above pushes down
            q.iter().for_each(|&i| force[i][2] -= p * d * d / 4.0);
        }
        let fr = FieldFrame { points, cells, point_fields: vec![], cell_fields: vec![] };
        let got = cell_contact_pressures(&fr, &force);
        assert!(got.iter().all(|&g| (g - p).abs() < 1e-9 * p), "{got:?}");
        let up: Vec<[f64; 3]> = force.iter().map(|f| [0.0, 0.0, -f[2]]).collect();
        assert!(cell_contact_pressures(&fr, &up).iter().all(|&g| (g + p).abs() < 1e-9 * p));
        // 2D: a strip along +x (normal +z); water below pushes it up, against... along its normal
        let points = vec![[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.3, 0.0, 0.0]];
        let cells = vec![CellNodes::Line([0, 1]), CellNodes::Line([1, 2])];
        let force = [[0.0, 0.0, p * 0.05], [0.0, 0.0, p * 0.15], [0.0, 0.0, p * 0.1]];
        let fr = FieldFrame { points, cells, point_fields: vec![], cell_fields: vec![] };
        let got = cell_contact_pressures(&fr, &force);
        assert!(got.iter().all(|&g| (g + p).abs() < 1e-9 * p), "{got:?}");
    }
}
