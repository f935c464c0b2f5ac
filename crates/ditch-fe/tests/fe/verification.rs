//! Verification of ditch-fe against exact and analytic answers (issue 3).
//! Heavy variants are `#[ignore]`d; run them with `cargo test -p ditch-fe -- --ignored`.

use ditch_fe::mesh::{BoxMesh, PlateMesh};
use ditch_fe::{
    BeamKind, BeamSection2d, FeError, Frame2dBuilder, Hardening, Hourglass, Material, Model, ModelBuilder,
    ShellSection, dof, dof2, implicit,
};
use ditch_math::{DMat3, DVec2, DVec3};

fn plate_material() -> Material {
    Material::elastic("plate", 2700.0, 70e9, 0.3)
}

/// The MacNeal-Harder membrane patch (0.24 x 0.12, four interior nodes).
fn patch() -> (ModelBuilder, Vec<usize>) {
    let mut b = ModelBuilder::new();
    b.add_material(plate_material());
    let s = b.add_shell_section(ShellSection {
        thickness: 0.001,
        integration_points: 2,
        material: "plate".into(),
        hourglass: Hourglass::Stiffness(0.05),
    });
    let p =
        [(0.0, 0.0), (0.24, 0.0), (0.24, 0.12), (0.0, 0.12), (0.04, 0.02), (0.18, 0.03), (0.16, 0.08), (0.08, 0.08)];
    for (x, y) in p {
        b.add_node(DVec3::new(x, y, 0.0));
    }
    for q in [[0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7], [4, 5, 6, 7]] {
        b.add_shell(q, s);
    }
    (b, vec![4, 5, 6, 7])
}

fn global_stress(m: &Model, e: usize, k: usize) -> DMat3 {
    let [e1, e2, _] = m.shell_frame(e).unwrap();
    let s = m.shell_stress(e, k);
    let r = DMat3::from_cols(e1, e2, DVec3::Z);
    let sl = DMat3::from_cols(DVec3::new(s[0], s[2], 0.0), DVec3::new(s[2], s[1], 0.0), DVec3::ZERO);
    r * sl * r.transpose()
}

/// Drive every node of `m` with the linear velocity field v = L x, L symmetric (a pure
/// strain rate: 1, -0.3 and 0.5 per second in xx, yy, xy), rotations held, for two steps
/// of the returned dt.
fn strain_at_rate(m: &mut Model) -> f64 {
    let l = DMat3::from_cols(DVec3::new(1.0, 0.5, 0.0), DVec3::new(0.5, -0.3, 0.0), DVec3::ZERO);
    let dt = 1e-11;
    for n in 0..m.n_nodes() {
        let v = l * m.position(n);
        for d in 0..3 {
            m.prescribe_velocity(n, d, v[d]).unwrap();
            m.prescribe_velocity(n, d + 3, 0.0).unwrap();
        }
    }
    m.step(dt).unwrap();
    m.step(dt).unwrap();
    dt
}

#[test]
fn membrane_patch_test_explicit() {
    let (b, interior) = patch();
    let mut m = b.build().unwrap();
    let dt = strain_at_rate(&mut m);
    let mat = plate_material();
    let c11 = mat.young / (1.0 - 0.09);
    let (exx, eyy, exy) = (dt * 1.0, dt * -0.3, dt * 0.5);
    let sxx = c11 * (exx + 0.3 * eyy);
    let syy = c11 * (eyy + 0.3 * exx);
    let sxy = mat.shear_modulus() * 2.0 * exy;
    let scale = sxx.abs().max(syy.abs()).max(sxy.abs());
    let mut err: f64 = 0.0;
    for e in 0..m.n_shells() {
        for k in 0..2 {
            let s = global_stress(&m, e, k);
            err = err.max((s.x_axis.x - sxx).abs()).max((s.y_axis.y - syy).abs()).max((s.y_axis.x - sxy).abs());
        }
    }
    let err = err / scale;
    println!("membrane patch (explicit): max relative stress error {err:e}");
    assert!(err < 1e-10, "{err}");
    // interior nodes: internal forces vanish
    let fscale = scale * 0.001 * 0.1;
    for &n in &interior {
        let f = m.internal_forces()[n].length() / fscale;
        assert!(f < 1e-10, "node {n}: {f}");
    }
}

