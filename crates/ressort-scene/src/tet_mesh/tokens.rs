//! Whitespace-separated tokens with their line numbers, the one reader of the text mesh formats.

use std::collections::HashMap;

use super::ParseError;

/// The tokens of a text, each with its 1-based line; `#` starts a comment to the end of the line when
/// `comments` is set.
pub(crate) struct Tokens<'a> {
    tokens: Vec<(usize, &'a str)>,
    next: usize,
}

impl<'a> Tokens<'a> {
    pub(crate) fn new(text: &'a str, comments: bool) -> Self {
        let tokens = text
            .lines()
            .enumerate()
            .flat_map(|(k, line)| {
                let content = if comments { line.split('#').next().unwrap_or("") } else { line };
                content.split_whitespace().map(move |t| (k + 1, t))
            })
            .collect();
        Self { tokens, next: 0 }
    }

    /// The line of the next token (or of the last one, at the end).
    pub(crate) fn line(&self) -> Option<usize> {
        self.tokens.get(self.next).or(self.tokens.last()).map(|t| t.0)
    }

    pub(crate) fn at_end(&self) -> bool {
        self.next >= self.tokens.len()
    }

    /// The next token; `what` names it in the error at the end of the file.
    pub(crate) fn word(&mut self, what: &str) -> Result<&'a str, ParseError> {
        match self.tokens.get(self.next) {
            Some(&(_, t)) => {
                self.next += 1;
                Ok(t)
            }
            None => Err((self.line(), format!("the file ends where {what} was expected"))),
        }
    }

    pub(crate) fn number(&mut self, what: &str) -> Result<f64, ParseError> {
        let line = self.line();
        let t = self.word(what)?;
        match t.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err((line, format!("{what}: {t:?} is not a finite number"))),
        }
    }

    pub(crate) fn integer(&mut self, what: &str) -> Result<i64, ParseError> {
        let line = self.line();
        let t = self.word(what)?;
        t.parse::<i64>().map_err(|_| (line, format!("{what}: {t:?} is not an integer")))
    }

    /// A count (an integer ≥ 0).
    pub(crate) fn count(&mut self, what: &str) -> Result<usize, ParseError> {
        let line = self.line();
        let n = self.integer(what)?;
        usize::try_from(n).map_err(|_| (line, format!("{what}: {n} is not a count (>= 0)")))
    }

    /// Three coordinates.
    pub(crate) fn point(&mut self, what: &str) -> Result<[f64; 3], ParseError> {
        Ok([self.number(what)?, self.number(what)?, self.number(what)?])
    }

    /// Skips `n` tokens.
    pub(crate) fn skip(&mut self, n: usize, what: &str) -> Result<(), ParseError> {
        for _ in 0..n {
            self.word(what)?;
        }
        Ok(())
    }

    /// Skips tokens up to and including `end`.
    pub(crate) fn skip_past(&mut self, end: &str) -> Result<(), ParseError> {
        while self.word(end)? != end {}
        Ok(())
    }

    /// The next token, which must be `expected`.
    pub(crate) fn expect(&mut self, expected: &str) -> Result<(), ParseError> {
        let line = self.line();
        let t = self.word(expected)?;
        if t == expected {
            Ok(())
        } else {
            Err((line, format!("expected {expected}, found {t:?}")))
        }
    }
}

/// Vertices numbered by the file's own numbers (tags), as indices in order of appearance.
#[derive(Default)]
pub(crate) struct Numbering {
    index: HashMap<i64, usize>,
}

impl Numbering {
    /// Records number `n` as the next vertex; a repeated number is an error.
    pub(crate) fn insert(&mut self, n: i64, line: Option<usize>) -> Result<(), ParseError> {
        let next = self.index.len();
        if self.index.insert(n, next).is_some() {
            return Err((line, format!("vertex {n} is defined twice")));
        }
        Ok(())
    }

    /// The index of vertex number `n` of element `element` (counted from 0 in the file).
    pub(crate) fn get(&self, n: i64, element: usize, line: Option<usize>) -> Result<usize, ParseError> {
        self.index
            .get(&n)
            .copied()
            .ok_or_else(|| (line, format!("tet {element} refers to vertex {n}, which the file does not define")))
    }
}
