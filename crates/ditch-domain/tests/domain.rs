//! Domain invariants: wrapping keeps every particle and its properties and puts it in the
//! box; damping leaves the undisturbed state alone and converges to it.

use ditch_domain::{DampingZone, Domain, PeriodicAxis, Restore};
use ditch_math::DVec3;
use ditch_particles::Particles;
use proptest::prelude::*;

fn cloud(pts: &[(f64, f64, f64)]) -> Particles<DVec3> {
    let mut p = Particles::default();
    for (k, &(x, y, z)) in pts.iter().enumerate() {
        p.push(DVec3::new(x, y, z), DVec3::new(1.0, 0.0, 0.0), 1000.0 + k as f64, 0.5 + k as f64, 0.01);
    }
    p
}

proptest! {
    /// After any translation, every particle lies in the shifted box on the periodic axes,
    /// has moved by whole periods only, and keeps mass, velocity and density.
    #[test]
    fn wrapping_is_by_whole_periods(pts in prop::collection::vec((-3.0..3.0f64, -1.0..1.0f64, 0.0..1.0f64), 1..100),
                                    shift in -5.0..5.0f64) {
        let mut p = cloud(&pts);
        let before = p.clone();
        let axes = vec![
            PeriodicAxis { axis: 0, lo: -1.0, hi: 1.0, translating: true },
            PeriodicAxis { axis: 1, lo: -0.5, hi: 0.5, translating: false },
        ];
        let mut d = Domain::new(axes, vec![], &p);
        d.translate(shift);
        d.apply(&mut p, 1e-3);
        for i in 0..p.n_fluid {
            let (x, x0) = (p.pos[i], before.pos[i]);
            prop_assert!(x.x >= -1.0 + shift && x.x < 1.0 + shift, "{x}");
            prop_assert!(x.y >= -0.5 && x.y < 0.5, "{x}");
            prop_assert_eq!(x.z, x0.z);
            let periods = ((x.x - x0.x) / 2.0, (x.y - x0.y) / 1.0);
            prop_assert!((periods.0 - periods.0.round()).abs() < 1e-9 && (periods.1 - periods.1.round()).abs() < 1e-9);
            prop_assert_eq!((p.mass[i], p.rho[i], p.vel[i]), (before.mass[i], before.rho[i], before.vel[i]));
        }
    }
}

/// The undisturbed state is a fixed point of the damping (to round-off), and a disturbed
/// particle held in the zone converges to it. Spray above the initial free surface
/// (z = 0.6 here) that came in through the periodic face rejoins the row it left, as the
/// wake's other particles do; spray that reached the zone from inside keeps its height.
#[test]
fn damping_restores_the_initial_state() {
    let mut p = cloud(&[(0.9, 0.0, 0.3), (0.5, 0.0, 0.3), (0.1, 0.0, 0.6), (0.95, 0.0, 0.1), (0.3, 0.0, 0.2)]);
    let zone = DampingZone { axis: 0, start: 0.6, end: 1.0, relaxation_time: 1e-3, restore: Restore::All };
    let axes = vec![PeriodicAxis { axis: 0, lo: 0.0, hi: 1.0, translating: false }];
    let mut d = Domain::new(axes, vec![zone], &p);
    let undisturbed = p.clone();
    d.apply(&mut p, 1e-4);
    assert_eq!(p.pos, undisturbed.pos);
    assert_eq!(p.vel, undisturbed.vel);
    assert_eq!(p.rho, undisturbed.rho);
    p.pos[0].z = 0.5;
    p.vel[0] = DVec3::new(-3.0, 0.0, 2.0);
    p.rho[0] = 1100.0;
    p.pos[1].z = 0.5; // outside the zone: untouched
    p.pos[3].z = 0.7; // spray in the zone
    p.vel[3] = DVec3::new(80.0, 0.0, 5.0);
    p.pos[4] = DVec3::new(-0.01, 0.0, 0.7); // spray out through the low face: wraps into the zone
    for _ in 0..1000 {
        d.apply(&mut p, 1e-4);
    }
    assert!((p.pos[0].z - 0.3).abs() < 1e-6 && (p.vel[0] - DVec3::X).length() < 1e-5);
    assert!((p.rho[0] - 1000.0).abs() < 1e-3);
    assert_eq!(p.pos[1].z, 0.5);
    assert_eq!(p.pos[3].z, 0.7);
    assert!((p.vel[3] - DVec3::X).length() < 1e-4);
    assert!((p.pos[4].x - 0.99).abs() < 1e-12 && (p.pos[4].z - 0.2).abs() < 1e-6, "{}", p.pos[4]);
}

/// One particle at rest at z = 0.3 in a zone restoring `restore`, then moved to `z`,
/// compressed to 1010 kg/m^3 and given an upward 5 m/s.
fn disturbed_in_zone(restore: Restore, z: f64) -> (Particles<DVec3>, Domain<DVec3>) {
    let mut p = cloud(&[(0.9, 0.0, 0.3)]);
    let zone = DampingZone { axis: 0, start: 0.6, end: 1.0, relaxation_time: 1e-3, restore };
    let d = Domain::new(vec![], vec![zone], &p);
    p.pos[0].z = z;
    p.rho[0] = 1010.0;
    p.vel[0] = DVec3::new(0.0, 0.0, 5.0);
    (p, d)
}

/// A particle held by something else (tied to a far field) is relaxed in velocity and
/// density only; released, it is restored in position too.
#[test]
fn a_held_particle_keeps_its_position() {
    let (mut p, mut d) = disturbed_in_zone(Restore::All, 0.25);
    d.hold(&[0]);
    for _ in 0..1000 {
        d.apply(&mut p, 1e-4);
    }
    assert!((p.vel[0] - DVec3::X).length() < 1e-5 && (p.rho[0] - 1000.0).abs() < 1e-3);
    assert_eq!(p.pos[0].z, 0.25);
    d.hold(&[]);
    for _ in 0..1000 {
        d.apply(&mut p, 1e-4);
    }
    assert!((p.pos[0].z - 0.3).abs() < 1e-6);
}

/// A velocity-only zone (a wave absorber) damps the velocity and leaves position and density.
#[test]
fn a_velocity_zone_keeps_the_level() {
    let (mut p, mut d) = disturbed_in_zone(Restore::Velocity, 0.35);
    for _ in 0..1000 {
        d.apply(&mut p, 1e-4);
    }
    assert!((p.vel[0] - DVec3::X).length() < 1e-5);
    assert_eq!((p.pos[0].z, p.rho[0]), (0.35, 1010.0));
}