#[test]
fn membrane_patch_test_static_reference() {
    let (b, _) = patch();
    let mut m = b.build().unwrap();
    for n in 0..m.n_nodes() {
        m.fix(n, dof::Z | dof::ROT);
    }
    m.fix(0, dof::X | dof::Y);
    m.fix(1, dof::Y);
    // boundary tractions of a uniform stress (sx, sy, txy) on the 0.24 x 0.12 rectangle
    let (sx, sy, txy) = (1e6, -0.4e6, 0.3e6);
    let t = 0.001;
    let edges = [
        ([0usize, 1usize], DVec3::new(0.0, -1.0, 0.0)),
        ([1, 2], DVec3::X),
        ([2, 3], DVec3::Y),
        ([3, 0], DVec3::new(-1.0, 0.0, 0.0)),
    ];
    for (ed, nrm) in edges {
        let len = (m.position(ed[1]) - m.position(ed[0])).length();
        let tr = DVec3::new(sx * nrm.x + txy * nrm.y, txy * nrm.x + sy * nrm.y, 0.0);
        for n in ed {
            m.add_force(n, tr * (0.5 * len * t));
        }
    }
    let u = implicit::static_solve(&m).unwrap();
    let mat = plate_material();
    let (e, nu, g) = (mat.young, mat.poisson, mat.shear_modulus());
    let exx = (sx - nu * sy) / e;
    let eyy = (sy - nu * sx) / e;
    let gxy = txy / g;
    let mut err: f64 = 0.0;
    for n in 0..m.n_nodes() {
        let p = m.position(n);
        let ux = exx * p.x + gxy * p.y;
        let uy = eyy * p.y;
        err = err.max((u[n].0.x - ux).abs()).max((u[n].0.y - uy).abs());
    }
    let err = err / (exx.abs() * 0.24);
    println!("membrane patch (faer static): max relative displacement error {err:e}");
    assert!(err < 1e-10, "{err}");
}

#[test]
fn rigid_rotation_90_degrees_gives_no_strain() {
    // a warped-free but irregular 3 x 2 shell mesh in a tilted plane
    let mesh = PlateMesh { nx: 3, ny: 2, lx: 0.3, ly: 0.2, ..Default::default() };
    let mut b = ModelBuilder::new();
    b.add_material(plate_material());
    let s = b.add_shell_section(ShellSection {
        thickness: 0.002,
        integration_points: 3,
        material: "plate".into(),
        hourglass: Hourglass::Stiffness(0.1),
    });
    let tilt = DMat3::from_rotation_x(0.3);
    let shift = |i, j| if (i, j) == (1, 1) { DVec3::new(0.017, -0.011, 0.0) } else { DVec3::ZERO };
    mesh.add_placed(&mut b, s, false, |i, j, p| tilt * (p + shift(i, j))).unwrap();
    let mut m = b.build().unwrap();
    let x0: Vec<DVec3> = m.positions().to_vec();
    let axis = DVec3::new(0.2, 1.0, 0.4).normalize();
    let c = DVec3::new(0.1, 0.05, 0.02);
    let nsteps = 2000;
    let dth = std::f64::consts::FRAC_PI_2 / nsteps as f64;
    let dt = 1e-6;
    let r = DMat3::from_axis_angle(axis, dth);
    let w = axis * (2.0 * (0.5 * dth).tan() / dt);
    for _ in 0..nsteps {
        for n in 0..m.n_nodes() {
            let v = (r * (m.position(n) - c) - (m.position(n) - c)) / dt;
            for d in 0..3 {
                m.prescribe_velocity(n, d, v[d]).unwrap();
                m.prescribe_velocity(n, d + 3, w[d]).unwrap();
            }
        }
        m.step(dt).unwrap();
    }
    let rot = DMat3::from_axis_angle(axis, std::f64::consts::FRAC_PI_2);
    let pos_err = (0..m.n_nodes()).map(|n| (m.position(n) - (c + rot * (x0[n] - c))).length()).fold(0.0, f64::max);
    m.step(dt).unwrap(); // stress update of the last increment
    let mat = plate_material();
    let mut worst: f64 = 0.0;
    for e in 0..m.n_shells() {
        for k in 0..3 {
            for s in m.shell_stress(e, k) {
                worst = worst.max(s.abs() / mat.young);
            }
        }
        for s in m.shell_transverse_shear(e) {
            worst = worst.max(s.abs() / mat.young);
        }
    }
    println!("rigid rotation 90 deg: max strain {worst:e}, position error {pos_err:e} m");
    assert!(worst < 1e-10, "{worst}");
    assert!(pos_err < 1e-12);
}

#[test]
fn beam_elastic_plastic_collapse_moment() {
    // a strip bent by end moments beyond yield approaches the plastic moment M_p = s_y b t^2 / 4
    let mut b = Frame2dBuilder::new();
    b.add_material(Material::j2("pp", 7850.0, 210e9, 0.3, Hardening::Linear { yield_stress: 250e6, modulus: 0.0 }));
    let s = b.add_section(BeamSection2d {
        thickness: 0.01,
        width: 0.01,
        integration_points: 5,
        material: "pp".into(),
        kind: BeamKind::Beam,
    });
    let ids = b.add_line(DVec2::ZERO, DVec2::new(0.2, 0.0), 4, s);
    let mut f = b.build().unwrap();
    f.fix(ids[0], dof2::ALL);
    let tip = *ids.last().unwrap();
    f.prescribe_velocity(tip, 2, 0.5).unwrap(); // rotate the tip
    f.set_damping(200.0);
    let dt = 0.9 * f.stable_dt();
    let mut mmax: f64 = 0.0;
    for _ in 0..20000 {
        f.clear_forces();
        f.step(dt).unwrap();
        mmax = mmax.max(f.section_forces(0)[2].abs());
    }
    let my = 250e6 * 0.01 * 0.01f64.powi(2) / 6.0;
    let mp = 1.5 * my;
    println!("elastic-plastic beam: max |M| = {:.3} N m, M_y = {my:.3}, M_p = {mp:.3} (5 Gauss fibres)", mmax);
    assert!(mmax > 1.2 * my && mmax <= mp * 1.001);
}

