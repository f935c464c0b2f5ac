//! Faces and boxes against brute force: the closest point on a segment or triangle is the
//! nearest of a dense sampling of the face, its weights reproduce it, and the `Face` view
//! agrees with the concrete types; boxes hold the points they were made from.

use ditch_math::{Aabb, DVec2, DVec3, Face, Segment, Triangle, Vector};
use proptest::prelude::*;

/// Samples per edge of the brute-force search.
const N: usize = 200;

fn v2() -> impl Strategy<Value = DVec2> {
    (-1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, z)| DVec2::new(x, z))
}

fn v3() -> impl Strategy<Value = DVec3> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

/// The least distance from `p` to the samples: within the samples' spacing of the true one.
fn nearest<V: Vector>(p: V, samples: impl Iterator<Item = V>) -> f64 {
    samples.map(|s| (p - s).norm()).fold(f64::INFINITY, f64::min)
}

proptest! {
    #[test]
    fn segment_closest_point_is_the_nearest_sample(a in v2(), b in v2(), p in v2()) {
        let s = Segment::new(a, b);
        let (c, t) = s.closest_point(p);
        let d_bf = nearest(p, (0..=N).map(|k| a + (b - a) * (k as f64 / N as f64)));
        let gap = s.length() / N as f64;
        let d = (p - c).length();
        prop_assert!(d <= d_bf + 1e-12 && d >= d_bf - gap, "{d} against {d_bf} (gap {gap})");
        prop_assert!((0.0..=1.0).contains(&t) && (a + (b - a) * t - c).length() < 1e-12);
        // the Face view: the same point, weights (1 - t, t, 0), the signed distance along the normal
        let (cf, w) = Face::closest(&s, p);
        prop_assert_eq!((cf, w), (c, [1.0 - t, t, 0.0]));
        let (sd, n, _) = s.signed_distance(p);
        prop_assert!((sd - (p - a).dot(n)).abs() < 1e-12);
    }

    #[test]
    fn triangle_closest_point_is_the_nearest_sample(a in v3(), b in v3(), c in v3(), p in v3()) {
        let t = Triangle::new(a, b, c);
        prop_assume!(t.area() > 1e-3);
        let (q, w) = t.closest_point(p);
        // barycentric grid (i, j) with i + j <= N; neighbouring samples are an edge / N apart
        let samples = (0..=N).flat_map(|i| (0..=N - i).map(move |j| (i as f64 / N as f64, j as f64 / N as f64)));
        let edge = [(b - a).length(), (c - b).length(), (a - c).length()].into_iter().fold(0.0, f64::max);
        let d_bf = nearest(p, samples.map(|(u, v)| a + (b - a) * u + (c - a) * v));
        let gap = edge / N as f64;
        let d = (p - q).length();
        prop_assert!(d <= d_bf + 1e-12 && d >= d_bf - gap, "{d} against {d_bf} (gap {gap})");
        prop_assert!(w.iter().all(|&wk| (-1e-12..=1.0 + 1e-12).contains(&wk)));
        prop_assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        prop_assert!((a * w[0] + b * w[1] + c * w[2] - q).length() < 1e-12);
    }

    /// Moving a face and the point together moves the closest point with them.
    #[test]
    fn closest_points_follow_a_translation(a in v3(), b in v3(), c in v3(), p in v3(), d in v3()) {
        let t = Triangle::new(a, b, c);
        prop_assume!(t.area() > 1e-3);
        let (q, w) = t.closest(p);
        let (qd, wd) = t.translated(d).closest(p + d);
        prop_assert!((qd - q - d).length() < 1e-9);
        prop_assert!(w.iter().zip(wd).all(|(x, y)| (x - y).abs() < 1e-6));
        prop_assert!((t.translated(d).normal() - t.normal()).length() < 1e-9);
    }

    #[test]
    fn a_box_holds_its_points(pts in prop::collection::vec(v3(), 1..50), grow in 0.0..1.0f64) {
        let b = Aabb::from_points(pts.iter().copied()).unwrap();
        prop_assert!(pts.iter().all(|&p| b.contains(p)));
        let g = b.inflate(grow);
        prop_assert!((g.extent() - b.extent() - DVec3::splat(2.0 * grow)).length() < 1e-12);
    }
}

/// A triangle's normal follows the right-hand rule and is orthogonal to its edges; the
/// `Face` built from nodes is the triangle of those nodes.
#[test]
fn triangle_normal_and_faces_from_nodes() {
    let (a, b, c) = (DVec3::new(0.1, 0.2, 0.3), DVec3::new(1.0, 0.0, 0.5), DVec3::new(0.0, 1.5, -0.2));
    let t = <Triangle as Face<DVec3>>::from_nodes([a, b, c]);
    assert_eq!(t, Triangle::new(a, b, c));
    let n = t.normal();
    assert!((n.length() - 1.0).abs() < 1e-15 && n.dot(b - a).abs() < 1e-15 && n.dot(c - a).abs() < 1e-15);
    assert!(n.dot((b - a).cross(c - a)) > 0.0);
    assert_eq!(Face::measure(&t), t.area());
    assert_eq!(Aabb::<DVec3>::from_points([]), None);
}

/// A 2D vector is (x, z): output puts it in the x-z plane, and its vertical is z.
#[test]
fn two_d_is_the_x_z_plane() {
    let v = DVec2::new(1.5, -2.0);
    assert_eq!(v.to_xyz(), [1.5, 0.0, -2.0]);
    assert_eq!(v.vertical(), -2.0);
    assert_eq!(DVec3::new(1.0, 2.0, 3.0).vertical(), 3.0);
    assert_eq!(<DVec2 as Vector>::from_slice(&[4.0, 5.0, 6.0]), DVec2::new(4.0, 5.0));
}
