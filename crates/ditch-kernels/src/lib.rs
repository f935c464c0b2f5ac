//! Smoothing kernels and equations of state for weakly-compressible SPH.
//!
//! Kernels are zero-sized types behind the [`Kernel`] trait, so solver loops are
//! generic over them and pay no dispatch. W(r, h) = sigma_d / h^d f(r/h) with a
//! compact support of [`Kernel::SUPPORT`] h. Equations of state give pressure and
//! sound speed from density behind [`EquationOfState`].
//!
//! Not for: neighbour search, particle storage (see ditch-neighbours, ditch-particles).
//!
//! ```
//! use ditch_kernels::{Kernel, Wendland, EquationOfState, Tait};
//! use ditch_math::DVec2;
//! let h = 0.01;
//! // The kernel peaks at r = 0 and vanishes at its support 2h.
//! assert!(Wendland::w::<DVec2>(0.0, h) > 0.0);
//! assert_eq!(Wendland::w::<DVec2>(2.0 * h, h), 0.0);
//! let eos = Tait::water(50.0);
//! assert_eq!(eos.pressure(1000.0), 0.0);
//! assert!((eos.sound_speed(1000.0) - 50.0).abs() < 1e-12);
//! ```

mod eos;
mod kernel;

pub use eos::{EquationOfState, Linear, Tait};
pub use kernel::{CubicSpline, Kernel, Wendland};

/// The README's examples, compiled and run as doc-tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
