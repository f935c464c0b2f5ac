//! 2D structures: co-rotational Timoshenko plane-frame beams in the x-z plane.
//!
//! **Choice** (issue 3): 2D scenes use plane-frame beams with 3 DOF per node
//! (x, z, rotation theta), not 3D elements constrained to the plane. A 2D ditching
//! plate strip is a [`BeamKind::PlateStrip`]: thickness t per unit width, plane
//! strain across the width (eps_yy = 0, so its elastic modulus is E / (1 - nu^2) and
//! its fibres use the plane-stress J2 return with the strain increment
//! [d eps_xx, 0, 0]); a slender member is a [`BeamKind::Beam`] with uniaxial fibres.
//!
//! A `DVec2` holds (x, z) (ditch convention); theta is measured from +x towards +z
//! (that is, about -y in 3D).
//!
//! Element: the two-node co-rotational beam (Crisfield 1991, *Non-linear Finite
//! Element Analysis of Solids and Structures* Vol. 1, Sec. 7.3; Belytschko & Hsieh
//! 1973) with linear Timoshenko interpolation and one-point (reduced) integration
//! along the axis, which is free of shear locking and of spurious modes in 2D.
//! Local deformations: `u = (l^2 - L0^2) / (l + L0)`, `th_i = theta_i - phi` with phi
//! the chord rotation. Strains: `eps0 = u / L0`, `kappa = (th2 - th1) / L0`,
//! `gamma = -(th1 + th2) / 2`; a fibre at z reads `eps = eps0 - z kappa`. Section
//! forces `N = int sigma dA`, `M = int z sigma dA` (Gauss points through the
//! thickness), `V = k G A gamma` (k = 5/6, elastic). Virtual work gives the local
//! forces `(N, M1 = M - V L0/2, M2 = -M - V L0/2)` and the global ones
//! `f2 = N e1 - (M1 + M2) / l n = -f1`, moments M1, M2.
//!
//! Masses are lumped, `rho A L0 / 2`; the rotary inertia is scaled to
//! `rho L0 / 2 max(I, A L0^2 / 8)` so that the stable step is the bar rule `L / c`
//! (as for the Belytschko-Schwer beam, Hallquist 2006, Sec. 5).
//!
//! Rigid bodies: node sets moving as one body (mass, rotational inertia about the
//! centre, angle), as the rigid bodies of [`crate::Model`]
//! ([`Frame2dBuilder::add_rigid_body`]); [`Frame2dBuilder::add_rigid_polyline`] makes
//! a rigid outline whose segments are contact facets, with the mass and inertia of a
//! uniform area (closed) or line (open).
//!
//! The element pass is a serial loop, unlike that of [`crate::Model`] (issue 13): the 2D
//! strips of the cases have 20 to 100 beams, fewer than the 128 below which a set of
//! the 3D model runs as one task anyway, and cost little beside their fluid.

use ditch_math::{DVec2, Segment};
use serde::{Deserialize, Serialize};

use crate::assembly::{self, Lumped, Parts, builder_methods, push};
use crate::error::FeError;
use crate::integrator::{Explicit, Pass, Plane, StepCoef, Sums};
use crate::material::{ElasticConst, Material, MaterialModel};
use crate::nodal::{Nodal, nodal_methods};
use crate::shell::{MAX_IP, gauss};

/// How the fibres of a beam section behave.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum BeamKind {
    /// Uniaxial stress fibres (a beam of width b).
    Beam,
    /// Plate strip of unit width in cylindrical bending: plane strain across the width.
    PlateStrip,
}

/// A 2D beam section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamSection2d {
    /// Depth in the plane (m), > 0.
    pub thickness: f64,
    /// Out-of-plane width (m), > 0 (1 for a plate strip per unit width).
    pub width: f64,
    /// Gauss points through the thickness, 1..=5.
    pub integration_points: usize,
    /// Material name (defined in the builder or a preset).
    pub material: String,
    /// Fibre behaviour.
    pub kind: BeamKind,
}

