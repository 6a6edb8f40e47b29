//! Reading a scene file: syntax and types (serde), then the validator; positions of errors in the file.
//!
//! ```text
//! text ──► span tree (TOML: the parser's spanned document; JSON: json_locate) ── path ⇄ line:column
//!   │
//!   ├──► fixed-length lists (positions [x, y, z], springs [i, j], grid sizes [u, v]) checked on the tree:
//!   │     every one at once
//!   ├──► serde → SceneDesc; on failure each top-level section and each [[item]] is read again on its own,
//!   │     so one error per item is reported, not just the first of the file
//!   └──► validate(SceneDesc): every range and consistency problem, by path
//! ```
//! Serde's messages are rewritten to the style of the validator (`unknown field "stifness"; valid: name,
//! positions, …`), the same for both encodings.

use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::de::{DeArray, DeTable, DeValue};
use toml::Spanned;

use crate::desc::SceneDesc;
use crate::error::{SceneError, SceneIssue};
use crate::json_locate::locate_json;
use crate::spans::{Hit, LineIndex, Name, NodeKind, SpanTree};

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
        issues: vec![SceneIssue {
            path: String::new(),
            message: format!("cannot read the file: {e}"),
            line: None,
            column: None,
        }],
    })?;
    let format = if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json")) {
        SceneFormat::Json
    } else {
        SceneFormat::Toml
    };
    let mut scene = load_scene_str(&text, &file, format)?;
    scene.base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    Ok(scene)
}

/// Parses and validates scene text. On failure the error holds every problem found, in file order.
pub fn load_scene_str(text: &str, file: &str, format: SceneFormat) -> Result<ValidScene, SceneError> {
    let Read { tree, result, complete } = match format {
        SceneFormat::Toml => read_toml(text),
        SceneFormat::Json => read_json(text),
    };
    let lines = LineIndex::new(text);
    // After a syntax error the tree holds what the parser could recover: its lists may be cut anywhere.
    let mut issues = if complete { shape_issues(&tree) } else { Vec::new() };
    let shape_paths: Vec<String> = issues.iter().map(|i| i.path.clone()).collect();
    let tables = if complete { table_issues(&tree, &lines) } else { Vec::new() };
    let table_paths: Vec<String> = tables.iter().map(|i| i.path.clone()).collect();
    issues.extend(tables);
    // A list of the wrong length was read as if it were right (cut or padded with zeros) so that the rest
    // of the file is still checked; problems inside it are the same problem. So are the problems of a table
    // written as a list (serde reads it as the list of its fields) and of everything in it. A box pin is
    // checked on its two corners together, and the pins of a cloth against its grid: if a corner or the grid
    // was read repaired, so were those checks.
    let covered = |issue: &SceneIssue| {
        let under = |p: &String, more: &[char]| {
            issue.path.strip_prefix(p.as_str()).is_some_and(|rest| rest.is_empty() || rest.starts_with(more))
        };
        let corner_repaired = || {
            shape_paths.iter().any(|p| {
                let region = p.strip_suffix(".min").or_else(|| p.strip_suffix(".max"));
                region.is_some_and(|r| r.ends_with(".box") && r == issue.path)
            })
        };
        let mesh_repaired = || {
            let cloth = issue.path.find(".pins[").map_or("", |i| &issue.path[..i]);
            shape_paths
                .iter()
                .chain(&table_paths)
                .any(|p| p.strip_prefix(cloth).is_some_and(|rest| rest.starts_with(".mesh")))
        };
        shape_paths.iter().any(|p| under(p, &['[']))
            || table_paths.iter().any(|p| p.is_empty() || under(p, &['[', '.']))
            || corner_repaired()
            || crate::validate::depends_on_grid(issue) && mesh_repaired()
    };
    match result {
        Ok(desc) => match crate::validate::validate(&desc) {
            Ok(mut warnings) if issues.is_empty() => {
                for w in &mut warnings {
                    place(w, &tree, &lines);
                }
                return Ok(ValidScene {
                    desc,
                    file: file.into(),
                    base_dir: PathBuf::new(),
                    source_hash: sha256_hex(text.as_bytes()),
                    warnings,
                });
            }
            Ok(_) => {}
            Err(errors) => issues.extend(errors.into_iter().filter(|i| !covered(i))),
        },
        Err(raws) => {
            let raws = raws.into_iter().map(|raw| raw.into_issue(&tree, &lines, text));
            issues.extend(raws.filter(|i| !covered(i)));
        }
    }
    for issue in &mut issues {
        place(issue, &tree, &lines);
    }
    // File order; whole-file problems last. The sort is stable: issues at one place keep their order.
    issues.sort_by_key(|i| (i.line.is_none(), i.line, i.column));
    Err(SceneError { file: file.into(), issues })
}

