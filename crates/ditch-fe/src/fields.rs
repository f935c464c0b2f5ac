//! Result fields of a structure as plain arrays, for output (VTU frames) and probes:
//! the mesh (points, cells), nodal displacement and velocity, and per-cell element
//! results (stresses, gauge strains at the outer and inner surfaces, plastic strain,
//! section forces).

use ditch_math::{DVec3, Vector};

use crate::frame2d::Frame2d;
use crate::material::von_mises_plane;
use crate::model::Model;

/// A cell of the output mesh (node ids).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CellNodes {
    /// A beam or a 2D plate strip.
    Line([usize; 2]),
    /// A shell (a 3-node shell repeats its last node).
    Quad([usize; 4]),
    /// A hexahedron, VTK node order.
    Hex([usize; 8]),
}

/// Mesh and results of a structure at one instant. A cell field has one value per
/// cell, 0 for cells it does not apply to (a hex has no bending moment).
#[derive(Clone, Debug, Default)]
pub struct FieldFrame {
    /// Node positions as (x, y, z); 2D (x, z) becomes (x, 0, z).
    pub points: Vec<[f64; 3]>,
    /// Cells.
    pub cells: Vec<CellNodes>,
    /// Nodal vectors: `displacement`, `velocity`.
    pub point_fields: Vec<(&'static str, Vec<[f64; 3]>)>,
    /// Cell scalars.
    pub cell_fields: Vec<(&'static str, Vec<f64>)>,
}

impl FieldFrame {
    /// The values of cell field `name`.
    pub fn cell_field(&self, name: &str) -> Option<&[f64]> {
        self.cell_fields.iter().find(|(n, _)| *n == name).map(|(_, v)| v.as_slice())
    }
}

fn xyz<V: Vector>(v: impl Iterator<Item = V>) -> Vec<[f64; 3]> {
    v.map(|p| p.to_xyz()).collect()
}

impl Frame2d {
    /// Mesh and results: per beam `axial_force`, `shear_force`, `moment` (per unit width
    /// for a plate strip), `stress_outer` and `stress_inner` at the outermost fibres (+n
    /// side and opposite), `strain_outer` and `strain_inner` on the two surfaces (what a
    /// gauge bonded there reads), and the largest `plastic_strain` over the fibres.
    pub fn fields(&self) -> FieldFrame {
        let n = self.n_beams();
        let mut f: Vec<(&'static str, Vec<f64>)> = [
            "axial_force",
            "shear_force",
            "moment",
            "stress_outer",
            "stress_inner",
            "strain_outer",
            "strain_inner",
            "plastic_strain",
        ]
        .into_iter()
        .map(|name| (name, Vec::with_capacity(n)))
        .collect();
        for e in 0..n {
            let [nf, vf, mf] = self.section_forces(e);
            let (outer, inner) = self.outer_inner_fibres(e);
            let [gauge_outer, gauge_inner] = self.surface_strains(e);
            let ep = self.beam_plastic_strain(e);
            let row =
                [nf, vf, mf, self.fibre_stress(e, outer), self.fibre_stress(e, inner), gauge_outer, gauge_inner, ep];
            for (col, v) in f.iter_mut().zip(row) {
                col.1.push(v);
            }
        }
        let nn = self.n_nodes();
        FieldFrame {
            points: xyz((0..nn).map(|i| self.position(i))),
            cells: (0..n).map(|e| CellNodes::Line(self.beam_nodes(e))).collect(),
            point_fields: vec![
                ("displacement", xyz((0..nn).map(|i| self.displacement(i)))),
                ("velocity", xyz((0..nn).map(|i| self.velocity(i)))),
            ],
            cell_fields: f,
        }
    }

    /// Axial strain on the outer (+n) and inner surfaces of beam e, at z = +-t/2: the
    /// fibre strains are linear through the thickness, so the outermost two give it.
    pub fn surface_strains(&self, e: usize) -> [f64; 2] {
        let (o, i) = self.outer_inner_fibres(e);
        let (zo, zi) = (self.fibre_z(e, o), self.fibre_z(e, i));
        let (eo, ei) = (self.fibre_strain(e, o), self.fibre_strain(e, i));
        if zo <= zi {
            return [eo, ei];
        }
        let slope = (eo - ei) / (zo - zi);
        let half = 0.5 * self.thickness(e);
        [eo + (half - zo) * slope, ei + (-half - zi) * slope]
    }

    /// Fibres of beam e farthest along and against its normal.
    pub fn outer_inner_fibres(&self, e: usize) -> (usize, usize) {
        let z = |k: &usize| self.fibre_z(e, *k);
        let ks = 0..self.fibres(e);
        let outer = ks.clone().max_by(|a, b| z(a).total_cmp(&z(b))).unwrap_or(0);
        let inner = ks.min_by(|a, b| z(a).total_cmp(&z(b))).unwrap_or(0);
        (outer, inner)
    }
}

impl Model {
    /// Mesh and results: shells as quads, hexes, and beams as lines. Shell fields:
    /// `thickness`, `von_mises_outer` / `von_mises_inner` at the outermost points, the gauge
    /// strains (element frame) `strain_outer_xx`, `_yy`, `_xy` and `strain_inner_*` at
    /// +-t/2, and the largest `plastic_strain` through the thickness; hexes: `pressure`;
    /// beams: `axial_force`.
    pub fn fields(&self) -> FieldFrame {
        let (ns, nh, nb) = (self.n_shells(), self.n_hexes(), self.n_beams());
        let nc = ns + nh + nb;
        let names = [
            "thickness",
            "von_mises_outer",
            "von_mises_inner",
            "strain_outer_xx",
            "strain_outer_yy",
            "strain_outer_xy",
            "strain_inner_xx",
            "strain_inner_yy",
            "strain_inner_xy",
            "plastic_strain",
            "pressure",
            "axial_force",
        ];
        let mut f: Vec<(&'static str, Vec<f64>)> = names.into_iter().map(|n| (n, vec![0.0; nc])).collect();
        let mut cells = Vec::with_capacity(nc);
        for e in 0..ns {
            cells.push(CellNodes::Quad(self.shell_nodes(e)));
            let t = self.shell_thickness(e);
            let nip = self.shell_integration_points(e);
            let z = |k: &usize| self.shell_point_z(e, *k);
            let outer = (0..nip).max_by(|a, b| z(a).total_cmp(&z(b))).unwrap_or(0);
            let inner = (0..nip).min_by(|a, b| z(a).total_cmp(&z(b))).unwrap_or(0);
            let (so, si) = (self.shell_strain(e, 0.5 * t), self.shell_strain(e, -0.5 * t));
            let ep = self.shell_max_plastic_strain(e);
            let row = [
                t,
                von_mises_plane(self.shell_stress(e, outer)),
                von_mises_plane(self.shell_stress(e, inner)),
                so[0],
                so[1],
                so[2],
                si[0],
                si[1],
                si[2],
                ep,
            ];
            for (col, v) in f.iter_mut().zip(row) {
                col.1[e] = v;
            }
        }
        for h in 0..nh {
            cells.push(CellNodes::Hex(self.hex_nodes(h)));
            f[10].1[ns + h] = crate::Output::cell_pressure(self, ns + h);
        }
        for b in 0..nb {
            cells.push(CellNodes::Line(self.beam_nodes_of(b)));
            f[11].1[ns + nh + b] = self.beam_forces(b)[0];
        }
        let nn = self.n_nodes();
        FieldFrame {
            points: xyz::<DVec3>((0..nn).map(|i| self.position(i))),
            cells,
            point_fields: vec![
                ("displacement", xyz::<DVec3>((0..nn).map(|i| self.displacement(i)))),
                ("velocity", xyz::<DVec3>((0..nn).map(|i| self.velocity(i)))),
            ],
            cell_fields: f,
        }
    }
}

#[cfg(test)]
mod tests {

    use crate::mesh::PlateMesh;
    use crate::{BeamKind, BeamSection2d, Frame2dBuilder};
    use ditch_math::DVec2;

    #[test]
    fn a_bent_strip_reads_tension_on_the_convex_side() {
        let mut b = Frame2dBuilder::new();
        let s = b.add_section(BeamSection2d {
            thickness: 0.01,
            width: 1.0,
            integration_points: 5,
            material: "al2024_t3_elastic".into(),
            kind: BeamKind::PlateStrip,
        });
        // along +x: the normal points up (+z); a 0.2 m cantilever brought to rest under a
        // tip load by mass-proportional damping (first period about 5 ms)
        let nodes = b.add_line(DVec2::ZERO, DVec2::new(0.2, 0.0), 8, s);
        let mut f = b.build().unwrap();
        f.fix(nodes[0], crate::dof2::ALL);
        f.set_damping(2000.0);
        for _ in 0..20000 {
            f.clear_forces();
            f.add_force(*nodes.last().unwrap(), DVec2::new(0.0, -100.0));
            let dt = 0.9 * f.stable_dt();
            f.step(dt).unwrap();
        }
        let fr = f.fields();
        assert_eq!((fr.points.len(), fr.cells.len()), (9, 8));
        // hogging near the clamp: the top (outer) fibre stretches, the bottom one shortens,
        // by M c / (E I) = P L (t / 2) / (E t^3 / 12) (plate strip: E / (1 - nu^2))
        let (so, si) = (fr.cell_field("strain_outer").unwrap()[0], fr.cell_field("strain_inner").unwrap()[0]);
        let m = 100.0 * (0.2 - 0.2 / 16.0);
        let want = m * 0.005 / (73.1e9 / (1.0 - 0.33f64.powi(2)) * 0.01f64.powi(3) / 12.0);
        assert!(so > 0.0 && si < 0.0, "{so} {si}");
        assert!((so / want - 1.0).abs() < 0.05 && (si / want + 1.0).abs() < 0.05, "{so} {si} {want}");
        assert!(fr.point_fields[0].1[8][2] < 0.0, "the tip goes down");
    }

    #[test]
    fn shell_fields_have_one_value_per_cell() {
        let mesh = PlateMesh { nx: 2, ny: 3, ..Default::default() };
        let m = mesh.builder(0.004, 3, "steel").unwrap().build().unwrap();
        let fr = m.fields();
        assert_eq!(fr.cells.len(), 6);
        assert!(fr.cell_fields.iter().all(|(_, v)| v.len() == 6));
        assert_eq!(fr.cell_field("thickness").unwrap()[5], 0.004);
    }
}