/// A 2D rigid body: a node set with mass, centre and rotational inertia. Omitted
/// values are computed from the lumped nodal masses (and rotary inertias) of the set;
/// the nodes' masses then report their shares of the body's mass.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigidBody2dSpec {
    /// The nodes of the body.
    pub nodes: Vec<usize>,
    /// Mass (kg; per unit width in a plate-strip scene).
    #[serde(default)]
    pub mass: Option<f64>,
    /// Centre of mass (x, z) (m).
    #[serde(default)]
    pub centre: Option<[f64; 2]>,
    /// Rotational inertia about the centre (kg m^2).
    #[serde(default)]
    pub inertia: Option<f64>,
}

/// DOF bits of a 2D node.
pub mod dof2 {
    /// Translation along x.
    pub const X: u8 = 1;
    /// Translation along z.
    pub const Z: u8 = 2;
    /// Rotation.
    pub const R: u8 = 4;
    /// Clamped.
    pub const ALL: u8 = 7;
}

#[derive(Clone, Debug)]
struct SecConst {
    mat: usize,
    k: ElasticConst,
    kind: BeamKind,
    thickness: f64,
    nip: usize,
    z: [f64; MAX_IP],
    wz: [f64; MAX_IP],
    area: f64,
    inertia: f64,
    shear_stiff: f64,
    rho: f64,
    c: f64,
}

impl SecConst {
    /// The constants of section `s` of material `m` (material `mat` of the frame).
    fn new(s: &BeamSection2d, m: &Material, mat: usize) -> Self {
        let (p, w) = gauss(s.integration_points);
        let mut z = [0.0; MAX_IP];
        let mut wz = [0.0; MAX_IP];
        for i in 0..s.integration_points {
            z[i] = 0.5 * s.thickness * p[i];
            wz[i] = 0.5 * s.thickness * w[i] * s.width;
        }
        let area = s.thickness * s.width;
        let e_eff = match s.kind {
            BeamKind::Beam => m.young,
            BeamKind::PlateStrip => m.young / (1.0 - m.poisson * m.poisson),
        };
        Self {
            mat,
            k: m.constants(),
            kind: s.kind,
            thickness: s.thickness,
            nip: s.integration_points,
            z,
            wz,
            area,
            inertia: s.width * s.thickness.powi(3) / 12.0,
            shear_stiff: 5.0 / 6.0 * m.shear_modulus() * area,
            rho: m.density,
            c: (e_eff / m.density).sqrt(),
        }
    }
}

/// Builder of a [`Frame2d`].
#[derive(Clone, Debug, Default)]
pub struct Frame2dBuilder {
    parts: Parts<DVec2, RigidBody2dSpec>,
    sections: Vec<BeamSection2d>,
    beams: Vec<([usize; 2], usize)>,
    rigid_segments: Vec<(usize, [usize; 2])>,
}

/// The beams of a frame as built: nodes, section, initial length and direction.
type BeamLines = (Vec<[u32; 2]>, Vec<u16>, Vec<f64>, Vec<DVec2>);