/// Lower-case hex SHA-256.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// Gives an issue known by its path the line and column of that path (or of its nearest written ancestor).
fn place(issue: &mut SceneIssue, tree: &SpanTree, lines: &LineIndex<'_>) {
    if issue.line.is_none() {
        if let Some(offset) = tree.offset_of(&issue.path) {
            let (line, column) = lines.line_column(offset);
            issue.line = Some(line);
            issue.column = Some(column);
        }
    }
}

/// The span tree of a file, and its description or the errors of the parser and the deserializer.
struct Read {
    tree: SpanTree,
    result: Result<SceneDesc, Vec<RawError>>,
    /// Whether the whole file was read into the tree (no syntax error).
    complete: bool,
}

/// An error of the parser or the deserializer: a message and a byte offset, no path yet.
#[derive(Debug, PartialEq)]
struct RawError {
    offset: Option<usize>,
    message: String,
    /// The span text of a TOML duplicate key, to name it.
    key: Option<String>,
    /// A syntax error is shown where the parser stopped; a type error at the start of the value.
    syntax: bool,
}

impl RawError {
    fn toml(e: &toml::de::Error, text: &str) -> Self {
        let span = e.span();
        let key = span.as_ref().and_then(|s| text.get(s.clone())).map(str::to_string);
        RawError { offset: span.map(|s| s.start), message: e.message().to_string(), key, syntax: false }.placed()
    }

    /// A missing `format` has no place in the file.
    fn placed(mut self) -> Self {
        if self.message == "missing field `format`" {
            self.offset = None;
        }
        self
    }

    fn json(e: &serde_json::Error, lines: &LineIndex<'_>) -> Self {
        let offset = (e.line() > 0).then(|| lines.offset(e.line(), e.column()));
        // serde_json appends " at line L column C" to its Display; the bare message is wanted.
        let full = e.to_string();
        let message = match full.rfind(" at line ") {
            Some(i) if e.line() > 0 => full[..i].to_string(),
            _ => full,
        };
        let syntax = matches!(e.classify(), serde_json::error::Category::Syntax | serde_json::error::Category::Eof);
        RawError { offset, message, key: None, syntax }.placed()
    }

    fn into_issue(self, tree: &SpanTree, lines: &LineIndex<'_>, text: &str) -> SceneIssue {
        let Some(offset) = self.offset else {
            return SceneIssue { path: String::new(), message: tidy(&self.message), line: None, column: None };
        };
        let offset = lines.floor(offset);
        let (id, hit) = tree.node_at(offset);
        let node = &tree.nodes[id];
        let (path_id, at) = match hit {
            Hit::Key => (id, offset_of_key(tree, id, offset)),
            Hit::Value if self.syntax => (id, offset),
            Hit::Value => (id, node.span.start),
            Hit::Near => {
                let own = node.header || lines.same_line(node.span.start, offset);
                (if own { id } else { node.parent.unwrap_or(0) }, offset)
            }
        };
        let mut message = tidy(&self.message);
        let mut path = tree.path(path_id);
        let pattern = tree.pattern(path_id);
        // serde_json reads `"shape": {}` as a syntax error; the JSON locator has read the file, so it is not.
        if message == "expected value" && pattern == "collider[].shape" && tree.nodes[path_id].children == 0 {
            message = SHAPE.into();
        }
        if message == SHAPE && pattern == "collider[]" {
            path.push_str(".shape");
        }
        if message == "duplicate key" {
            if let Some(key) = self.key.filter(|k| !k.is_empty() && !k.contains('\n')) {
                message = format!("duplicate key {:?}", key.trim_matches(['"', '\'']));
            }
        }
        let (line, column) = lines.line_column(at.min(text.len()));
        SceneIssue { path, message, line: Some(line), column: Some(column) }
    }
}

