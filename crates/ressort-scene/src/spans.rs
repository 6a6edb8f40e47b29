//! Where things are in a scene file: a flat tree of every key and value with its byte span, built from the
//! TOML parser's spanned document or from the JSON locator, and the two lookups the error reporting needs:
//! field path → place in the file (for validation issues) and place in the file → field path (for errors
//! of the parser and the deserializer, which come with a byte offset only).
//!
//! Paths are written like `spring_network[0].stiffness[3]`: keys joined by `.`, array items as `[index]`.

use std::cell::OnceCell;
use std::collections::HashMap;
use std::ops::Range;

use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// What a node holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum NodeKind {
    Table,
    Array,
    Scalar,
}

/// One key/value of the file.
#[derive(Clone, Debug)]
pub(crate) struct SpanNode {
    /// How the parent names it (the document has no name).
    pub name: Name,
    pub parent: Option<usize>,
    pub kind: NodeKind,
    /// Byte span of the value. For a TOML table written with a header (`[settings]`, `[[particles]]`)
    /// this is the header only: its keys follow it.
    pub span: Range<usize>,
    /// Byte span of the key that names the value (none for array items and the document).
    pub key: Option<Range<usize>>,
    /// A TOML `[table]` or `[[array]]` header: its keys are after the span, not inside it.
    pub header: bool,
    /// Number of items (arrays) or entries (tables).
    pub children: usize,
    pub depth: usize,
}

/// One step of a path.
pub(crate) enum Segment<'a> {
    Key(&'a str),
    Index(usize),
}

/// A node's step of the path, as stored.
#[derive(Clone, Debug)]
pub(crate) enum Name {
    Document,
    Key(Box<str>),
    Index(usize),
}

/// Every key and value of one file, in document order for JSON (TOML: tables before their entries).
/// Paths are built only when asked for: a large file has hundreds of thousands of values.
#[derive(Clone, Debug, Default)]
pub(crate) struct SpanTree {
    pub nodes: Vec<SpanNode>,
    by_path: OnceCell<HashMap<String, usize>>,
}

/// How an offset was found in the tree.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Hit {
    /// The offset is on the key of the node: the problem is in the table that holds the key.
    Key,
    /// The offset is inside the node's value.
    Value,
    /// The offset is between values (a syntax error); the node is the nearest thing before it.
    Near,
}

impl SpanTree {
    /// A tree with only the document node (spanning `len` bytes).
    pub fn new(len: usize, kind: NodeKind) -> Self {
        let mut tree = Self::default();
        tree.nodes.push(SpanNode {
            name: Name::Document,
            parent: None,
            kind,
            span: 0..len,
            key: None,
            header: false,
            children: 0,
            depth: 0,
        });
        tree
    }

    /// Adds a child of `parent`; returns its index.
    pub fn push(
        &mut self,
        parent: usize,
        segment: Segment<'_>,
        kind: NodeKind,
        span: Range<usize>,
        key: Option<Range<usize>>,
    ) -> usize {
        let name = match segment {
            Segment::Key(k) => Name::Key(k.into()),
            Segment::Index(i) => Name::Index(i),
        };
        let depth = self.nodes[parent].depth + 1;
        self.nodes[parent].children += 1;
        let id = self.nodes.len();
        self.nodes.push(SpanNode { name, parent: Some(parent), kind, span, key, header: false, children: 0, depth });
        id
    }

    /// The field path of a node (`""` for the document).
    pub fn path(&self, id: usize) -> String {
        let mut chain = Vec::with_capacity(self.nodes[id].depth);
        let mut at = Some(id);
        while let Some(i) = at {
            chain.push(i);
            at = self.nodes[i].parent;
        }
        let mut out = String::new();
        for &i in chain.iter().rev() {
            match &self.nodes[i].name {
                Name::Document => {}
                Name::Key(k) => {
                    if !out.is_empty() {
                        out.push('.');
                    }
                    out.push_str(k);
                }
                Name::Index(k) => {
                    out.push('[');
                    out.push_str(&k.to_string());
                    out.push(']');
                }
            }
        }
        out
    }

    /// The node of exactly this path.
    pub fn find(&self, path: &str) -> Option<&SpanNode> {
        let by_path = self.by_path.get_or_init(|| {
            let mut map = HashMap::with_capacity(self.nodes.len());
            for id in 0..self.nodes.len() {
                // The first node of a path wins (a duplicate key is an error reported elsewhere).
                map.entry(self.path(id)).or_insert(id);
            }
            map
        });
        by_path.get(path).map(|&i| &self.nodes[i])
    }

