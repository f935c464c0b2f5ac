//! Rigid bodies in 2D (Frame2d) and 3D (Model): free fall at g, angular acceleration
//! M / I, attached elements, energy balance, contact facets (outward normals, half
//! thickness 0) and the Structure trait's surface.

use ditch_fe::mesh::{PlateMesh, RigidBoxMesh, RigidRectangleMesh};
use ditch_fe::{BeamKind, BeamSection2d, ContactFaces, Frame2d, Frame2dBuilder, Model, ModelBuilder, dof2};
use ditch_math::{DVec2, DVec3, Segment};

const G: f64 = -9.81;

fn rectangle(mass: f64) -> (Frame2d, Vec<usize>) {
    let mut b = Frame2dBuilder::new();
    let r = RigidRectangleMesh { nx: 3, nz: 2, size: [0.6, 0.2], origin: [1.0, 2.0], mass, inertia: None };
    let (body, ids) = r.add_to(&mut b).unwrap();
    assert_eq!(body, 0);
    (b.build().unwrap(), ids)
}

fn rigid_box(mass: f64) -> (Model, Vec<usize>) {
    let mut b = ModelBuilder::new();
    let r = RigidBoxMesh { nx: 2, ny: 3, nz: 1, size: [0.4, 0.6, 0.2], origin: [0.0, 0.0, 1.0], mass, inertia: None };
    let (_, ids) = r.add_to(&mut b).unwrap();
    (b.build().unwrap(), ids)
}

#[test]
fn free_rigid_rectangle_falls_at_g_2d() {
    let (mut f, ids) = rectangle(3.0);
    assert!((f.rigid_body_centre(0) - DVec2::new(1.3, 2.1)).length() < 1e-14);
    // uniform solid rectangle: I = m (a^2 + c^2) / 12
    assert!((f.rigid_body_inertia(0) / (3.0 * (0.36 + 0.04) / 12.0) - 1.0).abs() < 1e-12);
    let total: f64 = ids.iter().map(|&n| f.mass(n)).sum();
    assert!((total - 3.0).abs() < 1e-12, "node masses are shares of the body's: {total}");
    ditch_fe::Dynamics::set_gravity(&mut f, DVec2::new(0.0, G));
    let (c0, dt, n) = (f.rigid_body_centre(0), 1e-3, 500);
    for _ in 0..n {
        f.clear_forces();
        f.step(dt).unwrap();
    }
    let t = f.time();
    // leap-frog from rest with its half kick at the start: exactly x = x0 + g t^2 / 2,
    // and v(n+1/2) = g (t - dt/2), the velocity at the half step
    let want = c0 + DVec2::new(0.0, G) * (0.5 * t * t);
    let (c, v) = (f.rigid_body_centre(0), f.rigid_body_velocity(0));
    println!("2D rigid free fall: centre error {:e} m, velocity {v:?}", (c - want).length());
    assert!((c - want).length() < 1e-12);
    assert!((v - DVec2::new(0.0, G * (t - 0.5 * dt))).length() < 1e-12);
    assert!(ids.iter().all(|&i| (f.velocity(i) - v).length() < 1e-9));
    assert!(f.rigid_body_angle(0).abs() < 1e-15 && f.rigid_body_angular_velocity(0) == 0.0);
    let e = f.energies();
    assert!(e.balance().abs() < 1e-9 * e.external_work, "{e:?}");
    assert!(e.external_work > 0.0 && e.internal == 0.0);
}

