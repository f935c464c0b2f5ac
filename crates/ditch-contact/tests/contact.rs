//! Penalty contact: action equals reaction, the nearest face only, O(n) bucket search
//! agrees with a brute-force check; two-sided (shell) faces: a fast particle pushed back to
//! its side and counted, the push away from free edges, the side carried across joints and
//! folds and by id through a re-sort, forgotten out of reach; action equals reaction and
//! thread-count independence with all of it in play. Tied contact: action equals reaction, normal pull-back
//! in tension and compression, rigid motion free of force, the stable step, determinism,
//! and a chain of point masses dragged by a moving face through compression and tension.

use ditch_contact::{Contact, ContactParams, MasterSurface, Slaves, Tangential, TiedContact, TiedParams};
use ditch_math::{DMat3, DVec2, DVec3};
use proptest::prelude::*;

fn params() -> ContactParams {
    ContactParams { thickness: 0.01, kappa: 1.0, damping: 0.1, friction: 0.0 }
}

/// Stable ids 0..n, one per slave.
fn ids(n: usize) -> Vec<u32> {
    (0..n as u32).collect()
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
        c.apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &ids(pos.len()), &mut s, &mut f);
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

/// One contact serves several surfaces in turn: after a surface with no faces it reports
/// no slave in contact, not those of the surface before.
#[test]
fn an_empty_surface_has_no_slaves_in_contact() {
    let mut floor = MasterSurface::new(vec![DVec2::new(-1.0, 0.0), DVec2::new(1.0, 0.0)], vec![[0, 1, 0]]);
    let mut none = MasterSurface::new(vec![DVec2::new(-1.0, 0.0)], Vec::new());
    let pos = [DVec2::new(0.0, 0.005)];
    let (vel, mass) = ([DVec2::ZERO], [0.1]);
    let mut f = [DVec2::ZERO];
    let mut c = Contact::new(params(), 50.0);
    c.apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &ids(pos.len()), &mut floor, &mut f);
    assert_eq!(c.n_active(), 1);
    c.apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &ids(pos.len()), &mut none, &mut f);
    assert_eq!(c.n_active(), 0);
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
        Contact::new(params(), 50.0).apply(
            Slaves { pos: &pos, vel: &vel, mass: &mass },
            &ids(pos.len()),
            &mut s,
            &mut f,
        );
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
    Contact::new(params(), 50.0).apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &ids(pos.len()), &mut s, &mut f);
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
    Contact::new(params(), 50.0).apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &ids(pos.len()), &mut two, &mut f);
    assert!(f[0].y > 0.0 && f[1].y < 0.0, "{f:?}");
    assert!((f[0].y + f[1].y).abs() < 1e-9, "symmetric: {f:?}");
    assert!((two.total_force() + f[0] + f[1]).length() < 1e-12);
    // one-sided, t = 0.01: neither particle is within reach
    let mut f = [DVec2::ZERO; 2];
    Contact::new(params(), 50.0).apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &ids(pos.len()), &mut one, &mut f);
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
    Contact::new(p, 50.0).apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &ids(pos.len()), &mut s, &mut f);
    assert!(f[0].x < 0.0 && f[0].x.abs() <= 0.3 * f[0].y && f[0].x.abs() > 0.29 * f[0].y, "{f:?}");
    assert!((s.total_force() + f[0]).length() < 1e-12);
}

/// The unit square [0, 1]^2 at z = 0 as n x n quads, each split into triangles
/// [a, b, c], [a, c, d] as the driver splits a shell's quads; normals +z, half thickness `ht`.
fn shell_plate(n: usize, ht: f64) -> MasterSurface<DVec3> {
    let nodes = (0..(n + 1) * (n + 1)).map(|k| DVec3::new((k % (n + 1)) as f64, (k / (n + 1)) as f64, 0.0) / n as f64);
    let id = |i: usize, j: usize| (i + (n + 1) * j) as u32;
    let mut faces = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            faces.extend([[a, b, c], [a, c, d]]);
        }
    }
    MasterSurface::new(nodes.collect(), faces).with_half_thickness(vec![ht; 2 * n * n])
}

/// A shell from (-1, 0) to (1, 0) in two segments, normals up, half thickness `ht`.
fn shell_2d(ht: f64) -> MasterSurface<DVec2> {
    floor_2d().with_half_thickness(vec![ht; 2])
}

/// The force on one slave of mass 0.1 at `x` moving at `v`, on `surface` (a call of `c`).
fn push<V: ditch_math::Vector>(c: &mut Contact<V>, surface: &mut MasterSurface<V>, x: V, v: V) -> V {
    let mut f = [V::ZERO];
    c.apply(Slaves { pos: &[x], vel: &[v], mass: &[0.1] }, &[3], surface, &mut f);
    f[0]
}

