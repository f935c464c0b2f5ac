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

use ditch_math::{DVec2, Segment};
use serde::{Deserialize, Serialize};

use crate::error::FeError;
use crate::material::{ElasticConst, Material, MaterialModel};
use crate::model::Energies;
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
    nip: usize,
    z: [f64; MAX_IP],
    wz: [f64; MAX_IP],
    area: f64,
    inertia: f64,
    shear_stiff: f64,
    rho: f64,
    c: f64,
}

/// Builder of a [`Frame2d`].
#[derive(Clone, Debug, Default)]
pub struct Frame2dBuilder {
    nodes: Vec<DVec2>,
    materials: Vec<Material>,
    sections: Vec<BeamSection2d>,
    beams: Vec<([usize; 2], usize)>,
    point_masses: Vec<(usize, f64, f64)>,
}

impl Frame2dBuilder {
    /// Empty builder.
    pub fn new() -> Self {
        Self::default()
    }
    /// Add a node at (x, z); returns its id.
    pub fn add_node(&mut self, p: DVec2) -> usize {
        self.nodes.push(p);
        self.nodes.len() - 1
    }
    /// Define a material (shadows presets of the same name).
    pub fn add_material(&mut self, m: Material) {
        self.materials.push(m);
    }
    /// Add a section; returns its id.
    pub fn add_section(&mut self, s: BeamSection2d) -> usize {
        self.sections.push(s);
        self.sections.len() - 1
    }
    /// Add a beam between two nodes; returns its id.
    pub fn add_beam(&mut self, nodes: [usize; 2], section: usize) -> usize {
        self.beams.push((nodes, section));
        self.beams.len() - 1
    }
    /// Concentrated mass and rotary inertia at a node.
    pub fn add_point_mass(&mut self, node: usize, mass: f64, inertia: f64) {
        self.point_masses.push((node, mass, inertia));
    }
    /// A straight line of `n` beams from `a` to `b`; returns the node ids.
    pub fn add_line(&mut self, a: DVec2, b: DVec2, n: usize, section: usize) -> Vec<usize> {
        let ids: Vec<usize> = (0..=n).map(|i| self.add_node(a + (b - a) * (i as f64 / n as f64))).collect();
        for i in 0..n {
            self.add_beam([ids[i], ids[i + 1]], section);
        }
        ids
    }

