//! Integration tests of ditch-neighbours: Verlet lists and radius queries
//! against brute force in 2D and 3D, multi-level and periodic, and
//! thread-count independence.

use ditch_math::{DVec2, DVec3, Vector};
use ditch_neighbours::{CellGrid, NeighbourList, Periodic, VerletSearch, apply_permutation, cell_sort_permutation};
use proptest::prelude::*;

/// All (i, j), j != i, with |x_i - x_j| < 0.5 (R_i + R_j) + extra, per i ascending.
fn brute<V: Vector>(pos: &[V], radius: &[f64], extra: f64) -> Vec<Vec<u32>> {
    (0..pos.len())
        .map(|i| {
            (0..pos.len())
                .filter(|&j| {
                    let c = 0.5 * (radius[i] + radius[j]) + extra;
                    j != i && (pos[j] - pos[i]).norm2() < c * c
                })
                .map(|j| j as u32)
                .collect()
        })
        .collect()
}

/// As [`brute`] with minimum-image distances in `per`.
fn brute_periodic<V: Vector>(pos: &[V], radius: &[f64], extra: f64, per: &Periodic<V>) -> Vec<Vec<u32>> {
    (0..pos.len())
        .map(|i| {
            (0..pos.len())
                .filter(|&j| {
                    let c = 0.5 * (radius[i] + radius[j]) + extra;
                    j != i && per.delta(pos[i], pos[j]).norm2() < c * c
                })
                .map(|j| j as u32)
                .collect()
        })
        .collect()
}

fn as_vecs(l: &NeighbourList) -> Vec<Vec<u32>> {
    (0..l.len()).map(|i| l.neighbours(i).to_vec()).collect()
}

fn is_subset(a: &[Vec<u32>], b: &[Vec<u32>]) -> bool {
    a.iter().zip(b).all(|(a, b)| a.iter().all(|j| b.binary_search(j).is_ok()))
}

/// Points from flat coordinates, radii `r0 * factor` (factor in [1, 4]).
fn cloud<V: Vector>(coords: &[f64], factors: &[f64], r0: f64) -> (Vec<V>, Vec<f64>) {
    let pos: Vec<V> = coords.chunks_exact(V::DIM).map(V::from_slice).collect();
    let radius = factors[..pos.len()].iter().map(|f| r0 * f).collect();
    (pos, radius)
}

/// Move every point by less than `limit`: `dirs` gives a direction in the
/// unit box and a fraction of `limit`.
fn moved<V: Vector>(pos: &[V], dirs: &[f64], limit: f64) -> Vec<V> {
    pos.iter()
        .zip(dirs.chunks_exact(V::DIM + 1))
        .map(|(&x, d)| {
            let v = V::from_slice(d);
            let n = v.norm();
            if n > 0.0 { x + v * (0.999 * limit * d[V::DIM] / n) } else { x }
        })
        .collect()
}

fn check_verlet<V: Vector>(
    coords: &[f64],
    factors: &[f64],
    dirs: &[f64],
    r0: f64,
    skin: f64,
) -> Result<(), TestCaseError> {
    let (pos, radius) = cloud::<V>(coords, factors, r0);
    let mut s = VerletSearch::new(skin);
    prop_assert!(s.update(&pos, &radius));
    let list = as_vecs(s.list());
    // At build: exactly the pairs within 0.5 (R_i + R_j) + skin.
    prop_assert_eq!(&list, &brute(&pos, &radius, skin));
    prop_assert_eq!(s.list().n_pairs(), list.iter().map(Vec::len).sum::<usize>());
    if skin > 0.0 {
        // Moved by less than skin / 2: no rebuild, and the list still holds every
        // pair within 0.5 (R_i + R_j), and only pairs within 0.5 (R_i + R_j) + 2 skin
        // now (within + skin of the build positions, checked above).
        let x1 = moved(&pos, dirs, 0.5 * skin);
        prop_assert!(!s.update(&x1, &radius));
        prop_assert!(is_subset(&brute(&x1, &radius, 0.0), &list));
        prop_assert!(is_subset(&list, &brute(&x1, &radius, 2.0 * skin)));
        // A rebuild at the new positions equals brute force there.
        s.rebuild(&x1, &radius);
        prop_assert_eq!(as_vecs(s.list()), brute(&x1, &radius, skin));
        prop_assert_eq!(s.n_rebuilds(), 2);
    }
    Ok(())
}

