//! The common face of the 2D and 3D structures for a driver, in three small traits:
//! [`Dynamics`] (nodes, external forces, the step, energies), [`ContactFaces`] (outer
//! surfaces as node ids) and [`Output`] (frames, gauges); [`Structure`] is all three.

use ditch_math::{DVec2, DVec3, Segment, Vector};

use crate::error::FeError;
use crate::fields::FieldFrame;
use crate::frame2d::Frame2d;
use crate::model::{Energies, Model};

/// A structure on the explicit clock, generic over the dimension (`DVec2` (x, z) or
/// `DVec3`): its nodes, the external forces on them, the step and the energies.
///
/// Per step: [`Dynamics::clear_forces`], [`Dynamics::add_node_force`] for the contact
/// forces, then [`Dynamics::step`] with `dt <= safety * stable_dt()`.
pub trait Dynamics {
    /// Vector type of the positions.
    type V: Vector;
    /// Node count.
    fn n_nodes(&self) -> usize;
    /// Position of node i.
    fn node_position(&self, i: usize) -> Self::V;
    /// Velocity of node i (half step).
    fn node_velocity(&self, i: usize) -> Self::V;
    /// Lumped mass of node i.
    fn node_mass(&self, i: usize) -> f64;
    /// Displacement of node i from its initial position.
    fn node_displacement(&self, i: usize) -> Self::V;
    /// Freeze node i (held at rest from the next step) or thaw it.
    fn freeze(&mut self, i: usize, frozen: bool);
    /// Zero the external forces.
    fn clear_forces(&mut self);
    /// Add an external force to node i.
    fn add_node_force(&mut self, i: usize, f: Self::V);
    /// Uniform acceleration of gravity (m/s^2): a body force m g on every node and
    /// rigid body, counted in the external work.
    fn set_gravity(&mut self, g: Self::V);
    /// Smallest element stable step (no safety factor).
    fn stable_dt(&self) -> f64;
    /// Advance by dt.
    fn step(&mut self, dt: f64) -> Result<(), FeError>;
    /// Energies.
    fn energies(&self) -> Energies;
    /// Simulated time.
    fn time(&self) -> f64;
    /// The last step taken [s] (0 before the first): a step `dt` kicks the velocities
    /// over [`ditch_math::kick`]`(last_step, dt)`.
    fn last_step(&self) -> f64;
}

/// The outer faces of a structure a contact pushes on, as node ids.
pub trait ContactFaces {
    /// Outer surface for contact: node ids of each facet (2 for a segment in 2D; 4 for a
    /// quad in 3D, a triangle repeats its last node).
    fn surface(&self) -> Vec<Vec<usize>>;
    /// Half thickness of each facet of [`ContactFaces::surface`], same order.
    ///
    /// `h > 0`: the facet is a mid-surface (a shell, a 2D beam or plate strip: half the
    /// shell thickness or section depth); its material lies on both sides, so a contact
    /// treats it as two-sided, at distance h from the facet. `h = 0`: a one-sided outer
    /// face (a hex face, a rigid-body facet) whose normal points out of the solid: for a
    /// segment [`Segment::normal`] (to the left of a -> b), for a quad
    /// `(x3 - x1) x (x4 - x2)` (counter-clockwise seen from outside).
    fn surface_half_thickness(&self) -> Vec<f64>;
}

/// What a structure shows of itself: frames and gauges.
pub trait Output {
    /// Mesh and results for output ([`FieldFrame`]).
    fn fields(&self) -> FieldFrame;
    /// What strain gauges bonded on the two surfaces of element `cell` (a cell of
    /// [`Output::fields`]) read: 3D shells along `dir` (global, projected on the shell's
    /// plane), `[on the surface that `side` points to, on the other]`; 2D beams along
    /// the beam axis, `[outer, inner]` (the normal's side first) whatever `dir` and
    /// `side`; 0 for cells without surfaces (hexes, rigid facets).
    fn gauge_strains(&self, cell: usize, dir: DVec3, side: DVec3) -> [f64; 2];
    /// Mean pressure -tr(sigma)/3 of solid element `cell` (a cell of [`Output::fields`]):
    /// what a pressure transducer in an elastic-fluid block reads; 0 for other cells.
    fn cell_pressure(&self, cell: usize) -> f64;
    /// The largest equivalent plastic strain through the thickness of element `cell`
    /// (shells, 2D beams); 0 for other cells.
    fn cell_plastic_strain(&self, cell: usize) -> f64;
    /// The largest equivalent plastic strain of the structure.
    fn max_plastic_strain(&self) -> f64;
    /// Section forces of 3D beam `beam` (its index among the beams) in its local frame,
    /// `[N, V2, V3, T, M2, M3]` (N, N m): what a load cell modelled as a beam reads;
    /// `None` for a structure without that beam (2D frames have no 3D beams).
    fn section_forces(&self, beam: usize) -> Option<[f64; 6]>;
}