/// A particle driven at 40 m/s through a thin shell (t = 10 mm, half thickness 1 mm, reach
/// 11 mm) crosses the mid-surface within one step of 0.25 ms (10 mm): found 4 mm behind, it
/// is pushed back up with the depth reach + 4 mm, and counted once; let go there, it comes
/// back out on its own side. Without the memory (a fresh surface) it is pushed on through.
fn fast_crossing<V: ditch_math::Vector>(mut s: MasterSurface<V>, at: V) {
    let up = V::unit(V::DIM - 1);
    let (v0, dt) = (up * -40.0, 2.5e-4);
    let fresh = s.clone();
    let mut c = Contact::new(params(), 50.0);
    assert!(push(&mut c, &mut s, at + up * 0.006, v0).dot(up) > 0.0);
    let (z1, m) = (0.006 - 40.0 * dt, 0.1);
    let f = push(&mut c, &mut s, at + up * z1, v0);
    let k = m * (50.0f64 / 0.011).powi(2);
    let expect = k * (0.011 - z1) + 2.0 * 0.1 * (k * m).sqrt() * 40.0;
    assert!((f - up * expect).norm() < 1e-9 * expect, "{f:?} against {expect} up");
    assert_eq!((c.crossings(), c.total_crossings()), (1, 1));
    assert!((s.total_force() + f).norm() < 1e-9 * expect);
    assert!(push(&mut Contact::new(params(), 50.0), &mut fresh.clone(), at + up * z1, v0).dot(up) < 0.0);
    // let go, behind the shell at 40 m/s down
    let (mut x, mut v) = (at + up * z1, v0);
    let dt = 0.25 * c.stable_dt();
    for _ in 0..10_000 {
        let f = push(&mut c, &mut s, x, v);
        v += f * (dt / m);
        x += v * dt;
        if (x - at).norm() > 0.011 {
            break;
        }
    }
    assert!((x - at).dot(up) > 0.011 && v.dot(up) > 0.0, "back on top: x {x:?}, v {v:?}");
    assert_eq!(c.total_crossings(), 1, "counted once");
}

#[test]
fn a_fast_particle_is_pushed_back_to_its_side_2d() {
    fast_crossing(shell_2d(0.001), DVec2::new(0.4, 0.0));
}

#[test]
fn a_fast_particle_is_pushed_back_to_its_side_3d() {
    fast_crossing(shell_plate(2, 0.001), DVec3::new(0.3, 0.4, 0.0));
}

/// Just beyond a free edge of a shell plate (3D: its rim, a corner; 2D: a segment's free
/// end) a slave is pushed away from the edge, along x - c: with no normal component in the
/// plane of the shell; over a shared edge or node, along the normal as before.
#[test]
fn free_edges_push_away_from_the_edge() {
    let k = 0.1 * (50.0f64 / 0.011).powi(2);
    let mut s = shell_plate(2, 0.001);
    let mut c = Contact::new(params(), 50.0);
    for (x, dir, d) in [
        (DVec3::new(1.005, 0.3, 0.0), DVec3::X, 0.005),
        (DVec3::new(1.004, 0.3, 0.003), DVec3::new(0.8, 0.0, 0.6), 0.005),
        (DVec3::new(0.3, -0.004, -0.003), DVec3::new(0.0, -0.8, -0.6), 0.005),
        (DVec3::new(1.003, 1.004, 0.0), DVec3::new(0.6, 0.8, 0.0), 0.005),
        (DVec3::new(0.5, 0.5, 0.004), DVec3::Z, 0.004),
        (DVec3::new(0.25, 0.25, -0.004), -DVec3::Z, 0.004),
    ] {
        s.forget_sides(); // independent slaves
        let f = push(&mut c, &mut s, x, DVec3::ZERO);
        assert!((f - dir * k * (0.011 - d)).length() < 1e-9 * k * 0.011, "at {x:?}: {f:?} against {dir:?}");
        if x.z == 0.0 {
            assert_eq!(f.z, 0.0, "in the plane: no normal component");
        }
        assert!((s.total_force() + f).length() < 1e-12 * k);
    }
    assert_eq!(c.total_crossings(), 0);
    let mut s = shell_2d(0.001);
    let mut c = Contact::new(params(), 50.0);
    for (x, dir) in [
        (DVec2::new(1.005, 0.0), DVec2::X),
        (DVec2::new(-1.003, -0.004), DVec2::new(-0.6, -0.8)),
        (DVec2::new(0.0, 0.005), DVec2::Y),
    ] {
        s.forget_sides();
        let f = push(&mut c, &mut s, x, DVec2::ZERO);
        assert!((f - dir * k * 0.006).length() < 1e-9 * k * 0.011, "at {x:?}: {f:?} against {dir:?}");
        if x.y == 0.0 {
            assert_eq!(f.y, 0.0, "in the line: no normal component");
        }
    }
    assert_eq!(c.total_crossings(), 0);
}