fn check_within<V: Vector>(coords: &[f64], q: &[f64], r: f64, cell: f64) -> Result<(), TestCaseError> {
    let pos: Vec<V> = coords.chunks_exact(V::DIM).map(V::from_slice).collect();
    let x = V::from_slice(q);
    let g = CellGrid::from_points(&pos, cell);
    let mut got = Vec::new();
    g.for_each_within(&pos, x, r, |j| got.push(j));
    got.sort_unstable();
    let want: Vec<usize> = (0..pos.len()).filter(|&j| (pos[j] - x).norm2() < r * r).collect();
    prop_assert_eq!(got, want);
    // Points moved by less than d = r / 4 since the build: every point now
    // within r - d is visited, and only points now within r.
    let d = 0.25 * r;
    let dirs: Vec<f64> = coords.iter().cycle().skip(1).take(pos.len() * (V::DIM + 1)).map(|c| c.abs()).collect();
    let x1 = moved(&pos, &dirs, d);
    let mut got = Vec::new();
    g.for_each_within(&x1, x, r, |j| got.push(j));
    prop_assert!(got.iter().all(|&j| (x1[j] - x).norm2() < r * r));
    for j in 0..x1.len() {
        if (x1[j] - x).norm() < r - d {
            prop_assert!(got.contains(&j), "missed {}", j);
        }
    }
    Ok(())
}

/// Multi-level and periodic search against brute force (minimum image) in
/// the box [-1, 1)^DIM, periodic along the axes set in `mask`; points lie in
/// [-1.5, 1.5) so some start outside the box. Radii are `r0 ratio^u`, u in
/// [0, 1]. Checks the build, moves within the skin (some particles wrapped by
/// the caller, which is no move), and a move that forces a rebuild.
fn check_multiscale<V: Vector>(
    coords: &[f64],
    us: &[f64],
    dirs: &[f64],
    r0: f64,
    ratio: f64,
    skin: f64,
    mask: usize,
) -> Result<(), TestCaseError> {
    let pos: Vec<V> = coords.chunks_exact(V::DIM).map(|c| V::from_slice(c) * 1.5).collect();
    let radius: Vec<f64> = us[..pos.len()].iter().map(|u| r0 * ratio.powf(*u)).collect();
    let axes = [mask & 1 != 0, mask & 2 != 0, mask & 4 != 0];
    let one = V::from_slice(&[1.0; 3]);
    let per = Periodic::new(-one, one, axes);
    let mut s = VerletSearch::new(skin);
    s.set_periodic(Some(per));
    prop_assert!(s.update(&pos, &radius));
    let list = as_vecs(s.list());
    prop_assert_eq!(&list, &brute_periodic(&pos, &radius, skin, &per));
    // The grid holds every particle, on one level per factor 2 of cut-off at most.
    prop_assert_eq!(s.grid().len(), pos.len());
    let q = |r: f64| r + skin;
    let spread =
        q(radius.iter().cloned().fold(0.0, f64::max)) / q(radius.iter().cloned().fold(f64::INFINITY, f64::min));
    prop_assert!(s.grid().n_levels() <= 1 + spread.log2().floor() as usize);
    // A single level gives the same list.
    let mut single = VerletSearch::new(skin);
    single.set_periodic(Some(per));
    single.set_max_levels(1);
    single.rebuild(&pos, &radius);
    prop_assert_eq!(single.list(), s.list());

    let mut last = pos.clone();
    if skin > 0.0 {
        // Moved by less than skin / 2, every other particle then wrapped into
        // the box by the caller: no rebuild, and the list holds every pair now
        // within 0.5 (R_i + R_j), and only pairs within that + 2 skin.
        let mut x1 = moved(&pos, dirs, 0.5 * skin);
        for x in x1.iter_mut().step_by(2) {
            *x = per.wrap(*x);
        }
        prop_assert!(!s.update(&x1, &radius));
        prop_assert!(is_subset(&brute_periodic(&x1, &radius, 0.0, &per), &list));
        prop_assert!(is_subset(&list, &brute_periodic(&x1, &radius, 2.0 * skin, &per)));
        // One particle moved by more than skin / 2: the update rebuilds, and
        // equals brute force at the new positions.
        let mut x2 = moved(&x1, dirs, 2.0 * skin);
        x2[0] = pos[0] + V::unit(0) * (0.6 * skin);
        prop_assert!(s.update(&x2, &radius));
        prop_assert_eq!(as_vecs(s.list()), brute_periodic(&x2, &radius, skin, &per));
        prop_assert_eq!(s.n_rebuilds(), 2);
        last = x2;
    }

    // Radius queries on the search's multi-level grid, with the positions of
    // its build (some outside the box), minimum image.
    let gauge = per.wrap(V::from_slice(&coords[coords.len() - V::DIM..]) * 1.7);
    let r = 0.5 * (radius[0] + radius[radius.len() - 1]);
    let mut got = Vec::new();
    s.grid().for_each_within_periodic(&last, gauge, r, &per, |j| got.push(j));
    got.sort_unstable();
    let want: Vec<usize> = (0..last.len()).filter(|&j| per.delta(last[j], gauge).norm2() < r * r).collect();
    prop_assert_eq!(got, want);
    Ok(())
}

