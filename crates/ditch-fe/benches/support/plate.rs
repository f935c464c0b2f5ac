//! The throughput plate of issue 13: `n` x `n` Belytschko-Tsay shells of 10 mm, 2 mm
//! thick, under a stretching and bending velocity field. Shared by the criterion bench
//! (`benches/shell.rs`), the `fe_shell_speed` validation row (xtask) and the
//! thread-count tests, so that all three measure the same element pass.

use ditch_fe::mesh::PlateMesh;
use ditch_fe::{Hourglass, Material, Model, ModelBuilder, ShellSection};
use ditch_math::DVec3;

/// The step of the element passes (s): at rate 1 a strain increment of about 1e-4 per
/// pass, so that every point of `al2024_t3` yields after a few passes (the yield strain
/// is 4.7e-3) and runs the plastic return at every pass after that.
pub const DT: f64 = 1e-4;

/// The plate of `material` with `nip` thickness points and stiffness hourglass control,
/// its nodes moving with `rate` times the field `v = (x, 0.3 y, 0.1 x y)` m/s,
/// `w = (0.2 y, -0.5 x, 0)` rad/s (x, y in m).
pub fn plate(n: usize, material: Material, nip: usize, rate: f64) -> Model {
    let mesh = PlateMesh { nx: n, ny: n, lx: 0.01 * n as f64, ly: 0.01 * n as f64, origin: [0.0; 3] };
    let mut b = ModelBuilder::new();
    let section = ShellSection {
        thickness: 0.002,
        integration_points: nip,
        material: material.name.clone(),
        hourglass: Hourglass::Stiffness(0.05),
    };
    b.add_material(material);
    let s = b.add_shell_section(section);
    mesh.add_to(&mut b, s).expect("a valid plate");
    let mut m = b.build().expect("a valid plate");
    for i in 0..m.n_nodes() {
        let p = m.position(i);
        m.set_velocity(i, DVec3::new(p.x, 0.3 * p.y, 0.1 * p.x * p.y) * rate);
        m.set_angular_velocity(i, DVec3::new(0.2 * p.y, -0.5 * p.x, 0.0) * rate);
    }
    m
}