/// Start of the key under `offset` in table `table`.
fn offset_of_key(tree: &SpanTree, table: usize, offset: usize) -> usize {
    tree.nodes
        .iter()
        .filter(|n| n.parent == Some(table))
        .filter_map(|n| n.key.clone())
        .find(|k| k.start <= offset && offset < k.end)
        .map_or(offset, |k| k.start)
}

fn dedup(raws: &mut Vec<RawError>) {
    let mut seen: Vec<(Option<usize>, String)> = Vec::new();
    raws.retain(|r| {
        let id = (r.offset, r.message.clone());
        let new = !seen.contains(&id);
        seen.push(id);
        new
    });
}

/// Errors of a section read alone that are not its own.
fn foreign(section: &str, message: &str) -> bool {
    section != "format" && message == "missing field `format`"
}

fn read_toml<'a>(text: &'a str) -> Read {
    let (root, syntax) = DeTable::parse_recoverable(text);
    let tree = SpanTree::from_toml(&root, text);
    if !syntax.is_empty() {
        let mut raws: Vec<RawError> =
            syntax.iter().map(|e| RawError { syntax: true, ..RawError::toml(e, text) }).collect();
        dedup(&mut raws);
        raws.sort_by_key(|r| r.offset);
        return Read { tree, result: Err(first_per_table(raws, text)), complete: false };
    }
    // Lists of the wrong length are cut or padded, see [`FIXED_LENGTH`].
    let needs_repair = !shape_issues(&tree).is_empty();
    let prepare = |mut root: Spanned<DeTable<'a>>| -> Spanned<DeTable<'a>> {
        if needs_repair {
            for (key, value) in root.get_mut().iter_mut() {
                repair_toml(value, key.get_ref());
            }
        }
        root
    };
    let whole = match SceneDesc::deserialize(toml::de::Deserializer::from(prepare(root))) {
        Ok(desc) => return Read { tree, result: Ok(desc), complete: true },
        Err(e) => RawError::toml(&e, text),
    };
    // Parsed again rather than kept: the document is consumed by the deserializer, and copying it for a
    // file that turns out valid would cost more than parsing one that does not.
    let root = prepare(DeTable::parse_recoverable(text).0);
    let mut raws = vec![whole];
    for (section, doc) in toml_sections(&root) {
        if let Err(e) = SceneDesc::deserialize(toml::de::Deserializer::from(doc)) {
            if !foreign(&section, e.message()) {
                raws.push(RawError::toml(&e, text));
            }
        }
    }
    dedup(&mut raws);
    raws.sort_by_key(|r| r.offset);
    Read { tree, result: Err(raws), complete: true }
}

/// The parser recovers from a syntax error, but what follows in the same table is often reported again in
/// other words: keep the first error, then only errors after a later `[table]` header.
fn first_per_table(raws: Vec<RawError>, text: &str) -> Vec<RawError> {
    let mut kept: Vec<RawError> = Vec::new();
    for raw in raws {
        let fresh = match (kept.last().and_then(|k| k.offset), raw.offset) {
            (None, _) => kept.is_empty(),
            (Some(_), None) => false,
            (Some(a), Some(b)) => {
                let between = text.get(a.min(b)..b.max(a)).unwrap_or_default();
                between.lines().skip(1).any(|l| l.trim_start().starts_with('['))
            }
        };
        if fresh {
            kept.push(raw);
        }
    }
    kept
}

/// Cuts or pads (with zeros) the fixed-length lists of the wrong length, see [`FIXED_LENGTH`].
fn repair_toml(value: &mut Spanned<DeValue<'_>>, pattern: &str) {
    let span = value.span();
    let fixed = match value.get_mut() {
        DeValue::Table(table) => {
            for (key, item) in table.iter_mut() {
                repair_toml(item, &format!("{pattern}.{}", key.get_ref()));
            }
            None
        }
        DeValue::Array(items) => {
            for item in items.iter_mut() {
                repair_toml(item, &format!("{pattern}[]"));
            }
            match fixed(pattern).map(|(n, _)| n) {
                Some(n) if items.len() != n => {
                    let mut fixed = DeArray::new();
                    for item in items.iter().take(n) {
                        fixed.push(item.clone());
                    }
                    for _ in items.len()..n {
                        fixed.push(Spanned::new(span.clone(), toml_zero()));
                    }
                    Some(fixed)
                }
                _ => None,
            }
        }
        _ => None,
    };
    if let Some(fixed) = fixed {
        *value.get_mut() = DeValue::Array(fixed);
    }
}

