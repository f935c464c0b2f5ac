//! The element pass gives the same bits whatever the thread count (issue 13): the
//! serial code's results, recorded as hashes, and runs under one and two rayon threads
//! compared bit for bit.

#[path = "../../benches/support/plate.rs"]
mod plate;

use ditch_fe::mesh::{BoxMesh, PlateMesh};
use ditch_fe::{BeamSection3d, FeError, Hourglass, LinkSpec, Material, Model, ModelBuilder, SpringSpec, dof};
use ditch_math::DVec3;

/// `f` on a pool of `n` rayon threads.
fn with_threads<T: Send>(n: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap().install(f)
}

/// Index and values of the first difference of the bits of `a` and `b`, if any.
fn first_difference(a: &[f64], b: &[f64]) -> Option<(usize, f64, f64)> {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).enumerate().find(|(_, (x, y))| x.to_bits() != y.to_bits()).map(|(i, (x, y))| (i, *x, *y))
}

/// FNV-1a over the bits of `values`.
fn hash(values: impl IntoIterator<Item = f64>) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325_u64;
    for v in values {
        for b in v.to_bits().to_le_bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

/// What an element pass leaves: internal forces, element state, energies, stable step.
fn pass_state(m: &Model) -> Vec<f64> {
    let mut out: Vec<f64> = m.internal_forces().iter().flat_map(|f| f.to_array()).collect();
    for e in 0..m.n_shells() {
        for k in 0..m.shell_integration_points(e) {
            out.extend(m.shell_stress(e, k));
            out.push(m.shell_plastic_strain(e, k));
        }
        out.extend(m.shell_hourglass(e));
        out.extend(m.shell_transverse_shear(e));
        out.extend(m.shell_strain(e, 0.5 * m.shell_thickness(e)));
    }
    out.extend((0..m.n_hexes()).flat_map(|h| m.hex_stress(h)));
    let e = m.energies();
    out.extend([e.internal, e.plastic, e.hourglass, m.stable_dt(), m.stable_dt_element() as f64]);
    out
}

/// Two boxes of hexes: water (viscous hourglass) and steel (stiffness hourglass), under
/// a shearing and compressing velocity field.
fn hex_blocks() -> Model {
    let mut b = ModelBuilder::new();
    let water = b.add_solid_section("water", Hourglass::Viscous(0.1));
    let steel = b.add_solid_section("steel", Hourglass::Stiffness(0.05));
    BoxMesh { nx: 10, ny: 8, nz: 4, size: [1.0, 0.8, 0.4], origin: [0.0; 3] }.add_to(&mut b, water).unwrap();
    BoxMesh { nx: 8, ny: 8, nz: 2, size: [0.4, 0.4, 0.1], origin: [0.0, 0.0, 1.0] }.add_to(&mut b, steel).unwrap();
    let mut m = b.build().unwrap();
    for n in 0..m.n_nodes() {
        let p = m.position(n);
        m.set_velocity(n, DVec3::new(-0.01 * p.x, 0.02 * p.z, 0.01 * p.x * p.y));
    }
    m
}

/// The yielding J2 plate of the benches, 24 x 24 shells with 5 points.
fn j2_plate() -> Model {
    plate::plate(24, Material::preset("al2024_t3").unwrap(), 5, 1.0)
}

/// `m` after `n` element passes over `dt` (no time integration).
fn passes(mut m: Model, dt: f64, n: usize) -> Model {
    for _ in 0..n {
        m.update_internal_forces(dt).unwrap();
    }
    m
}

#[test]
fn element_passes_give_the_bits_of_the_serial_code() {
    // recorded with the serial element pass before it ran in parallel (issue 13); a
    // change of these bits is a change of the results, to be made on purpose
    for n in [1, 2] {
        let shells = with_threads(n, || passes(j2_plate(), plate::DT, 80));
        let yielded = (0..shells.n_shells()).all(|e| (0..5).all(|k| shells.shell_plastic_strain(e, k) > 0.0));
        assert!(yielded, "every point runs the plastic return");
        assert_eq!(hash(pass_state(&shells)), 0x1d96_ef37_8c3d_0d3a, "shells, {n} threads");
        let hexes = with_threads(n, || passes(hex_blocks(), 1e-5, 30));
        assert_eq!(hash(pass_state(&hexes)), 0xe9a6_5c67_456d_40cb, "hexes, {n} threads");
    }
}

/// Every kind of element in one model: a clamped J2 plate under pressure and a fast
/// velocity field (its points yield within the run), water and steel hexes, a line of
/// 3D beams, springs and links between them. Shells and hexes are sets of several rayon
/// tasks, the beams one task ([`ditch_fe`]'s 64 elements per task at least).
fn mixed_model() -> Model {
    let mesh = PlateMesh { nx: 20, ny: 16, lx: 0.2, ly: 0.16, origin: [0.0; 3] };
    let mut b = mesh.builder(0.002, 5, "al2024_t3").unwrap();
    let water = b.add_solid_section("water", Hourglass::Viscous(0.1));
    let steel = b.add_solid_section("steel", Hourglass::Stiffness(0.05));
    let water_nodes = b.n_nodes();
    BoxMesh { nx: 8, ny: 6, nz: 4, size: [0.08, 0.06, 0.04], origin: [0.0, 0.0, 0.1] }.add_to(&mut b, water).unwrap();
    BoxMesh { nx: 6, ny: 6, nz: 3, size: [0.06, 0.06, 0.03], origin: [0.0, 0.0, 0.2] }.add_to(&mut b, steel).unwrap();
    let beam = b.add_beam_section(BeamSection3d::rectangle(0.01, 0.02, "steel"));
    let line: Vec<usize> = (0..=40).map(|i| b.add_node(DVec3::new(0.005 * i as f64, 0.0, -0.1))).collect();
    for w in line.windows(2) {
        b.add_beam([w[0], w[1]], beam, DVec3::Y);
    }
    for (k, (&a, c)) in line.iter().zip([mesh.node(3, 0), mesh.node(9, 0), water_nodes]).enumerate() {
        b.add_spring(SpringSpec { nodes: [a, c], stiffness: 1e5 * (k + 1) as f64, damping: 1.0 });
        b.add_link(LinkSpec {
            nodes: [c, a],
            stiffness: [2e4; 3],
            rotational_stiffness: [1.0; 3],
            damping: [0.5; 3],
            rotational_damping: [0.0; 3],
        });
    }
    let mut m = b.build().unwrap();
    for n in 0..m.n_nodes() {
        let p = m.position(n);
        m.set_velocity(n, DVec3::new(p.x, 0.3 * p.y, 0.1 * p.x * p.y - 2.0 * p.z) * 200.0);
        m.set_angular_velocity(n, DVec3::new(0.2 * p.y, -0.5 * p.x, 0.0) * 200.0);
    }
    for n in mesh.edge_nodes() {
        m.fix(n, dof::ALL);
    }
    m.set_pressure_all(2e5);
    m
}

/// Positions, velocities, element state, beam forces and every energy after `steps`
/// steps of the mixed model.
fn run_mixed(steps: usize) -> Vec<f64> {
    let mut m = mixed_model();
    let dt = 0.5 * m.stable_dt();
    for _ in 0..steps {
        m.step(dt).unwrap();
    }
    let yielded = (0..m.n_shells()).filter(|&e| m.shell_plastic_strain(e, 0) > 0.0).count();
    println!("{yielded} of {} shells yield", m.n_shells());
    assert!(yielded > m.n_shells() / 4, "the plate yields");
    let mut out = pass_state(&m);
    for q in [m.positions(), m.velocities(), m.angular_velocities()] {
        out.extend(q.iter().flat_map(|v| v.to_array()));
    }
    out.extend((0..m.n_beams()).flat_map(|b| m.beam_forces(b)));
    let e = m.energies();
    out.extend([e.kinetic, e.external_work, e.damping, e.initial_kinetic]);
    out
}

#[test]
fn steps_of_every_element_kind_are_bit_identical_on_one_and_two_threads() {
    let one = with_threads(1, || run_mixed(60));
    let two = with_threads(2, || run_mixed(60));
    assert_eq!(first_difference(&one, &two), None, "(index, 1 thread, 2 threads)");
}

#[test]
fn an_inverted_element_is_the_first_in_element_order_whatever_the_threads() {
    // two nodes crushed through their elements at once, at the start and the end of
    // the element order (576 shells: several rayon tasks)
    let mesh = PlateMesh { nx: 24, ny: 24, lx: 0.24, ly: 0.24, ..Default::default() };
    let crush = |threads| {
        with_threads(threads, || {
            let mut m = mesh.builder(0.002, 3, "steel").unwrap().build().unwrap();
            for n in [mesh.node(2, 2), mesh.node(21, 22)] {
                m.prescribe_velocity(n, 1, -2e4).unwrap();
            }
            let dt = 0.5 * m.stable_dt();
            (0..10_000).find_map(|_| m.step(dt).err()).expect("the elements invert")
        })
    };
    let (one, two) = (crush(1), crush(2));
    assert_eq!(one.to_string(), two.to_string());
    let FeError::ElementInverted { element, .. } = one else { panic!("{one}") };
    assert!(element < 3 * 24, "element {element}: the first one near node (2, 2)");
}
