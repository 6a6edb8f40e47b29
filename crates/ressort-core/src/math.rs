//! Scalar and small-vector types used everywhere (glam, double precision).

pub use glam::{DMat3, DQuat, DVec3};

/// The engine's scalar type.
pub type Real = f64;

/// `a bᵀ` as a 3×3 matrix.
#[inline]
pub fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// The rotation `Rz(γ) Ry(β) Rx(α)` of the angles `[α, β, γ]` in degrees (the scene format's `rotate_deg`).
pub fn rotation_from_degrees(angles: DVec3) -> DQuat {
    let [a, b, c] = angles.to_array().map(Real::to_radians);
    DQuat::from_rotation_z(c) * DQuat::from_rotation_y(b) * DQuat::from_rotation_x(a)
}

/// The diagonal of the axis-aligned box around `points` (0 for none).
pub fn extent(points: impl IntoIterator<Item = DVec3>) -> Real {
    let mut points = points.into_iter();
    let Some(first) = points.next() else { return 0.0 };
    let (low, high) = points.fold((first, first), |(low, high), x| (low.min(x), high.max(x)));
    (high - low).length()
}

/// The lowest y of `points` (∞ for none): a comparison, not `f64::min`, so the loop vectorises.
#[inline]
pub fn lowest_height(points: &[DVec3]) -> Real {
    points.iter().fold(Real::INFINITY, |m, x| if x.y < m { x.y } else { m })
}