/// The TOML integer 0 (its type has no public constructor).
fn toml_zero() -> DeValue<'static> {
    let doc = DeTable::parse("zero = 0").expect("valid TOML");
    doc.into_inner().get("zero").expect("the key just parsed").get_ref().clone()
}

/// One document per top-level key (`format` alone, then each other key with `format` left out), and one
/// per item of an array of tables: each is deserialized on its own so each reports its first error.
fn toml_sections<'i>(root: &Spanned<DeTable<'i>>) -> Vec<(String, Spanned<DeTable<'i>>)> {
    let span = root.span();
    let mut docs = Vec::new();
    let mut format_only = DeTable::new();
    if let Some((k, v)) = root.get_ref().get_key_value("format") {
        format_only.insert(k.clone(), v.clone());
    }
    docs.push(("format".to_string(), Spanned::new(span.clone(), format_only)));
    for (key, value) in root.get_ref().iter() {
        let name = key.get_ref().to_string();
        if name == "format" {
            continue;
        }
        match value.get_ref() {
            DeValue::Array(items) if items.len() > 1 && items.iter().all(|i| i.get_ref().is_table()) => {
                for item in items.iter() {
                    let mut one = DeArray::new();
                    one.push(item.clone());
                    let mut doc = DeTable::new();
                    doc.insert(key.clone(), Spanned::new(value.span(), DeValue::Array(one)));
                    docs.push((name.clone(), Spanned::new(span.clone(), doc)));
                }
            }
            _ => {
                let mut doc = DeTable::new();
                doc.insert(key.clone(), value.clone());
                docs.push((name, Spanned::new(span.clone(), doc)));
            }
        }
    }
    docs
}

fn read_json(text: &str) -> Read {
    let (tree, stop) = locate_json(text);
    // The fixed-length lists of the wrong length are cut or padded with zeros, see [`FIXED_LENGTH`]; the
    // deserializer reads the repaired text, and its offsets are mapped back to the file.
    let repaired = Repaired::new(text, &tree);
    let edited_tree = repaired.edited.then(|| locate_json(&repaired.text).0);
    let (rtree, rtext) = match &edited_tree {
        Some(edited) => (edited, repaired.text.as_str()),
        None => (&tree, text),
    };
    let lines = LineIndex::new(rtext);
    let back = |raw: RawError| RawError { offset: raw.offset.map(|o| repaired.original(o)), ..raw };
    let whole = match serde_json::from_str::<SceneDesc>(rtext) {
        Ok(desc) => return Read { tree, result: Ok(desc), complete: true },
        Err(e) => back(RawError::json(&e, &lines)),
    };
    if stop.is_none() && rtree.nodes[0].kind != NodeKind::Table {
        let message = "a scene is a JSON object: { \"format\": 1, … }".to_string();
        let raw = RawError { offset: None, message, key: None, syntax: false };
        return Read { tree, result: Err(vec![raw]), complete: true };
    }
    let mut raws = vec![whole];
    if stop.is_none() {
        for JsonSection { section, key, prefix, body, suffix } in json_sections(rtree, rtext) {
            let doc = format!("{prefix}{}{suffix}", &rtext[body.clone()]);
            if let Err(e) = serde_json::from_str::<SceneDesc>(&doc) {
                let mut raw = RawError::json(&e, &LineIndex::new(&doc));
                if foreign(&section, &raw.message) {
                    continue;
                }
                // Back to offsets of the file: the prefix holds a copy of the key (after `{`), the body a copy
                // of the value.
                raw.offset = raw.offset.map(|o| match key.clone() {
                    Some(key) if o < prefix.len() => key.start + o.saturating_sub(1).min(key.len().saturating_sub(1)),
                    _ => body.start + o.saturating_sub(prefix.len()).min(body.len().saturating_sub(1)),
                });
                raws.push(back(raw));
            }
        }
    }
    dedup(&mut raws);
    raws.sort_by_key(|r| r.offset);
    Read { tree, result: Err(raws), complete: stop.is_none() }
}