    /// Byte offset of the value at `path`, or of its nearest ancestor that is written in the file (a value
    /// left at its default has no place of its own). `None` for the document itself.
    pub fn offset_of(&self, path: &str) -> Option<usize> {
        let mut path = path;
        while !path.is_empty() {
            if let Some(node) = self.find(path) {
                return Some(node.span.start);
            }
            path = parent_path(path);
        }
        None
    }

    /// The node at a byte offset: a key (the problem is in its table), else the innermost value that
    /// contains the offset, else the nearest value before it. Returns the node's index.
    pub fn node_at(&self, offset: usize) -> (usize, Hit) {
        if let Some((i, _)) = self
            .nodes
            .iter()
            .enumerate()
            .find(|(_, n)| n.key.as_ref().is_some_and(|k| k.start <= offset && offset < k.end))
        {
            return (self.nodes[i].parent.unwrap_or(0), Hit::Key);
        }
        let inside = self
            .nodes
            .iter()
            .enumerate()
            .skip(1)
            .filter(|(_, n)| {
                n.span.start <= offset && (offset < n.span.end || n.span.is_empty() && offset == n.span.start)
            })
            .min_by_key(|(_, n)| (n.span.len(), usize::MAX - n.depth));
        if let Some((i, _)) = inside {
            return (i, Hit::Value);
        }
        let start = |n: &SpanNode| n.key.as_ref().map_or(n.span.start, |k| k.start.min(n.span.start));
        let before = self
            .nodes
            .iter()
            .enumerate()
            .skip(1)
            .filter(|(_, n)| start(n) <= offset)
            .max_by_key(|(_, n)| (start(n), n.depth));
        match before {
            Some((i, _)) => (i, Hit::Near),
            None => (0, Hit::Near),
        }
    }

    /// Builds the tree of a TOML document (possibly a partial one, recovered from a syntax error).
    pub fn from_toml(root: &Spanned<DeTable<'_>>, text: &str) -> Self {
        let mut tree = Self::new(text.len(), NodeKind::Table);
        tree.add_toml_table(0, root.get_ref(), text);
        tree
    }

    fn add_toml_table(&mut self, id: usize, table: &DeTable<'_>, text: &str) {
        for (key, value) in table.iter() {
            let child =
                self.push(id, Segment::Key(key.get_ref()), kind_of(value.get_ref()), value.span(), Some(key.span()));
            self.add_toml_value(child, value, text);
        }
    }

    fn add_toml_value(&mut self, id: usize, value: &Spanned<DeValue<'_>>, text: &str) {
        match value.get_ref() {
            DeValue::Table(table) => {
                self.nodes[id].header = text.as_bytes().get(value.span().start) == Some(&b'[');
                self.add_toml_table(id, table, text);
            }
            DeValue::Array(items) => {
                for (i, item) in items.iter().enumerate() {
                    let child = self.push(id, Segment::Index(i), kind_of(item.get_ref()), item.span(), None);
                    self.add_toml_value(child, item, text);
                }
            }
            _ => {}
        }
    }
}

fn kind_of(value: &DeValue<'_>) -> NodeKind {
    match value {
        DeValue::Table(_) => NodeKind::Table,
        DeValue::Array(_) => NodeKind::Array,
        _ => NodeKind::Scalar,
    }
}

/// `a.b[2]` → `a.b`, `a.b` → `a`, `a` → ``.
pub(crate) fn parent_path(path: &str) -> &str {
    if path.ends_with(']') {
        if let Some(i) = path.rfind('[') {
            return &path[..i];
        }
    }
    match path.rfind('.') {
        Some(i) => &path[..i],
        None => "",
    }
}

/// `positions[3]` and `springs[12]` become `positions[]`, `springs[]`: the shape of a path.
#[cfg(test)]
pub(crate) fn path_pattern(path: &str) -> String {
    let mut out = String::with_capacity(path.len());
    let mut in_index = false;
    for c in path.chars() {
        match c {
            '[' => {
                in_index = true;
                out.push('[');
            }
            ']' => {
                in_index = false;
                out.push(']');
            }
            _ if in_index => {}
            _ => out.push(c),
        }
    }
    out
}