#[test]
fn bad_input_errors_name_the_culprit() {
    // unknown material
    let e = PlateMesh { nx: 2, ny: 2, ..Default::default() }.builder(0.01, 3, "cheese").unwrap().build().unwrap_err();
    assert!(matches!(e, FeError::UnknownMaterial { .. }) && e.to_string().contains("cheese"), "{e}");
    // thickness <= 0
    let e = PlateMesh { nx: 2, ny: 2, ..Default::default() }.builder(0.0, 3, "steel").unwrap().build().unwrap_err();
    assert!(matches!(e, FeError::BadSection { element: 0, .. }), "{e}");
    // inverted element (clockwise)
    let mut b = ModelBuilder::new();
    let s = b.add_shell_section(ShellSection {
        thickness: 0.01,
        integration_points: 3,
        material: "steel".into(),
        hourglass: Hourglass::default(),
    });
    for p in [(0., 0.), (1., 0.), (1., 1.), (0., 1.), (2., 0.), (2., 1.)] {
        b.add_node(DVec3::new(p.0, p.1, 0.0));
    }
    b.add_shell([0, 1, 2, 3], s);
    b.add_shell([1, 5, 2, 4], s); // bow-tie
    let e = b.clone().build().unwrap_err();
    assert!(matches!(e, FeError::BadElement { element: 1, .. }), "{e}");
    // node used by no element
    let mut b = ModelBuilder::new();
    let s = b.add_shell_section(ShellSection {
        thickness: 0.01,
        integration_points: 3,
        material: "steel".into(),
        hourglass: Hourglass::default(),
    });
    for p in [(0., 0.), (1., 0.), (1., 1.), (0., 1.), (5., 5.)] {
        b.add_node(DVec3::new(p.0, p.1, 0.0));
    }
    b.add_shell([0, 1, 2, 3], s);
    let e = b.build().unwrap_err();
    assert_eq!(e, FeError::UnusedNode { node: 4 });
    // stable dt below a floor
    let mut m = PlateMesh { nx: 2, ny: 2, ..Default::default() }.builder(0.01, 3, "steel").unwrap().build().unwrap();
    m.set_dt_floor(1.0);
    let e = m.step(1e-6).unwrap_err();
    assert!(matches!(e, FeError::TimeStepBelowFloor { .. }), "{e}");
    assert!(e.to_string().contains("element"));
}

#[test]
fn element_inverting_mid_run_reports_element_and_step() {
    let mut m = PlateMesh { nx: 2, ny: 1, lx: 2.0, ly: 1.0, ..Default::default() }
        .builder(0.01, 3, "steel")
        .unwrap()
        .build()
        .unwrap();
    // crush node 1 (bottom middle) through the element at high speed
    let mesh = PlateMesh { nx: 2, ny: 1, lx: 2.0, ly: 1.0, ..Default::default() };
    let n = mesh.node(1, 1);
    m.prescribe_velocity(n, 1, -2e4).unwrap();
    let dt = 0.5 * m.stable_dt();
    let mut err = None;
    for _ in 0..10000 {
        if let Err(e) = m.step(dt) {
            err = Some(e);
            break;
        }
    }
    let e = err.expect("the element must invert");
    println!("{e}");
    assert!(matches!(e, FeError::ElementInverted { step, .. } if step > 0));
    // the model is left in the last configuration where every element was valid
    assert!((0..m.n_shells()).all(|e| m.shell_frame(e).is_some()));
}

fn box_model(material: Material, perturb: bool) -> (Model, BoxMesh) {
    let bm = BoxMesh { nx: 2, ny: 2, nz: 2, size: [0.2, 0.3, 0.25], origin: [0.0; 3] };
    let mut b = ModelBuilder::new();
    let name = material.name.clone();
    b.add_material(material);
    let s = b.add_solid_section(&name, Hourglass::Stiffness(0.05));
    // perturbed: the centre node moved, irregular hexes
    let shift = DVec3::new(0.013, -0.021, 0.017);
    bm.add_placed(&mut b, s, |ijk, p| if perturb && ijk == [1, 1, 1] { p + shift } else { p }).unwrap();
    (b.build().unwrap(), bm)
}

#[test]
fn a_j2_material_on_a_hex_is_refused_naming_the_hex() {
    let bm = BoxMesh { nx: 1, ny: 1, nz: 1, size: [0.1; 3], origin: [0.0; 3] };
    let mut b = ModelBuilder::new();
    b.add_material(Material::j2("alu", 2780.0, 73e9, 0.33, Hardening::Linear { yield_stress: 300e6, modulus: 1e9 }));
    let s = b.add_solid_section("alu", Hourglass::Stiffness(0.05));
    bm.add_placed(&mut b, s, |_, p| p).unwrap();
    let e = b.build().unwrap_err();
    assert!(matches!(e, FeError::BadSection { element: 0, .. }), "{e}");
    assert!(e.to_string().contains("`alu` is J2"), "{e}");
}