/// JSON text with the fixed-length lists of the wrong length replaced, and the way back to the file.
struct Repaired {
    text: String,
    edited: bool,
    /// (start in `text`, start in the file, length in `text`, whether the piece was replaced).
    pieces: Vec<(usize, usize, usize, bool)>,
}

impl Repaired {
    fn new(text: &str, tree: &SpanTree) -> Self {
        // Innermost lists are never inside another fixed-length list, so the edits do not overlap.
        let mut edits: Vec<(Range<usize>, String)> = Vec::new();
        for (id, node) in tree.nodes.iter().enumerate() {
            let Some(n) = fixed_length(tree, id) else { continue };
            if node.kind != NodeKind::Array || node.children == n {
                continue;
            }
            let mut items: Vec<&str> =
                tree.nodes.iter().filter(|c| c.parent == Some(id)).take(n).map(|c| &text[c.span.clone()]).collect();
            items.resize(n, "0");
            edits.push((node.span.clone(), format!("[{}]", items.join(", "))));
        }
        edits.sort_by_key(|(r, _)| r.start);
        let mut out = String::with_capacity(text.len());
        let mut pieces = Vec::new();
        let mut at = 0;
        for (range, replacement) in &edits {
            if range.start < at {
                continue;
            }
            pieces.push((out.len(), at, range.start - at, false));
            out.push_str(&text[at..range.start]);
            pieces.push((out.len(), range.start, replacement.len(), true));
            out.push_str(replacement);
            at = range.end;
        }
        pieces.push((out.len(), at, text.len() - at, false));
        out.push_str(&text[at..]);
        Self { text: out, edited: !edits.is_empty(), pieces }
    }

    /// The file offset of an offset in the repaired text (a replaced list maps to its start).
    fn original(&self, offset: usize) -> usize {
        let i = self.pieces.partition_point(|&(start, ..)| start <= offset).saturating_sub(1);
        match self.pieces.get(i) {
            Some(&(start, file, len, false)) => file + (offset - start).min(len),
            Some(&(_, file, _, true)) => file,
            None => offset,
        }
    }
}

/// A top-level value or one item of a top-level array, to be read alone as `prefix + body + suffix`.
struct JsonSection {
    section: String,
    /// The key in the file (copied into `prefix` after its `{`).
    key: Option<Range<usize>>,
    prefix: String,
    body: Range<usize>,
    suffix: &'static str,
}

/// The JSON counterpart of [`toml_sections`].
fn json_sections(tree: &SpanTree, text: &str) -> Vec<JsonSection> {
    let children = |id: usize| tree.nodes.iter().enumerate().filter(move |(_, n)| n.parent == Some(id));
    let mut docs = Vec::new();
    let mut has_format = false;
    for (id, node) in children(0) {
        let Some(key) = node.key.clone() else { continue };
        let key_text = &text[key.clone()];
        let section = tree.path(id);
        has_format |= section == "format";
        let items: Vec<&crate::spans::SpanNode> = children(id).map(|(_, n)| n).collect();
        if node.kind == NodeKind::Array && items.len() > 1 && items.iter().all(|n| n.kind == NodeKind::Table) {
            for item in items {
                let (prefix, body) = (format!("{{{key_text}:["), item.span.clone());
                docs.push(JsonSection { section: section.clone(), key: Some(key.clone()), prefix, body, suffix: "]}" });
            }
        } else {
            let (prefix, body) = (format!("{{{key_text}:"), node.span.clone());
            docs.push(JsonSection { section, key: Some(key), prefix, body, suffix: "}" });
        }
    }
    if !has_format {
        docs.push(JsonSection { section: "format".into(), key: None, prefix: "{".into(), body: 0..0, suffix: "}" });
    }
    docs
}

