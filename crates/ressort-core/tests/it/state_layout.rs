//! The state owns its layout: no integrator or solver reads or writes a block's fields. They go through the
//! state's operations (stages, kick and drift, the increments of implicit solves, error norms), so a new kind
//! of degree of freedom is added in `src/state/` and every scheme moves it.

use std::path::{Path, PathBuf};

/// Every Rust source file under `dir`, recursively.
fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files.extend(sources(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
    files.sort();
    files
}

/// Whether `code` holds `word` not as part of a longer name (`Points` is not in `IndependentPoints`).
fn contains_word(code: &str, word: &str) -> bool {
    let is_name = |c: char| c.is_alphanumeric() || c == '_';
    code.match_indices(word).any(|(at, _)| {
        let before = code[..at].chars().next_back();
        let after = code[at + word.len()..].chars().next();
        let glued_before = word.starts_with(is_name) && before.is_some_and(is_name);
        let glued_after = after.is_some_and(is_name);
        !glued_before && !glued_after
    })
}

#[test]
fn no_integrator_or_solver_touches_a_state_block_directly() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/integrate");
    let files = sources(&dir);
    assert!(files.len() >= 12, "found only {} integrator sources under {}", files.len(), dir.display());
    // A block's fields and the types that would let a scheme assume the layout.
    let forbidden = [
        ".points",
        "Points",
        "PointRates",
        ".bodies",
        "Bodies",
        "BodyRates",
        "particle_x",
        "particle_v",
        "MechanicalSystem",
        "LinearSystem",
    ];
    let mut offences = Vec::new();
    for path in &files {
        let source = std::fs::read_to_string(path).unwrap();
        for (number, line) in source.lines().enumerate() {
            let code = line.split("//").next().unwrap_or_default();
            for word in forbidden.iter().filter(|w| contains_word(code, w)) {
                offences.push(format!("{}:{}: {word}: {}", path.display(), number + 1, line.trim()));
            }
        }
    }
    assert!(offences.is_empty(), "integrators must use the state's operations:\n{}", offences.join("\n"));
}

#[test]
fn the_core_trait_names_no_concrete_system() {
    let source = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/system.rs")).unwrap();
    for concrete in ["MechanicalSystem", "LinearSystem", "ParticleDynamics", "Springs", "as_mechanical", "as_linear"] {
        let uses: Vec<&str> =
            source.lines().filter(|l| l.split("//").next().unwrap_or_default().contains(concrete)).collect();
        assert!(uses.is_empty(), "system.rs names {concrete}:\n{}", uses.join("\n"));
    }
}
