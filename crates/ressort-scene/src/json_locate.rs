//! A small JSON tokenizer that records where every key and value is (byte spans and field paths), so that
//! errors of serde_json (which know only a line and column) get a field path and validation issues (which
//! know only a path) get a line and column. It is not a validator: serde_json decides what is valid JSON;
//! this reads as far as it can and reports the first thing it does not understand.

use crate::spans::{NodeKind, Segment, SpanTree};

/// Deepest nesting read (serde_json stops at 128).
const MAX_DEPTH: usize = 256;

/// The tree of `text`, and the byte offset where reading stopped early (malformed JSON), if it did.
/// Containers left open by an early stop span to the end of the text.
pub(crate) fn locate_json(text: &str) -> (SpanTree, Option<usize>) {
    let mut reader = Reader { bytes: text.as_bytes(), text, pos: 0 };
    let mut tree = SpanTree::new(text.len(), NodeKind::Table);
    reader.skip_ws();
    let result = reader.value(&mut tree, None, 0).and_then(|()| {
        reader.skip_ws();
        if reader.pos < reader.bytes.len() {
            Err(reader.pos)
        } else {
            Ok(())
        }
    });
    (tree, result.err())
}

struct Reader<'a> {
    bytes: &'a [u8],
    text: &'a str,
    pos: usize,
}

/// Where the value being read goes: the document node (`None`) or a new child of a node.
type Slot<'k> = Option<(usize, Segment<'k>, Option<std::ops::Range<usize>>)>;

