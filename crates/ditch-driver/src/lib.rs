//! The scene and its time loop: a fluid, rigid walls and bodies, and finite-element
//! parts ([`FePart`], any `ditch_fe::Structure`) acting on it through penalty contact
//! or a tied interface ([`Interface`]), gauges, all on one explicit clock.
//!
//! A step: predict the full-step fluid state, refresh neighbours, apply the
//! density filter when due, compute fluid rates, add contact forces on both
//! sides, take dt = min(fluid CFL and force limits, contact limit, the
//! structures' element limits, dt_max), advance the leap-frog, the bodies and
//! the structures, then check the state. A scene pays only for the parts it
//! has: no body, no contact search; no FE part, no structure. A structure steps
//! with the scene's dt unless its part is subcycled ([`FePart::subcycle`]): then
//! it takes its own stable steps within the scene's, with the contact evaluated
//! at each (the particles moved on at their velocities) and the mean force on the
//! particles handed to the fluid, so it no longer sets the scene's dt.
//!
//! Not for: reading case files or writing output (ditch-io); observers see the
//! scene after each step through [`Observer`].
//!
//! ```
//! use ditch_driver::{Scene, RigidBody};
//! use ditch_kernels::{Tait, Wendland};
//! use ditch_math::DVec2;
//! use ditch_particles::Particles;
//! use ditch_sph::{Fluid, FluidParams};
//! let dx = 0.01;
//! let mut parts = Particles::default();
//! for k in 0..100 {
//!     let x = DVec2::new((k % 10) as f64 + 0.5, (k / 10) as f64 + 0.5) * dx;
//!     parts.push(x, DVec2::ZERO, 1000.0, 0.1, 1.3 * dx);
//! }
//! let fluid = Fluid::<_, Wendland, _>::new(parts, Tait::water(20.0), FluidParams::default(), DVec2::new(0.0, -9.81), vec![]);
//! let floor = RigidBody::polyline("floor", &[DVec2::new(-1.0, 0.0), DVec2::new(1.0, 0.0)], DVec2::ZERO);
//! let mut scene = Scene::new(fluid, vec![floor], Default::default(), dx);
//! for _ in 0..20 {
//!     scene.step().unwrap();
//! }
//! assert!(scene.bodies[0].force.y < 0.0); // the water pushes the floor down
//! ```

mod body;
mod part;
mod scene;

pub use body::RigidBody;
pub use part::{FePart, Interface, Probe};
pub use scene::{Follow, Gauge, Observer, RunError, Scene, SceneError};