/// 1-based line and column (in characters) of byte offsets.
pub(crate) struct LineIndex<'a> {
    text: &'a str,
    starts: Vec<usize>,
    /// Whether each line is plain ASCII (its columns are byte counts; a scene with a hundred thousand
    /// points may be one long line).
    ascii: Vec<bool>,
}

impl<'a> LineIndex<'a> {
    pub fn new(text: &'a str) -> Self {
        let mut starts = vec![0];
        let mut ascii = vec![true];
        for (i, b) in text.bytes().enumerate() {
            if b == b'\n' {
                starts.push(i + 1);
                ascii.push(true);
            } else if !b.is_ascii() {
                *ascii.last_mut().expect("one line at least") = false;
            }
        }
        Self { text, starts, ascii }
    }

    /// Largest char boundary ≤ `offset` (clamped to the text).
    pub fn floor(&self, offset: usize) -> usize {
        let mut o = offset.min(self.text.len());
        while !self.text.is_char_boundary(o) {
            o -= 1;
        }
        o
    }

    /// Byte offset of 1-based `line` and byte `column` (as serde_json counts); clamped to the text.
    pub fn offset(&self, line: usize, column: usize) -> usize {
        let start = self.starts.get(line.saturating_sub(1)).copied().unwrap_or(self.text.len());
        self.floor(start + column.saturating_sub(1))
    }

    pub fn line_column(&self, offset: usize) -> (usize, usize) {
        let offset = self.floor(offset);
        let line = self.starts.partition_point(|&s| s <= offset);
        let start = self.starts[line - 1];
        let column = if self.ascii[line - 1] { offset - start } else { self.text[start..offset].chars().count() };
        (line, column + 1)
    }

    pub fn same_line(&self, a: usize, b: usize) -> bool {
        self.line_column(a).0 == self.line_column(b).0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parent_and_pattern_of_paths() {
        assert_eq!(parent_path("spring_network[0].stiffness[3]"), "spring_network[0].stiffness");
        assert_eq!(parent_path("spring_network[0].stiffness"), "spring_network[0]");
        assert_eq!(parent_path("spring_network[0]"), "spring_network");
        assert_eq!(parent_path("format"), "");
        assert_eq!(path_pattern("spring_network[10].springs[3]"), "spring_network[].springs[]");
    }

    #[test]
    fn line_and_column() {
        let text = "ab\ncé\n\nx";
        let lines = LineIndex::new(text);
        assert_eq!(lines.line_column(0), (1, 1));
        assert_eq!(lines.line_column(3), (2, 1));
        assert_eq!(lines.line_column(6), (2, 3)); // after the two-byte é
        assert_eq!(lines.line_column(5), (2, 2)); // inside é: floored to its start
        assert_eq!(lines.line_column(8), (4, 1));
        assert_eq!(lines.line_column(100), (4, 2));
        assert_eq!(lines.offset(2, 2), 4);
        assert_eq!(lines.offset(9, 1), text.len());
    }

    #[test]
    fn toml_tree_has_paths_and_spans() {
        let text = "format = 1\n[settings]\nduration = 2.0\n[[particles]]\nname = \"a\"\npositions = [[0, 1, 2]]\n";
        let (root, errors) = DeTable::parse_recoverable(text);
        assert!(errors.is_empty());
        let tree = SpanTree::from_toml(&root, text);
        let at = |p: &str| &text[tree.find(p).unwrap().span.clone()];
        assert_eq!(at("format"), "1");
        assert_eq!(at("settings"), "[settings]");
        assert_eq!(at("particles[0]"), "[[particles]]");
        assert_eq!(at("particles[0].positions[0][2]"), "2");
        assert!(tree.find("particles[0]").unwrap().header);
        // A default value has no place: its table's is used.
        assert_eq!(tree.offset_of("settings.fps"), Some(text.find("[settings]").unwrap()));
        assert_eq!(tree.offset_of("nothing.here"), None);
        let (i, hit) = tree.node_at(text.find("2]]").unwrap());
        assert_eq!((tree.path(i).as_str(), hit), ("particles[0].positions[0][2]", Hit::Value));
        let (i, hit) = tree.node_at(text.find("name").unwrap() + 1);
        assert_eq!((tree.path(i).as_str(), hit), ("particles[0]", Hit::Key));
    }
}
