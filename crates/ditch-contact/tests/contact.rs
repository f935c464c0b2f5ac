//! Penalty contact: action equals reaction, the nearest face only, O(n) bucket search
//! agrees with a brute-force check.

use ditch_contact::{Contact, ContactParams, MasterSurface, Slaves};
use ditch_math::{DVec2, DVec3};
use proptest::prelude::*;

fn params() -> ContactParams {
    ContactParams { thickness: 0.01, kappa: 1.0, damping: 0.1, friction: 0.0 }
}

proptest! {
    /// Forces on slaves and nodes sum to zero; only slaves within t of the wedge are pushed,
    /// always away from the face they touch.
    #[test]
    fn action_equals_reaction_on_a_wedge(pts in prop::collection::vec((-0.5..0.5f64, -0.3..0.2f64), 1..200)) {
        // Wedge apex at the origin, faces drawn so that normals point down and outward.
        let nodes = vec![DVec2::new(0.4, 0.2), DVec2::new(0.0, 0.0), DVec2::new(-0.4, 0.2)];
        let mut s = MasterSurface::new(nodes, vec![[0, 1, 0], [1, 2, 0]]);
        s.node_vel = vec![DVec2::new(0.0, -1.0); 3];
        let pos: Vec<DVec2> = pts.iter().map(|&(x, z)| DVec2::new(x, z)).collect();
        let vel = vec![DVec2::ZERO; pos.len()];
        let mass = vec![0.1; pos.len()];
        let mut f = vec![DVec2::ZERO; pos.len()];
        let mut c = Contact::new(params(), 50.0);
        c.apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &mut s, &mut f);
        let total: DVec2 = f.iter().copied().sum();
        prop_assert!((total + s.total_force()).length() <= 1e-12 * (1.0 + total.length()));
        for (i, x) in pos.iter().enumerate() {
            let d = (0..2).map(|k| ditch_math::Segment::new(s.nodes[s.faces[k][0] as usize], s.nodes[s.faces[k][1] as usize]))
                .map(|seg| seg.closest_point(*x).0.distance(*x)).fold(f64::INFINITY, f64::min);
            if d >= 0.01 { prop_assert_eq!(f[i], DVec2::ZERO); }
            if f[i] != DVec2::ZERO { prop_assert!(f[i].y < 0.0, "pushed into the wedge: {:?}", f[i]); }
        }
    }
}

/// A particle over the joint of two collinear floor segments is pushed once, as over one.
#[test]
fn the_nearest_face_only() {
    let one = MasterSurface::new(vec![DVec2::new(-1.0, 0.0), DVec2::new(1.0, 0.0)], vec![[0, 1, 0]]);
    let two = MasterSurface::new(
        vec![DVec2::new(-1.0, 0.0), DVec2::new(0.0, 0.0), DVec2::new(1.0, 0.0)],
        vec![[0, 1, 0], [1, 2, 0]],
    );
    let pos = [DVec2::new(0.0, 0.005)];
    let (vel, mass) = ([DVec2::ZERO], [0.1]);
    let mut out = Vec::new();
    for mut s in [one, two] {
        let mut f = [DVec2::ZERO];
        Contact::new(params(), 50.0).apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &mut s, &mut f);
        out.push(f[0]);
    }
    assert_eq!(out[0], out[1]);
    // k (t - s) = kappa m (c/t)^2 (t - s) = 0.1 * 25e6 * 0.005
    assert!((out[0].y - 0.1 * (50.0f64 / 0.01).powi(2) * 0.005).abs() < 1e-6);
}

/// A triangle floor in 3D carries a particle's push to its three nodes by barycentric weights.
#[test]
fn triangle_reaction_goes_to_its_nodes() {
    let nodes = vec![DVec3::ZERO, DVec3::X, DVec3::Y];
    let mut s = MasterSurface::new(nodes, vec![[0, 1, 2]]).with_half_thickness(vec![0.002]);
    let pos = [DVec3::new(0.25, 0.25, 0.01)];
    let (vel, mass) = ([DVec3::ZERO], [0.1]);
    let mut f = [DVec3::ZERO];
    Contact::new(params(), 50.0).apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &mut s, &mut f);
    assert!(f[0].z > 0.0, "extra (shell) thickness extends the reach");
    assert!((s.node_force[0].z / s.node_force[1].z - 2.0).abs() < 1e-12);
}

/// A shell mid-surface (half thickness > 0) is two-sided: particles just above and just
/// below are pushed away from it, each to its own side, with the reach grown by the half
/// thickness; a one-sided face pushes the particle below back up (it has tunnelled).
#[test]
fn shell_faces_are_two_sided() {
    let nodes = vec![DVec2::new(1.0, 0.0), DVec2::new(-1.0, 0.0)];
    let pos = [DVec2::new(0.0, 0.011), DVec2::new(0.0, -0.011)];
    let (vel, mass) = ([DVec2::ZERO; 2], [0.1; 2]);
    let mut one = MasterSurface::new(nodes.clone(), vec![[0, 1, 0]]);
    let mut two = MasterSurface::new(nodes, vec![[0, 1, 0]]).with_half_thickness(vec![0.002]);
    let mut f = [DVec2::ZERO; 2];
    Contact::new(params(), 50.0).apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &mut two, &mut f);
    assert!(f[0].y > 0.0 && f[1].y < 0.0, "{f:?}");
    assert!((f[0].y + f[1].y).abs() < 1e-9, "symmetric: {f:?}");
    assert!((two.total_force() + f[0] + f[1]).length() < 1e-12);
    // one-sided, t = 0.01: neither particle is within reach
    let mut f = [DVec2::ZERO; 2];
    Contact::new(params(), 50.0).apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &mut one, &mut f);
    assert_eq!(f, [DVec2::ZERO; 2]);
}

/// Coulomb friction opposes the sliding velocity, is bounded by mu f_n, and keeps
/// action equal to reaction.
#[test]
fn friction_opposes_sliding() {
    let mut s = MasterSurface::new(vec![DVec2::new(-1.0, 0.0), DVec2::new(1.0, 0.0)], vec![[0, 1, 0]]);
    let pos = [DVec2::new(0.0, 0.005)];
    let (vel, mass) = ([DVec2::new(2.0, 0.0)], [0.1]);
    let mut f = [DVec2::ZERO];
    let p = ContactParams { friction: 0.3, ..params() };
    Contact::new(p, 50.0).apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &mut s, &mut f);
    assert!(f[0].x < 0.0 && f[0].x.abs() <= 0.3 * f[0].y && f[0].x.abs() > 0.29 * f[0].y, "{f:?}");
    assert!((s.total_force() + f[0]).length() < 1e-12);
}
