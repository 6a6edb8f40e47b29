//! Gmsh `.msh` files, ASCII, versions 2.x and 4.1 (the Gmsh reference manual, "MSH file format"): the
//! `$Nodes` and `$Elements` sections; element type 4 is the 4-node tet, other types are skipped, and the
//! second-order tet (type 11) is refused with a hint. Other sections are skipped.

use super::tokens::{Numbering, Tokens};
use super::{ParseError, TetFile};

const TET: i64 = 4;
const QUADRATIC_TET: i64 = 11;

/// Nodes per element of the types a 3D mesh holds (skipped unless a tet), by Gmsh's type number.
fn nodes_per_element(kind: i64) -> Option<usize> {
    Some(match kind {
        1 => 2,
        2 => 3,
        3 => 4,
        4 => 4,
        5 => 8,
        6 => 6,
        7 => 5,
        8 => 3,
        9 => 6,
        10 => 9,
        11 => 10,
        15 => 1,
        _ => return None,
    })
}

pub(crate) fn parse(text: &str) -> Result<TetFile, ParseError> {
    let mut t = Tokens::new(text, false);
    t.expect("$MeshFormat")?;
    let line = t.line();
    let version = t.word("the format version")?;
    let binary = t.integer("the file type")?;
    t.skip_past("$EndMeshFormat")?;
    if binary != 0 {
        return Err((
            line,
            "a binary .msh file: save it as ASCII (Gmsh: File > Export, or -format msh41 -bin 0)".into(),
        ));
    }
    let v4 = match version {
        "4.1" => true,
        v if v.starts_with("2.") => false,
        v => return Err((line, format!("MSH version {v} is not read; valid: 2.2 and 4.1 (save as one of them)"))),
    };
    let mut numbering = Numbering::default();
    let mut mesh = TetFile::default();
    let mut seen_nodes = false;
    while !t.at_end() {
        let line = t.line();
        match t.word("a section")? {
            "$Nodes" => {
                if v4 {
                    nodes_v4(&mut t, &mut numbering, &mut mesh)?;
                } else {
                    nodes_v2(&mut t, &mut numbering, &mut mesh)?;
                }
                t.expect("$EndNodes")?;
                seen_nodes = true;
            }
            "$Elements" => {
                if !seen_nodes {
                    return Err((line, "$Elements comes before $Nodes".into()));
                }
                if v4 {
                    elements_v4(&mut t, &numbering, &mut mesh)?;
                } else {
                    elements_v2(&mut t, &numbering, &mut mesh)?;
                }
                t.expect("$EndElements")?;
            }
            section if section.starts_with('$') && !section.starts_with("$End") => {
                let end = format!("$End{}", &section[1..]);
                t.skip_past(&end)?;
            }
            other => return Err((line, format!("expected a section such as $Nodes, found {other:?}"))),
        }
    }
    if !seen_nodes {
        return Err((None, "the file has no $Nodes section".into()));
    }
    Ok(mesh)
}

fn nodes_v2(t: &mut Tokens, numbering: &mut Numbering, mesh: &mut TetFile) -> Result<(), ParseError> {
    let count = t.count("the node count")?;
    for _ in 0..count {
        let line = t.line();
        numbering.insert(t.integer("a node number")?, line)?;
        mesh.vertices.push(t.point("a node coordinate")?);
    }
    Ok(())
}

fn nodes_v4(t: &mut Tokens, numbering: &mut Numbering, mesh: &mut TetFile) -> Result<(), ParseError> {
    let blocks = t.count("the number of node blocks")?;
    t.skip(3, "the node counts")?;
    for _ in 0..blocks {
        t.skip(2, "the entity of a node block")?;
        let parametric = t.integer("the parametric flag")? != 0;
        let n = t.count("the nodes in a block")?;
        let lines: Vec<Option<usize>> = (0..n).map(|_| t.line()).collect();
        let tags: Vec<i64> = (0..n).map(|_| t.integer("a node tag")).collect::<Result<_, _>>()?;
        for (tag, line) in tags.into_iter().zip(lines) {
            numbering.insert(tag, line)?;
        }
        for _ in 0..n {
            mesh.vertices.push(t.point("a node coordinate")?);
            if parametric {
                return Err((t.line(), "parametric nodes are not read: save the mesh without them".into()));
            }
        }
    }
    Ok(())
}

fn element(kind: i64, line: Option<usize>) -> Result<usize, ParseError> {
    if kind == QUADRATIC_TET {
        return Err((line, "second-order (10-node) tets are not read: export linear tets (Gmsh: -order 1)".into()));
    }
    nodes_per_element(kind).ok_or_else(|| (line, format!("element type {kind} is not a type this reader knows")))
}

fn push_tet(t: &mut Tokens, numbering: &Numbering, mesh: &mut TetFile, line: Option<usize>) -> Result<(), ParseError> {
    let element = mesh.tets.len();
    let mut tet = [0; 4];
    for v in &mut tet {
        *v = numbering.get(t.integer("a node of a tet")?, element, line)?;
    }
    mesh.tets.push(tet);
    Ok(())
}

fn elements_v2(t: &mut Tokens, numbering: &Numbering, mesh: &mut TetFile) -> Result<(), ParseError> {
    let count = t.count("the element count")?;
    for _ in 0..count {
        let line = t.line();
        t.integer("an element number")?;
        let kind = t.integer("an element type")?;
        let tags = t.count("the number of tags")?;
        t.skip(tags, "an element tag")?;
        let nodes = element(kind, line)?;
        if kind == TET {
            push_tet(t, numbering, mesh, line)?;
        } else {
            t.skip(nodes, "an element's nodes")?;
        }
    }
    Ok(())
}

fn elements_v4(t: &mut Tokens, numbering: &Numbering, mesh: &mut TetFile) -> Result<(), ParseError> {
    let blocks = t.count("the number of element blocks")?;
    t.skip(3, "the element counts")?;
    for _ in 0..blocks {
        t.skip(2, "the entity of an element block")?;
        let line = t.line();
        let kind = t.integer("an element type")?;
        let n = t.count("the elements in a block")?;
        let nodes = element(kind, line)?;
        for _ in 0..n {
            let line = t.line();
            t.integer("an element tag")?;
            if kind == TET {
                push_tet(t, numbering, mesh, line)?;
            } else {
                t.skip(nodes, "an element's nodes")?;
            }
        }
    }
    Ok(())
}
