//! Scene errors: every problem of a file at once, each with its place and what would be valid.

/// One problem in a scene.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SceneIssue {
    /// Field path, e.g. `spring_network[0].stiffness[3]` (empty for a whole-file problem).
    pub path: String,
    /// What is wrong, with the value and what is valid.
    pub message: String,
    /// 1-based line and column of the value in the file, when known.
    pub line: Option<usize>,
    pub column: Option<usize>,
}

/// Everything wrong with one scene file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SceneError {
    /// The file name as given (or `<dict>` for a scene built in memory).
    pub file: String,
    pub issues: Vec<SceneIssue>,
}

impl std::fmt::Display for SceneError {
    /// One line per issue: `file:line:column: path: message`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for (k, issue) in self.issues.iter().enumerate() {
            if k > 0 {
                writeln!(f)?;
            }
            write!(f, "{}", self.file)?;
            if let Some(line) = issue.line {
                write!(f, ":{line}")?;
                if let Some(column) = issue.column {
                    write!(f, ":{column}")?;
                }
            }
            if issue.path.is_empty() {
                write!(f, ": {}", issue.message)?;
            } else {
                write!(f, ": {}: {}", issue.path, issue.message)?;
            }
        }
        Ok(())
    }
}

impl std::error::Error for SceneError {}