/// Water goes round a free edge: a slave led from above the shell round its free end to
/// below is pushed away from the shell all the way, is not counted as a crossing, and
/// belongs below at the end (then crossing up through the shell is one).
#[test]
fn going_round_a_free_edge_is_no_crossing() {
    let mut s = shell_2d(0.001);
    let mut c = Contact::new(params(), 50.0);
    for k in 0..=36 {
        let a = std::f64::consts::PI * (0.5 - k as f64 / 36.0);
        let x = DVec2::new(1.0, 0.0) + DVec2::from_angle(a) * 0.006
            - DVec2::new(0.002 * (k == 0 || k == 36) as u8 as f64, 0.0);
        let f = push(&mut c, &mut s, x, DVec2::ZERO);
        assert!(f.dot(x - DVec2::new(x.x.min(1.0), 0.0)) > 0.0, "step {k} at {x:?}: {f:?}");
    }
    assert_eq!(c.total_crossings(), 0);
    assert!(push(&mut c, &mut s, DVec2::new(0.99, -0.006), DVec2::ZERO).y < 0.0);
    assert!(push(&mut c, &mut s, DVec2::new(0.99, 0.003), DVec2::ZERO).y < 0.0, "pushed back down");
    assert_eq!(c.total_crossings(), 1);
}

/// A slave crossing a shell next to a joint, so that its nearest face changes as it
/// crosses, is caught: in 2D across a node, in 3D across the edge between two quads,
/// whether the second face is wound like the first or the other way (its normal flipped).
#[test]
fn a_crossing_at_a_joint_is_caught_whatever_the_winding() {
    for reversed in [false, true] {
        let mut s = shell_2d(0.001);
        if reversed {
            s.faces[1] = [2, 1, 2];
        }
        let mut c = Contact::new(params(), 50.0);
        assert!(push(&mut c, &mut s, DVec2::new(-0.002, 0.004), DVec2::ZERO).y > 0.0);
        let f = push(&mut c, &mut s, DVec2::new(0.003, -0.004), DVec2::ZERO);
        assert!(f.y > 0.0 && c.crossings() == 1, "reversed {reversed}: {f:?}, {} crossings", c.crossings());
        let mut s = shell_plate(2, 0.001);
        if reversed {
            for f in &mut s.faces[2..4] {
                f.swap(1, 2);
            }
        }
        let mut c = Contact::new(params(), 50.0);
        assert!(push(&mut c, &mut s, DVec3::new(0.498, 0.3, 0.004), DVec3::ZERO).z > 0.0);
        let f = push(&mut c, &mut s, DVec3::new(0.503, 0.3, -0.004), DVec3::ZERO);
        assert!(f.z > 0.0 && c.crossings() == 1, "reversed {reversed}: {f:?}, {} crossings", c.crossings());
    }
}

/// A slave sliding round the outside of a hairpin fold (two segments 23 degrees apart,
/// consistently wound) keeps its side, although the two normals point almost opposite
/// ways: never counted as a crossing, always pushed away from the fold.
#[test]
fn the_side_carries_round_a_hairpin() {
    let nodes = vec![DVec2::new(1.0, 0.2), DVec2::ZERO, DVec2::new(1.0, -0.2)];
    let mut s = MasterSurface::new(nodes, vec![[0, 1, 0], [1, 2, 1]]).with_half_thickness(vec![0.001; 2]);
    let mut c = Contact::new(params(), 50.0);
    for k in 0..=40 {
        let a = std::f64::consts::PI * (0.45 + 1.1 * k as f64 / 40.0);
        let x = DVec2::from_angle(a) * 0.006;
        let f = push(&mut c, &mut s, x, DVec2::ZERO);
        assert!(f.dot(x) > 0.0 || f == DVec2::ZERO, "step {k} at {x:?}: {f:?}");
        assert_eq!(c.crossings(), 0, "step {k} at {x:?}");
    }
}

/// The memory follows the ids, not the slaves' order: after a re-sort, the slave that
/// crossed is pushed back and the one that was below all along stays below.
#[test]
fn sides_follow_ids_through_a_resort() {
    let mut s = shell_2d(0.001);
    let mut c = Contact::new(params(), 50.0);
    let (vel, mass) = ([DVec2::ZERO; 2], [0.1; 2]);
    let mut f = [DVec2::ZERO; 2];
    let pos = [DVec2::new(0.5, 0.004), DVec2::new(0.5, -0.004)];
    c.apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &[5, 9], &mut s, &mut f);
    assert!(f[0].y > 0.0 && f[1].y < 0.0);
    let mut f = [DVec2::ZERO; 2];
    let pos = [DVec2::new(0.5, -0.005), DVec2::new(0.5, -0.003)];
    c.apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &[9, 5], &mut s, &mut f);
    assert!(f[0].y < 0.0 && f[1].y > 0.0, "{f:?}");
    assert_eq!(c.crossings(), 1);
}

