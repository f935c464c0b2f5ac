//! Contact between slave points (SPH particles) and master faces (a wall segment, a body
//! triangle, the outer face of an FE part), by penalty springs (Groenenboom & Siemann 2015,
//! section 2.2), in two kinds:
//!
//! - [`Contact`], sliding node-to-face contact: slaves that come closer than the contact
//!   thickness to a face are pushed back by a force proportional to the penetration; the
//!   equal and opposite force goes to the face's nodes through the closest point's weights.
//!   Faces are one-sided (outer faces of solids) or two-sided (shell and beam mid-surfaces,
//!   with half their thickness added to the reach); optional Coulomb friction.
//! - [`TiedContact`], tied contact for an artificial interface inside one body of water
//!   (particles on one side, elastic-fluid solid elements on the other, as in the far field
//!   of the paper's ditching pool, section 4.2): slaves found within a tie distance of the
//!   faces at the start are held to them in tension as well as compression, along the normal
//!   with free sliding (the default: water has no shear stiffness) or in every direction.
//!
//! Slaves and masters are plain arrays ([`Slaves`], [`MasterSurface`]): the
//! crate knows no particle and no element, so the fluid and the structure stay
//! independent of each other.
//!
//! Not for: self-contact of structures, node-to-node ties between meshes.
//!
//! ```
//! use ditch_contact::{ContactParams, MasterSurface, Slaves, Contact};
//! use ditch_math::DVec2;
//! // A floor segment from (-1, 0) to (1, 0): its normal points up (+z).
//! let floor = MasterSurface::new(vec![DVec2::new(-1.0, 0.0), DVec2::new(1.0, 0.0)], vec![[0, 1, 0]]);
//! let params = ContactParams { thickness: 0.01, ..ContactParams::default() };
//! let mut contact = Contact::new(params, 100.0);
//! let (pos, vel, mass) = ([DVec2::new(0.0, 0.004)], [DVec2::ZERO], [0.1]);
//! let mut force = [DVec2::ZERO];
//! let mut surf = floor;
//! contact.apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &[0], &mut surf, &mut force);
//! assert!(force[0].y > 0.0);                     // the particle is pushed up
//! assert!((surf.total_force() + force[0]).length() < 1e-12); // and the floor down
//! ```
//!
//! Tied, the same particle is also pulled back when it moves away (ties are keyed by a
//! stable particle id, here 42):
//!
//! ```
//! use ditch_contact::{MasterSurface, Slaves, TiedContact, TiedParams};
//! use ditch_math::DVec2;
//! let mut top = MasterSurface::new(vec![DVec2::new(-1.0, 0.0), DVec2::new(1.0, 0.0)], vec![[0, 1, 0]]);
//! let mut tied = TiedContact::new(TiedParams { thickness: 0.005, ..TiedParams::default() }, 100.0);
//! let (vel, mass, ids) = ([DVec2::ZERO], [0.1], [42]);
//! assert_eq!(tied.tie(Slaves { pos: &[DVec2::new(0.0, 0.005)], vel: &vel, mass: &mass }, &ids, &top, 0.01), 1);
//! let mut force = [DVec2::ZERO];
//! tied.apply(Slaves { pos: &[DVec2::new(0.0, 0.006)], vel: &vel, mass: &mass }, &ids, &mut top, &mut force);
//! assert!(force[0].y < 0.0);                     // pulled back down
//! assert!((top.total_force() + force[0]).length() < 1e-12); // the face up
//! ```

mod grid;
mod penalty;
mod sides;
mod tied;

pub use penalty::{Contact, ContactParams, MasterSurface, Slaves};
pub use tied::{Tangential, Tie, TiedContact, TiedParams};

/// The README's examples, compiled and run as doc-tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
