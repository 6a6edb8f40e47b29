//! What the scene crate's test files share: where their scenes are.
#![allow(dead_code)] // each test file uses some of it

use std::path::{Path, PathBuf};

/// The repository's `scenes/` folder.
pub fn repo_scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
}

/// `tests/scenes/<kind>` (`good` or `bad`).
pub fn test_scenes(kind: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes").join(kind)
}

/// The scene files of `dir` (TOML and JSON), sorted.
pub fn scene_files_in(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml" || e == "json"))
        .collect();
    files.sort();
    files
}
