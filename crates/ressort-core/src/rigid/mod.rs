//! Rigid bodies, the lecture's second level (`SEED.md` §1): one set of parameters for a whole solid, its
//! state `x, q, P, L` a block of the engine's state ([`crate::state::Bodies`]) that every integrator steps.
//!
//! * [`shape`] — the shapes, as parry3d-f64 shapes (contacts, bounding boxes, mass properties);
//! * [`body`] — one body's constants: mass, principal inertia and frame, motion kind, damping, material;
//! * [`dynamics`] — the free motion `(ẋ, q̇, Ṗ, L̇)` of every body and its implicit steps;
//! * [`rotation`] — the implicit rotation of a step (Cayley), energy-exact for symplectic Euler;
//! * [`contact`] — which bodies touch which, and where (broad phase, parry's contact manifolds);
//! * [`joint`] — joints between bodies or a body and the world (ball, hinge, prismatic, fixed, distance),
//!   and the rows they add to the solver (`joint_rows`);
//! * [`solver`] — the contact and joint impulses of the World's constraints phase (soft step, Coulomb
//!   friction, restitution, warm starting).

pub mod body;
pub mod contact;
pub mod dynamics;
pub mod joint;
mod joint_rows;
pub mod rotation;
pub mod shape;
pub mod sleep;
pub mod solver;

pub use body::{BodyMotion, MassSpec, RigidBody, RigidBodyError};
pub use dynamics::RigidBodies;
pub use joint::{Joint, JointError, JointKind, JointSpec, Motor, Spring};
pub use joint_rows::JointSet;
pub use shape::{BodyShape, ShapeError};