/// Multi-level grid (non-periodic) radius queries against brute force: the
/// gauge use of [`VerletSearch::grid`].
fn check_multilevel_within<V: Vector>(coords: &[f64], us: &[f64], r0: f64, r: f64) -> Result<(), TestCaseError> {
    let pos: Vec<V> = coords.chunks_exact(V::DIM).map(V::from_slice).collect();
    let radius: Vec<f64> = us[..pos.len()].iter().map(|u| r0 * 16f64.powf(*u)).collect();
    let mut s = VerletSearch::new(0.1 * r0);
    s.rebuild(&pos, &radius);
    let x = V::from_slice(&coords[..V::DIM]) * 1.2;
    let mut got = Vec::new();
    s.grid().for_each_within(&pos, x, r, |j| got.push(j));
    got.sort_unstable();
    let want: Vec<usize> = (0..pos.len()).filter(|&j| (pos[j] - x).norm2() < r * r).collect();
    prop_assert_eq!(got, want);
    Ok(())
}

fn coords(dim: usize) -> impl Strategy<Value = Vec<f64>> {
    (1usize..160).prop_flat_map(move |n| prop::collection::vec(-1.0..1.0f64, n * dim))
}

const FACTORS: usize = 160;
fn factors() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(1.0..4.0f64, FACTORS)
}
fn dirs(dim: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-1.0..1.0f64, FACTORS * (dim + 1)).prop_map(move |mut d| {
        // The last entry of each group is the fraction of the limit, in [0, 1).
        for g in d.chunks_exact_mut(dim + 1) {
            g[dim] = g[dim].abs();
        }
        d
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn verlet_2d_equals_brute_force(c in coords(2), f in factors(), d in dirs(2),
                                    r0 in 0.01..0.3f64, skin_frac in prop_oneof![Just(0.0), 0.01..0.5f64]) {
        check_verlet::<DVec2>(&c, &f, &d, r0, skin_frac * r0)?;
    }

    #[test]
    fn verlet_3d_equals_brute_force(c in coords(3), f in factors(), d in dirs(3),
                                    r0 in 0.02..0.5f64, skin_frac in prop_oneof![Just(0.0), 0.01..0.5f64]) {
        check_verlet::<DVec3>(&c, &f, &d, r0, skin_frac * r0)?;
    }

    #[test]
    fn within_2d_equals_brute_force(c in coords(2), q in prop::collection::vec(-1.5..1.5f64, 2),
                                    r in 0.0..1.0f64, cell in 0.02..1.0f64) {
        check_within::<DVec2>(&c, &q, r, cell)?;
    }

    #[test]
    fn within_3d_equals_brute_force(c in coords(3), q in prop::collection::vec(-1.5..1.5f64, 3),
                                    r in 0.0..1.0f64, cell in 0.02..1.0f64) {
        check_within::<DVec3>(&c, &q, r, cell)?;
    }
}

fn unit_interval() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(0.0..1.0f64, FACTORS)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    // Radii up to 16 times apart; twice the largest pair support plus skin
    // stays below the box length 2 (2 r0 16 (1 + 0.5) < 2).
    #[test]
    fn multiscale_periodic_2d_equals_brute_force(c in coords(2), u in unit_interval(), d in dirs(2),
                                                 r0 in 0.005..0.04f64, ratio in prop_oneof![Just(1.0), 1.0..16.0f64, Just(16.0)],
                                                 skin_frac in prop_oneof![Just(0.0), 0.01..0.5f64], mask in 0usize..4) {
        check_multiscale::<DVec2>(&c, &u, &d, r0, ratio, skin_frac * r0, mask)?;
    }

    #[test]
    fn multiscale_periodic_3d_equals_brute_force(c in coords(3), u in unit_interval(), d in dirs(3),
                                                 r0 in 0.005..0.04f64, ratio in prop_oneof![Just(1.0), 1.0..16.0f64, Just(16.0)],
                                                 skin_frac in prop_oneof![Just(0.0), 0.01..0.5f64], mask in 0usize..8) {
        check_multiscale::<DVec3>(&c, &u, &d, r0, ratio, skin_frac * r0, mask)?;
    }

    #[test]
    fn multilevel_within_2d_equals_brute_force(c in coords(2), u in unit_interval(), r0 in 0.01..0.1f64, r in 0.0..1.5f64) {
        check_multilevel_within::<DVec2>(&c, &u, r0, r)?;
    }

    #[test]
    fn multilevel_within_3d_equals_brute_force(c in coords(3), u in unit_interval(), r0 in 0.01..0.1f64, r in 0.0..1.5f64) {
        check_multilevel_within::<DVec3>(&c, &u, r0, r)?;
    }
}