    /// Check and build.
    pub fn build(self) -> Result<Frame2d, FeError> {
        let nn = self.nodes.len();
        let mut materials: Vec<Material> = Vec::new();
        let mut secs = Vec::new();
        for (si, s) in self.sections.iter().enumerate() {
            let first = self.beams.iter().position(|e| e.1 == si).unwrap_or(usize::MAX);
            let m = match self.materials.iter().rev().find(|m| m.name == s.material) {
                Some(m) => m.clone(),
                None => Material::preset(&s.material)?,
            };
            m.validate()?;
            if matches!(m.model, MaterialModel::ElasticFluid { .. }) {
                return Err(FeError::BadSection { element: first, why: "beams need a solid material".into() });
            }
            if !(s.thickness > 0.0 && s.thickness.is_finite()) {
                return Err(FeError::BadSection {
                    element: first,
                    why: format!("thickness {} must be > 0", s.thickness),
                });
            }
            if !(s.width > 0.0 && s.width.is_finite()) {
                return Err(FeError::BadSection { element: first, why: format!("width {} must be > 0", s.width) });
            }
            if !(1..=MAX_IP).contains(&s.integration_points) {
                return Err(FeError::BadSection {
                    element: first,
                    why: format!("{} integration points (1..={MAX_IP})", s.integration_points),
                });
            }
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
            secs.push(SecConst {
                mat: materials.len(),
                k: m.constants(),
                kind: s.kind,
                nip: s.integration_points,
                z,
                wz,
                area,
                inertia: s.width * s.thickness.powi(3) / 12.0,
                shear_stiff: 5.0 / 6.0 * m.shear_modulus() * area,
                rho: m.density,
                c: (e_eff / m.density).sqrt(),
            });
            materials.push(m);
        }
        let ne = self.beams.len();
        let mut mass = vec![0.0; nn];
        let mut inertia = vec![0.0; nn];
        let mut used = vec![false; nn];
        let mut nodes = Vec::with_capacity(ne);
        let mut sec = Vec::with_capacity(ne);
        let mut l0 = Vec::with_capacity(ne);
        let mut dir = Vec::with_capacity(ne);
        for (e, (nd, s)) in self.beams.iter().enumerate() {
            if *s >= secs.len() {
                return Err(FeError::BadSection { element: e, why: format!("section {s} does not exist") });
            }
            for &n in nd {
                if n >= nn {
                    return Err(FeError::NoSuchNode { element: e, node: n, n_nodes: nn });
                }
            }
            let d = self.nodes[nd[1]] - self.nodes[nd[0]];
            let l = d.length();
            if !(l > 0.0) || nd[0] == nd[1] {
                return Err(FeError::BadElement { element: e, why: "beam of zero length".into() });
            }
            let sc = &secs[*s];
            let mn = sc.rho * sc.area * l * 0.5;
            let jn = sc.rho * l * 0.5 * sc.inertia.max(sc.area * l * l / 8.0);
            for &n in nd {
                mass[n] += mn;
                inertia[n] += jn;
                used[n] = true;
            }
            nodes.push([nd[0] as u32, nd[1] as u32]);
            sec.push(*s as u16);
            l0.push(l);
            dir.push(d / l);
        }
        for &(n, m, j) in &self.point_masses {
            if n >= nn {
                return Err(FeError::BadNode { node: n, why: "point mass on a node that does not exist".into() });
            }
            if !(m >= 0.0 && j >= 0.0) {
                return Err(FeError::BadNode { node: n, why: "negative point mass or inertia".into() });
            }
            mass[n] += m;
            inertia[n] += j;
            used[n] |= m > 0.0;
        }
        if let Some(n) = (0..nn).find(|&n| !used[n] || !(mass[n] > 0.0)) {
            return Err(FeError::UnusedNode { node: n });
        }
        let mut fixed = vec![0u8; nn];
        for n in 0..nn {
            if inertia[n] == 0.0 {
                inertia[n] = 1.0;
                fixed[n] |= dof2::R;
            }
        }
        let z2 = vec![DVec2::ZERO; nn];
        let mut f = Frame2d {
            x0: self.nodes.clone(),
            x_prev: self.nodes.clone(),
            x: self.nodes,
            v: z2.clone(),
            th: vec![0.0; nn],
            w: vec![0.0; nn],
            mass,
            inertia,
            f_ext: z2.clone(),
            m_ext: vec![0.0; nn],
            f_int: z2,
            m_int: vec![0.0; nn],
            fixed,
            pres: vec![0; nn],
            vpres: vec![[0.0; 3]; nn],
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
            damping: 0.0,
            gravity: DVec2::ZERO,
            time: 0.0,
            steps: 0,
            dt_stable: f64::INFINITY,
            dt_element: 0,
            dt_floor: 0.0,
            energy: Energies::default(),
            dt_prev: 0.0,
            pend_ext: 0.0,
            pend_damp: 0.0,
            started: false,
        };
        f.element_pass()?;
        Ok(f)
    }
}

/// A 2D plane frame (x-z plane) of co-rotational beams; nodes with x, z, theta.
///
/// Same time loop as [`crate::Model`]: `clear_forces`, `add_force`, `step(dt)`.
#[derive(Clone, Debug)]
pub struct Frame2d {
    x0: Vec<DVec2>,
    x: Vec<DVec2>,
    x_prev: Vec<DVec2>,
    v: Vec<DVec2>,
    th: Vec<f64>,
    w: Vec<f64>,
    mass: Vec<f64>,
    inertia: Vec<f64>,
    f_ext: Vec<DVec2>,
    m_ext: Vec<f64>,
    f_int: Vec<DVec2>,
    m_int: Vec<f64>,
    fixed: Vec<u8>,
    pres: Vec<u8>,
    vpres: Vec<[f64; 3]>,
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
    damping: f64,
    gravity: DVec2,
    time: f64,
    steps: u64,
    dt_stable: f64,
    dt_element: usize,
    dt_floor: f64,
    energy: Energies,
    dt_prev: f64,
    pend_ext: f64,
    pend_damp: f64,
    started: bool,
}

