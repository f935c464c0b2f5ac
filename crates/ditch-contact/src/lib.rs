//! Contact between slave points (SPH particles) and master faces (a wall segment, a body
//! triangle, the outer face of an FE part), by penalty springs (Groenenboom & Siemann 2015,
//! section 2.2), in two kinds:
//!
//! - [`Contact`], sliding node-to-face contact: slaves that come closer than the contact
//!   thickness to a face are pushed back by a force proportional to the penetration; the
//!   equal and opposite force goes to the face's nodes through the closest point's weights.
//!   Faces are one-sided (outer faces of solids) or two-sided (shell and beam mid-surfaces,
//!   with half their thickness added to the reach, see below); optional Coulomb friction.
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
//! # Two-sided faces: no water through a thin shell
//!
//! A shell's mid-surface has water on both sides, and the penalty layer alone cannot tell
//! which side a slave belongs to once it has crossed the mid-surface. So [`Contact::apply`]
//! takes the slaves' stable ids, and each [`MasterSurface`] remembers, for every slave
//! within reach of one of its two-sided faces, that face and the side of it the slave is
//! on. At the next call the slave is pushed back to that side wherever it is found: behind
//! it, it has crossed, its depth is the reach plus its distance past the mid-surface, and
//! the crossing is counted ([`Contact::crossings`], [`Contact::total_crossings`]). The rule
//! and its limits:
//!
//! - When the nearest face changes, the side carries over through the orientation of the
//!   surface, found once from the faces (faces joined by edges of exactly two faces, or 2D
//!   nodes of exactly two segments, form a sheet whose normals are made consistent): right
//!   at any fold angle, between faces of one sheet that share a node. Across a T-junction,
//!   to another shell or to a face that shares no node with the last one, the side is taken
//!   afresh from where the slave is.
//! - A free edge (3D: an edge of one face; 2D: a segment end used by one segment) pushes a
//!   slave whose closest point is on it away from it, along (x - c)/|x - c|: the contact
//!   surface wraps round the edge, as in LS-DYNA's automatic contacts (Hallquist 2006, LS-DYNA
//!   Theory Manual, contact chapter). Going round a free edge is no crossing: there the
//!   memory takes the side the slave is on.
//! - The memory lasts from one call to the next on the same surface: a slave out of reach of
//!   every face, or absent, is forgotten (one that leaves the reach behind its face, through
//!   it, is counted first); [`MasterSurface::forget_sides`] forgets all, for slaves that
//!   jumped (a periodic wrap). It catches a crossing when the relative normal speed is below
//!   the reach per step; faster, the slave is first seen behind and taken to belong there.
//! - Where nothing crosses and no edge is free, the forces are those of the memoryless rule
//!   (push away from the side the slave is on), bit for bit; one-sided faces are unchanged.
//!
//! ```
//! use ditch_contact::{Contact, ContactParams, MasterSurface, Slaves};
//! use ditch_math::DVec2;
//! // A shell 2 mm thick from (-1, 0) to (1, 0); the particle (id 7) is above it...
//! let mut shell = MasterSurface::new(vec![DVec2::new(-1.0, 0.0), DVec2::new(1.0, 0.0)], vec![[0, 1, 0]])
//!     .with_half_thickness(vec![0.001]);
//! let mut contact = Contact::new(ContactParams { thickness: 0.01, ..ContactParams::default() }, 100.0);
//! let (vel, mass, ids) = ([DVec2::new(0.0, -40.0)], [0.1], [7]);
//! let mut force = [DVec2::ZERO];
//! contact.apply(Slaves { pos: &[DVec2::new(0.0, 0.006)], vel: &vel, mass: &mass }, &ids, &mut shell, &mut force);
//! // ...and one step later 4 mm below its mid-surface: pushed back up, the crossing counted
//! let mut force = [DVec2::ZERO];
//! contact.apply(Slaves { pos: &[DVec2::new(0.0, -0.004)], vel: &vel, mass: &mass }, &ids, &mut shell, &mut force);
//! assert!(force[0].y > 0.0);
//! assert_eq!((contact.crossings(), contact.total_crossings()), (1, 1));
//! ```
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