#[test]
fn hex_patch_test_explicit() {
    let (mut m, bm) = box_model(Material::elastic("solid", 7850.0, 210e9, 0.3), true);
    let l = DMat3::from_cols(DVec3::new(1.0, 0.2, -0.1), DVec3::new(0.2, -0.5, 0.3), DVec3::new(-0.1, 0.3, 0.7));
    let dt = 1e-11;
    for n in 0..m.n_nodes() {
        let v = l * m.position(n);
        for d in 0..3 {
            m.prescribe_velocity(n, d, v[d]).unwrap();
        }
    }
    m.step(dt).unwrap();
    m.step(dt).unwrap();
    let mat = Material::elastic("solid", 7850.0, 210e9, 0.3);
    let (g, k) = (mat.shear_modulus(), mat.bulk_modulus());
    let lam = k - 2.0 * g / 3.0;
    let tr = (1.0 - 0.5 + 0.7) * dt;
    let want = [
        lam * tr + 2.0 * g * dt,
        lam * tr - 2.0 * g * 0.5 * dt,
        lam * tr + 2.0 * g * 0.7 * dt,
        2.0 * g * 0.2 * dt,
        2.0 * g * 0.3 * dt,
        -2.0 * g * 0.1 * dt,
    ];
    let scale = want.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let mut err: f64 = 0.0;
    for h in 0..m.n_hexes() {
        let s = m.hex_stress(h);
        for i in 0..6 {
            err = err.max((s[i] - want[i]).abs() / scale);
        }
    }
    let c = bm.node(1, 1, 1);
    let f = m.internal_forces()[c].length() / (scale * 0.01);
    println!("hex patch test: stress error {err:e}, interior node force {f:e}");
    assert!(err < 1e-10 && f < 1e-10);
}

#[test]
fn hex_static_reference_uniaxial() {
    let mat = Material::elastic("solid", 7850.0, 210e9, 0.3);
    let (mut m, bm) = box_model(mat.clone(), false);
    // symmetry planes x = 0, y = 0, z = 0; traction p on z = 0.25
    for k in 0..=2 {
        for j in 0..=2 {
            for i in 0..=2 {
                let n = bm.node(i, j, k);
                if i == 0 {
                    m.fix(n, dof::X);
                }
                if j == 0 {
                    m.fix(n, dof::Y);
                }
                if k == 0 {
                    m.fix(n, dof::Z);
                }
            }
        }
    }
    let p = 1e6;
    let w = [0.25, 0.5, 0.25];
    for j in 0..=2 {
        for i in 0..=2 {
            m.add_force(bm.node(i, j, 2), DVec3::new(0.0, 0.0, p * 0.2 * 0.3 * w[i] * w[j]));
        }
    }
    let u = implicit::static_solve(&m).unwrap();
    let top = u[bm.node(2, 2, 2)].0;
    let ez = p / mat.young;
    let err = ((top.z - ez * 0.25) / (ez * 0.25)).abs().max(((top.x + mat.poisson * ez * 0.2) / (ez * 0.2)).abs());
    println!("hex faer static uniaxial: relative error {err:e}");
    assert!(err < 1e-10);
}

#[test]
fn hex_elastic_fluid_compression_pressure() {
    let water = Material::preset("water").unwrap();
    let (mut m, bm) = box_model(water.clone(), false);
    // uniaxial compression along z at constant rate; lateral faces fixed
    let rate = -1.0; // 1/s
    for k in 0..=2 {
        for j in 0..=2 {
            for i in 0..=2 {
                let n = bm.node(i, j, k);
                let z = m.position(n).z;
                m.fix(n, dof::X | dof::Y);
                m.prescribe_velocity(n, 2, rate * z).unwrap();
            }
        }
    }
    let dt = 0.5 * m.stable_dt();
    for _ in 0..200 {
        m.step(dt).unwrap();
    }
    // stress of the last pass used the velocities of step 199; the volume ratio at that pass
    let k = water.bulk_modulus();
    let s = m.hex_stress(0);
    let zt = m.position(bm.node(0, 0, 1)).z;
    let vol_ratio = zt / 0.125;
    let want = k * vol_ratio.ln();
    // stress update lags one step behind the positions: compare with the state one step back
    let lagged = k * (vol_ratio / (1.0 + rate * dt)).ln();
    println!("elastic fluid: s_zz = {:e}, K ln(V/V0) = {want:e} (lagged {lagged:e}), shear {:e}", s[2], s[3]);
    assert!((s[2] - lagged).abs() < 1e-3 * lagged.abs());
    assert!((s[0] - s[2]).abs() < 1e-12 * k && s[3].abs() < 1e-12 * k);
}