/// Lists of fixed length, checked on the file itself: serde reports only the first short list, and the
/// TOML deserializer silently drops the extra numbers of a long one.
const FIXED_LENGTH: &[(&str, usize, &str)] = &[
    ("settings.gravity", 3, "numbers [x, y, z]"),
    ("particles[].positions[]", 3, "numbers [x, y, z]"),
    ("particles[].velocities[]", 3, "numbers [x, y, z]"),
    ("spring_network[].positions[]", 3, "numbers [x, y, z]"),
    ("spring_network[].velocities[]", 3, "numbers [x, y, z]"),
    ("spring_network[].springs[]", 2, "point indices [i, j]"),
    ("collider[].shape.plane.normal", 3, "numbers [x, y, z]"),
    ("force[].wind.velocity", 3, "numbers [x, y, z]"),
    ("cloth[].mesh.grid.size", 2, "numbers [size_u, size_v] (the extent along each in-plane axis)"),
    ("cloth[].mesh.grid.resolution", 2, "integers [nx, ny] (the vertices along each in-plane axis)"),
    ("cloth[].mesh.grid.center", 3, "numbers [x, y, z]"),
    ("cloth[].mesh.grid.normal", 3, "numbers [x, y, z]"),
    ("cloth[].pins[].box.min", 3, "numbers [x, y, z]"),
    ("cloth[].pins[].box.max", 3, "numbers [x, y, z]"),
];

/// The length of a list and what it holds, by path pattern (`particles[].positions[]`).
fn fixed(pattern: &str) -> Option<(usize, &'static str)> {
    FIXED_LENGTH.iter().find(|(p, _, _)| *p == pattern).map(|&(_, n, what)| (n, what))
}

/// The length node `id` must have, if it is one of [`FIXED_LENGTH`].
fn fixed_length(tree: &SpanTree, id: usize) -> Option<usize> {
    fixed_spec(tree, id).map(|(n, _)| n)
}

fn fixed_spec(tree: &SpanTree, id: usize) -> Option<(usize, &'static str)> {
    let node = &tree.nodes[id];
    // Cheap tests first: a large file has a node per number.
    let last_key = |id: usize| match &tree.nodes[id].name {
        Name::Key(k) => Some(&**k),
        _ => None,
    };
    let candidate = node.kind == NodeKind::Array
        && match node.name {
            // The deepest: cloth[0].pins[0].box.min.
            Name::Key(ref k) => {
                node.depth <= 6
                    && matches!(
                        &**k,
                        "gravity" | "normal" | "velocity" | "size" | "resolution" | "center" | "min" | "max"
                    )
            }
            Name::Index(_) => {
                node.depth <= 4
                    && node
                        .parent
                        .and_then(last_key)
                        .is_some_and(|k| matches!(k, "positions" | "velocities" | "springs"))
            }
            Name::Document => false,
        };
    if candidate {
        fixed(&tree.pattern(id))
    } else {
        None
    }
}

fn shape_issues(tree: &SpanTree) -> Vec<SceneIssue> {
    let mut issues = Vec::new();
    for (id, node) in tree.nodes.iter().enumerate() {
        if let Some((n, what)) = fixed_spec(tree, id) {
            if node.children != n {
                let found = match node.children {
                    0 => "an empty list".to_string(),
                    1 => "a list of 1 item".to_string(),
                    k => format!("a list of {k} items"),
                };
                issues.push(SceneIssue {
                    path: tree.path(id),
                    message: format!("{found} is not valid; expected {n} {what}"),
                    line: None,
                    column: None,
                });
            }
        }
    }
    issues
}

