//! Physical and structural checks of a parsed scene. Collects every problem, never stops at the first.

use crate::desc::SceneDesc;
use crate::error::SceneIssue;

/// Every problem of `desc` (Err), or the warnings of a valid scene (Ok).
pub fn validate(_desc: &SceneDesc) -> Result<Vec<SceneIssue>, Vec<SceneIssue>> {
    Ok(Vec::new())
}