#[test]
fn spring_and_link_oscillators() {
    use ditch_fe::{LinkSpec, SpringSpec};
    // node 0 fixed, node 1 of mass 2 kg on a spring k = 800 N/m along x; node 2 on a
    // link ky = 200 N/m to node 0 (coincident): periods 2 pi sqrt(m/k)
    let mut b = ModelBuilder::new();
    let a = b.add_node(DVec3::ZERO);
    let n1 = b.add_node(DVec3::new(1.0, 0.0, 0.0));
    let n2 = b.add_node(DVec3::ZERO);
    for n in [a, n1, n2] {
        b.add_point_mass(n, 2.0, 0.1);
    }
    b.add_spring(SpringSpec { nodes: [a, n1], stiffness: 800.0, damping: 0.0 });
    b.add_link(LinkSpec {
        nodes: [a, n2],
        stiffness: [0.0, 200.0, 0.0],
        rotational_stiffness: [0.0, 0.0, 10.0],
        damping: [0.0; 3],
        rotational_damping: [0.0; 3],
    });
    let mut m = b.build().unwrap();
    m.fix(a, dof::ALL);
    m.set_velocity(n1, DVec3::new(0.1, 0.0, 0.0));
    m.set_velocity(n2, DVec3::new(0.0, 0.1, 0.0));
    m.set_angular_velocity(n2, DVec3::new(0.0, 0.0, 0.3));
    // leap-frog period error (w dt)^2 / 24: small steps for a 2e-3 check
    let dt = 0.02 * m.stable_dt();
    let (mut c1, mut c2) = (Vec::new(), Vec::new());
    let (mut p1, mut p2) = (0.0, 0.0);
    let e0 = m.energies().initial_kinetic;
    let mut drift: f64 = 0.0;
    for _ in 0..20000 {
        let t = m.time();
        m.step(dt).unwrap();
        let u1 = m.displacement(n1).x;
        let u2 = m.displacement(n2).y;
        if (u1 > 0.0) != (p1 > 0.0) && p1 != 0.0 {
            c1.push(t + dt * p1 / (p1 - u1));
        }
        if (u2 > 0.0) != (p2 > 0.0) && p2 != 0.0 {
            c2.push(t + dt * p2 / (p2 - u2));
        }
        p1 = u1;
        p2 = u2;
        drift = drift.max(m.energies().balance().abs() / e0);
    }
    let period = |c: &Vec<f64>| 2.0 * (c[c.len() - 1] - c[0]) / (c.len() - 1) as f64;
    let (t1, t2) = (period(&c1), period(&c2));
    let (e1, e2) =
        (2.0 * std::f64::consts::PI * (2.0f64 / 800.0).sqrt(), 2.0 * std::f64::consts::PI * (2.0f64 / 200.0).sqrt());
    println!("spring period {t1:.6} vs {e1:.6}; link period {t2:.6} vs {e2:.6}; energy drift {drift:e}");
    assert!((t1 / e1 - 1.0).abs() < 2e-3 && (t2 / e2 - 1.0).abs() < 2e-3);
    assert!(drift < 1e-3);
}

#[test]
fn rigid_body_free_fall_and_torque_free_spin() {
    use ditch_fe::RigidBodySpec;
    // a 3 x 2 steel plate made rigid, with an explicit asymmetric inertia tensor
    let mesh = PlateMesh { nx: 3, ny: 2, lx: 0.3, ly: 0.2, ..Default::default() };
    let b0 = mesh.builder(0.002, 3, "steel").unwrap();
    let mut b = b0.clone();
    b.add_rigid_body(RigidBodySpec {
        nodes: (0..mesh.n_nodes()).collect(),
        mass: Some(10.0),
        centre: None,
        inertia: Some([[0.5, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.4]]),
    });
    let mut m = b.build().unwrap();
    let g = DVec3::new(0.0, 0.0, -9.81);
    m.set_gravity(g);
    let w0 = DVec3::new(0.3, 2.0, 0.1); // near the intermediate axis: tumbling
    m.set_rigid_velocity(0, DVec3::new(1.0, 0.0, 0.0), w0);
    let (c0, _, _, _) = m.rigid_body_state(0);
    let dt = 1e-4;
    let i0 = DMat3::from_cols(DVec3::new(0.5, 0.0, 0.0), DVec3::new(0.0, 1.0, 0.0), DVec3::new(0.0, 0.0, 1.4));
    let h0 = i0 * w0;
    let ke_rot0 = 0.5 * w0.dot(i0 * w0);
    let mut worst_shape: f64 = 0.0;
    let x0: Vec<DVec3> = m.positions().to_vec();
    for _ in 0..10000 {
        m.step(dt).unwrap();
        // shape preserved
        let d0 = (x0[0] - x0[11]).length();
        let d = (m.position(0) - m.position(11)).length();
        worst_shape = worst_shape.max((d - d0).abs());
    }
    let (c, r, v, w) = m.rigid_body_state(0);
    let t = m.time();
    // centre: x = c0 + v0 t + g t^2 / 2, exact for constant g (the leap-frog puts v at
    // half steps and starts with half a kick)
    let want = c0 + DVec3::new(1.0, 0.0, 0.0) * t + g * (0.5 * t * t);
    let ig = r * i0 * r.transpose();
    let h = ig * w;
    let ke_rot = 0.5 * w.dot(ig * w);
    println!(
        "rigid body: centre error {:e} m, |H - H0|/|H0| {:e}, rot. KE change {:e}, shape error {:e} m, v {:?}",
        (c - want).length(),
        (h - h0).length() / h0.length(),
        (ke_rot / ke_rot0 - 1.0).abs(),
        worst_shape,
        v
    );
    assert!((c - want).length() < 1e-9);
    assert!((h - h0).length() / h0.length() < 5e-3);
    assert!((ke_rot / ke_rot0 - 1.0).abs() < 5e-3);
    assert!(worst_shape < 1e-12);
}

