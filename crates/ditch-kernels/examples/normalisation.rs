//! What a kernel must satisfy, checked for both kernels in 2D and 3D, and the water EOS.
//!
//! Printed per kernel and dimension:
//! - the normalisation integral of W over its support (Simpson on the radius), which is 1;
//! - the lattice sum of W dx^d (the SPH colour of a lattice) at h = 1.3 dx and 1.5 dx,
//!   close to 1 but not exactly: what a particle at rest in a lattice sees;
//! - the largest gap between `Kernel::grad` and a central difference of `Kernel::w`
//!   along a direction, relative to the largest gradient.
//!
//! Then the Tait water EOS: pressure and sound speed at 1 % compression, and the density
//! that 1 kPa takes.
//!
//! `cargo run --release -p ditch-kernels --example normalisation`

use std::f64::consts::PI;

use ditch_kernels::{CubicSpline, EquationOfState, Kernel, Tait, Wendland};
use ditch_math::{DVec2, DVec3, Vector};

/// Integral of W over R^d by Simpson's rule on r in [0, 2h] with the shell measure 2 pi r
/// (2D) or 4 pi r^2 (3D).
fn radial_integral<K: Kernel, V: Vector>(h: f64) -> f64 {
    let n = 2000;
    let dr = K::SUPPORT * h / n as f64;
    let shell = |r: f64| if V::DIM == 2 { 2.0 * PI * r } else { 4.0 * PI * r * r };
    let sum: f64 = (0..=n)
        .map(|i| {
            let r = i as f64 * dr;
            let weight = if i == 0 || i == n { 1.0 } else { 2.0 + 2.0 * (i % 2) as f64 };
            weight * K::w::<V>(r, h) * shell(r)
        })
        .sum();
    sum * dr / 3.0
}

/// Sum of W dx^d over a lattice of spacing `dx` around a lattice point.
fn lattice_sum<K: Kernel, V: Vector>(h: f64, dx: f64) -> f64 {
    let m = (K::SUPPORT * h / dx).ceil() as i64;
    let side = (2 * m + 1) as usize;
    let count = side.pow(V::DIM as u32);
    let sum: f64 = (0..count)
        .map(|k| {
            let (mut x, mut k) = (V::ZERO, k);
            for a in 0..V::DIM {
                x[a] = ((k % side) as i64 - m) as f64 * dx;
                k /= side;
            }
            K::w::<V>(x.norm(), h)
        })
        .sum();
    sum * dx.powi(V::DIM as i32)
}

/// Largest |grad W - central difference of W| along a fixed direction over the support,
/// relative to the largest |grad W|.
fn gradient_check<K: Kernel, V: Vector>(h: f64) -> f64 {
    let mut dir = V::ZERO;
    for a in 0..V::DIM {
        dir[a] = 1.0 + a as f64;
    }
    let dir = dir / dir.norm();
    let e = 1e-6 * h;
    let (mut worst, mut largest) = (0.0f64, 0.0f64);
    for i in 1..400 {
        let x = dir * (i as f64 / 400.0 * K::SUPPORT * h);
        let g = K::grad(x, x.norm(), h);
        let mut fd = V::ZERO;
        for a in 0..V::DIM {
            let (xp, xm) = (x + V::unit(a) * e, x - V::unit(a) * e);
            fd[a] = (K::w::<V>(xp.norm(), h) - K::w::<V>(xm.norm(), h)) / (2.0 * e);
        }
        worst = worst.max((g - fd).norm());
        largest = largest.max(g.norm());
    }
    worst / largest
}

fn report<K: Kernel, V: Vector>(name: &str) {
    let dx = 0.01;
    println!(
        "{name} {}D: integral {:.12}, lattice sum {:.4} (h = 1.3 dx) {:.4} (h = 1.5 dx), gradient gap {:.1e}",
        V::DIM,
        radial_integral::<K, V>(1.3 * dx),
        lattice_sum::<K, V>(1.3 * dx, dx),
        lattice_sum::<K, V>(1.5 * dx, dx),
        gradient_check::<K, V>(1.3 * dx)
    );
}

fn main() {
    report::<Wendland, DVec2>("Wendland C2  ");
    report::<Wendland, DVec3>("Wendland C2  ");
    report::<CubicSpline, DVec2>("cubic spline ");
    report::<CubicSpline, DVec3>("cubic spline ");

    let eos = Tait::water(50.0);
    let rho = 1.01 * eos.rho0;
    println!(
        "Tait water, c0 = {} m/s: p({rho} kg/m^3) = {:.1} Pa, c = {:.2} m/s; p = 1 kPa at rho = {:.4} kg/m^3",
        eos.c0,
        eos.pressure(rho),
        eos.sound_speed(rho),
        eos.density(1e3)
    );
}
