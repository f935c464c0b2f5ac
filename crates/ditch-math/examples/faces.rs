//! One function, both dimensions: the closest point of a face (segment in 2D, triangle in 3D)
//! to a point, written once over `Vector` and `Face`, as solver code is.
//!
//! Printed per dimension: the face's normal and measure, the closest point to a few probes
//! with its vertex weights and signed distance, and the box around the face grown by a reach
//! (what a contact search buckets). 2D vectors are the x-z plane and print as (x, 0, z).
//!
//! `cargo run --release -p ditch-math --example faces`

use ditch_math::{Aabb, DVec2, DVec3, Face, Segment, Triangle, Vector};

/// Closest point, weights and signed distance (positive on the normal's side) of `p` to `f`.
fn probe<V: Vector>(f: &V::Face, p: V) -> (V, [f64; 3], f64) {
    let (c, w) = f.closest(p);
    let side = (p - c).dot(f.normal());
    (c, w, (p - c).norm().copysign(side))
}

/// A vector as (x, y, z) to 3 decimals (+ 0.0 turns -0 into 0).
fn xyz<V: Vector>(v: V) -> String {
    let [x, y, z] = v.to_xyz().map(|c| c + 0.0);
    format!("({x:.3}, {y:.3}, {z:.3})")
}

fn show<V: Vector>(name: &str, f: V::Face, probes: &[V]) {
    let nv = <V::Face as Face<V>>::NV;
    println!("{name}: {nv} vertices, normal {}, measure {}", xyz(f.normal()), f.measure());
    for &p in probes {
        let (c, w, d) = probe(&f, p);
        let w = w.map(|wk| format!("{wk:.3}")).join(", ");
        println!("  probe {} -> closest {}, weights ({w}), signed distance {d:+.4}", xyz(p), xyz(c));
    }
    let reach = 0.1;
    let bbox = Aabb::from_points((0..nv).map(|k| f.vertex(k))).expect("a face has vertices").inflate(reach);
    let inside = probes.iter().filter(|&&p| bbox.contains(p)).count();
    println!("  box grown by {reach}: {} .. {}, holds {inside} of the probes", xyz(bbox.min), xyz(bbox.max));
}

fn main() {
    // The top of a body, left to right in the x-z plane: the normal points up, into the water.
    let seg = Segment::new(DVec2::new(0.0, 0.0), DVec2::new(1.0, 0.0));
    show("segment", seg, &[DVec2::new(0.25, 0.05), DVec2::new(1.2, 0.1), DVec2::new(0.5, -0.02)]);
    let tri = Triangle::new(DVec3::ZERO, DVec3::X, DVec3::Y);
    show("triangle", tri, &[DVec3::new(0.2, 0.3, 0.05), DVec3::new(1.0, 1.0, 0.0), DVec3::new(-0.5, 0.2, -0.3)]);
}