#[test]
fn triangle_shell_membrane_patch_and_rotation() {
    // the MacNeal-Harder patch with each quad split into two 3-node shells
    let (b, interior) = patch();
    let mut bt = ModelBuilder::new();
    bt.add_material(plate_material());
    let s = bt.add_shell_section(ShellSection {
        thickness: 0.001,
        integration_points: 2,
        material: "plate".into(),
        hourglass: Hourglass::Stiffness(0.05),
    });
    let quads = [[0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7], [4, 5, 6, 7]];
    for n in 0..b.n_nodes() {
        bt.add_node(b.node(n));
    }
    for q in quads {
        bt.add_triangle([q[0], q[1], q[2]], s);
        bt.add_triangle([q[0], q[2], q[3]], s);
    }
    let mut m = bt.build().unwrap();
    assert!((m.total_mass() - 2700.0 * 0.001 * 0.24 * 0.12).abs() < 1e-12);
    let dt = strain_at_rate(&mut m);
    let mat = plate_material();
    let c11 = mat.young / (1.0 - 0.09);
    let sxx = c11 * dt * (1.0 - 0.3 * 0.3);
    let mut err: f64 = 0.0;
    for e in 0..m.n_shells() {
        let s = global_stress(&m, e, 0);
        err = err.max((s.x_axis.x - sxx).abs() / sxx.abs());
    }
    let fscale = sxx * 0.001 * 0.1;
    let fmax = interior.iter().map(|&n| m.internal_forces()[n].length() / fscale).fold(0.0, f64::max);
    println!("triangle patch: stress error {err:e}, interior force {fmax:e}");
    assert!(err < 1e-10 && fmax < 1e-10);
}

#[test]
fn clamped_plate_with_triangles_reported() {
    // 3-node shells (degenerate BT with stabilised shear): reported, loose bound only
    for nel in [8usize, 16, 32] {
        let c = tri_clamped(nel);
        println!(
            "clamped plate, 2 x {nel} x {nel} triangles (faer static): coefficient {c:.6} vs 0.001265 ({:+.1} %)",
            100.0 * (c / 0.001265319 - 1.0)
        );
        assert!(c > 0.0008 && c < 0.0018);
    }
}

fn tri_clamped(nel: usize) -> f64 {
    let mesh = PlateMesh { nx: nel, ny: nel, lx: 1.0, ly: 1.0, origin: [0.0; 3] };
    let mut b = ModelBuilder::new();
    b.add_material(plate_material());
    let s = b.add_shell_section(ShellSection {
        thickness: 0.01,
        integration_points: 3,
        material: "plate".into(),
        hourglass: Hourglass::Stiffness(0.05),
    });
    mesh.add_placed(&mut b, s, true, |_, _, p| p).unwrap();
    let mut m = b.build().unwrap();
    for n in 0..m.n_nodes() {
        m.fix(n, dof::RZ);
    }
    for n in mesh.edge_nodes() {
        m.fix(n, dof::ALL);
    }
    m.set_pressure_all(50.0);
    let u = implicit::static_solve(&m).unwrap();
    let d = 70e9 * 1e-6 / (12.0 * 0.91);
    u[mesh.node(nel / 2, nel / 2)].0.z.abs() * d / 50.0
}

#[test]
fn mass_scaling_is_off_by_default_and_reported_when_on() {
    let mesh = PlateMesh { nx: 4, ny: 4, ..Default::default() };
    let m = mesh.builder(0.002, 3, "steel").unwrap().build().unwrap();
    assert_eq!(m.added_mass(), 0.0);
    assert_eq!(m.mass_scaling(), None);
    let dt0 = m.stable_dt();
    let mut b = mesh.builder(0.002, 3, "steel").unwrap();
    b.set_mass_scaling(Some(3.0 * dt0));
    let ms = b.build().unwrap();
    println!(
        "mass scaling to 3 dt0: stable dt {:.3e} (target {:.3e}), added mass {:.3} kg of {:.3}",
        ms.stable_dt(),
        3.0 * dt0,
        ms.added_mass(),
        m.total_mass()
    );
    assert!((ms.stable_dt() / (3.0 * dt0) - 1.0).abs() < 1e-12);
    assert!((ms.added_mass() - 8.0 * m.total_mass()).abs() < 1e-9 * m.total_mass());
    assert!((ms.total_mass() - 9.0 * m.total_mass()).abs() < 1e-9 * m.total_mass());
}