impl Frame2dBuilder {
    builder_methods!(DVec2, RigidBody2dSpec);
    /// Add a section; returns its id.
    pub fn add_section(&mut self, s: BeamSection2d) -> usize {
        push(&mut self.sections, s)
    }
    /// A straight line of `n` beams from `a` to `b`; returns the node ids.
    pub fn add_line(&mut self, a: DVec2, b: DVec2, n: usize, section: usize) -> Vec<usize> {
        let ids: Vec<usize> = (0..=n).map(|i| self.add_node(a + (b - a) * (i as f64 / n as f64))).collect();
        for i in 0..n {
            self.add_beam([ids[i], ids[i + 1]], section);
        }
        ids
    }
    /// Add a beam between two nodes; returns its id.
    pub fn add_beam(&mut self, nodes: [usize; 2], section: usize) -> usize {
        push(&mut self.beams, (nodes, section))
    }
    /// Add a contact facet to rigid body `body`: the segment from node `nodes[0]` to
    /// `nodes[1]` of the body, normal [`Segment::normal`] (to the left of a -> b: a
    /// clockwise outline has it pointing out of the solid). It is no element;
    /// [`Frame2d::segments`] lists it after the beams, with half thickness 0 (a
    /// one-sided outer face). Returns its index among rigid segments.
    pub fn add_rigid_segment(&mut self, body: usize, nodes: [usize; 2]) -> usize {
        push(&mut self.rigid_segments, (body, nodes))
    }
    /// A rigid part outlined by `points` (closed: the last point joins the first),
    /// with total mass `mass`: new nodes at the points, a rigid body of them and its
    /// contact segments from each point to the next. Normals follow
    /// [`Segment::normal`]: an outline drawn clockwise around a solid has them pointing
    /// outwards (counter-clockwise: inwards, e.g. the inside of a tank). Centre and
    /// inertia are those of the mass spread uniformly over the enclosed area (closed)
    /// or along the line (open); `inertia` overrides the inertia about the centre.
    /// Returns the body index and the node ids.
    pub fn add_rigid_polyline(
        &mut self,
        points: &[DVec2],
        closed: bool,
        mass: f64,
        inertia: Option<f64>,
    ) -> Result<(usize, Vec<usize>), FeError> {
        let first = self.parts.nodes.len();
        let bad = |why: String| FeError::BadNode { node: first, why: format!("rigid polyline: {why}") };
        if !(mass > 0.0 && mass.is_finite()) {
            return Err(bad(format!("mass {mass} must be > 0")));
        }
        let (c, j) = polyline_mass_properties(points, closed)
            .ok_or_else(|| bad(format!("{} points enclose no area / have no length", points.len())))?;
        let ids: Vec<usize> = points.iter().map(|&p| self.add_node(p)).collect();
        let body = self.add_rigid_body(RigidBody2dSpec {
            nodes: ids.clone(),
            mass: Some(mass),
            centre: Some(c.to_array()),
            inertia: Some(inertia.unwrap_or(mass * j)),
        });
        let n = ids.len();
        for i in 0..if closed { n } else { n - 1 } {
            self.add_rigid_segment(body, [ids[i], ids[(i + 1) % n]]);
        }
        Ok((body, ids))
    }

    /// Check and build.
    pub fn build(self) -> Result<Frame2d, FeError> {
        let (materials, secs) = self.section_constants()?;
        let mut lump = Lumped::new(self.parts.nodes.len());
        let lines = self.lump_beams(&secs, &mut lump)?;
        self.parts.add_point_masses(&mut lump)?;
        let given =
            self.parts.rigids.iter().map(|r| (&r.nodes[..], r.mass, r.centre.map(DVec2::from_array), r.inertia));
        let (rigid, rigid_of) = assembly::rigid_bodies(given, &self.parts.nodes, &mut lump)?;
        let x = &self.parts.nodes;
        let zero_length = |s: &[usize; 2]| {
            (s[0] == s[1] || x[s[0]] == x[s[1]]).then(|| format!("rigid segment {s:?} of zero length"))
        };
        let rigid_segments = assembly::rigid_facets(&self.rigid_segments, &rigid_of, rigid.len(), zero_length)?;
        let nodal = lump.into_nodal(self.parts.nodes, rigid, rigid_of)?;
        let mut f = Frame2d::at_rest(nodal, materials, secs, lines, rigid_segments);
        f.element_pass()?;
        Ok(f)
    }

    /// The material and the constants of each section (errors name its first beam).
    fn section_constants(&self) -> Result<(Vec<Material>, Vec<SecConst>), FeError> {
        let mut materials = Vec::new();
        let mut secs = Vec::new();
        for (si, s) in self.sections.iter().enumerate() {
            let first = self.beams.iter().position(|e| e.1 == si).unwrap_or(usize::MAX);
            let m = self.parts.material(&s.material)?;
            m.validate()?;
            if matches!(m.model, MaterialModel::ElasticFluid { .. }) {
                return Err(FeError::BadSection { element: first, why: "beams need a solid material".into() });
            }
            assembly::check_positive(first, "thickness", s.thickness)?;
            assembly::check_positive(first, "width", s.width)?;
            assembly::check_points(first, s.integration_points)?;
            secs.push(SecConst::new(s, &m, materials.len()));
            materials.push(m);
        }
        Ok((materials, secs))
    }