#[test]
fn moment_gives_angular_acceleration_2d() {
    let (mut f, ids) = rectangle(2.0);
    let j = f.rigid_body_inertia(0);
    let c = f.rigid_body_centre(0);
    // a couple on two opposite corners: (1.0, 2.2) upper left, (1.6, 2.0) lower right
    let (a, b) = (ids[0], ids[5]);
    assert_eq!((f.position(a), f.position(b)), (DVec2::new(1.0, 2.2), DVec2::new(1.6, 2.0)));
    let p = DVec2::new(0.0, 5.0);
    let m = (f.position(a) - c).perp_dot(-p) + (f.position(b) - c).perp_dot(p);
    let dt = 1e-4;
    f.clear_forces();
    f.add_force(a, -p);
    f.add_force(b, p);
    f.step(dt).unwrap();
    let (fr, mr) = f.rigid_body_force(0);
    println!("2D couple: M = {m} N m, body force {fr:?}, moment {mr}, w {}", f.rigid_body_angular_velocity(0));
    assert!(fr.length() < 1e-15 && (mr - m).abs() < 1e-14);
    assert!((f.rigid_body_angular_velocity(0) - m / j * 0.5 * dt).abs() < 1e-14);
    // keep the couple turning with the body (a torque M): w = M (t - dt/2) / I, angle = M t^2 / (2 I)
    for _ in 1..2000 {
        f.clear_forces();
        let ra = f.position(a) - f.rigid_body_centre(0);
        let pa = ra.perp() * (m / (2.0 * ra.length_squared()));
        f.add_force(a, pa);
        f.add_force(b, -pa);
        f.step(dt).unwrap();
    }
    let t = f.time();
    let alpha = m / j;
    let (w, th) = (f.rigid_body_angular_velocity(0), f.rigid_body_angle(0));
    let (w_want, th_want) = (alpha * (t - 0.5 * dt), 0.5 * alpha * t * t);
    println!("2D torque: w {w} vs {w_want}, angle {th} vs {th_want}");
    assert!((w / w_want - 1.0).abs() < 1e-9);
    assert!((th / th_want - 1.0).abs() < 1e-9);
    assert!((f.rigid_body_centre(0) - c).length() < 1e-12);
    // the shape is kept
    let d = (f.position(a) - f.position(b)).length();
    assert!((d - (0.36f64 + 0.04).sqrt()).abs() < 1e-12);
    let e = f.energies();
    println!("2D torque energies: {e:?}");
    assert!(e.balance().abs() < 1e-9 * e.kinetic);
}

/// A plate strip cantilevered from a rigid block (rotation and x fixed) whose vertical
/// velocity is `shake(t)`, or (`clamped`) from a fixed node; under gravity. Returns
/// the model and the tip node.
fn strip_on_block(shake: impl Fn(f64) -> f64, clamped: bool, steps: usize) -> (Frame2d, usize) {
    let mut b = Frame2dBuilder::new();
    let r = RigidRectangleMesh { nx: 2, nz: 2, size: [0.2, 0.2], origin: [-0.2, -0.1], mass: 5.0, inertia: None };
    let (body, ids) = r.add_to(&mut b).unwrap();
    let s = b.add_section(BeamSection2d {
        thickness: 0.005,
        width: 1.0,
        integration_points: 3,
        material: "al2024_t3_elastic".into(),
        kind: BeamKind::PlateStrip,
    });
    let tip = b.add_node(DVec2::new(0.5, 0.0));
    let mid = b.add_node(DVec2::new(0.25, 0.0));
    // ids[3] is the middle of the block's right side, (0, 0)
    let root = if clamped { b.add_node(DVec2::ZERO) } else { ids[3] };
    b.add_beam([root, mid], s);
    b.add_beam([mid, tip], s);
    let mut f = b.build().unwrap();
    assert_eq!(f.position(root), DVec2::ZERO);
    f.fix_rigid_body(body, dof2::R);
    f.prescribe_rigid_velocity(body, 0, 0.0);
    if clamped {
        f.fix(root, dof2::ALL);
    }
    f.set_gravity(DVec2::new(0.0, G));
    let dt = 0.9 * f.stable_dt();
    for _ in 0..steps {
        f.clear_forces();
        f.prescribe_rigid_velocity(body, 1, shake(f.time()));
        f.step(dt).unwrap();
    }
    (f, tip)
}