#[test]
fn beam3d_cantilever_bending_torsion_and_rigid_rotation() {
    use ditch_fe::BeamSection3d;
    let (l, n) = (1.0, 20);
    let sec = BeamSection3d::rectangle(0.01, 0.02, "steel");
    let build = || {
        let mut b = ModelBuilder::new();
        let s = b.add_beam_section(sec.clone());
        let ids: Vec<usize> = (0..=n).map(|i| b.add_node(DVec3::new(l * i as f64 / n as f64, 0.0, 0.0))).collect();
        for i in 0..n {
            b.add_beam([ids[i], ids[i + 1]], s, DVec3::Y);
        }
        let mut m = b.build().unwrap();
        m.fix(ids[0], dof::ALL);
        (m, ids)
    };
    let steel = Material::preset("steel").unwrap();
    let (e, g) = (steel.young, steel.shear_modulus());
    let mut results = Vec::new();
    for (load, moment) in [
        (DVec3::new(0.0, 0.0, -1.0), DVec3::ZERO),
        (DVec3::new(0.0, 1.0, 0.0), DVec3::ZERO),
        (DVec3::ZERO, DVec3::new(0.5, 0.0, 0.0)),
    ] {
        let (mut m, ids) = build();
        let tip = ids[n];
        m.add_force(tip, load);
        m.add_moment(tip, moment);
        let w1 = 3.516 / (l * l) * (e * sec.i3.min(sec.i2) / (7850.0 * sec.area)).sqrt();
        m.set_damping(2.0 * w1);
        let dt = 0.9 * m.stable_dt();
        let mut last = 0.0;
        for k in 1..400_000 {
            m.step(dt).unwrap();
            if k % 2000 == 0 {
                let u = m.displacement(tip).length();
                if k > 40_000 && (u - last).abs() < 1e-10 * u.abs().max(1e-30) {
                    break;
                }
                last = u;
            }
        }
        results.push((m, tip));
    }
    let wz = results[0].0.displacement(results[0].1).z.abs() / (1.0 * l.powi(3) / (3.0 * e * sec.i2));
    let wy = results[1].0.displacement(results[1].1).y.abs() / (1.0 * l.powi(3) / (3.0 * e * sec.i3));
    // twist (nodal rotations are not stored): from the internal energy, E = T phi / 2
    let et = results[2].0.energies().internal;
    let phi = 2.0 * et / 0.5;
    let twist = phi / (0.5 * l / (g * sec.j));
    let t_res = results[2].0.beam_forces(0)[3];
    println!(
        "3D beam: w_z / theory {wz:.5}, w_y / theory {wy:.5}, twist / theory {twist:.5}, root torque {t_res:.5} N m"
    );
    assert!((wz - 1.0).abs() < 0.01 && (wy - 1.0).abs() < 0.01);
    // the faer static solve of the same mesh (beam stiffness probed from the kernel)
    let (mut ms, ids) = build();
    ms.add_force(ids[n], DVec3::new(0.0, 0.0, -1.0));
    let u = implicit::static_solve(&ms).unwrap();
    let wref = u[ids[n]].0.z.abs() / (1.0 * l.powi(3) / (3.0 * e * sec.i2));
    println!("3D beam: faer static w_z / theory {wref:.5}");
    assert!((wref / wz - 1.0).abs() < 1e-3);
    assert!((twist - 1.0).abs() < 0.01 && (t_res - 0.5).abs() < 1e-3);
    // load cell reading: root section shear force and moment balance the tip load
    let f0 = results[0].0.beam_forces(0);
    println!("root section forces (tip load z): {f0:?}");
    assert!((f0[2].abs() - 1.0).abs() < 1e-3 && (f0[4].abs() - 0.975).abs() < 2e-3);

    // rigid rotation through 90 deg: no section forces
    let mut m2 = {
        let mut b = ModelBuilder::new();
        let s = b.add_beam_section(sec.clone());
        let ids: Vec<usize> = (0..=4).map(|i| b.add_node(DVec3::new(0.1 * i as f64, 0.05, 0.0))).collect();
        for i in 0..4 {
            b.add_beam([ids[i], ids[i + 1]], s, DVec3::new(0.0, 1.0, 1.0));
        }
        b.build().unwrap()
    };
    let axis = DVec3::new(0.3, 0.5, 1.0).normalize();
    let nsteps = 1000;
    let dth = std::f64::consts::FRAC_PI_2 / nsteps as f64;
    let dt = 1e-6;
    let r = DMat3::from_axis_angle(axis, dth);
    let w = axis * (2.0 * (0.5 * dth).tan() / dt);
    for _ in 0..=nsteps {
        for k in 0..m2.n_nodes() {
            let p = m2.position(k);
            let v = (r * p - p) / dt;
            for d in 0..3 {
                m2.prescribe_velocity(k, d, v[d]).unwrap();
                m2.prescribe_velocity(k, d + 3, w[d]).unwrap();
            }
        }
        m2.step(dt).unwrap();
    }
    let worst = (0..m2.n_beams()).flat_map(|b| m2.beam_forces(b)).fold(0.0f64, |a, f| a.max(f.abs()));
    println!("3D beam rigid rotation: max section force {worst:e} (E A = {:e})", e * sec.area);
    assert!(worst < 1e-9 * e * sec.area);
}