/// Out of reach of every face, a slave is forgotten: back within reach behind the shell
/// it belongs there. One that leaves the reach through the shell within one step is
/// counted as a crossing (it got through), then forgotten.
#[test]
fn memory_is_forgotten_out_of_reach_and_a_leak_is_counted() {
    let mut s = shell_2d(0.001);
    let mut c = Contact::new(params(), 50.0);
    let (above, below) = (DVec2::new(0.5, 0.004), DVec2::new(0.5, -0.004));
    push(&mut c, &mut s, above, DVec2::ZERO);
    push(&mut c, &mut s, DVec2::new(0.5, 0.02), DVec2::ZERO);
    assert!(push(&mut c, &mut s, below, DVec2::ZERO).y < 0.0);
    assert_eq!(c.total_crossings(), 0);
    push(&mut c, &mut s, DVec2::new(0.5, -0.02), DVec2::ZERO);
    push(&mut c, &mut s, above, DVec2::ZERO);
    assert_eq!(push(&mut c, &mut s, DVec2::new(0.5, -0.02), DVec2::ZERO), DVec2::ZERO);
    assert_eq!(c.crossings(), 1);
    assert!(push(&mut c, &mut s, below, DVec2::ZERO).y < 0.0);
    assert_eq!(c.total_crossings(), 1);
    // `forget_sides` forgets at once
    push(&mut c, &mut s, DVec2::new(0.5, -0.02), DVec2::ZERO);
    push(&mut c, &mut s, above, DVec2::ZERO);
    s.forget_sides();
    assert!(push(&mut c, &mut s, below, DVec2::ZERO).y < 0.0);
    assert_eq!(c.total_crossings(), 1);
}

/// A shell plate in 3D (free rim, diagonals) and a folded 2D shell with free ends, the
/// slaves at `pts`, moved by `moves` (up to 15 mm: some cross) over three calls; ids a
/// permutation. Every call's slave forces, node forces and crossing count.
type Calls<V> = Vec<(Vec<V>, Vec<V>, usize)>;
fn shell_calls(pts: &[(f64, f64, f64)], moves: &[(f64, f64, f64)]) -> (Calls<DVec3>, Calls<DVec2>) {
    let n = pts.len();
    let ids: Vec<u32> = (0..n as u32).map(|i| (i * 7 + 3) % n as u32).collect();
    let ids: Vec<u32> = if n % 7 == 0 { (0..n as u32).rev().collect() } else { ids };
    let mv = |k: usize| moves[k % moves.len()];
    let mut s3 = shell_plate(3, 0.002);
    let mut s2 = MasterSurface::new(
        vec![DVec2::new(-0.5, 0.1), DVec2::ZERO, DVec2::new(0.5, 0.1), DVec2::new(0.6, 0.3)],
        vec![[0, 1, 0], [1, 2, 1], [2, 3, 2]],
    )
    .with_half_thickness(vec![0.002; 3]);
    s3.node_vel = (0..16).map(|a| DVec3::new(mv(a).0, mv(a).1, mv(a).2) * 10.0).collect();
    let mut c3 = Contact::new(ContactParams { friction: 0.2, ..params() }, 50.0);
    let mut c2 = Contact::new(params(), 50.0);
    let mass: Vec<f64> = (0..n).map(|i| 0.1 + 0.01 * (i % 3) as f64).collect();
    let (mut x3, mut x2): (Vec<DVec3>, Vec<DVec2>) = pts
        .iter()
        .map(|&(x, y, z)| (DVec3::new(1.2 * x - 0.1, 1.2 * y - 0.1, z), DVec2::new(x - 0.5, y * 0.4 + z)))
        .unzip();
    let (mut out3, mut out2) = (Vec::new(), Vec::new());
    for call in 0..3 {
        let v3: Vec<DVec3> =
            (0..n).map(|i| DVec3::new(mv(i + call).0, mv(i + call).1, mv(i + call).2) * 40.0).collect();
        let v2: Vec<DVec2> = v3.iter().map(|v| DVec2::new(v.x, v.z)).collect();
        let mut f3 = vec![DVec3::ZERO; n];
        c3.apply(Slaves { pos: &x3, vel: &v3, mass: &mass }, &ids, &mut s3, &mut f3);
        out3.push((f3, s3.node_force.clone(), c3.crossings()));
        let mut f2 = vec![DVec2::ZERO; n];
        c2.apply(Slaves { pos: &x2, vel: &v2, mass: &mass }, &ids, &mut s2, &mut f2);
        out2.push((f2, s2.node_force.clone(), c2.crossings()));
        for i in 0..n {
            x3[i] += v3[i] * 2.5e-4;
            x2[i] += v2[i] * 2.5e-4;
        }
    }
    (out3, out2)
}

fn shell_points() -> impl Strategy<Value = Vec<(f64, f64, f64)>> {
    prop::collection::vec((0.0..1.0f64, 0.0..1.0f64, -0.015..0.015f64), 1..300)
}

fn shell_moves() -> impl Strategy<Value = Vec<(f64, f64, f64)>> {
    prop::collection::vec((-1.5..1.5f64, -1.5..1.5f64, -1.5..1.5f64), 1..60)
}