#[test]
fn rigid_body_with_attached_beam_keeps_energy_balance_2d() {
    // a block held still carries the strip exactly as a clamp does
    let (held, tip) = strip_on_block(|_| 0.0, false, 3000);
    let (clamp, ctip) = strip_on_block(|_| 0.0, true, 3000);
    println!("strip on a held block: tip {:?}, clamped {:?}", held.displacement(tip), clamp.displacement(ctip));
    assert_eq!(held.displacement(tip), clamp.displacement(ctip));
    assert_eq!(held.energies().internal, clamp.energies().internal);
    // a shaken block: the work of gravity and of the block's constraint reactions goes
    // into the strip's strain and the kinetic energy (O(dt^2) balance)
    let (f, tip) = strip_on_block(|t| 0.5 * (2.0 * std::f64::consts::PI * 20.0 * t).sin(), false, 4000);
    let e = f.energies();
    let rel = e.balance().abs() / e.external_work.abs();
    println!("strip on a shaken block: {e:?}, tip {:?}, relative balance {rel:e}", f.displacement(tip));
    assert!(e.internal > 0.1 && e.kinetic > 0.0);
    assert!(rel < 1e-6);
    // the strip pulls on the block
    assert!(f.rigid_body_force(0).0.length() > 0.0);
    assert_eq!(f.rigid_body_angle(0), 0.0);
}

#[test]
fn polyline_facets_have_outward_normals_and_zero_half_thickness_2d() {
    let mut b = Frame2dBuilder::new();
    let s = b.add_section(BeamSection2d {
        thickness: 0.004,
        width: 1.0,
        integration_points: 3,
        material: "steel".into(),
        kind: BeamKind::PlateStrip,
    });
    b.add_line(DVec2::new(0.0, 1.0), DVec2::new(1.0, 1.0), 4, s);
    // a wedge, clockwise: apex down
    let wedge = [DVec2::new(-0.5, 0.3), DVec2::new(0.5, 0.3), DVec2::new(0.0, 0.0)];
    let (body, _) = b.add_rigid_polyline(&wedge, true, 10.0, None).unwrap();
    // an open line: I = m L^2 / 12 about its middle
    let (line, _) = b.add_rigid_polyline(&[DVec2::new(3.0, 0.0), DVec2::new(5.0, 0.0)], false, 6.0, None).unwrap();
    let f = b.build().unwrap();
    assert_eq!(f.n_rigid_bodies(), 2);
    assert!((f.rigid_body_centre(body) - DVec2::new(0.0, 0.2)).length() < 1e-15);
    // triangle about its centroid: m (a^2 + b^2 + c^2) / 36
    let sides: f64 = [1.0, 0.25 + 0.09, 0.25 + 0.09].iter().sum();
    assert!((f.rigid_body_inertia(body) / (10.0 * sides / 36.0) - 1.0).abs() < 1e-12);
    assert!((f.rigid_body_inertia(line) - 6.0 * 4.0 / 12.0).abs() < 1e-12);
    let facets = f.surface();
    let half = f.surface_half_thickness();
    assert_eq!((facets.len(), half.len()), (4 + 3 + 1, 8));
    assert!(half[..4].iter().all(|&h| h == 0.002) && half[4..].iter().all(|&h| h == 0.0));
    let c = f.rigid_body_centre(body);
    for fc in &facets[4..7] {
        let s = Segment::new(f.position(fc[0]), f.position(fc[1]));
        assert!((0.5 * (s.a + s.b) - c).dot(s.normal()) > 0.0, "outward normal");
    }
    // bad input names the cause
    let mut b = Frame2dBuilder::new();
    let e = b.add_rigid_polyline(&[DVec2::ZERO, DVec2::X, DVec2::X * 2.0], true, 1.0, None).unwrap_err();
    assert!(e.to_string().contains("no area"), "{e}");
}

#[test]
fn free_rigid_box_falls_at_g_3d() {
    let (mut m, ids) = rigid_box(4.0);
    let (c0, _, _, _) = m.rigid_body_state(0);
    assert!((c0 - DVec3::new(0.2, 0.3, 1.1)).length() < 1e-15);
    let total: f64 = ids.iter().map(|&n| m.mass(n)).sum();
    assert!((total - 4.0).abs() < 1e-12 && (m.total_mass() - 4.0).abs() < 1e-12);
    ditch_fe::Dynamics::set_gravity(&mut m, DVec3::new(0.0, 0.0, G));
    let dt = 1e-3;
    for _ in 0..500 {
        m.clear_forces();
        m.step(dt).unwrap();
    }
    let t = m.time();
    let (c, _, v, w) = m.rigid_body_state(0);
    let want = c0 + DVec3::new(0.0, 0.0, G) * (0.5 * t * t);
    println!("3D rigid box free fall: centre error {:e} m", (c - want).length());
    assert!((c - want).length() < 1e-12 && (v - DVec3::new(0.0, 0.0, G * (t - 0.5 * dt))).length() < 1e-12);
    assert_eq!(w, DVec3::ZERO);
    let e = m.energies();
    assert!(e.balance().abs() < 1e-9 * e.external_work, "{e:?}");
}