#[test]
fn plastic_plate_under_pressure_pulse_keeps_energy_balance() {
    // 1 mm Al 2024-T3 plate, 0.5 m, clamped, a 200 kPa pressure for 2 ms then released:
    // large plastic deflection; the energy balance must hold (work of the follower
    // pressure = kinetic + internal (elastic + plastic) + hourglass)
    let mesh = PlateMesh { nx: 12, ny: 12, lx: 0.5, ly: 0.5, origin: [0.0; 3] };
    let mut m = mesh.builder(0.001, 5, "al2024_t3").unwrap().build().unwrap();
    for n in 0..m.n_nodes() {
        m.fix(n, dof::RZ);
    }
    for n in mesh.edge_nodes() {
        m.fix(n, dof::ALL);
    }
    let dt = 0.9 * m.stable_dt();
    let mut emax: f64 = 0.0;
    for k in 0..6000 {
        m.set_pressure_all(if m.time() < 2e-3 { 2e5 } else { 0.0 });
        m.step(dt).unwrap();
        if k % 50 == 0 {
            emax = emax.max(m.energies().external_work);
        }
    }
    let e = m.energies();
    let ep = (0..m.n_shells())
        .flat_map(|el| (0..5).map(move |k| (el, k)))
        .map(|(el, k)| m.shell_plastic_strain(el, k))
        .fold(0.0, f64::max);
    let w = m.displacement(mesh.node(6, 6)).z;
    println!(
        "plastic pulse: centre w {w:.4} m, max eps_p {ep:.4}, W_ext {:.2} J, KE {:.2}, IE {:.2}, HG {:.3}, balance {:.2e} J",
        e.external_work,
        e.kinetic,
        e.internal,
        e.hourglass,
        e.balance()
    );
    assert!(ep > 0.01);
    assert!(e.balance().abs() < 0.01 * emax);
    // the elastic stiffness-type hourglass control stiffens relative to the yielded
    // material: measured 6.2 % of the internal energy here (12 x 12, r = 0.05); bound 10 %
    assert!(e.hourglass.abs() < 0.10 * e.internal);
}

#[test]
fn plastic_dissipation_is_the_stress_work_less_the_elastic_energy() {
    // 2D bar, perfectly plastic, stretched to 2.5 x the yield strain and unloaded
    let sy = 250e6;
    let mut b = Frame2dBuilder::new();
    b.add_material(Material::j2("pp", 7850.0, 210e9, 0.3, Hardening::Linear { yield_stress: sy, modulus: 0.0 }));
    let s = b.add_section(BeamSection2d {
        thickness: 0.01,
        width: 0.01,
        integration_points: 3,
        material: "pp".into(),
        kind: BeamKind::Beam,
    });
    let ids = b.add_line(DVec2::ZERO, DVec2::new(1.0, 0.0), 1, s);
    let mut f = b.build().unwrap();
    f.fix(ids[0], dof2::ALL);
    f.fix(ids[1], dof2::Z | dof2::R);
    let (area, young, dt) = (1e-4, 210e9, 1e-3);
    let stored = |f: &ditch_fe::Frame2d| f.fibre_stress(0, 0).powi(2) * area / (2.0 * young);
    for (rate, steps) in [(1e-3, 3000), (-1e-3, 1000)] {
        f.prescribe_velocity(ids[1], 0, rate).unwrap();
        for _ in 0..steps {
            f.step(dt).unwrap();
        }
        let e = f.energies();
        let ep = f.fibre_plastic_strain(0, 0);
        println!(
            "bar: internal {:.6e} J, plastic {:.6e} (s_y ep A L = {:.6e}), elastic {:.6e} (s^2 A L / 2E = {:.6e})",
            e.internal,
            e.plastic,
            sy * ep * area,
            e.elastic(),
            stored(&f)
        );
        assert!(ep > 1e-3);
        assert!((e.plastic / (sy * ep * area) - 1.0).abs() < 1e-6);
        assert!((e.elastic() - stored(&f)).abs() < 1e-9 * e.internal);
    }
    // shell membrane under an isochoric strain path (area kept): elastic energy t A psi(sigma)
    let mesh = PlateMesh { nx: 1, ny: 1, lx: 0.1, ly: 0.1, ..Default::default() };
    let mut m = mesh.builder(0.002, 3, "al2024_t3").unwrap().build().unwrap();
    let l = DMat3::from_cols(DVec3::new(1.0, 0.2, 0.0), DVec3::new(0.2, -1.0, 0.0), DVec3::ZERO);
    for n in 0..m.n_nodes() {
        m.fix(n, dof::Z | dof::ROT);
    }
    for _ in 0..1000 {
        for n in 0..m.n_nodes() {
            let v = l * m.position(n);
            m.prescribe_velocity(n, 0, v.x).unwrap();
            m.prescribe_velocity(n, 1, v.y).unwrap();
        }
        m.step(1e-5).unwrap();
    }
    m.step(1e-5).unwrap();
    let e = m.energies();
    let psi = Material::preset("al2024_t3").unwrap().constants().energy_density(m.shell_stress(0, 0));
    let want = psi * 0.002 * 0.01;
    println!(
        "shell: internal {:.6e} J, plastic {:.6e}, elastic {:.6e} vs t A psi {want:.6e}",
        e.internal,
        e.plastic,
        e.elastic()
    );
    assert!(m.shell_plastic_strain(0, 0) > 0.001 && e.plastic > 0.5 * e.internal);
    assert!((e.elastic() / want - 1.0).abs() < 1e-3);
    // elastic material: no dissipation
    let mesh = PlateMesh { nx: 4, ny: 4, ..Default::default() };
    let mut m = mesh.builder(0.002, 3, "al2024_t3_elastic").unwrap().build().unwrap();
    for n in mesh.edge_nodes() {
        m.fix(n, dof::ALL);
    }
    m.add_force(mesh.node(2, 2), DVec3::new(0.0, 0.0, -10.0));
    m.run_steps(200, 0.9).unwrap();
    assert!(m.energies().internal > 0.0 && m.energies().plastic == 0.0);
}