proptest! {
    /// With side memory, crossings and free edges in play, the forces on the slaves and on
    /// the nodes still sum to zero to round-off at every call, in 3D and 2D.
    #[test]
    fn action_equals_reaction_with_sides_and_free_edges(pts in shell_points(), moves in shell_moves()) {
        let (out3, out2) = shell_calls(&pts, &moves);
        for (f, nf, _) in &out3 {
            let (sum, scale) = (f.iter().chain(nf).copied().sum::<DVec3>(), f.iter().map(|fi| fi.length()).sum::<f64>());
            prop_assert!(sum.length() <= 1e-13 * (1.0 + scale), "{sum:?} against {scale}");
        }
        for (f, nf, _) in &out2 {
            let (sum, scale) = (f.iter().chain(nf).copied().sum::<DVec2>(), f.iter().map(|fi| fi.length()).sum::<f64>());
            prop_assert!(sum.length() <= 1e-13 * (1.0 + scale), "{sum:?} against {scale}");
        }
    }

    /// The same forces, reactions and crossing counts on 1 and 2 threads, bit for bit.
    #[test]
    fn sides_are_deterministic_on_1_and_2_threads(pts in shell_points(), moves in shell_moves()) {
        let pool = |k| rayon::ThreadPoolBuilder::new().num_threads(k).build().unwrap();
        let one = pool(1).install(|| shell_calls(&pts, &moves));
        let two = pool(2).install(|| shell_calls(&pts, &moves));
        prop_assert!(one == two, "results differ between 1 and 2 threads");
    }
}

fn tied_params(tangential: Tangential) -> TiedParams {
    TiedParams { thickness: 0.01, kappa: 1.0, damping: 0.1, tangential }
}

/// The unit square at z = 0 as 2 x n x n triangles, normals +z.
fn square(n: usize) -> MasterSurface<DVec3> {
    let mut nodes = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            nodes.push(DVec3::new(i as f64 / n as f64, j as f64 / n as f64, 0.0));
        }
    }
    let mut faces = Vec::new();
    let id = |i: usize, j: usize| (i + (n + 1) * j) as u32;
    for j in 0..n {
        for i in 0..n {
            faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            faces.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    MasterSurface::new(nodes, faces)
}

/// A floor from (-1, 0) to (1, 0) in two segments, normals up (+z of the x-z plane).
fn floor_2d() -> MasterSurface<DVec2> {
    MasterSurface::new(vec![DVec2::new(-1.0, 0.0), DVec2::ZERO, DVec2::new(1.0, 0.0)], vec![[0, 1, 0], [1, 2, 0]])
}

fn tangential() -> impl Strategy<Value = Tangential> {
    prop_oneof![Just(Tangential::Free), Just(Tangential::Tied)]
}

proptest! {
    /// Tied forces on slaves and nodes sum to zero to round-off, in 3D and in 2D, whatever
    /// the slaves and nodes did after the tie.
    #[test]
    fn tied_action_equals_reaction(
        pts in prop::collection::vec((-0.1..1.1f64, -0.1..1.1f64, -0.02..0.02f64), 1..100),
        moves in prop::collection::vec((-0.01..0.01f64, -0.01..0.01f64, -0.01..0.01f64), 200),
        tangential in tangential(),
    ) {
        let mv = |k: usize| DVec3::new(moves[k % 200].0, moves[k % 200].1, moves[k % 200].2);
        // 3D
        let mut s = square(3);
        let pos: Vec<DVec3> = pts.iter().map(|&(x, y, z)| DVec3::new(x, y, z)).collect();
        let ids: Vec<u32> = (0..pos.len() as u32).rev().collect();
        let mass = vec![0.1; pos.len()];
        let mut vel = vec![DVec3::ZERO; pos.len()];
        let mut t = TiedContact::new(tied_params(tangential), 50.0);
        t.tie(Slaves { pos: &pos, vel: &vel, mass: &mass }, &ids, &s, 0.02);
        for (a, x) in s.nodes.iter_mut().enumerate() {
            *x += mv(a);
            s.node_vel[a] = mv(a + 50) * 100.0;
        }
        let pos: Vec<DVec3> = pos.iter().enumerate().map(|(i, &x)| x + mv(i + 100)).collect();
        for (i, v) in vel.iter_mut().enumerate() {
            *v = mv(i + 150) * 100.0;
        }
        let mut f = vec![DVec3::ZERO; pos.len()];
        t.apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &ids, &mut s, &mut f);
        let total: DVec3 = f.iter().copied().sum();
        let scale: f64 = f.iter().map(|fi| fi.length()).sum();
        prop_assert!((total + s.total_force()).length() <= 1e-13 * (1.0 + scale));
        // 2D
        let mut s = floor_2d();
        let pos: Vec<DVec2> = pts.iter().map(|&(x, _, z)| DVec2::new(2.0 * x - 1.0, z)).collect();
        let vel = vec![DVec2::new(1.0, -0.5); pos.len()];
        let mut t = TiedContact::new(tied_params(tangential), 50.0);
        t.tie(Slaves { pos: &pos, vel: &vel, mass: &mass }, &ids, &s, 0.02);
        s.nodes[1] += DVec2::new(0.01, 0.005);
        s.node_vel[2] = DVec2::new(0.0, 2.0);
        let pos: Vec<DVec2> = pos.iter().enumerate().map(|(i, &x)| x + DVec2::new(mv(i).x, mv(i).z)).collect();
        let mut f = vec![DVec2::ZERO; pos.len()];
        t.apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &ids, &mut s, &mut f);
        let total: DVec2 = f.iter().copied().sum();
        let scale: f64 = f.iter().map(|fi| fi.length()).sum();
        prop_assert!((total + s.total_force()).length() <= 1e-13 * (1.0 + scale));
    }
}

