//! Collision response against static colliders, applied between integrator steps (the `project` phase).

mod collider;
mod shape;

pub use collider::Collider;
pub use shape::ColliderShape;
