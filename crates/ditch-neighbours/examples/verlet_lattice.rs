//! A Verlet list over about 100,000 particles of a jittered lattice (spacing 1, each point
//! moved by up to ±0.2), interaction radius R = 2.6 (h = 1.3 dx), skin 0.1 R, in 2D and 3D.
//!
//! Printed per dimension: the pairs found and the build time; a check of the lists of a
//! sample of particles against brute force; that random moves below half the skin keep the
//! list (`update` returns false, at the cost of a displacement check), which still holds
//! every pair within R, and that larger ones rebuild it; and the build time once the
//! particles are sorted by cell, as the solver keeps them.
//! Times are wall-clock on rayon's default pool.
//!
//! `cargo run --release -p ditch-neighbours --example verlet_lattice`

use std::time::Instant;

use ditch_math::{DVec2, DVec3, Vector};
use ditch_neighbours::{VerletSearch, apply_permutation, cell_sort_permutation};

const R: f64 = 2.6;

/// Uniform numbers in [-0.5, 0.5) (xorshift64), reproducible from `seed`.
fn rng(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}

/// A vector of components `u() * scale`, each in [-scale/2, scale/2).
fn random<V: Vector>(u: &mut impl FnMut() -> f64, scale: f64) -> V {
    let mut x = V::ZERO;
    for a in 0..V::DIM {
        x[a] = u() * scale;
    }
    x
}

/// `n_side^DIM` lattice points, each jittered by up to ±0.2.
fn jittered<V: Vector>(n_side: usize, u: &mut impl FnMut() -> f64) -> Vec<V> {
    (0..n_side.pow(V::DIM as u32))
        .map(|k| {
            let (mut x, mut k) = (random::<V>(u, 0.4), k);
            for a in 0..V::DIM {
                x[a] += (k % n_side) as f64;
                k /= n_side;
            }
            x
        })
        .collect()
}

/// The neighbours of `i` within `r`, by brute force over all points.
fn brute_force<V: Vector>(pos: &[V], i: usize, r: f64) -> Vec<u32> {
    (0..pos.len() as u32).filter(|&j| j as usize != i && (pos[j as usize] - pos[i]).norm() < r).collect()
}

/// Milliseconds that `f` takes.
fn ms(f: impl FnOnce()) -> f64 {
    let t = Instant::now();
    f();
    t.elapsed().as_secs_f64() * 1e3
}

fn run<V: Vector>(n_side: usize) {
    let mut u = rng(0x9E37_79B9_7F4A_7C15);
    let mut pos = jittered::<V>(n_side, &mut u);
    let n = pos.len();
    let radius = vec![R; n];
    let mut s = VerletSearch::new(0.1 * R);
    let skin = s.skin();
    let t_build = ms(|| s.rebuild(&pos, &radius));
    let pairs = s.list().n_pairs();
    println!(
        "{}D: {n} particles, {pairs} entries ({:.1} neighbours each), built in {t_build:.1} ms (cold)",
        V::DIM,
        pairs as f64 / n as f64
    );

    // Every 500th particle's list against all the others: at the build the list holds the
    // pairs within R + skin.
    let sample: Vec<usize> = (0..n).step_by(500).collect();
    let exact = sample.iter().all(|&i| s.list().neighbours(i) == brute_force(&pos, i, R + skin));
    println!("  lists of {} particles equal brute force within R + skin: {exact}", sample.len());

    // Random moves of less than skin / 2 each: the list is kept and still holds every pair
    // within R.
    let mut moves =
        |pos: &mut Vec<V>| pos.iter_mut().for_each(|x| *x += random::<V>(&mut u, 0.9 * skin / (V::DIM as f64).sqrt()));
    moves(&mut pos);
    let mut rebuilt = true;
    let t_keep = ms(|| rebuilt = s.update(&pos, &radius));
    let holds = sample.iter().all(|&i| brute_force(&pos, i, R).iter().all(|j| s.list().neighbours(i).contains(j)));
    println!("  moved by < skin/2: rebuilt {rebuilt} (checked in {t_keep:.2} ms), holds every pair within R: {holds}");
    moves(&mut pos);
    let t_again = ms(|| rebuilt = s.update(&pos, &radius));
    println!("  moved again (beyond skin/2): rebuilt {rebuilt} in {t_again:.1} ms ({} builds)", s.n_rebuilds());

    let (mut perm, mut scratch) = (Vec::new(), Vec::new());
    cell_sort_permutation(&pos, R, &mut perm);
    apply_permutation(&perm, &mut pos, &mut scratch);
    let t_sorted = ms(|| s.rebuild(&pos, &radius));
    println!("  sorted by cell: built in {t_sorted:.1} ms, {} entries", s.list().n_pairs());
}

fn main() {
    run::<DVec2>(317);
    run::<DVec3>(47);
}