    /// The beams with their lumped masses and scaled rotary inertias (module docs).
    fn lump_beams(&self, secs: &[SecConst], lump: &mut Lumped) -> Result<BeamLines, FeError> {
        let (mut l0, mut dir) = (Vec::with_capacity(self.beams.len()), Vec::with_capacity(self.beams.len()));
        for (e, &(nd, s)) in self.beams.iter().enumerate() {
            assembly::check_section(e, s, secs.len(), "section")?;
            assembly::check_nodes(e, &nd, self.parts.nodes.len())?;
            let d = self.parts.nodes[nd[1]] - self.parts.nodes[nd[0]];
            let l = d.length();
            if !(l > 0.0) || nd[0] == nd[1] {
                return Err(FeError::BadElement { element: e, why: "beam of zero length".into() });
            }
            let sc = &secs[s];
            let mn = sc.rho * sc.area * l * 0.5;
            let jn = sc.rho * l * 0.5 * sc.inertia.max(sc.area * l * l / 8.0);
            for &n in &nd {
                lump.add(n, mn, jn);
            }
            l0.push(l);
            dir.push(d / l);
        }
        let (nodes, sec) = assembly::connectivity(&self.beams);
        Ok((nodes, sec, l0, dir))
    }
}

/// A 2D plane frame (x-z plane) of co-rotational beams; nodes with x, z, theta.
///
/// Same time loop as [`crate::Model`]: `clear_forces`, `add_force`, `step(dt)`.
#[derive(Clone, Debug)]
pub struct Frame2d {
    nodal: Nodal<Plane>,
    th: Vec<f64>,
    materials: Vec<Material>,
    secs: Vec<SecConst>,
    nodes: Vec<[u32; 2]>,
    sec: Vec<u16>,
    l0: Vec<f64>,
    dir: Vec<DVec2>,
    phi: Vec<f64>,
    sig: Vec<[f64; 2]>,
    ep: Vec<f64>,
    eps: Vec<f64>,
    forces: Vec<[f64; 3]>,
    shear_e: Vec<f64>,
    rigid_segments: Vec<[u32; 2]>,
}

/// Output of one beam evaluation.
pub(crate) struct BeamOut {
    pub f: [DVec2; 2],
    pub m: [f64; 2],
    pub de: f64,
    /// Plastic dissipation of the increment (part of `de`).
    pub dp: f64,
    pub nvm: [f64; 3],
}

/// Co-rotational beam kernel (see the module docs). Updates chord direction `dir`,
/// chord rotation `phi` and the fibre state; `None` if the element collapsed.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn beam2d(
    x: [DVec2; 2],
    th: [f64; 2],
    l0: f64,
    dir: &mut DVec2,
    phi: &mut f64,
    sc: &SecConstPub<'_>,
    sig: &mut [[f64; 2]],
    ep: &mut [f64],
    eps: &mut [f64],
) -> Option<BeamOut> {
    let d = x[1] - x[0];
    let l = d.length();
    if !(l > 1e-6 * l0) {
        return None;
    }
    let e1 = d / l;
    let dphi = dir.perp_dot(e1).atan2(dir.dot(e1));
    *phi += dphi;
    *dir = e1;
    let n = e1.perp();
    let u = (l * l - l0 * l0) / (l + l0);
    let t1 = th[0] - *phi;
    let t2 = th[1] - *phi;
    let e0 = u / l0;
    let kap = (t2 - t1) / l0;
    let gam = -0.5 * (t1 + t2);
    let (s, mat, nip) = (sc.s, sc.mat, sc.s.nip);
    let ([mut dd, mut old, mut diss], mut st) = ([[0.0; MAX_IP]; 3], [[0.0; 3]; MAX_IP]);
    for k in 0..nip {
        let en = e0 - s.z[k] * kap;
        (dd[k], eps[k], old[k]) = (en - eps[k], en, sig[k][0]);
        st[k] = [sig[k][0], sig[k][1], 0.0];
    }
    match s.kind {
        BeamKind::Beam => {
            for k in 0..nip {
                diss[k] = mat.uniaxial_update(&mut sig[k][0], &mut ep[k], dd[k]);
            }
        }
        BeamKind::PlateStrip => {
            // every fibre at once (the shell's lockstep return), each from a cold start
            let de = dd.map(|d| [d, 0.0, 0.0]);
            mat.plane_stress_update_points::<MAX_IP>(
                &s.k,
                &mut st[..nip],
                &mut ep[..nip],
                &de[..nip],
                &mut [0.0; MAX_IP][..nip],
                &mut diss[..nip],
            );
            for k in 0..nip {
                sig[k] = [st[k][0], st[k][1]];
            }
        }
    }
    let (mut nf, mut mf, mut de, mut dp) = (0.0, 0.0, 0.0, 0.0);
    for k in 0..nip {
        let sx = sig[k][0];
        de += s.wz[k] * 0.5 * (old[k] + sx) * dd[k];
        dp += s.wz[k] * diss[k];
        nf += s.wz[k] * sx;
        mf += s.wz[k] * s.z[k] * sx;
    }
    let v = s.shear_stiff * gam;
    let m1 = mf - 0.5 * v * l0;
    let m2 = -mf - 0.5 * v * l0;
    let f2 = e1 * nf - n * ((m1 + m2) / l);
    Some(BeamOut { f: [-f2, f2], m: [m1, m2], de: de * l0, dp: dp * l0, nvm: [nf, v, mf] })
}