/// A whole structure for a driver: stepping, contact faces and output, as one trait
/// object (`Box<dyn Structure<V = DVec3>>`).
pub trait Structure: Dynamics + ContactFaces + Output {
    /// The concrete structure, for what only it can do (a [`Model`]'s modal analysis).
    fn as_any(&self) -> &dyn std::any::Any;
}

impl<T: Dynamics + ContactFaces + Output + 'static> Structure for T {
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

impl Dynamics for Model {
    type V = DVec3;
    fn n_nodes(&self) -> usize {
        Model::n_nodes(self)
    }
    fn node_position(&self, i: usize) -> DVec3 {
        self.position(i)
    }
    fn node_velocity(&self, i: usize) -> DVec3 {
        self.velocity(i)
    }
    fn node_mass(&self, i: usize) -> f64 {
        self.mass(i)
    }
    fn node_displacement(&self, i: usize) -> DVec3 {
        self.displacement(i)
    }
    fn freeze(&mut self, i: usize, frozen: bool) {
        Model::freeze(self, i, frozen)
    }
    fn clear_forces(&mut self) {
        Model::clear_forces(self)
    }
    fn add_node_force(&mut self, i: usize, f: DVec3) {
        self.add_force(i, f)
    }
    fn set_gravity(&mut self, g: DVec3) {
        Model::set_gravity(self, g)
    }
    fn stable_dt(&self) -> f64 {
        Model::stable_dt(self)
    }
    fn step(&mut self, dt: f64) -> Result<(), FeError> {
        Model::step(self, dt)
    }
    fn energies(&self) -> Energies {
        Model::energies(self)
    }
    fn time(&self) -> f64 {
        Model::time(self)
    }
    fn last_step(&self) -> f64 {
        Model::last_step(self)
    }
}

impl ContactFaces for Model {
    fn surface(&self) -> Vec<Vec<usize>> {
        self.outer_faces().into_iter().map(|f| f.to_vec()).collect()
    }
    fn surface_half_thickness(&self) -> Vec<f64> {
        self.outer_faces_half_thickness()
    }
}

impl Output for Model {
    fn fields(&self) -> FieldFrame {
        Model::fields(self)
    }
    fn gauge_strains(&self, cell: usize, dir: DVec3, side: DVec3) -> [f64; 2] {
        match (cell < self.n_shells()).then(|| self.shell_frame(cell)).flatten() {
            Some(e) => {
                let t = 0.5 * self.shell_thickness(cell) * e[2].dot(side).signum();
                [gauge_reading(self.shell_strain(cell, t), e, dir), gauge_reading(self.shell_strain(cell, -t), e, dir)]
            }
            None => [0.0; 2],
        }
    }
    fn cell_pressure(&self, cell: usize) -> f64 {
        match cell.checked_sub(self.n_shells()) {
            Some(h) if h < self.n_hexes() => {
                let s = self.hex_stress(h);
                -(s[0] + s[1] + s[2]) / 3.0
            }
            _ => 0.0,
        }
    }
    fn cell_plastic_strain(&self, cell: usize) -> f64 {
        if cell < self.n_shells() { self.shell_max_plastic_strain(cell) } else { 0.0 }
    }
    fn max_plastic_strain(&self) -> f64 {
        (0..self.n_shells()).map(|e| self.shell_max_plastic_strain(e)).fold(0.0, f64::max)
    }
    fn section_forces(&self, beam: usize) -> Option<[f64; 6]> {
        (beam < self.n_beams()).then(|| self.beam_forces(beam))
    }
}

/// The normal strain along `dir` of a membrane strain `[e_xx, e_yy, g_xy]` (engineering
/// shear) given in the shell frame `e`: with (c, s) the direction's components along
/// e1, e2 (normalised), e = e_xx c^2 + e_yy s^2 + g_xy c s; 0 for a direction normal
/// to the shell.
fn gauge_reading(strain: [f64; 3], e: [DVec3; 3], dir: DVec3) -> f64 {
    let (c, s) = (dir.dot(e[0]), dir.dot(e[1]));
    let l2 = c * c + s * s;
    if l2 < 1e-12 * dir.length_squared() {
        return 0.0;
    }
    (strain[0] * c * c + strain[1] * s * s + strain[2] * c * s) / l2
}

