//! Contact against the organ's surface, not its nodes: the [`Boundary`] triangles a mesh
//! is wrapped in, and the [`proxy`] (god-object) that stays on them while the tool is inside.
//!
//! Beside the surface, the two contacts of a tool with the nodes themselves, which the probe
//! runs instead of the proxy: `node.rs`, every free node inside the tool's sphere pushed out
//! along the radius, and `grasp.rs`, the seized nodes held at their grasp points.
//!
//! The layers of surface contact, in the order a tick runs them:
//! - [`boundary`]: the surface as triangles of the mesh's nodes, oriented outward, each with
//!   its three neighbours across its edges, checked once when lent (closed for a solid, and
//!   consistently oriented); read-only, from flash for a baked mesh, or built into a
//!   [`BoundaryBuffer`] from a box or from any tetrahedral source;
//! - [`proxy`]: the contact point on the deformed surface. Out of contact, a scan of the
//!   boundary finds where the tool touches it; in contact, a walk over neighbouring
//!   triangles keeps the surface point nearest the tool, a fixed number of steps at most, and
//!   the normal there is shaded from the vertex normals;
//! - [`Probe::surface_tick`](crate::Probe::surface_tick) turns that contact into the device
//!   force, limited as every probe force is, and hands its opposite to the nodes around the
//!   contact point (the reaction's patch, [`proxy::NEIGHBOUR_SHARE`]), so that the two sum
//!   to zero. A probe needs room for the surface's
//!   [`widest_patch`](Boundary::widest_patch);
//! - [`coupling`]: the same contact as a stiffness inside the implicit step's solve, for
//!   couplings far stiffer than an explicit step takes;
//! - [`local`]: what a mesh step leaves the haptic loop, the contact's free point and the
//!   mesh's compliance there, so that the device's ticks run faster than the mesh's steps.

pub mod boundary;
pub mod coupling;
pub(crate) mod grasp;
pub mod local;
pub(crate) mod node;
pub mod proxy;

pub use boundary::{Boundary, BoundaryBuffer, NO_NEIGHBOUR};
pub use coupling::{CouplingContact, ImplicitCoupling, Share};
pub use local::LocalContact;
pub use proxy::{Anchor, Contact, ProxySettings};