pub(crate) struct SecConstPub<'a> {
    s: &'a SecConst,
    mat: &'a Material,
}

impl Frame2d {
    nodal_methods!(DVec2, f64);
    /// A frame at rest on `nodal` with unstressed beams.
    fn at_rest(
        nodal: Nodal<Plane>,
        materials: Vec<Material>,
        secs: Vec<SecConst>,
        (nodes, sec, l0, dir): BeamLines,
        rigid_segments: Vec<[u32; 2]>,
    ) -> Self {
        let (nn, ne) = (nodal.x.len(), nodes.len());
        Frame2d {
            nodal,
            th: vec![0.0; nn],
            materials,
            secs,
            nodes,
            sec,
            l0,
            dir,
            phi: vec![0.0; ne],
            sig: vec![[0.0; 2]; ne * MAX_IP],
            ep: vec![0.0; ne * MAX_IP],
            eps: vec![0.0; ne * MAX_IP],
            forces: vec![[0.0; 3]; ne],
            shear_e: vec![0.0; ne],
            rigid_segments,
        }
    }
    /// Beam count.
    pub fn n_beams(&self) -> usize {
        self.nodes.len()
    }
    /// Rotation of node i (rad, from +x towards +z).
    pub fn rotation(&self, i: usize) -> f64 {
        self.th[i]
    }
    /// Nodes of beam e.
    pub fn beam_nodes(&self, e: usize) -> [usize; 2] {
        self.nodes[e].map(|n| n as usize)
    }
    /// Segments for contact (node pairs): one per beam (its axis, a mid-surface), then
    /// the rigid-body segments ([`Frame2dBuilder::add_rigid_segment`], outer faces).
    pub fn segments(&self) -> Vec<[usize; 2]> {
        (0..self.n_segments()).map(|i| self.segment_nodes(i)).collect()
    }
    /// Number of contact segments: beams plus rigid-body segments.
    pub fn n_segments(&self) -> usize {
        self.nodes.len() + self.rigid_segments.len()
    }
    /// Nodes of contact segment i (beam i, or rigid segment i - n_beams).
    pub fn segment_nodes(&self, i: usize) -> [usize; 2] {
        let ne = self.nodes.len();
        if i < ne { self.beam_nodes(i) } else { self.rigid_segments[i - ne].map(|n| n as usize) }
    }
    /// Geometry of contact segment i (normal to the left of node 0 -> node 1,
    /// [`Segment::normal`]).
    pub fn segment(&self, i: usize) -> Segment {
        let [a, b] = self.segment_nodes(i);
        Segment::new(self.nodal.x[a], self.nodal.x[b])
    }
    /// Half thickness of each segment of [`Frame2d::segments`], same order: half the
    /// section depth for beams and plate strips (mid-surfaces, two-sided), 0 for
    /// rigid-body segments (one-sided outer faces).
    pub fn segments_half_thickness(&self) -> Vec<f64> {
        let beams = self.sec.iter().map(|&s| 0.5 * self.secs[s as usize].thickness);
        beams.chain(self.rigid_segments.iter().map(|_| 0.0)).collect()
    }
    /// Rotational inertia of rigid body b about its centre.
    pub fn rigid_body_inertia(&self, b: usize) -> f64 {
        self.nodal.rigid[b].inertia0
    }
    /// Rotation angle of rigid body b from its initial orientation (rad, from +x
    /// towards +z).
    pub fn rigid_body_angle(&self, b: usize) -> f64 {
        self.nodal.rigid[b].rot
    }
    /// Section forces of beam e at its centre: [N, V, M] (N, N, N m).
    pub fn section_forces(&self, e: usize) -> [f64; 3] {
        self.forces[e]
    }
    /// Axial stress at fibre k of beam e.
    pub fn fibre_stress(&self, e: usize, k: usize) -> f64 {
        self.sig[e * MAX_IP + k][0]
    }
    /// Axial strain at fibre k of beam e (what a gauge at that depth reads).
    pub fn fibre_strain(&self, e: usize, k: usize) -> f64 {
        self.eps[e * MAX_IP + k]
    }
    /// Equivalent plastic strain at fibre k of beam e.
    pub fn fibre_plastic_strain(&self, e: usize, k: usize) -> f64 {
        self.ep[e * MAX_IP + k]
    }
    /// The largest equivalent plastic strain over the fibres of beam e.
    pub fn beam_plastic_strain(&self, e: usize) -> f64 {
        (0..self.fibres(e)).map(|k| self.fibre_plastic_strain(e, k)).fold(0.0, f64::max)
    }
    /// Section depth (thickness) of beam e [m].
    pub fn thickness(&self, e: usize) -> f64 {
        self.secs[self.sec[e] as usize].thickness
    }
    /// Fibres (through-thickness points) of beam e.
    pub fn fibres(&self, e: usize) -> usize {
        self.secs[self.sec[e] as usize].nip
    }
    /// Depth of fibre k of beam e from the beam axis, positive on the side of the
    /// segment normal [m].
    pub fn fibre_z(&self, e: usize, k: usize) -> f64 {
        self.secs[self.sec[e] as usize].z[k]
    }