/// Output of one beam evaluation.
pub(crate) struct BeamOut {
    pub f: [DVec2; 2],
    pub m: [f64; 2],
    pub de: f64,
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
    let s = sc.s;
    let mat = sc.mat;
    let (mut nf, mut mf, mut de) = (0.0, 0.0, 0.0);
    for k in 0..s.nip {
        let z = s.z[k];
        let en = e0 - z * kap;
        let dd = en - eps[k];
        eps[k] = en;
        let old = sig[k][0];
        match s.kind {
            BeamKind::Beam => {
                let mut sx = sig[k][0];
                mat.uniaxial_update(&mut sx, &mut ep[k], dd);
                sig[k][0] = sx;
            }
            BeamKind::PlateStrip => {
                let mut st = [sig[k][0], sig[k][1], 0.0];
                mat.plane_stress_update_k(&s.k, &mut st, &mut ep[k], [dd, 0.0, 0.0]);
                sig[k] = [st[0], st[1]];
            }
        }
        let sx = sig[k][0];
        de += s.wz[k] * 0.5 * (old + sx) * dd;
        nf += s.wz[k] * sx;
        mf += s.wz[k] * z * sx;
    }
    let v = s.shear_stiff * gam;
    let m1 = mf - 0.5 * v * l0;
    let m2 = -mf - 0.5 * v * l0;
    let f2 = e1 * nf - n * ((m1 + m2) / l);
    Some(BeamOut { f: [-f2, f2], m: [m1, m2], de: de * l0, nvm: [nf, v, mf] })
}

pub(crate) struct SecConstPub<'a> {
    s: &'a SecConst,
    mat: &'a Material,
}

