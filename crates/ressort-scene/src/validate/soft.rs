//! The checks of `[[soft_body]]`: one mesh (a box of cells or a file), its placement and initial motion, the
//! material's constants, damping, contact and the fixed vertices (their indices and boxes are checked
//! against the mesh when it is loaded).

use super::{num, Checker, Rule};
use crate::desc::SoftBodyDesc;

/// Most cells a box mesh may have (5 or 6 tets each).
pub(super) const MAX_BOX_CELLS: i64 = 2_000_000;

impl Checker {
    pub(super) fn soft_body(&mut self, path: &str, b: &SoftBodyDesc) {
        let mesh = format!("{path}.mesh");
        let kinds = [b.mesh.boxed.is_some(), b.mesh.file.is_some(), b.mesh.surface.is_some()];
        if kinds.iter().filter(|k| **k).count() > 1 {
            self.error(&mesh, "give one of box, file or surface");
            return;
        }
        if b.mesh.resolution.is_some() && b.mesh.surface.is_none() {
            self.error(format!("{mesh}.resolution"), "applies to a surface mesh only (mesh = { surface = \"…\" })");
        }
        match (&b.mesh.boxed, b.mesh.file.as_ref().or(b.mesh.surface.as_ref())) {
            (None, None) => self.error(
                &mesh,
                "needs box = { size = [x, y, z], cells = [nx, ny, nz] }, file = \"part.msh\" (.msh, .node/.ele, \
                 .mesh, .vtk, .vtu) or surface = \"shape.obj\" (a closed OBJ surface to fill with tets)",
            ),
            (Some(boxed), _) => {
                let bpath = format!("{mesh}.box");
                for (k, &edge) in boxed.size.iter().enumerate() {
                    self.quantity(&format!("{bpath}.size[{k}]"), edge, Rule::Positive, "an edge length [m]");
                }
                let mut cells: i64 = 1;
                for (k, &n) in boxed.cells.iter().enumerate() {
                    self.at_least(&format!("{bpath}.cells[{k}]"), n, 1, "a cell count");
                    cells = cells.saturating_mul(n.max(1));
                }
                if cells > MAX_BOX_CELLS {
                    self.error(
                        format!("{bpath}.cells"),
                        format!("makes {cells} cells; a box mesh may have at most {MAX_BOX_CELLS}"),
                    );
                }
                self.finite3(&format!("{bpath}.center"), &boxed.center, "the centre [m]");
                if !matches!(boxed.tets_per_cell, 5 | 6) {
                    self.error(
                        format!("{bpath}.tets_per_cell"),
                        format!("{} is not valid; a cell is cut into 5 or 6 tets", boxed.tets_per_cell),
                    );
                }
            }
            (None, Some(file)) => {
                let field = if b.mesh.file.is_some() { "file" } else { "surface" };
                if file.trim().is_empty() {
                    self.error(format!("{mesh}.{field}"), "is empty; give a file, relative to the scene");
                }
            }
        }
        if let Some(r) = b.mesh.resolution {
            let max = ressort_core::fem::stuffing::MAX_RESOLUTION as i64;
            if !(1..=max).contains(&r) {
                self.error(
                    format!("{mesh}.resolution"),
                    format!("{r} is not valid; the lattice has 1 to {max} cells along the surface's longest side"),
                );
            }
        }
        self.finite3(&format!("{path}.position"), &b.position, "the position [m]");
        self.finite3(&format!("{path}.rotate_deg"), &b.rotate_deg, "the rotation [°]");
        self.quantity(&format!("{path}.scale"), b.scale, Rule::Positive, "the scale");
        self.finite3(&format!("{path}.velocity"), &b.velocity, "the velocity [m/s]");
        self.finite3(&format!("{path}.angular_velocity"), &b.angular_velocity, "the angular velocity [rad/s]");
        self.quantity(&format!("{path}.youngs_modulus"), b.youngs_modulus, Rule::Positive, "Young's modulus [Pa]");
        let nu = b.poisson_ratio;
        if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
            self.error(
                format!("{path}.poisson_ratio"),
                format!(
                    "{} is not valid; Poisson's ratio must be in (-1, 0.5): 0.5 is a perfectly incompressible \
                     material, which linear tets cannot represent (use 0.45 to 0.49 for rubber or flesh)",
                    num(nu)
                ),
            );
        }
        self.quantity(&format!("{path}.density"), b.density, Rule::Positive, "the density [kg/m³]");
        self.quantity(&format!("{path}.damping"), b.damping, Rule::NonNegative, "the Rayleigh damping [s]");
        self.quantity(&format!("{path}.friction"), b.friction, Rule::NonNegative, "the friction coefficient");
        self.quantity(&format!("{path}.thickness"), b.thickness, Rule::NonNegative, "the thickness [m]");
        self.pins(&format!("{path}.fixed"), &b.fixed.0, None);
    }
}