    /// Beam e at the current configuration: its kernel on the stored state.
    fn beam(&mut self, e: usize) -> Result<BeamOut, FeError> {
        let [a, b] = self.beam_nodes(e);
        let s = &self.secs[self.sec[e] as usize];
        let sp = SecConstPub { s, mat: &self.materials[s.mat] };
        let r = e * MAX_IP..(e + 1) * MAX_IP;
        beam2d(
            [self.nodal.x[a], self.nodal.x[b]],
            [self.th[a], self.th[b]],
            self.l0[e],
            &mut self.dir[e],
            &mut self.phi[e],
            &sp,
            &mut self.sig[r.clone()],
            &mut self.ep[r.clone()],
            &mut self.eps[r],
        )
        .ok_or_else(|| self.nodal.clock.inverted(e))
    }

    /// Only the element pass at the current configuration (total co-rotational
    /// strains: no time step needed). For benchmarks.
    pub fn update_internal_forces(&mut self) -> Result<(), FeError> {
        self.element_pass()
    }

    /// Element stiffness of beam e at the current geometry (elastic tangent from the
    /// unstressed state), node-major [x, z, theta], by central differences of the kernel.
    pub(crate) fn beam_stiffness(&self, e: usize) -> [[f64; 6]; 6] {
        let [a, b] = self.beam_nodes(e);
        let s = &self.secs[self.sec[e] as usize];
        let sp = SecConstPub { s, mat: &self.materials[s.mat] };
        let l0 = self.l0[e];
        let mut k = [[0.0; 6]; 6];
        for j in 0..6 {
            let h = if j % 3 == 2 { 1e-7 } else { 1e-7 * l0 };
            let mut col = [[0.0; 6]; 2];
            for (side, sgn) in [(0, 1.0), (1, -1.0)] {
                let mut x = [self.nodal.x[a], self.nodal.x[b]];
                let mut th = [self.th[a], self.th[b]];
                let (node, d) = (j / 3, j % 3);
                if d < 2 {
                    x[node][d] += sgn * h;
                } else {
                    th[node] += sgn * h;
                }
                let (mut dir, mut phi) = (self.dir[e], self.phi[e]);
                let r = e * MAX_IP..(e + 1) * MAX_IP;
                let mut sig = [[0.0; 2]; MAX_IP];
                let mut ep = [0.0; MAX_IP];
                let mut eps: Vec<f64> = self.eps[r].to_vec();
                let out = beam2d(x, th, l0, &mut dir, &mut phi, &sp, &mut sig, &mut ep, &mut eps).expect("valid beam");
                col[side] = [out.f[0].x, out.f[0].y, out.m[0], out.f[1].x, out.f[1].y, out.m[1]];
            }
            for i in 0..6 {
                k[i][j] = (col[0][i] - col[1][i]) / (2.0 * h);
            }
        }
        k
    }
}