impl Dynamics for Frame2d {
    type V = DVec2;
    fn n_nodes(&self) -> usize {
        Frame2d::n_nodes(self)
    }
    fn node_position(&self, i: usize) -> DVec2 {
        self.position(i)
    }
    fn node_velocity(&self, i: usize) -> DVec2 {
        self.velocity(i)
    }
    fn node_mass(&self, i: usize) -> f64 {
        self.mass(i)
    }
    fn node_displacement(&self, i: usize) -> DVec2 {
        self.displacement(i)
    }
    fn freeze(&mut self, i: usize, frozen: bool) {
        Frame2d::freeze(self, i, frozen)
    }
    fn clear_forces(&mut self) {
        Frame2d::clear_forces(self)
    }
    fn add_node_force(&mut self, i: usize, f: DVec2) {
        self.add_force(i, f)
    }
    fn set_gravity(&mut self, g: DVec2) {
        Frame2d::set_gravity(self, g)
    }
    fn stable_dt(&self) -> f64 {
        Frame2d::stable_dt(self)
    }
    fn step(&mut self, dt: f64) -> Result<(), FeError> {
        Frame2d::step(self, dt)
    }
    fn energies(&self) -> Energies {
        Frame2d::energies(self)
    }
    fn time(&self) -> f64 {
        Frame2d::time(self)
    }
    fn last_step(&self) -> f64 {
        Frame2d::last_step(self)
    }
}

impl ContactFaces for Frame2d {
    fn surface(&self) -> Vec<Vec<usize>> {
        self.segments().into_iter().map(|s| s.to_vec()).collect()
    }
    fn surface_half_thickness(&self) -> Vec<f64> {
        self.segments_half_thickness()
    }
}

impl Output for Frame2d {
    fn fields(&self) -> FieldFrame {
        Frame2d::fields(self)
    }
    fn gauge_strains(&self, cell: usize, _dir: DVec3, _side: DVec3) -> [f64; 2] {
        if cell < self.n_beams() { self.surface_strains(cell) } else { [0.0; 2] }
    }
    fn cell_pressure(&self, _cell: usize) -> f64 {
        0.0
    }
    fn cell_plastic_strain(&self, cell: usize) -> f64 {
        if cell < self.n_beams() { self.beam_plastic_strain(cell) } else { 0.0 }
    }
    fn max_plastic_strain(&self) -> f64 {
        (0..self.n_beams()).map(|e| self.beam_plastic_strain(e)).fold(0.0, f64::max)
    }
    fn section_forces(&self, _beam: usize) -> Option<[f64; 6]> {
        None
    }
}

/// The contact segments of a 2D structure (beams, then rigid-body segments) as
/// geometry (for a contact that wants plain shapes).
pub fn segments_geometry(f: &Frame2d) -> Vec<Segment> {
    (0..f.n_segments()).map(|i| f.segment(i)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::PlateMesh;

    fn drive<S: Structure>(s: &mut S, n: usize, f: S::V) -> f64 {
        for _ in 0..n {
            s.clear_forces();
            s.add_node_force(n.min(s.n_nodes() - 1), f);
            let dt = 0.9 * s.stable_dt();
            s.step(dt).unwrap();
        }
        s.energies().external_work
    }

    #[test]
    fn generic_driving_of_2d_and_3d() {
        let mut m =
            PlateMesh { nx: 2, ny: 2, ..Default::default() }.builder(0.01, 3, "steel").unwrap().build().unwrap();
        assert!(drive(&mut m, 5, DVec3::new(0.0, 0.0, 1.0)) > 0.0);
        assert_eq!(m.surface().len(), 4);
        let mut b = crate::Frame2dBuilder::new();
        let s = b.add_section(crate::BeamSection2d {
            thickness: 0.01,
            width: 1.0,
            integration_points: 3,
            material: "steel".into(),
            kind: crate::BeamKind::PlateStrip,
        });
        b.add_line(DVec2::ZERO, DVec2::new(1.0, 0.0), 4, s);
        let mut f = b.build().unwrap();
        assert!(drive(&mut f, 3, DVec2::new(0.0, 1.0)) > 0.0);
        assert_eq!(segments_geometry(&f).len(), 4);
    }

    /// A gauge reads the strain tensor's normal component along its direction, in any
    /// in-plane frame, whatever the direction's length or out-of-plane part.
    #[test]
    fn a_gauge_reads_the_normal_strain_along_its_direction() {
        let (a, b, g) = (1e-3, -4e-4, 6e-4);
        let id = [DVec3::X, DVec3::Y, DVec3::Z];
        assert!((gauge_reading([a, b, g], id, DVec3::X * 3.0) - a).abs() < 1e-15);
        assert!((gauge_reading([a, b, g], id, DVec3::new(0.0, 1.0, 5.0)) - b).abs() < 1e-15);
        let diag = gauge_reading([a, b, g], id, DVec3::new(1.0, 1.0, 0.0));
        assert!((diag - 0.5 * (a + b + g)).abs() < 1e-15, "{diag}");
        // the shell frame turned 90 deg about z: global x is its -e2
        let turned = [DVec3::Y, -DVec3::X, DVec3::Z];
        assert!((gauge_reading([a, b, g], turned, DVec3::X) - b).abs() < 1e-15);
        assert_eq!(gauge_reading([a, b, g], id, DVec3::Z), 0.0);
    }
}
