//! Deformable solids by tetrahedral finite elements (lecture §1, level three: `ρ ü = ∇·σ + F_ext` with the
//! Green strain), as point masses of the mechanical system and one force model per solid
//! (docs/soft-bodies.md).
//!
//! * [`mesh`]: checked tet meshes, the box mesh, boundaries, lumped masses.
//! * [`material`]: linear, corotational, StVK, Neo-Hookean and stable Neo-Hookean energies, stresses and
//!   their differentials.
//! * [`embedding`]: a fine surface carried by the tets (barycentric weights).
//! * [`stuffing`]: closed surfaces filled with tets (isosurface stuffing).
//! * [`solid`]: [`FemSolid`], the force model: forces, exact and definite Hessians, Rayleigh damping.
//! * [`linalg`]: the small dense eigensolves and polar decomposition they need.

pub mod embedding;
pub mod linalg;
pub mod material;
pub mod mesh;
pub mod solid;
pub mod stuffing;

pub use embedding::Embedding;
pub use material::{Material, MaterialError, MaterialModel};
pub use mesh::{HexSplit, MeshError, MeshQuality, TetMesh};
pub use solid::{FemSolid, TetElements};
pub use stuffing::{stuff, StuffingError};
