//! Reading a scene file: syntax and types (serde), then the validator; positions of errors in the file.

use std::path::{Path, PathBuf};

use crate::desc::SceneDesc;
use crate::error::{SceneError, SceneIssue};

/// The two encodings of a scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneFormat {
    Toml,
    Json,
}

/// A scene that parsed and passed every check.
#[derive(Debug, Clone)]
pub struct ValidScene {
    pub desc: SceneDesc,
    /// File name as given (`<dict>` for a scene built in memory).
    pub file: String,
    /// Directory relative paths in the scene (meshes) are resolved against.
    pub base_dir: PathBuf,
    /// SHA-256 (hex) of the exact source bytes.
    pub source_hash: String,
    /// Problems that do not stop the scene (reported by `ressort check`).
    pub warnings: Vec<SceneIssue>,
}

/// Reads, parses and validates a scene file; the format follows the extension (`.json`, else TOML).
pub fn load_scene_file(path: &Path) -> Result<ValidScene, SceneError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| SceneError {
        file: file.clone(),
        issues: vec![SceneIssue { path: String::new(), message: format!("cannot read the file: {e}"), line: None, column: None }],
    })?;
    let format = if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json")) { SceneFormat::Json } else { SceneFormat::Toml };
    let mut scene = load_scene_str(&text, &file, format)?;
    scene.base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    Ok(scene)
}

/// Parses and validates scene text.
pub fn load_scene_str(text: &str, file: &str, format: SceneFormat) -> Result<ValidScene, SceneError> {
    let desc: SceneDesc = match format {
        SceneFormat::Toml => toml::from_str(text).map_err(|e| SceneError {
            file: file.into(),
            issues: vec![SceneIssue { path: String::new(), message: e.message().to_string(), line: None, column: None }],
        })?,
        SceneFormat::Json => serde_json::from_str(text).map_err(|e| SceneError {
            file: file.into(),
            issues: vec![SceneIssue { path: String::new(), message: e.to_string(), line: Some(e.line()), column: Some(e.column()) }],
        })?,
    };
    let warnings = crate::validate::validate(&desc).map_err(|issues| SceneError { file: file.into(), issues })?;
    Ok(ValidScene { desc, file: file.into(), base_dir: PathBuf::new(), source_hash: sha256_hex(text.as_bytes()), warnings })
}

/// Lower-case hex SHA-256.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}