/// A jittered lattice of `n_side^DIM` points, spacing 1, deterministic.
fn jittered<V: Vector>(n_side: usize, jitter: f64) -> Vec<V> {
    let mut s = 0x9E37_79B9_7F4A_7C15u64;
    let mut u = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let n = n_side.pow(V::DIM as u32);
    (0..n)
        .map(|k| {
            let mut x = V::ZERO;
            let mut k = k;
            for a in 0..V::DIM {
                x[a] = (k % n_side) as f64 + jitter * u();
                k /= n_side;
            }
            x
        })
        .collect()
}

fn build_in_pool<V: Vector>(threads: usize, pos: &[V], radius: &[f64], skin: f64) -> NeighbourList {
    build_in_pool_periodic(threads, pos, radius, skin, None)
}

fn build_in_pool_periodic<V: Vector>(
    threads: usize,
    pos: &[V],
    radius: &[f64],
    skin: f64,
    periodic: Option<Periodic<V>>,
) -> NeighbourList {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut s = VerletSearch::new(skin);
        s.set_periodic(periodic);
        s.rebuild(pos, radius);
        s.list().clone()
    })
}

#[test]
fn list_is_identical_with_one_and_two_threads() {
    let pos = jittered::<DVec3>(28, 0.4);
    let radius: Vec<f64> = (0..pos.len()).map(|i| 2.6 * (1.0 + (i % 7) as f64 / 6.0)).collect();
    let a = build_in_pool(1, &pos, &radius, 0.3);
    let b = build_in_pool(2, &pos, &radius, 0.3);
    assert!(a.n_pairs() > 0);
    assert_eq!(a, b);
    let pos = jittered::<DVec2>(150, 0.4);
    let radius = vec![2.6; pos.len()];
    assert_eq!(build_in_pool(1, &pos, &radius, 0.2), build_in_pool(2, &pos, &radius, 0.2));
}

