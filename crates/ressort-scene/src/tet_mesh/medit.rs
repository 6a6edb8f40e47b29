//! Medit `.mesh` files (ASCII; Frey, "MEDIT: an interactive mesh visualization software", INRIA RT-0253):
//! keywords followed by a count and that many entries — `Vertices` (x y z ref), `Tetrahedra` (four
//! 1-based vertex indices and a ref); the other sections of a volume mesh are skipped; `#` starts a comment.

use super::tokens::Tokens;
use super::{ParseError, TetFile};

/// Tokens per entry of the sections skipped.
fn entry_size(keyword: &str) -> Option<usize> {
    Some(match keyword {
        "Edges" => 3,
        "Triangles" => 4,
        "Quadrilaterals" => 5,
        "Hexahedra" => 9,
        "Prisms" => 7,
        "Corners" | "Ridges" | "RequiredVertices" | "RequiredEdges" | "RequiredTriangles" => 1,
        "Normals" | "Tangents" => 3,
        "NormalAtVertices" | "TangentAtVertices" => 2,
        _ => return None,
    })
}

pub(crate) fn parse(text: &str) -> Result<TetFile, ParseError> {
    let mut t = Tokens::new(text, true);
    let mut mesh = TetFile::default();
    let mut vertices_read = false;
    while !t.at_end() {
        let line = t.line();
        match t.word("a keyword")? {
            "MeshVersionFormatted" => {
                t.integer("the version")?;
            }
            "Dimension" => {
                let line = t.line();
                let d = t.integer("the dimension")?;
                if d != 3 {
                    return Err((line, format!("dimension {d}: a tet mesh has dimension 3")));
                }
            }
            "Vertices" => {
                let count = t.count("the number of vertices")?;
                for _ in 0..count {
                    mesh.vertices.push(t.point("a vertex coordinate")?);
                    t.integer("a vertex reference")?;
                }
                vertices_read = true;
            }
            "Tetrahedra" => {
                if !vertices_read {
                    return Err((line, "Tetrahedra come before Vertices".into()));
                }
                let count = t.count("the number of tetrahedra")?;
                let n = mesh.vertices.len();
                for element in 0..count {
                    let line = t.line();
                    let mut tet = [0; 4];
                    for v in &mut tet {
                        let i = t.integer("a tet's vertex")?;
                        if !(1..=n as i64).contains(&i) {
                            return Err((
                                line,
                                format!("tet {element} refers to vertex {i}; valid: 1 to {n} (Medit counts from 1)"),
                            ));
                        }
                        *v = (i - 1) as usize;
                    }
                    t.integer("a tet reference")?;
                    mesh.tets.push(tet);
                }
            }
            "End" => break,
            keyword => match entry_size(keyword) {
                Some(size) => {
                    let count = t.count("the number of entries")?;
                    t.skip(count * size, keyword)?;
                }
                None => return Err((line, format!("unknown keyword {keyword:?} in a .mesh file"))),
            },
        }
    }
    Ok(mesh)
}
