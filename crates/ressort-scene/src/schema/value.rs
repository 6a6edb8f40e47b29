//! A parsed scene as plain values, the same for both encodings: what the schema's deserializer reads.
//!
//! TOML keeps its integers and floats apart, and so does JSON (`1` and `1.0`); both are kept as written, so
//! `substeps = 1.5` is "expected an integer, found the number 1.5" in either.

use toml::de::{DeTable, DeValue};

/// One value of a scene file.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Value {
    Bool(bool),
    Integer(i64),
    /// An integer literal outside the 64-bit range, as written.
    BigInteger(String),
    Float(f64),
    String(String),
    /// A TOML date or time, as written.
    Datetime(String),
    /// JSON's `null`.
    Null,
    Array(Vec<Value>),
    /// Entries in file order.
    Table(Vec<(String, Value)>),
}

impl Value {
    /// The values of a TOML document.
    pub(crate) fn from_toml(table: &DeTable<'_>) -> Self {
        Value::Table(table.iter().map(|(k, v)| (k.get_ref().to_string(), Self::from_toml_value(v.get_ref()))).collect())
    }

    fn from_toml_value(value: &DeValue<'_>) -> Self {
        match value {
            DeValue::String(s) => Value::String(s.to_string()),
            DeValue::Integer(i) => {
                let digits = i.as_str();
                i64::from_str_radix(digits, i.radix()).map_or_else(|_| Value::BigInteger(i.to_string()), Value::Integer)
            }
            // The parser has checked the literal; Rust reads TOML's `inf`, `+inf`, `-inf` and `nan` too.
            DeValue::Float(f) => Value::Float(f.as_str().parse().unwrap_or(f64::NAN)),
            DeValue::Boolean(b) => Value::Bool(*b),
            DeValue::Datetime(d) => Value::Datetime(d.to_string()),
            DeValue::Array(items) => Value::Array(items.iter().map(|v| Self::from_toml_value(v.get_ref())).collect()),
            DeValue::Table(table) => Self::from_toml(table),
        }
    }

    /// The values of a JSON document.
    pub(crate) fn from_json(value: serde_json::Value) -> Self {
        match value {
            serde_json::Value::Null => Value::Null,
            serde_json::Value::Bool(b) => Value::Bool(b),
            serde_json::Value::Number(n) => match (n.as_i64(), n.as_u64(), n.as_f64()) {
                (Some(i), _, _) => Value::Integer(i),
                (None, Some(u), _) => Value::BigInteger(u.to_string()),
                (None, None, f) => Value::Float(f.unwrap_or(f64::NAN)),
            },
            serde_json::Value::String(s) => Value::String(s),
            serde_json::Value::Array(items) => Value::Array(items.into_iter().map(Self::from_json).collect()),
            serde_json::Value::Object(map) => {
                Value::Table(map.into_iter().map(|(k, v)| (k, Self::from_json(v))).collect())
            }
        }
    }

    /// The value at a field path (`particles[0].positions[1]`), if the document has it.
    pub(crate) fn at_mut(&mut self, path: &str) -> Option<&mut Value> {
        let mut value = self;
        for step in path.split('.') {
            let (key, indices) = step.split_once('[').map_or((step, ""), |(k, rest)| (k, rest));
            if !key.is_empty() {
                let Value::Table(entries) = value else { return None };
                value = entries.iter_mut().find(|(k, _)| k == key).map(|(_, v)| v)?;
            }
            for index in indices.split('[').filter(|s| !s.is_empty()) {
                let i: usize = index.strip_suffix(']')?.parse().ok()?;
                let Value::Array(items) = value else { return None };
                value = items.get_mut(i)?;
            }
        }
        Some(value)
    }

    /// What the value is, in the words of an error message: "the integer 7", "a list".
    pub(crate) fn describe(&self) -> String {
        match self {
            Value::Bool(b) => b.to_string(),
            Value::Integer(i) => format!("the integer {i}"),
            Value::BigInteger(i) => format!("the integer {i} (out of range)"),
            Value::Float(f) => format!("the number {}", crate::validate::num(*f)),
            Value::String(s) => format!("the string {s:?}"),
            Value::Datetime(d) => format!("the date {d}"),
            Value::Null => "null".into(),
            Value::Array(_) => "a list".into(),
            Value::Table(_) => "a table".into(),
        }
    }
}
