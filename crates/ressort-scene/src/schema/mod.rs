//! The scene schema in one place: the serde types of `desc.rs`, read from a parsed file's [`Value`]s by
//! [`deserializer`], which knows the field path of what it reads and words every error itself.
//!
//! ```text
//! TOML / JSON text ──► Value ──► SceneDesc
//!                                  │ on failure: each top-level section and each [[item]] read again on
//!                                  │ its own, so each reports its first error, not only the file's first
//!                                  └ lists of the wrong length, tables written as lists, unknown names:
//!                                    noted, read repaired, reading goes on
//! ```

mod deserializer;
mod value;

pub(crate) use deserializer::SchemaError;
pub(crate) use value::Value;

use crate::desc::SceneDesc;
use deserializer::{read, Reading};

/// What reading a document gave.
pub(crate) struct SchemaReading {
    /// The description, when nothing but lists of the wrong length, tables written as lists and unknown names
    /// was wrong (those read repaired).
    pub desc: Option<SceneDesc>,
    /// The first error of the document and of each section, in no particular order, once each.
    pub errors: Vec<SchemaError>,
    /// What was read repaired (lists of the wrong length, tables written as lists, unknown names), once each.
    pub repaired: Vec<SchemaError>,
}

/// Most unknown names read on past in one file (each costs a reading of the whole document).
const MAX_NAMES_REPAIRED: usize = 32;

/// Reads a scene's description from its values.
pub(crate) fn read_scene(root: &Value) -> SchemaReading {
    let mut root = std::borrow::Cow::Borrowed(root);
    let mut repaired = Vec::new();
    let mut names_repaired = 0;
    let first = loop {
        let reading = Reading::default();
        let whole = read::<SceneDesc>(&root, &reading);
        repaired.extend(reading.repaired.take());
        match whole {
            Ok(desc) => {
                once_each(&mut repaired);
                return SchemaReading { desc: Some(desc), errors: Vec::new(), repaired };
            }
            // An unknown name (`integrator = "rk5"`): noted, and read on with the first valid name in its place,
            // so the rest of the file is still read and validated.
            Err(e) if names_repaired < MAX_NAMES_REPAIRED => {
                let place =
                    e.path.as_deref().and_then(|p| root.to_mut().at_mut(p)).filter(|v| matches!(v, Value::String(_)));
                match (place, e.valid_names()) {
                    (Some(value), Some(valid)) if !valid.is_empty() => {
                        *value = Value::String(valid[0].into());
                        repaired.push(e);
                        names_repaired += 1;
                    }
                    _ => break e,
                }
            }
            Err(e) => break e,
        }
    };
    let mut errors = vec![first];
    if let Value::Table(entries) = &*root {
        // Each section with the document's `format` after it (so a section's own error comes first).
        let format: Vec<(String, Value)> = entries.iter().filter(|(k, _)| k == "format").cloned().collect();
        let with_format = |entry: (String, Value)| Value::Table([vec![entry], format.clone()].concat());
        for (key, value) in entries.iter().filter(|(k, _)| k != "format") {
            let sections: Vec<(Value, Option<(String, usize)>)> = match value {
                Value::Array(items) if items.len() > 1 => items
                    .iter()
                    .enumerate()
                    .map(|(k, item)| {
                        (with_format((key.clone(), Value::Array(vec![item.clone()]))), Some((key.clone(), k)))
                    })
                    .collect(),
                _ => vec![(with_format((key.clone(), value.clone())), None)],
            };
            for (section, renumber) in sections {
                let reading = Reading::of_item(renumber);
                if let Err(e) = read::<SceneDesc>(&section, &reading) {
                    errors.push(e);
                }
                repaired.extend(reading.repaired.take());
            }
        }
    }
    once_each(&mut errors);
    once_each(&mut repaired);
    SchemaReading { desc: None, errors, repaired }
}

/// Keeps the first of equal errors.
fn once_each(errors: &mut Vec<SchemaError>) {
    let mut seen = std::collections::HashSet::new();
    errors.retain(|e| seen.insert((e.path.clone(), e.to_string())));
}
