//! The [`Vector`] trait: what solver code needs of a 2D or 3D vector.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Index, IndexMut, Mul, Neg, Sub, SubAssign};

use glam::{DMat2, DMat3, DVec2, DVec3};

use crate::Face;

/// A small square matrix matching a [`Vector`] (for renormalised gradients).
pub trait Matrix<V>: Copy + Send + Sync + Debug + Add<Output = Self> + Mul<f64, Output = Self> {
    /// All zeros.
    const ZERO: Self;
    /// The identity.
    const IDENTITY: Self;
    /// Outer product a b^T.
    fn outer(a: V, b: V) -> Self;
    /// Matrix times vector.
    fn mul_vec(&self, v: V) -> V;
    /// Determinant.
    fn det(&self) -> f64;
    /// Inverse; the caller checks [`Matrix::det`] first.
    fn inv(&self) -> Self;
}

/// A fixed-size f64 vector in 2 or 3 dimensions.
pub trait Vector:
    Copy
    + Send
    + Sync
    + Debug
    + PartialEq
    + Default
    + Add<Output = Self>
    + Sub<Output = Self>
    + Neg<Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign
    + SubAssign
    + Index<usize, Output = f64>
    + IndexMut<usize>
    + 'static
{
    /// Number of components.
    const DIM: usize;
    /// The zero vector.
    const ZERO: Self;
    /// The matching square matrix.
    type Mat: Matrix<Self>;
    /// The flat boundary face of this dimension: a segment in 2D, a triangle in 3D.
    type Face: Face<Self>;
    /// Unit vector along axis `a`.
    fn unit(a: usize) -> Self;
    /// Dot product.
    fn dot(self, o: Self) -> f64;
    /// Squared Euclidean norm.
    fn norm2(self) -> f64 {
        self.dot(self)
    }
    /// Euclidean norm.
    fn norm(self) -> f64 {
        self.norm2().sqrt()
    }
    /// Component-wise minimum.
    fn min_c(self, o: Self) -> Self;
    /// Component-wise maximum.
    fn max_c(self, o: Self) -> Self;
    /// Build from the first `DIM` entries of a slice.
    fn from_slice(s: &[f64]) -> Self;
    /// Components as (x, y, z) for output; 2D (x, z) maps to (x, 0, z).
    fn to_xyz(self) -> [f64; 3];
    /// The vertical (gravity) component: y of a `DVec2` (the x-z plane), z of a `DVec3`.
    fn vertical(self) -> f64 {
        self[Self::DIM - 1]
    }
    /// True when every component is finite.
    fn is_finite_v(self) -> bool;
}

impl Matrix<DVec2> for DMat2 {
    const ZERO: Self = DMat2::ZERO;
    const IDENTITY: Self = DMat2::IDENTITY;
    fn outer(a: DVec2, b: DVec2) -> Self {
        DMat2::from_cols(a * b.x, a * b.y)
    }
    fn mul_vec(&self, v: DVec2) -> DVec2 {
        *self * v
    }
    fn det(&self) -> f64 {
        self.determinant()
    }
    fn inv(&self) -> Self {
        self.inverse()
    }
}

impl Matrix<DVec3> for DMat3 {
    const ZERO: Self = DMat3::ZERO;
    const IDENTITY: Self = DMat3::IDENTITY;
    fn outer(a: DVec3, b: DVec3) -> Self {
        DMat3::from_cols(a * b.x, a * b.y, a * b.z)
    }
    fn mul_vec(&self, v: DVec3) -> DVec3 {
        *self * v
    }
    fn det(&self) -> f64 {
        self.determinant()
    }
    fn inv(&self) -> Self {
        self.inverse()
    }
}

impl Vector for DVec2 {
    const DIM: usize = 2;
    const ZERO: Self = DVec2::ZERO;
    type Mat = DMat2;
    type Face = crate::Segment;
    fn unit(a: usize) -> Self {
        let mut v = DVec2::ZERO;
        v[a] = 1.0;
        v
    }
    fn dot(self, o: Self) -> f64 {
        DVec2::dot(self, o)
    }
    fn min_c(self, o: Self) -> Self {
        self.min(o)
    }
    fn max_c(self, o: Self) -> Self {
        self.max(o)
    }
    fn from_slice(s: &[f64]) -> Self {
        DVec2::new(s[0], s[1])
    }
    fn to_xyz(self) -> [f64; 3] {
        [self.x, 0.0, self.y]
    }
    fn is_finite_v(self) -> bool {
        self.is_finite()
    }
}

impl Vector for DVec3 {
    const DIM: usize = 3;
    const ZERO: Self = DVec3::ZERO;
    type Mat = DMat3;
    type Face = crate::Triangle;
    fn unit(a: usize) -> Self {
        let mut v = DVec3::ZERO;
        v[a] = 1.0;
        v
    }
    fn dot(self, o: Self) -> f64 {
        DVec3::dot(self, o)
    }
    fn min_c(self, o: Self) -> Self {
        self.min(o)
    }
    fn max_c(self, o: Self) -> Self {
        self.max(o)
    }
    fn from_slice(s: &[f64]) -> Self {
        DVec3::new(s[0], s[1], s[2])
    }
    fn to_xyz(self) -> [f64; 3] {
        self.to_array()
    }
    fn is_finite_v(self) -> bool {
        self.is_finite()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn roundtrip<V: Vector>() {
        let a = V::from_slice(&[1.0, -2.0, 3.0]);
        let m = V::Mat::outer(a, a) + V::Mat::IDENTITY;
        let b = m.inv().mul_vec(m.mul_vec(a));
        assert!((b - a).norm() < 1e-12);
        assert_eq!(V::unit(V::DIM - 1).vertical(), 1.0);
    }

    #[test]
    fn matrices_invert_in_both_dimensions() {
        roundtrip::<DVec2>();
        roundtrip::<DVec3>();
    }
}
