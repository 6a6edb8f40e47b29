//! Tetrahedral mesh files, read by the engine so a scene stays self-contained: Gmsh `.msh` (2.2 and 4.1
//! ASCII), TetGen `.node` + `.ele`, Medit `.mesh`, VTK legacy `.vtk` (ASCII, 4.2 and 5.1 layouts) and VTK XML
//! `.vtu` (ASCII, or inline base64 binary, raw or zlib-compressed). Only 4-node tets are kept; other
//! elements (surface triangles, lines, points) are skipped. Errors name the file and line.

use std::path::Path;

mod gmsh;
mod medit;
mod tetgen;
mod tokens;
mod vtk;

/// Vertices and tets (0-based indices into the vertices) of a file, in the file's order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TetFile {
    pub vertices: Vec<[f64; 3]>,
    pub tets: Vec<[usize; 4]>,
}

/// `file:line: message`, as the OBJ reader's.
pub use crate::obj::ObjError as TetFileError;

/// A parse error: the 1-based line (when there is one) and what is wrong.
pub(crate) type ParseError = (Option<usize>, String);

/// The file extensions this reader knows, for messages.
pub const TET_MESH_EXTENSIONS: &str = ".msh (Gmsh), .node/.ele (TetGen), .mesh (Medit), .vtk or .vtu (VTK)";

/// Reads a tet mesh file, choosing the format by its extension.
pub fn read_tet_mesh(path: &Path) -> Result<TetFile, TetFileError> {
    let file = path.display().to_string();
    let fail = |line: Option<usize>, message: String| TetFileError { file: file.clone(), line, message };
    let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let read = |p: &Path| -> Result<String, TetFileError> {
        let shown = p.display().to_string();
        let bytes =
            std::fs::read(p).map_err(|e| TetFileError { file: shown.clone(), line: None, message: e.to_string() })?;
        String::from_utf8(bytes).map_err(|e| TetFileError {
            file: shown,
            line: None,
            message: format!(
                "not a text file (invalid UTF-8 at byte {}): binary mesh files are not read, save it as ASCII",
                e.utf8_error().valid_up_to()
            ),
        })
    };
    match extension.as_str() {
        "msh" => gmsh::parse(&read(path)?).map_err(|(l, m)| fail(l, m)),
        "mesh" => medit::parse(&read(path)?).map_err(|(l, m)| fail(l, m)),
        "vtk" => vtk::parse_legacy(&read(path)?).map_err(|(l, m)| fail(l, m)),
        "vtu" => vtk::parse_xml(&read(path)?).map_err(|(l, m)| fail(l, m)),
        "node" | "ele" => {
            let (node, ele) = (path.with_extension("node"), path.with_extension("ele"));
            let nodes = read(&node)?;
            let elements = read(&ele)?;
            let (numbers, vertices) = tetgen::parse_nodes(&nodes).map_err(|(l, m)| TetFileError {
                file: node.display().to_string(),
                line: l,
                message: m,
            })?;
            let tets = tetgen::parse_elements(&elements, &numbers).map_err(|(l, m)| TetFileError {
                file: ele.display().to_string(),
                line: l,
                message: m,
            })?;
            Ok(TetFile { vertices, tets })
        }
        other => Err(fail(
            None,
            format!("unknown tet mesh extension {:?}; valid: {TET_MESH_EXTENSIONS}", format!(".{other}")),
        )),
    }
}