/// A slave displaced from its tie point is pulled back: along the normal alone when free to
/// slide, along the whole displacement when tied; k = kappa m (c/t)^2; the face feels the
/// opposite, shared by the weights.
#[test]
fn a_displaced_slave_is_pulled_back() {
    let (vel, mass, ids) = ([DVec2::ZERO], [0.1], [0]);
    let k = 0.1 * (50.0f64 / 0.01).powi(2);
    for (tangential, expect) in
        [(Tangential::Free, DVec2::new(0.0, -0.002 * k)), (Tangential::Tied, DVec2::new(-0.003, -0.002) * k)]
    {
        let mut s = floor_2d();
        let mut t = TiedContact::new(tied_params(tangential), 50.0);
        t.tie(Slaves { pos: &[DVec2::new(0.5, 0.005)], vel: &vel, mass: &mass }, &ids, &s, 0.01);
        let mut f = [DVec2::ZERO];
        t.apply(Slaves { pos: &[DVec2::new(0.503, 0.007)], vel: &vel, mass: &mass }, &ids, &mut s, &mut f);
        assert!((f[0] - expect).length() < 1e-9 * k, "{tangential:?}: {f:?} against {expect:?}");
        // the tie point slides with the slave when free, stays at x = 0.5 when tied
        let w = if tangential == Tangential::Free { [0.497, 0.503] } else { [0.5, 0.5] };
        assert!((t.ties()[0].w[0] - w[0]).abs() < 1e-12, "{:?}", t.ties()[0]);
        assert!((s.node_force[1] + f[0] * w[0]).length() < 1e-9 * k, "{:?}", s.node_force);
        assert!((s.node_force[2] + f[0] * w[1]).length() < 1e-9 * k, "{:?}", s.node_force);
    }
}

/// The tie transmits tension as well as compression: a slave pulled away from the face is
/// pulled back toward it, one pushed toward it is pushed away, by the same spring.
#[test]
fn tension_and_compression_are_transmitted() {
    let (vel, mass, ids) = ([DVec2::ZERO], [0.1], [0]);
    let mut s = floor_2d();
    let mut t = TiedContact::new(tied_params(Tangential::Free), 50.0);
    t.tie(Slaves { pos: &[DVec2::new(-0.3, 0.005)], vel: &vel, mass: &mass }, &ids, &s, 0.01);
    let mut force_at = |z: f64| {
        let mut f = [DVec2::ZERO];
        t.apply(Slaves { pos: &[DVec2::new(-0.3, z)], vel: &vel, mass: &mass }, &ids, &mut s, &mut f);
        (f[0].y, s.total_force().y)
    };
    let (pull, face_pull) = force_at(0.009);
    let (push, face_push) = force_at(0.001);
    assert!(pull < 0.0 && face_pull > 0.0, "tension: slave pulled down, face up");
    assert!(push > 0.0 && face_push < 0.0, "compression: slave pushed up, face down");
    assert!((pull + push).abs() < 1e-9 * push, "linear spring: {pull} {push}");
    // far beyond the tie distance, still held
    assert!(force_at(0.05).0 < 10.0 * pull);
}

/// Slaves and faces in one rigid motion (a rotation and a translation of positions, the
/// matching rigid velocity field) feel no force, free or tied.
#[test]
fn rigid_motion_feels_no_force() {
    let s0 = square(4);
    let pos0: Vec<DVec3> = (0..50)
        .map(|i| DVec3::new(0.1 + 0.016 * i as f64, 0.9 - 0.015 * i as f64, 0.002 + 0.0001 * i as f64))
        .collect();
    let ids: Vec<u32> = (0..50).collect();
    let mass = vec![0.1; 50];
    let rot = DMat3::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.4);
    let (shift, omega, v0) = (DVec3::new(0.3, -0.2, 1.0), DVec3::new(2.0, -1.0, 0.5), DVec3::new(1.0, 3.0, -2.0));
    let rigid = |x: DVec3| (rot * x + shift, v0 + omega.cross(rot * x + shift));
    for tangential in [Tangential::Free, Tangential::Tied] {
        let mut s = s0.clone();
        let mut t = TiedContact::new(tied_params(tangential), 50.0);
        let vel = vec![DVec3::ZERO; 50];
        assert_eq!(t.tie(Slaves { pos: &pos0, vel: &vel, mass: &mass }, &ids, &s, 0.01), 50);
        for (x, v) in s.nodes.iter_mut().zip(s.node_vel.iter_mut()) {
            (*x, *v) = rigid(*x);
        }
        let (pos, vel): (Vec<DVec3>, Vec<DVec3>) = pos0.iter().map(|&x| rigid(x)).unzip();
        let mut f = vec![DVec3::ZERO; 50];
        t.apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &ids, &mut s, &mut f);
        // against k t, the force at a gap of one tie thickness
        let kt = 0.1 * 50.0f64.powi(2) / 0.01;
        let worst = f.iter().map(|fi| fi.length()).fold(0.0, f64::max);
        assert!(worst < 1e-9 * kt, "{tangential:?}: {worst} N against k t = {kt} N");
    }
}