impl Frame2d {
    /// Node count.
    pub fn n_nodes(&self) -> usize {
        self.x.len()
    }
    /// Beam count.
    pub fn n_beams(&self) -> usize {
        self.nodes.len()
    }
    /// Positions (x, z).
    pub fn positions(&self) -> &[DVec2] {
        &self.x
    }
    /// Velocities (half step).
    pub fn velocities(&self) -> &[DVec2] {
        &self.v
    }
    /// Position of node i.
    pub fn position(&self, i: usize) -> DVec2 {
        self.x[i]
    }
    /// Velocity of node i.
    pub fn velocity(&self, i: usize) -> DVec2 {
        self.v[i]
    }
    /// Displacement of node i.
    pub fn displacement(&self, i: usize) -> DVec2 {
        self.x[i] - self.x0[i]
    }
    /// Rotation of node i (rad, from +x towards +z).
    pub fn rotation(&self, i: usize) -> f64 {
        self.th[i]
    }
    /// Angular velocity of node i.
    pub fn angular_velocity(&self, i: usize) -> f64 {
        self.w[i]
    }
    /// Lumped mass of node i.
    pub fn mass(&self, i: usize) -> f64 {
        self.mass[i]
    }
    /// Lumped masses.
    pub fn masses(&self) -> &[f64] {
        &self.mass
    }
    /// Simulated time.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Energies.
    pub fn energies(&self) -> Energies {
        self.energy
    }
    /// Nodes of beam e.
    pub fn beam_nodes(&self, e: usize) -> [usize; 2] {
        self.nodes[e].map(|n| n as usize)
    }
    /// Segments for contact (node pairs; one per beam).
    pub fn segments(&self) -> Vec<[usize; 2]> {
        (0..self.n_beams()).map(|e| self.beam_nodes(e)).collect()
    }
    /// Geometry of beam e as a segment (normal to the left of node 0 -> node 1).
    pub fn segment(&self, e: usize) -> Segment {
        let [a, b] = self.beam_nodes(e);
        Segment::new(self.x[a], self.x[b])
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
    /// Zero external forces and moments.
    pub fn clear_forces(&mut self) {
        self.f_ext.iter_mut().for_each(|f| *f = DVec2::ZERO);
        self.m_ext.iter_mut().for_each(|f| *f = 0.0);
    }
    /// Add an external force.
    #[inline]
    pub fn add_force(&mut self, node: usize, f: DVec2) {
        self.f_ext[node] += f;
    }
    /// Add an external moment.
    #[inline]
    pub fn add_moment(&mut self, node: usize, m: f64) {
        self.m_ext[node] += m;
    }
    /// Internal forces of the last element pass.
    pub fn internal_forces(&self) -> &[DVec2] {
        &self.f_int
    }
    /// Fix DOFs ([`dof2`] mask).
    pub fn fix(&mut self, node: usize, mask: u8) {
        self.fixed[node] |= mask;
        self.constrain_now(node);
    }
    /// Prescribe the velocity of DOF d (0 x, 1 z, 2 rotation).
    pub fn prescribe_velocity(&mut self, node: usize, d: usize, value: f64) -> Result<(), FeError> {
        if node >= self.x.len() || d > 2 {
            return Err(FeError::BadNode { node, why: format!("cannot prescribe DOF {d}") });
        }
        self.pres[node] |= 1 << d;
        self.vpres[node][d] = value;
        self.constrain_now(node);
        Ok(())
    }
    /// Before the first step, make the stored velocity obey the constraints; later the
    /// new values take effect in the next velocity update (the stored v(n-1/2) is
    /// still needed by the stress update).
    fn constrain_now(&mut self, n: usize) {
        if self.started {
            return;
        }
        for d in 0..2 {
            if self.fixed[n] & (1 << d) != 0 {
                self.v[n][d] = 0.0;
            } else if self.pres[n] & (1 << d) != 0 {
                self.v[n][d] = self.vpres[n][d];
            }
        }
        if self.fixed[n] & 4 != 0 {
            self.w[n] = 0.0;
        } else if self.pres[n] & 4 != 0 {
            self.w[n] = self.vpres[n][2];
        }
    }
    /// Set an initial velocity.
    pub fn set_velocity(&mut self, node: usize, v: DVec2) {
        self.v[node] = v;
        self.constrain_now(node);
        if !self.started {
            self.energy.initial_kinetic = (0..self.x.len())
                .map(|i| 0.5 * (self.mass[i] * self.v[i].length_squared() + self.inertia[i] * self.w[i] * self.w[i]))
                .sum();
        }
    }
    /// Set an initial angular velocity.
    pub fn set_angular_velocity(&mut self, node: usize, w: f64) {
        self.w[node] = w;
        self.constrain_now(node);
        if !self.started {
            self.energy.initial_kinetic = (0..self.x.len())
                .map(|i| 0.5 * (self.mass[i] * self.v[i].length_squared() + self.inertia[i] * self.w[i] * self.w[i]))
                .sum();
        }
    }
    /// Gravity (m/s^2) in the x-z plane, e.g. (0, -9.81): a body force m g on every
    /// node, counted in the external work.
    pub fn set_gravity(&mut self, g: DVec2) {
        self.gravity = g;
    }
    /// Mass-proportional damping (1/s).
    pub fn set_damping(&mut self, alpha: f64) {
        self.damping = alpha;
    }
    /// Floor of the stable step.
    pub fn set_dt_floor(&mut self, floor: f64) {
        self.dt_floor = floor;
    }
    /// Smallest element stable step L / c.
    pub fn stable_dt(&self) -> f64 {
        self.dt_stable
    }

    fn element_pass(&mut self) -> Result<(), FeError> {
        self.f_int.iter_mut().for_each(|f| *f = DVec2::ZERO);
        self.m_int.iter_mut().for_each(|f| *f = 0.0);
        let mut de = 0.0;
        let mut dtm = f64::INFINITY;
        let mut dte = 0;
        for e in 0..self.nodes.len() {
            let [a, b] = self.nodes[e].map(|n| n as usize);
            let s = &self.secs[self.sec[e] as usize];
            let sp = SecConstPub { s, mat: &self.materials[s.mat] };
            let r = e * MAX_IP..(e + 1) * MAX_IP;
            let out = beam2d(
                [self.x[a], self.x[b]],
                [self.th[a], self.th[b]],
                self.l0[e],
                &mut self.dir[e],
                &mut self.phi[e],
                &sp,
                &mut self.sig[r.clone()],
                &mut self.ep[r.clone()],
                &mut self.eps[r],
            )
            .ok_or(FeError::ElementInverted { element: e, step: self.steps, time: self.time })?;
            self.f_int[a] += out.f[0];
            self.f_int[b] += out.f[1];
            self.m_int[a] += out.m[0];
            self.m_int[b] += out.m[1];
            self.forces[e] = out.nvm;
            // shear energy is total (elastic): add its change
            let v_new = 0.5 * out.nvm[1] * out.nvm[1] / s.shear_stiff * self.l0[e];
            de += out.de + v_new - self.shear_e[e];
            self.shear_e[e] = v_new;
            let dt = (self.x[b] - self.x[a]).length() / s.c;
            if dt < dtm {
                dtm = dt;
                dte = e;
            }
        }
        self.energy.internal += de;
        self.dt_stable = dtm;
        self.dt_element = dte;
        Ok(())
    }
    /// One explicit step (central differences, as [`crate::Model::step`]).
    pub fn step(&mut self, dt: f64) -> Result<(), FeError> {
        if self.started {
            if let Err(e) = self.element_pass() {
                // back to the last configuration in which every element was valid
                // (stresses of the elements before the failing one hold one more increment)
                if self.x_prev.len() == self.x.len() {
                    self.x.clone_from(&self.x_prev);
                }
                return Err(e);
            }
        }
        if self.dt_stable < self.dt_floor {
            return Err(FeError::TimeStepBelowFloor {
                element: self.dt_element,
                dt: self.dt_stable,
                floor: self.dt_floor,
            });
        }
        self.started = true;
        let a = self.damping;
        let c1 = 1.0 - 0.5 * a * dt;
        let c2 = 1.0 / (1.0 + 0.5 * a * dt);
        let dtp = self.dt_prev;
        let (mut ke, mut wo_, mut wn_, mut dmp) = (0.0, 0.0, 0.0, 0.0);
        for i in 0..self.x.len() {
            let m = self.mass[i];
            let j = self.inertia[i];
            let fg = self.gravity * m;
            let ft = self.f_ext[i] + fg - self.f_int[i];
            let mt = self.m_ext[i] - self.m_int[i];
            let vo = self.v[i];
            let wo = self.w[i];
            let vf = (vo * c1 + ft * (dt / m)) * c2;
            let wf = (wo * c1 + mt * (dt / j)) * c2;
            let (mut vn, mut wn) = (vf, wf);
            let (fx, pr) = (self.fixed[i], self.pres[i]);
            if fx | pr != 0 {
                for d in 0..2 {
                    if fx & (1 << d) != 0 {
                        vn[d] = 0.0;
                    } else if pr & (1 << d) != 0 {
                        vn[d] = self.vpres[i][d];
                    }
                }
                if fx & 4 != 0 {
                    wn = 0.0;
                } else if pr & 4 != 0 {
                    wn = self.vpres[i][2];
                }
            }
            let rf = (vn - vf) * (m / (dt * c2));
            let rm = (wn - wf) * (j / (dt * c2));
            let ff = self.f_ext[i] + fg + rf;
            let mf = self.m_ext[i] + rm;
            wo_ += 0.5 * dtp * (ff.dot(vo) + mf * wo);
            wn_ += 0.5 * dt * (ff.dot(vn) + mf * wn);
            ke += 0.5 * (m * vo.dot(vn) + j * wo * wn);
            if a != 0.0 {
                let va = (vo + vn) * 0.5;
                let wa = 0.5 * (wo + wn);
                dmp += a * dt * (m * va.length_squared() + j * wa * wa);
            }
            self.v[i] = vn;
            self.w[i] = wn;
            self.x_prev[i] = self.x[i];
            self.x[i] += vn * dt;
            self.th[i] += wn * dt;
        }
        self.energy.kinetic = ke;
        self.energy.external_work += self.pend_ext + wo_;
        self.pend_ext = wn_;
        self.energy.damping += self.pend_damp + 0.5 * dmp;
        self.pend_damp = 0.5 * dmp;
        self.dt_prev = dt;
        self.time += dt;
        self.steps += 1;
        Ok(())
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
                let mut x = [self.x[a], self.x[b]];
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
    /// Fixed and prescribed DOF masks (reference solves).
    pub(crate) fn constrained_masks(&self) -> Vec<u8> {
        self.fixed.iter().zip(&self.pres).map(|(a, b)| a | b).collect()
    }
    /// External forces and moments.
    pub(crate) fn external_loads(&self) -> (&[DVec2], &[f64]) {
        (&self.f_ext, &self.m_ext)
    }

    /// Run `n` steps of `safety * stable_dt()`.
    pub fn run_steps(&mut self, n: usize, safety: f64) -> Result<(), FeError> {
        for _ in 0..n {
            let dt = safety * self.stable_dt();
            self.step(dt)?;
        }
        Ok(())
    }
}