/// Values that must be tables (JSON: objects) in the file, by path pattern, with an example of each.
/// Serde's derived struct visitors also take a list of the fields in order, so without this check
/// `particles = [["a", [[0, 0, 0]], [[0, 0, 0]], 1.0]]` would be read as a particle set.
const TABLES: &[(&str, &str)] = &[
    ("", "{ \"format\": 1, ... }"),
    ("settings", "{ duration = 1.0, fps = 60, ... }"),
    ("settings.adaptive", "{ rtol = 1e-4, atol = 1e-6, ... }"),
    ("settings.implicit", "{ method = \"newton\", iterations = 1 }"),
    ("settings.linear_solver", "{ kind = \"cg\", tolerance = 1e-6, ... }"),
    ("output", "{ velocities = true }"),
    ("expect", "{ frames = 60, ... }"),
    ("particles[]", "{ name = \"ball\", ... }"),
    ("spring_network[]", "{ name = \"chain\", ... }"),
    ("collider[]", "{ name = \"ground\", ... }"),
    ("collider[].shape", "{ plane = { normal = [0, 1, 0] } }"),
    ("collider[].shape.plane", "{ normal = [0, 1, 0], offset = 0.0 }"),
    ("force[]", "{ drag = { coefficient = 0.1 } }"),
    ("force[].wind", "{ velocity = [2, 0, 0], ... }"),
    ("force[].drag", "{ coefficient = 0.1 }"),
    ("cloth[]", "{ name = \"sheet\", mesh = { grid = { ... } }, ... }"),
    ("cloth[].mesh", "{ grid = { size = [1, 1], resolution = [10, 10] } }"),
    ("cloth[].mesh.grid", "{ size = [1, 1], resolution = [10, 10], ... }"),
    ("cloth[].pins[].box", "{ min = [x, y, z], max = [x, y, z] }"),
];

/// The example of node `id`, if it is one of [`TABLES`].
fn table_spec(tree: &SpanTree, id: usize) -> Option<&'static str> {
    let node = &tree.nodes[id];
    // Cheap tests first: a large file has a node per number.
    // The deepest: cloth[0].pins[0].box.
    let candidate = node.depth <= 5
        && match &node.name {
            Name::Document => true,
            Name::Key(k) => matches!(
                &**k,
                "settings"
                    | "adaptive"
                    | "implicit"
                    | "linear_solver"
                    | "output"
                    | "expect"
                    | "shape"
                    | "plane"
                    | "wind"
                    | "drag"
                    | "mesh"
                    | "grid"
                    | "box"
            ),
            Name::Index(_) => node.depth == 2 && node.parent.is_some_and(|p| is_array_of_tables(&tree.nodes[p].name)),
        };
    if !candidate {
        return None;
    }
    let pattern = tree.pattern(id);
    TABLES.iter().find(|(p, _)| *p == pattern).map(|&(_, example)| example)
}

/// The top-level lists whose items are tables.
fn is_array_of_tables(name: &Name) -> bool {
    matches!(name, Name::Key(k) if matches!(&**k, "particles" | "spring_network" | "collider" | "force" | "cloth"))
}

/// Every table of [`TABLES`] written as a list, with its place (set here: the document has no path to look
/// up).
/// A table written as a number or a string is left to serde, which says what it found.
fn table_issues(tree: &SpanTree, lines: &LineIndex<'_>) -> Vec<SceneIssue> {
    let mut issues = Vec::new();
    for (id, node) in tree.nodes.iter().enumerate() {
        if node.kind != NodeKind::Array {
            continue;
        }
        let Some(example) = table_spec(tree, id) else { continue };
        let message = if id == 0 {
            format!("a scene is a JSON object (e.g. {example}), found a list")
        } else {
            format!("expected a table (e.g. {example}), found a list")
        };
        let (line, column) = lines.line_column(node.span.start);
        issues.push(SceneIssue { path: tree.path(id), message, line: Some(line), column: Some(column) });
    }
    issues
}

/// The items between backticks: "expected one of `a`, `b`" → [a, b].
fn backticked(s: &str) -> Vec<&str> {
    s.split('`').skip(1).step_by(2).collect()
}

/// Serde's name of what it expected, in the words of a scene file.
fn expected(s: &str) -> String {
    match s {
        "f64" | "f32" => "a number".into(),
        "i64" | "i32" | "u64" | "u32" | "usize" => "an integer".into(),
        "a sequence" => "a list".into(),
        "enum ShapeDesc" => "a shape table, e.g. { plane = { normal = [0, 1, 0] } }".into(),
        _ if s.starts_with("struct ") => "a table".into(),
        _ if s.starts_with("an array of length ") => format!("a list of {}", &s["an array of length ".len()..]),
        _ => s.into(),
    }
}