/// Leap-frog on one slave tied to a fixed face: bounded at the rule's step
/// t / (sqrt(kappa) c), unbounded just beyond the undamped limit 2/omega; the node rule
/// sqrt(M/K) holds a two-node face of the slave's mass, free to move, as well.
#[test]
fn the_stable_step_rule() {
    let run = |dt_factor: f64, damping: f64, node_mass: Option<f64>| {
        let p = TiedParams { damping, ..tied_params(Tangential::Free) };
        let mut s = MasterSurface::new(vec![DVec2::new(-0.5, 0.0), DVec2::new(0.5, 0.0)], vec![[0, 1, 0]]);
        let (mass, ids) = ([0.1], [0]);
        let mut t = TiedContact::new(p, 50.0);
        let (mut x, mut v) = ([DVec2::new(0.0, 0.005)], [DVec2::ZERO]);
        t.tie(Slaves { pos: &x, vel: &v, mass: &mass }, &ids, &s, 0.01);
        x[0].y += 0.001;
        let mut dt = t.stable_dt() * dt_factor;
        if let Some(m) = node_mass {
            dt = dt.min(t.stable_dt_nodes(&[m, m]) * dt_factor);
        }
        let mut worst: f64 = 0.0;
        for _ in 0..20_000 {
            let mut f = [DVec2::ZERO];
            t.apply(Slaves { pos: &x, vel: &v, mass: &mass }, &ids, &mut s, &mut f);
            v[0] += f[0] * (dt / mass[0]);
            x[0] += v[0] * dt;
            if let Some(m) = node_mass {
                for a in 0..2 {
                    let va = s.node_vel[a] + s.node_force[a] * (dt / m);
                    s.node_vel[a] = va;
                    s.nodes[a] += va * dt;
                }
            }
            let gap = x[0].y - 0.5 * (s.nodes[0].y + s.nodes[1].y) - 0.005;
            worst = worst.max(gap.abs());
        }
        (worst, t.stable_dt())
    };
    let (worst, dt) = run(1.0, 0.1, None);
    assert!((dt - 0.01 / 50.0).abs() < 1e-18);
    assert!(worst <= 0.001 * (1.0 + 1e-12), "stable: {worst}");
    // omega = c / t: the undamped limit is 2 t / c, twice the rule
    assert!(run(2.0 * 1.01, 0.0, None).0 > 1.0, "unstable beyond 2/omega");
    // a free face of the slave's mass: M_a = m/2 carries K_a = k/2, so the node rule equals the
    // slave's, and the pair (omega^2 = 2k/m) stays stable at it
    let (worst, _) = run(1.0, 0.1, Some(0.05));
    assert!(worst <= 0.0011, "stable with a free face: {worst}");
    assert!(run(1.01 * 2.0f64.sqrt(), 0.0, Some(0.05)).0 > 1.0, "the pair is unstable beyond 2/omega");
}

/// The same ties and forces on 1 and 2 threads, bit for bit (more slaves than the serial
/// threshold, so the parallel path runs).
#[test]
fn tied_is_deterministic_on_1_and_2_threads() {
    let n = 40;
    let run = || {
        let mut s = square(n);
        let m = 60;
        let pos: Vec<DVec3> = (0..m * m)
            .map(|k| {
                let (i, j) = (k % m, k / m);
                DVec3::new(
                    (i as f64 + 0.37) / m as f64,
                    (j as f64 + 0.61) / m as f64,
                    0.004 * ((k * 7919 % 13) as f64 / 13.0 - 0.3),
                )
            })
            .collect();
        let ids: Vec<u32> = (0..pos.len() as u32).map(|k| (k * 31) % pos.len() as u32).collect();
        let mass = vec![0.1; pos.len()];
        let vel: Vec<DVec3> = (0..pos.len()).map(|k| DVec3::new(0.0, 0.0, (k % 5) as f64 - 2.0)).collect();
        let mut out = Vec::new();
        for tangential in [Tangential::Free, Tangential::Tied] {
            let mut t = TiedContact::new(tied_params(tangential), 50.0);
            t.tie(Slaves { pos: &pos, vel: &vel, mass: &mass }, &ids, &s, 0.01);
            for (a, x) in s.nodes.iter_mut().enumerate() {
                x.z += 0.001 * ((a * 13 % 7) as f64 - 3.0);
                x.x += 0.003 * ((a * 5 % 3) as f64 - 1.0);
            }
            let mut f = vec![DVec3::ZERO; pos.len()];
            t.apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &ids, &mut s, &mut f);
            out.push((t.ties().to_vec(), f, s.node_force.clone()));
        }
        out
    };
    let pool = |k| rayon::ThreadPoolBuilder::new().num_threads(k).build().unwrap();
    let one = pool(1).install(run);
    let two = pool(2).install(run);
    assert!(one[0].0.len() > 1024, "{} ties", one[0].0.len());
    assert!(one == two, "results differ between 1 and 2 threads");
}