#[test]
fn moment_gives_angular_acceleration_3d() {
    let (mut m, _) = rigid_box(4.0);
    let (c, _, _, _) = m.rigid_body_state(0);
    let izz = 4.0 * (0.4f64.powi(2) + 0.6f64.powi(2)) / 12.0;
    // forces +-y at the two bottom corners x = 0 and x = 0.4 of the edge y = 0
    let find = |p: DVec3| (0..m.n_nodes()).find(|&i| (m.position(i) - p).length() < 1e-12).unwrap();
    let (a, b) = (find(DVec3::new(0.0, 0.0, 1.0)), find(DVec3::new(0.4, 0.0, 1.0)));
    let p = DVec3::new(0.0, 3.0, 0.0);
    let mz = ((m.position(a) - c).cross(-p) + (m.position(b) - c).cross(p)).z;
    let dt = 1e-4;
    m.add_force(a, -p);
    m.add_force(b, p);
    m.step(dt).unwrap();
    let (_, _, v, w) = m.rigid_body_state(0);
    let (fr, mr) = m.rigid_body_force(0);
    println!("3D couple: M_z = {mz}, w = {w:?} vs {}", mz / izz * 0.5 * dt);
    assert!(fr.length() < 1e-15 && (mr - DVec3::new(0.0, 0.0, mz)).length() < 1e-14);
    assert!(v.length() < 1e-15);
    assert!((w - DVec3::new(0.0, 0.0, mz / izz * 0.5 * dt)).length() < 1e-14);
    for _ in 1..100 {
        m.step(dt).unwrap();
    }
    let e = m.energies();
    assert!(e.kinetic > 0.0 && e.balance().abs() < 1e-6 * e.kinetic, "{e:?}");
}

#[test]
fn rigid_box_faces_point_outwards_3d() {
    let (m, _) = rigid_box(1.0);
    let faces = m.outer_faces();
    assert_eq!(faces.len(), 2 * (2 * 3 + 3 + 2));
    assert!(m.outer_faces_half_thickness().iter().all(|&h| h == 0.0));
    let (c, _, _, _) = m.rigid_body_state(0);
    for f in &faces {
        let x = f.map(|i| m.position(i));
        let n = (x[2] - x[0]).cross(x[3] - x[1]);
        let mid = (x[0] + x[1] + x[2] + x[3]) * 0.25;
        assert!(n.dot(mid - c) > 0.0, "{f:?}");
        assert!((n.length() - 2.0 * 0.2 * 0.2).abs() < 1e-12, "quads of 0.2 x 0.2: |d1 x d2| = 2 A");
    }
    // shells next to a rigid box: shell facets first with half their thickness
    let mut b = PlateMesh { nx: 2, ny: 2, ..Default::default() }.builder(0.01, 3, "steel").unwrap();
    RigidBoxMesh { origin: [0.0, 0.0, 2.0], ..Default::default() }.add_to(&mut b).unwrap();
    let m = b.build().unwrap();
    let h = ContactFaces::surface_half_thickness(&m);
    assert_eq!((h.len(), m.surface().len()), (4 + 96, 4 + 96));
    assert!(h[..4].iter().all(|&x| x == 0.005) && h[4..].iter().all(|&x| x == 0.0));
    // a facet must use nodes of its body
    let mut b = ModelBuilder::new();
    RigidBoxMesh::default().add_to(&mut b).unwrap();
    b.add_rigid_face(0, [0, 1, 2, 400]);
    assert!(b.build().unwrap_err().to_string().contains("not a node of rigid body 0"));
}
