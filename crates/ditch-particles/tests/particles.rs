//! The store's invariants: a permutation (the cell sort) moves every field of a particle
//! together and keeps its id, its inverse restores the store, and fluid-wide sums do not
//! depend on the order; ghosts copy their source and go away without touching the fluid.

use ditch_math::{DVec2, DVec3, Vector};
use ditch_particles::Particles;

/// A random permutation of 0..n (Fisher-Yates on xorshift64), reproducible from `seed`.
fn shuffled(n: usize, seed: u64) -> Vec<u32> {
    let mut s = seed;
    let mut perm: Vec<u32> = (0..n as u32).collect();
    for k in (1..n).rev() {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        perm.swap(k, (s % (k as u64 + 1)) as usize);
    }
    perm
}

/// The value of every field of particle `i`, all distinct, so that a field left behind
/// by a reordering shows.
fn fields_of<V: Vector>(i: usize) -> (V, V, V, V, [f64; 7]) {
    let f = i as f64;
    let v = |a: f64| V::from_slice(&[a, 2.0 * a, 3.0 * a]);
    (v(f), v(f + 0.1), v(f + 0.2), v(f + 0.3), [1000.0 + f, 1001.0 + f, 0.5 * f, 2.0 * f, 30.0 + f, 1.0 + f, 0.01 * f])
}

fn store<V: Vector>(n: usize) -> Particles<V> {
    let mut p = Particles::default();
    for i in 0..n {
        let (x, v, vn, a, s) = fields_of::<V>(i);
        assert_eq!(p.push(x, v, s[0], s[5], s[6]), i);
        (p.vel_n[i], p.acc[i], p.rho_n[i], p.drho[i], p.p[i], p.c[i]) = (vn, a, s[1], s[2], s[3], s[4]);
    }
    p
}

/// Every entry holds the fields of the particle its id names.
fn assert_consistent<V: Vector>(p: &Particles<V>) {
    for k in 0..p.len() {
        let (x, v, vn, a, s) = fields_of::<V>(p.id[k] as usize);
        assert_eq!((p.pos[k], p.vel[k], p.vel_n[k], p.acc[k]), (x, v, vn, a), "entry {k}");
        let got = [p.rho[k], p.rho_n[k], p.drho[k], p.p[k], p.c[k], p.mass[k], p.h[k]];
        assert_eq!(got, s, "entry {k}");
    }
}

fn permute_keeps_particles_whole<V: Vector>() {
    let n = 1000;
    let mut p = store::<V>(n);
    let (m, ke, mom) = (p.total_mass(), p.kinetic_energy(), p.momentum());
    let perm = shuffled(n, 0x9E37_79B9_7F4A_7C15);
    p.permute(&perm);
    assert_eq!(p.id, perm, "entry k is old entry perm[k], whose id was perm[k]");
    assert_consistent(&p);
    // sums over the fluid are the same to rounding in any order
    assert!((p.total_mass() - m).abs() < 1e-9 * m);
    assert!((p.kinetic_energy() - ke).abs() < 1e-9 * ke);
    assert!((p.momentum() - mom).norm() < 1e-9 * mom.norm());
    // the inverse permutation restores the original order
    let mut inv = vec![0u32; n];
    for (k, &old) in perm.iter().enumerate() {
        inv[old as usize] = k as u32;
    }
    p.permute(&inv);
    assert_eq!(p.id, (0..n as u32).collect::<Vec<_>>());
    assert_consistent(&p);
}

#[test]
fn permute_keeps_every_particle_whole_in_2d_and_3d() {
    permute_keeps_particles_whole::<DVec2>();
    permute_keeps_particles_whole::<DVec3>();
}

/// Ghosts copy their source's state (and id) at their own position and velocity, and
/// dropping them leaves the fluid as it was.
#[test]
fn ghosts_copy_their_source_and_leave_the_fluid_alone() {
    let mut p = store::<DVec2>(10);
    let fluid = p.clone();
    let mirrored = |x: DVec2| DVec2::new(x.x, -x.y);
    for src in [3, 7] {
        p.push_ghost(src, mirrored(p.pos[src]), mirrored(p.vel[src]));
    }
    assert_eq!((p.len(), p.n_fluid), (12, 10));
    for (g, src) in [(10, 3), (11, 7)] {
        assert_eq!(p.id[g], p.id[src]);
        assert_eq!(
            (p.rho[g], p.rho_n[g], p.p[g], p.c[g], p.mass[g], p.h[g]),
            (p.rho[src], p.rho_n[src], p.p[src], p.c[src], p.mass[src], p.h[src])
        );
        assert_eq!(
            (p.pos[g], p.vel[g], p.vel_n[g]),
            (mirrored(p.pos[src]), mirrored(p.vel[src]), mirrored(p.vel[src]))
        );
        assert_eq!((p.acc[g], p.drho[g]), (DVec2::ZERO, 0.0));
    }
    // fluid sums leave the ghosts out
    assert_eq!((p.total_mass(), p.momentum()), (fluid.total_mass(), fluid.momentum()));
    p.truncate_ghosts();
    assert_eq!((p.pos, p.id, p.rho), (fluid.pos, fluid.id, fluid.rho));
}

/// Kinetic and potential energy of two particles, and the momentum.
#[test]
fn energies_and_momentum() {
    let mut p = Particles::<DVec3>::default();
    p.push(DVec3::new(0.0, 0.0, 2.0), DVec3::new(3.0, 0.0, 4.0), 1000.0, 2.0, 0.1);
    p.push(DVec3::new(1.0, 0.0, -1.0), DVec3::new(0.0, -1.0, 0.0), 1000.0, 1.0, 0.1);
    assert_eq!(p.kinetic_energy(), 0.5 * 2.0 * 25.0 + 0.5 * 1.0);
    assert_eq!(p.potential_energy(9.81), 9.81 * (2.0 * 2.0 - 1.0));
    assert_eq!(p.momentum(), DVec3::new(6.0, -1.0, 8.0));
}

#[test]
#[should_panic(expected = "drop ghosts before permuting")]
fn permuting_with_ghosts_is_refused() {
    let mut p = store::<DVec2>(2);
    p.push_ghost(0, DVec2::ZERO, DVec2::ZERO);
    p.permute(&[1, 0]);
}

#[test]
#[should_panic(expected = "push fluid particles before ghosts")]
fn fluid_after_ghosts_is_refused() {
    let mut p = store::<DVec2>(2);
    p.push_ghost(0, DVec2::ZERO, DVec2::ZERO);
    p.push(DVec2::ZERO, DVec2::ZERO, 1000.0, 1.0, 0.1);
}