impl Reader<'_> {
    fn skip_ws(&mut self) {
        while self.pos < self.bytes.len() && matches!(self.bytes[self.pos], b' ' | b'\t' | b'\n' | b'\r') {
            self.pos += 1;
        }
    }

    fn peek(&self) -> Option<u8> {
        self.bytes.get(self.pos).copied()
    }

    /// Reads one value into `slot`.
    fn value(&mut self, tree: &mut SpanTree, slot: Slot<'_>, depth: usize) -> Result<(), usize> {
        if depth > MAX_DEPTH {
            return Err(self.pos);
        }
        let start = self.pos;
        let kind = match self.peek() {
            Some(b'{') => NodeKind::Table,
            Some(b'[') => NodeKind::Array,
            Some(_) => NodeKind::Scalar,
            None => return Err(self.pos),
        };
        let id = match slot {
            None => {
                tree.nodes[0].kind = kind;
                tree.nodes[0].span = start..self.bytes.len();
                0
            }
            Some((parent, segment, key)) => tree.push(parent, segment, kind, start..self.bytes.len(), key),
        };
        match kind {
            NodeKind::Table => self.object(tree, id, depth)?,
            NodeKind::Array => self.array(tree, id, depth)?,
            NodeKind::Scalar => self.scalar()?,
        }
        tree.nodes[id].span = start..self.pos;
        Ok(())
    }

    fn object(&mut self, tree: &mut SpanTree, id: usize, depth: usize) -> Result<(), usize> {
        self.pos += 1; // {
        self.skip_ws();
        if self.peek() == Some(b'}') {
            self.pos += 1;
            return Ok(());
        }
        loop {
            self.skip_ws();
            if self.peek() != Some(b'"') {
                return Err(self.pos);
            }
            let key_start = self.pos;
            self.string()?;
            let key_span = key_start..self.pos;
            let key: String = serde_json::from_str(&self.text[key_span.clone()]).map_err(|_| key_start)?;
            self.skip_ws();
            if self.peek() != Some(b':') {
                return Err(self.pos);
            }
            self.pos += 1;
            self.skip_ws();
            self.value(tree, Some((id, Segment::Key(&key), Some(key_span))), depth + 1)?;
            self.skip_ws();
            match self.peek() {
                Some(b',') => self.pos += 1,
                Some(b'}') => {
                    self.pos += 1;
                    return Ok(());
                }
                _ => return Err(self.pos),
            }
        }
    }

    fn array(&mut self, tree: &mut SpanTree, id: usize, depth: usize) -> Result<(), usize> {
        self.pos += 1; // [
        self.skip_ws();
        if self.peek() == Some(b']') {
            self.pos += 1;
            return Ok(());
        }
        for index in 0.. {
            self.skip_ws();
            self.value(tree, Some((id, Segment::Index(index), None)), depth + 1)?;
            self.skip_ws();
            match self.peek() {
                Some(b',') => self.pos += 1,
                Some(b']') => {
                    self.pos += 1;
                    return Ok(());
                }
                _ => return Err(self.pos),
            }
        }
        unreachable!("the loop above only ends by returning")
    }

    /// A string (including its quotes).
    fn string(&mut self) -> Result<(), usize> {
        let start = self.pos;
        self.pos += 1; // "
        while let Some(b) = self.peek() {
            self.pos += 1;
            match b {
                b'"' => return Ok(()),
                // The escaped byte is never a quote that ends the string; a `\u` escape is plain ASCII.
                b'\\' => self.pos += 1,
                _ => {}
            }
        }
        self.pos = self.pos.min(self.bytes.len());
        Err(start)
    }

    /// A string, number, `true`, `false` or `null`.
    fn scalar(&mut self) -> Result<(), usize> {
        if self.peek() == Some(b'"') {
            return self.string();
        }
        let start = self.pos;
        while let Some(b) = self.peek() {
            if b.is_ascii_alphanumeric() || matches!(b, b'-' | b'+' | b'.') {
                self.pos += 1;
            } else {
                break;
            }
        }
        if self.pos == start {
            Err(start)
        } else {
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spans::Hit;

    const SCENE: &str = r#"{
  "format": 1,
  "settings": { "duration": 2.0, "gravity": [0, -9.81, 0] },
  "spring_network": [
    { "name": "ch\"ain", "positions": [[0, 0, 0], [0, -0.1, 0]], "mass": 0.01,
      "springs": [[0, 1]], "stiffness": [100, -1], "pins": [] }
  ]
}"#;

    fn text_of<'a>(tree: &SpanTree, text: &'a str, path: &str) -> &'a str {
        &text[tree.find(path).unwrap_or_else(|| panic!("no {path}")).span.clone()]
    }

    #[test]
    fn paths_map_to_spans() {
        let (tree, stop) = locate_json(SCENE);
        assert_eq!(stop, None);
        assert_eq!(text_of(&tree, SCENE, "format"), "1");
        assert_eq!(text_of(&tree, SCENE, "settings.gravity[1]"), "-9.81");
        assert_eq!(text_of(&tree, SCENE, "spring_network[0].name"), r#""ch\"ain""#);
        assert_eq!(text_of(&tree, SCENE, "spring_network[0].positions[1]"), "[0, -0.1, 0]");
        assert_eq!(text_of(&tree, SCENE, "spring_network[0].stiffness[1]"), "-1");
        assert_eq!(text_of(&tree, SCENE, "spring_network[0].pins"), "[]");
        assert!(text_of(&tree, SCENE, "spring_network[0]").starts_with("{ \"name\""));
        assert_eq!(tree.find("spring_network[0].positions").unwrap().children, 2);
        assert_eq!(tree.find("").unwrap().children, 3);
        assert!(tree.find("spring_network[1]").is_none());
    }

    #[test]
    fn offsets_map_to_paths() {
        let (tree, _) = locate_json(SCENE);
        let at = |needle: &str, plus: usize| {
            let (i, hit) = tree.node_at(SCENE.find(needle).unwrap() + plus);
            (tree.path(i), hit)
        };
        assert_eq!(at("-1]", 1), ("spring_network[0].stiffness[1]".into(), Hit::Value));
        assert_eq!(at("-9.81", 0), ("settings.gravity[1]".into(), Hit::Value));
        // A key belongs to its object.
        assert_eq!(at("\"mass\"", 2), ("spring_network[0]".into(), Hit::Key));
        assert_eq!(at("\"duration\"", 0), ("settings".into(), Hit::Key));
        // Between the items of an array: the array.
        assert_eq!(at(", [0, -0.1", 0), ("spring_network[0].positions".into(), Hit::Value));
    }

    #[test]
    fn malformed_json_stops_where_it_goes_wrong_and_keeps_what_it_read() {
        let text = r#"{"format": 1, "particles": [{"name": "a", "mass": }]}"#;
        let (tree, stop) = locate_json(text);
        assert_eq!(stop, Some(text.find("}]").unwrap()));
        assert_eq!(text_of(&tree, text, "particles[0].name"), "\"a\"");
        // The open object spans to the end of the text.
        assert_eq!(tree.find("particles[0]").unwrap().span.end, text.len());
        for bad in ["", "{", "[1,", "{\"a\" 1}", "{\"a\": 1,}", "\"abc", "{\"a\": 1} x", "{1: 2}", "[1 2]", "{\"\\"] {
            assert!(locate_json(bad).1.is_some(), "{bad:?}");
        }
        let deep = "[".repeat(10_000);
        assert!(locate_json(&deep).1.is_some());
    }

    #[test]
    fn unicode_and_escapes() {
        let text = "{\"nämé\": \"ä\\u00e9\\\\\", \"b\": [true, null, -1.5e-3]}";
        let (tree, stop) = locate_json(text);
        assert_eq!(stop, None);
        assert_eq!(text_of(&tree, text, "nämé"), "\"ä\\u00e9\\\\\"");
        assert_eq!(text_of(&tree, text, "b[2]"), "-1.5e-3");
        assert_eq!(text_of(&tree, text, "b[1]"), "null");
    }
}
