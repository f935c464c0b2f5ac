//! Discrete elements and rigid bodies: axial spring-dampers, 6-DOF point links
//! (elastic joints) and rigid node sets.
//!
//! * Spring-damper: force along the current axis `e`,
//!   `F = k (l - l0) + c (v_b - v_a) . e` (Hallquist 2006, LS-DYNA Theory Manual,
//!   Sec. 6 "Discrete elements").
//! * 6-DOF link: in global axes, incremental
//!   `F += K (v_b - v_a) dt`, `M += K_r (w_b - w_a) dt`, plus the dampers
//!   `C (v_b - v_a)`, `C_r (w_b - w_a)`: small relative motion of two (usually
//!   coincident) nodes, e.g. the fasteners of a panel on its frame.
//! * Stable step of a discrete element between masses m_a, m_b (or inertias):
//!   `2 / omega` with `omega^2 = k (1/m_a + 1/m_b)`, reduced for damping
//!   (Belytschko, Liu & Moran 2000, eq. 6.2.11: `dt = 2/omega (sqrt(1 + xi^2) - xi)`).
//! * Rigid body: the nodes move as one body, `x_i = X + R r_i`; the body takes the sum
//!   of the nodal forces and their moments about X, Newton-Euler in global axes
//!   `I w' = M - w x I w`, `I = R I_0 R^T`, orientation updated by the exponential map
//!   of `dt w(n+1/2)` (Rodrigues); nodal velocities `(x_i(n+1) - x_i(n)) / dt`. The
//!   update is shared with the 2D rigid bodies of [`crate::Frame2d`] (`integrator.rs`).

use ditch_math::{DMat3, DVec3};
use serde::{Deserialize, Serialize};

/// An axial spring-damper between two nodes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringSpec {
    /// End nodes.
    pub nodes: [usize; 2],
    /// Axial stiffness (N/m).
    pub stiffness: f64,
    /// Axial damping (N s/m).
    #[serde(default)]
    pub damping: f64,
}

/// A 6-DOF point link between two nodes, global axes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// The two nodes.
    pub nodes: [usize; 2],
    /// Translational stiffnesses kx, ky, kz (N/m).
    pub stiffness: [f64; 3],
    /// Rotational stiffnesses (N m/rad).
    pub rotational_stiffness: [f64; 3],
    /// Translational dampers (N s/m).
    #[serde(default)]
    pub damping: [f64; 3],
    /// Rotational dampers (N m s/rad).
    #[serde(default)]
    pub rotational_damping: [f64; 3],
}

/// A rigid body: a node set with mass, centre and inertia tensor. Omitted values are
/// computed from the lumped nodal masses (and rotary inertias) of the set. Its contact
/// facets are added with [`crate::ModelBuilder::add_rigid_face`] (or made by
/// [`crate::mesh::RigidBoxMesh`]). The nodes' masses then report their shares of the
/// body's mass.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigidBodySpec {
    /// The nodes of the body.
    pub nodes: Vec<usize>,
    /// Mass (kg).
    #[serde(default)]
    pub mass: Option<f64>,
    /// Centre of mass (m).
    #[serde(default)]
    pub centre: Option<[f64; 3]>,
    /// Inertia tensor about the centre, global axes at t = 0 (kg m^2), row-major.
    #[serde(default)]
    pub inertia: Option<[[f64; 3]; 3]>,
}

/// Rotation matrix of the rotation vector `phi` (Rodrigues' formula).
#[inline]
pub(crate) fn exp_so3(phi: DVec3) -> DMat3 {
    let a = phi.length();
    if a < 1e-300 {
        return DMat3::IDENTITY;
    }
    DMat3::from_axis_angle(phi / a, a)
}

/// Axial spring-damper: returns the force on node b (node a gets the opposite) and
/// the current length.
#[inline]
pub(crate) fn spring_force(xa: DVec3, xb: DVec3, va: DVec3, vb: DVec3, l0: f64, k: f64, c: f64) -> (DVec3, f64) {
    let d = xb - xa;
    let l = d.length();
    if l <= 0.0 {
        return (DVec3::ZERO, 0.0);
    }
    let e = d / l;
    (e * -(k * (l - l0) + c * (vb - va).dot(e)), l)
}

/// Stable step of a discrete element: `2/omega (sqrt(1 + xi^2) - xi)`.
#[inline]
pub(crate) fn discrete_dt(k: f64, c: f64, ma: f64, mb: f64) -> f64 {
    let minv = 1.0 / ma + 1.0 / mb;
    if k <= 0.0 && c <= 0.0 {
        return f64::INFINITY;
    }
    let w = (k * minv).sqrt();
    let meff = 1.0 / minv;
    if w == 0.0 {
        return 2.0 * meff / c; // pure damper
    }
    let xi = c / (2.0 * meff * w);
    2.0 / w * ((1.0 + xi * xi).sqrt() - xi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rodrigues_and_dt() {
        let r = exp_so3(DVec3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
        assert!((r * DVec3::X - DVec3::Y).length() < 1e-15);
        // omega^2 = 4 (1/2 + 1/2) = 4: dt = 2 / omega = 1
        assert!((discrete_dt(4.0, 0.0, 2.0, 2.0) - 1.0).abs() < 1e-15);
        let (f, l) = spring_force(DVec3::ZERO, DVec3::new(2.0, 0.0, 0.0), DVec3::ZERO, DVec3::ZERO, 1.0, 10.0, 0.0);
        assert_eq!(l, 2.0);
        assert_eq!(f, DVec3::new(-10.0, 0.0, 0.0));
    }
}
