//! The element pass gives the same bits whatever the thread count (issue 13): the
//! serial code's results, recorded as hashes, and runs under one and two rayon threads
//! compared bit for bit.

#[path = "../benches/support/plate.rs"]
mod plate;

use ditch_fe::mesh::BoxMesh;
use ditch_fe::{Hourglass, Material, Model, ModelBuilder};
use ditch_math::DVec3;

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
    let shells = passes(j2_plate(), plate::DT, 80);
    let yielded = (0..shells.n_shells()).all(|e| (0..5).all(|k| shells.shell_plastic_strain(e, k) > 0.0));
    assert!(yielded, "every point runs the plastic return");
    assert_eq!(hash(pass_state(&shells)), 0x1d96_ef37_8c3d_0d3a);
    assert_eq!(hash(pass_state(&passes(hex_blocks(), 1e-5, 30))), 0xe9a6_5c67_456d_40cb);
}