/// A chain of point masses (particles, with springs between neighbours for the water's
/// stiffness, sound speed c) stands on a massive face that moves up and back down,
/// z_f = A (1 - cos W t), slowly against the chain's lowest mode. Tied at its foot, the
/// chain follows the face up (compression) and back down (tension, the face decelerating
/// the chain on the way up and pulling it on the way down); on a penalty contact instead
/// it leaves the face at the first deceleration and flies off.
#[test]
fn a_moving_face_drags_a_tied_chain_through_compression_and_tension() {
    let (n, dx, c, m) = (20, 0.01, 50.0, 0.1);
    let k_w = m * c * c / (dx * dx);
    let (amp, period) = (0.001, 0.1);
    let w = 2.0 * std::f64::consts::PI / period;
    let face = |t: f64| (amp * (1.0 - (w * t).cos()), amp * w * (w * t).sin());
    // tied or penalty contact, at the same stiffness k = m (c/t)^2, t = dx/2
    let run = |tied: bool| {
        let mut s = MasterSurface::new(vec![DVec2::new(-1.0, 0.0), DVec2::new(1.0, 0.0)], vec![[0, 1, 0]]);
        let mut x: Vec<DVec2> = (0..n).map(|j| DVec2::new(0.0, (j as f64 + 0.5) * dx)).collect();
        let mut v = vec![DVec2::ZERO; n];
        let (mass, ids): (Vec<f64>, Vec<u32>) = ((0..n).map(|_| m).collect(), (0..n as u32).collect());
        let mut tc = TiedContact::new(TiedParams { thickness: 0.5 * dx, ..TiedParams::default() }, c);
        let mut pc = Contact::new(ContactParams { thickness: 0.5 * dx, ..ContactParams::default() }, c);
        assert_eq!(tc.tie(Slaves { pos: &x, vel: &v, mass: &mass }, &ids, &s, dx), 1, "the foot alone");
        let dt = 0.5 * tc.stable_dt();
        let (mut t, mut f_min, mut f_max, mut err_max) = (0.0, 0.0f64, 0.0f64, 0.0f64);
        let mut f = vec![DVec2::ZERO; n];
        while t < period {
            let (zf, vf) = face(t);
            for a in 0..2 {
                (s.nodes[a].y, s.node_vel[a].y) = (zf, vf);
            }
            f.iter_mut().for_each(|fi| *fi = DVec2::ZERO);
            let sl = Slaves { pos: &x, vel: &v, mass: &mass };
            if tied {
                tc.apply(sl, &ids, &mut s, &mut f);
            } else {
                pc.apply(sl, &ids, &mut s, &mut f);
            }
            (f_min, f_max) = (f_min.min(f[0].y), f_max.max(f[0].y));
            for j in 0..n - 1 {
                let fs = k_w * (x[j + 1].y - x[j].y - dx);
                f[j].y += fs;
                f[j + 1].y -= fs;
            }
            for j in 0..n {
                v[j] += f[j] * (dt / m);
                x[j] += v[j] * dt;
            }
            t += dt;
            let mean = x.iter().enumerate().map(|(j, xj)| xj.y - (j as f64 + 0.5) * dx).sum::<f64>() / n as f64;
            err_max = err_max.max((mean - face(t).0).abs());
        }
        let mean = x.iter().enumerate().map(|(j, xj)| xj.y - (j as f64 + 0.5) * dx).sum::<f64>() / n as f64;
        (mean, f_min, f_max, err_max)
    };
    // the force the face needs to move the chain's mass with it: n m A W^2
    let f_ref = n as f64 * m * amp * w * w;
    let (mean, f_min, f_max, err) = run(true);
    assert!(err < 0.1 * amp, "the chain follows the face within {err} m (A = {amp} m)");
    assert!(mean.abs() < 0.1 * amp, "and is back at the start: {mean} m");
    assert!(f_max > 0.9 * f_ref && f_min < -0.9 * f_ref, "push {f_max} N, pull {f_min} N against {f_ref} N");
    let (mean, f_min, _, _) = run(false);
    assert!(f_min >= 0.0, "penalty contact only pushes");
    assert!(mean > 2.0 * amp, "and the chain flies off: {mean} m");
}
