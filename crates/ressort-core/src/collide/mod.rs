//! Collision response against static colliders, applied between integrator steps (the `project` phase).

mod plane;

pub use plane::PlaneCollider;