impl Explicit for Frame2d {
    type S = Plane;
    fn nodal(&mut self) -> &mut Nodal<Plane> {
        &mut self.nodal
    }
    /// Internal forces of every beam at the current configuration (total co-rotational
    /// strains, the fibres updated with their increments).
    fn element_pass(&mut self) -> Result<(), FeError> {
        self.nodal.clear_internal();
        let mut p = Pass::default();
        for e in 0..self.nodes.len() {
            let out = self.beam(e)?;
            self.nodal.add_internal(&self.nodes[e], &out.f, &out.m);
            self.forces[e] = out.nvm;
            let s = &self.secs[self.sec[e] as usize];
            // shear energy is total (elastic): add its change
            let v_new = 0.5 * out.nvm[1] * out.nvm[1] / s.shear_stiff * self.l0[e];
            p.internal += out.de + v_new - self.shear_e[e];
            p.plastic += out.dp;
            self.shear_e[e] = v_new;
            let [a, b] = self.beam_nodes(e);
            p.limit((self.nodal.x[b] - self.nodal.x[a]).length() / s.c, e);
        }
        self.nodal.clock.book(p);
        Ok(())
    }
    fn advance(&mut self, c: &StepCoef) -> Sums {
        let sums = self.nodal.advance(c, |f_ext, i| f_ext[i]);
        for (th, w) in self.th.iter_mut().zip(&self.nodal.w) {
            *th += w * c.dt;
        }
        sums
    }
}

/// Centre and rotational inertia per unit mass about it of a polyline: closed, of its
/// enclosed area (polygon moments by Green's theorem, as in Steger 1996, "On the
/// calculation of arbitrary moments of polygons", TU Munich report FGBV-96-05):
/// `A = 1/2 sum c_i`, `A C = 1/6 sum (p_i + p_i+1) c_i`,
/// `J_O = 1/12 sum c_i (p_i.p_i + p_i.p_i+1 + p_i+1.p_i+1)`, `c_i = p_i x p_i+1`);
/// open, of the line (a segment of length l about its middle: l^2 / 12). `None` if it
/// encloses no area (closed) or has no length (open).
fn polyline_mass_properties(p: &[DVec2], closed: bool) -> Option<(DVec2, f64)> {
    let n = p.len();
    if n < if closed { 3 } else { 2 } {
        return None;
    }
    let o = p[0];
    let q = |i: usize| p[i % n] - o;
    let scale = p.iter().map(|&x| (x - o).length_squared()).fold(0.0, f64::max);
    if closed {
        let (mut a2, mut c6, mut j12) = (0.0, DVec2::ZERO, 0.0);
        for i in 0..n {
            let (u, w) = (q(i), q(i + 1));
            let c = u.perp_dot(w);
            a2 += c;
            c6 += (u + w) * c;
            j12 += c * (u.dot(u) + u.dot(w) + w.dot(w));
        }
        if !(a2.abs() > 1e-12 * scale) {
            return None;
        }
        let area = 0.5 * a2;
        let c = c6 / (6.0 * area);
        Some((o + c, j12 / 12.0 / area - c.length_squared()))
    } else {
        let (mut len, mut cm) = (0.0, DVec2::ZERO);
        for i in 0..n - 1 {
            let l = (q(i + 1) - q(i)).length();
            len += l;
            cm += (q(i) + q(i + 1)) * (0.5 * l);
        }
        if !(len > 0.0) {
            return None;
        }
        let c = cm / len;
        let j: f64 = (0..n - 1)
            .map(|i| {
                let l = (q(i + 1) - q(i)).length();
                l * ((0.5 * (q(i) + q(i + 1)) - c).length_squared() + l * l / 12.0)
            })
            .sum();
        Some((o + c, j / len))
    }
}