#[test]
fn multi_level_periodic_list_is_identical_with_one_and_two_threads() {
    // Five levels of radius, 0.6 to 16 x 0.6, in a box periodic along x and z
    // (not y), with the particles shifted so that many start outside it.
    let pos: Vec<DVec3> = jittered::<DVec3>(20, 0.5).iter().map(|&x| x + DVec3::new(7.0, 0.0, -3.0)).collect();
    let radius: Vec<f64> = (0..pos.len()).map(|i| 0.6 * f64::from(1 << (i % 5))).collect();
    let per = Periodic::new(DVec3::splat(-0.5), DVec3::splat(19.5), [true, false, true]);
    let a = build_in_pool_periodic(1, &pos, &radius, 0.2, Some(per));
    let b = build_in_pool_periodic(2, &pos, &radius, 0.2, Some(per));
    assert!(a.n_pairs() > 0);
    assert_eq!(a, b);
    let pos = jittered::<DVec2>(120, 0.4);
    let radius: Vec<f64> = (0..pos.len()).map(|i| if (i % 120) < 60 { 1.3 } else { 5.2 }).collect();
    let per = Periodic::new(DVec2::splat(-0.5), DVec2::splat(119.5), [false, true, false]);
    assert_eq!(
        build_in_pool_periodic(1, &pos, &radius, 0.2, Some(per)),
        build_in_pool_periodic(2, &pos, &radius, 0.2, Some(per))
    );
}

#[test]
fn medium_lattice_equals_brute_force_through_the_parallel_split() {
    // Enough particles that the fill pass splits into many rayon tasks.
    let pos = jittered::<DVec2>(60, 0.5);
    let radius: Vec<f64> = (0..pos.len()).map(|i| 1.3 + (i % 5) as f64 * 0.6).collect();
    let mut s = VerletSearch::new(0.25);
    s.rebuild(&pos, &radius);
    assert_eq!(as_vecs(s.list()), brute(&pos, &radius, 0.25));
}

#[test]
fn cell_sorted_particles_give_the_same_pairs() {
    let pos = jittered::<DVec3>(12, 0.5);
    let radius: Vec<f64> = (0..pos.len()).map(|i| 1.5 + (i % 3) as f64).collect();
    let mut perm = Vec::new();
    cell_sort_permutation(&pos, 2.0, &mut perm);
    let (mut p2, mut r2, mut s1, mut s2) = (pos.clone(), radius.clone(), Vec::new(), Vec::new());
    apply_permutation(&perm, &mut p2, &mut s1);
    apply_permutation(&perm, &mut r2, &mut s2);
    let mut a = VerletSearch::new(0.1);
    a.rebuild(&pos, &radius);
    let mut b = VerletSearch::new(0.1);
    b.rebuild(&p2, &r2);
    // Pair (i, j) in the sorted numbering is (perm[i], perm[j]) in the original one.
    for (i_new, &i_old) in perm.iter().enumerate() {
        let mut mapped: Vec<u32> = b.list().neighbours(i_new).iter().map(|&j| perm[j as usize]).collect();
        mapped.sort_unstable();
        assert_eq!(mapped, a.list().neighbours(i_old as usize));
    }
}

#[test]
fn particles_in_the_grids_own_order_give_ascending_lists_on_every_level() {
    // Three scales (three levels), then renumbered in the search grid's order:
    // the build then skips sorting, so its lists must come out ascending.
    let mut pos = jittered::<DVec2>(40, 0.5);
    let radius: Vec<f64> = (0..pos.len()).map(|i| [1.3, 2.9, 6.1][(i / 7 + i) % 3]).collect();
    let mut s = VerletSearch::new(0.2);
    s.rebuild(&pos, &radius);
    assert_eq!(s.grid().n_levels(), 3);
    let perm = s.grid().sorted_indices().to_vec();
    let (mut r2, mut s1, mut s2) = (radius.clone(), Vec::new(), Vec::new());
    apply_permutation(&perm, &mut pos, &mut s1);
    apply_permutation(&perm, &mut r2, &mut s2);
    s.rebuild(&pos, &r2);
    assert_eq!(s.grid().sorted_indices(), (0..pos.len() as u32).collect::<Vec<_>>());
    assert_eq!(as_vecs(s.list()), brute(&pos, &r2, 0.2));
}