/// Serde's description of a value it got.
fn found(s: &str) -> String {
    let ticked =
        |prefix: &str| s.strip_prefix(prefix).and_then(|r| r.strip_prefix('`')).and_then(|r| r.split_once('`'));
    if let Some((v, rest)) = ticked("integer ") {
        return if rest.contains("i128") {
            format!("the integer {v} (out of range)")
        } else {
            format!("the integer {v}")
        };
    }
    if let Some((v, _)) = ticked("floating point ") {
        return format!("the number {}", if v == "NaN" { "nan" } else { v });
    }
    if let Some((v, _)) = ticked("boolean ") {
        return v.to_string();
    }
    match s {
        "sequence" => "a list".into(),
        "map" => "a table".into(),
        "unit value" | "null" => "null".into(),
        _ if s.starts_with("string ") => format!("the {s}"),
        _ => s.into(),
    }
}

/// What a collider shape looks like (`ShapeDesc` is the only enum of the format).
const SHAPE: &str = "expected a table with exactly one of plane, sphere, box, capsule, mesh, e.g. { plane = { normal \
                     = [0, 1, 0] } }";

/// Serde's messages in the words of the validator.
fn tidy(message: &str) -> String {
    if message.starts_with("wanted exactly 1 element") || message.ends_with("unit variant, expected newtype variant") {
        return SHAPE.into();
    }
    if let Some(rest) = message.strip_prefix("unknown field `") {
        if let Some((name, tail)) = rest.split_once('`') {
            let valid = backticked(tail);
            return if valid.is_empty() {
                format!("unknown field {name:?}; this table takes no fields")
            } else {
                format!("unknown field {name:?}; valid: {}", valid.join(", "))
            };
        }
    }
    if let Some(rest) = message.strip_prefix("unknown variant `") {
        if let Some((name, tail)) = rest.split_once('`') {
            return format!("unknown kind {name:?}; valid: {}", backticked(tail).join(", "));
        }
    }
    for (prefix, words) in [("missing field `", "missing field"), ("duplicate field `", "duplicate key")] {
        if let Some(rest) = message.strip_prefix(prefix) {
            if let Some((name, _)) = rest.split_once('`') {
                return format!("{words} {name:?}");
            }
        }
    }
    for prefix in ["invalid type: ", "invalid value: "] {
        if let Some(rest) = message.strip_prefix(prefix) {
            if let Some((got, want)) = rest.rsplit_once(", expected ") {
                return format!("expected {}, found {}", expected(want), found(got));
            }
        }
    }
    if let Some(rest) = message.strip_prefix("invalid length ") {
        if let Some((n, want)) = rest.split_once(", expected ") {
            return format!("expected {}, found {n} items", expected(want));
        }
    }
    message.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serde_messages_are_rewritten() {
        assert_eq!(
            tidy("unknown field `stifness`, expected one of `name`, `positions`, `mass`"),
            "unknown field \"stifness\"; valid: name, positions, mass"
        );
        assert_eq!(tidy("unknown field `y`, expected `x`"), "unknown field \"y\"; valid: x");
        assert_eq!(tidy("unknown field `y`, there are no fields"), "unknown field \"y\"; this table takes no fields");
        assert_eq!(
            tidy("unknown variant `cube`, expected one of `plane`, `sphere`"),
            "unknown kind \"cube\"; valid: plane, sphere"
        );
        assert_eq!(tidy("missing field `mass`"), "missing field \"mass\"");
        assert_eq!(tidy("invalid type: string \"a\", expected f64"), "expected a number, found the string \"a\"");
        assert_eq!(
            tidy("invalid type: floating point `1.5`, expected i64"),
            "expected an integer, found the number 1.5"
        );
        assert_eq!(
            tidy("invalid type: integer `99999999999999999999` as i128, expected i64"),
            "expected an integer, found the integer 99999999999999999999 (out of range)"
        );
        assert_eq!(tidy("invalid type: map, expected a sequence"), "expected a list, found a table");
        assert_eq!(
            tidy("invalid type: integer `3`, expected struct SettingsDesc"),
            "expected a table, found the integer 3"
        );
        assert_eq!(tidy("invalid length 2, expected an array of length 3"), "expected a list of 3, found 2 items");
        assert_eq!(tidy("expected newline, `#`"), "expected newline, `#`");
    }
}
