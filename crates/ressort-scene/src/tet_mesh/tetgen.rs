//! TetGen's `.node` and `.ele` files (TetGen manual, §5.2): `.node` starts with `points dimension
//! attributes markers`, then `number x y z [attributes] [marker]` per point; `.ele` starts with `tets
//! nodes_per_tet attributes`, then `number n₁ n₂ n₃ n₄ [more nodes] [attributes]`. Numbers may start at 0 or
//! 1; `#` starts a comment.

use super::tokens::{Numbering, Tokens};
use super::ParseError;

/// The points of a `.node` file: their numbering and coordinates.
pub(crate) fn parse_nodes(text: &str) -> Result<(Numbering, Vec<[f64; 3]>), ParseError> {
    let mut t = Tokens::new(text, true);
    let count = t.count("the number of points")?;
    let line = t.line();
    let dimension = t.integer("the dimension")?;
    if dimension != 3 {
        return Err((line, format!("dimension {dimension}: a tet mesh's points have 3 coordinates")));
    }
    let attributes = t.count("the number of attributes")?;
    let markers = t.count("the boundary marker flag")?.min(1);
    let mut numbering = Numbering::default();
    let mut vertices = Vec::with_capacity(count);
    for _ in 0..count {
        let line = t.line();
        numbering.insert(t.integer("a point number")?, line)?;
        vertices.push(t.point("a coordinate")?);
        t.skip(attributes + markers, "a point attribute")?;
    }
    Ok((numbering, vertices))
}

/// The tets of an `.ele` file, as indices of the points of `numbering`.
pub(crate) fn parse_elements(text: &str, numbering: &Numbering) -> Result<Vec<[usize; 4]>, ParseError> {
    let mut t = Tokens::new(text, true);
    let count = t.count("the number of tets")?;
    let line = t.line();
    let nodes = t.count("the nodes per tet")?;
    if nodes != 4 {
        return Err((line, format!("{nodes} nodes per tet: only linear (4-node) tets are read")));
    }
    let attributes = t.count("the number of attributes")?;
    let mut tets = Vec::with_capacity(count);
    for element in 0..count {
        let line = t.line();
        t.integer("a tet number")?;
        let mut tet = [0; 4];
        for v in &mut tet {
            *v = numbering.get(t.integer("a tet's point")?, element, line)?;
        }
        t.skip(attributes, "a tet attribute")?;
        tets.push(tet);
    }
    Ok(tets)
}
