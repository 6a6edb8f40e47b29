//! Property test: random mutations of the good scenes (characters deleted, duplicated or replaced, numbers
//! swapped for strings, `nan`, `inf` or huge values, lines repeated, text cut short) always give a scene or
//! an error with at least one issue, each with a message and a place inside the file; nothing panics.
//! The mutator is a seeded xorshift, so every run tries the same cases.

use std::path::PathBuf;

use ressort_scene::{load_scene_str, SceneFormat};

const MUTATIONS_PER_FILE: usize = 2000;

/// xorshift64*.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }

    fn pick<'a>(&mut self, items: &[&'a str]) -> &'a str {
        items[self.below(items.len())]
    }
}

/// Byte ranges of the number literals of `text`.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts =
            bytes[i].is_ascii_digit() || (bytes[i] == b'-' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit));
        let inside_word = i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_');
        if starts && !inside_word {
            let start = i;
            i += 1;
            while i < bytes.len() && (bytes[i].is_ascii_digit() || matches!(bytes[i], b'.' | b'e' | b'E' | b'+' | b'-'))
            {
                i += 1;
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

/// Char boundaries of `text`, end included.
fn boundaries(text: &str) -> Vec<usize> {
    text.char_indices().map(|(i, _)| i).chain([text.len()]).collect()
}

fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut text = text.to_string();
    for _ in 0..1 + rng.below(3) {
        let cuts = boundaries(&text);
        let at = cuts[rng.below(cuts.len())];
        let next = cuts.iter().copied().find(|&c| c > at).unwrap_or(at);
        match rng.below(8) {
            0 => text.replace_range(at..next, ""),
            1 => {
                let c = text[at..next].to_string();
                text.insert_str(at, &c);
            }
            2 => {
                let c = rng.pick(&[
                    "[", "]", "{", "}", "=", ",", ".", ":", "#", "\n", " ", "0", "7", "-", "e", "\"", "'", "a", "é",
                    "\\",
                ]);
                text.replace_range(at..next, c);
            }
            3..=5 => {
                let found = numbers(&text);
                if found.is_empty() {
                    continue;
                }
                let (start, end) = found[rng.below(found.len())];
                let with = rng.pick(&[
                    "\"x\"",
                    "nan",
                    "inf",
                    "-inf",
                    "+nan",
                    "1e999",
                    "-1e999",
                    "99999999999999999999",
                    "-0",
                    "0",
                    "1e-400",
                    "-1",
                    "1.5",
                    "true",
                    "[]",
                    "[1, 2]",
                    "{}",
                    "3000000000",
                ]);
                text.replace_range(start..end, with);
            }
            6 => {
                let lines: Vec<&str> = text.lines().collect();
                if lines.is_empty() {
                    continue;
                }
                let line = lines[rng.below(lines.len())].to_string();
                let cut = cuts[rng.below(cuts.len())];
                let at = text[..cut].rfind('\n').map_or(0, |i| i + 1);
                text.insert_str(at, &format!("{line}\n"));
            }
            _ => text.truncate(at),
        }
    }
    text
}

mod common;

fn good_scenes() -> Vec<PathBuf> {
    common::scene_files_in(&common::test_scenes("good"))
}

#[test]
fn mutated_good_scenes_never_panic_and_always_explain() {
    let files = good_scenes();
    assert!(files.len() >= 3);
    let (mut ok, mut failed) = (0usize, 0usize);
    for (k, path) in files.iter().enumerate() {
        let original = std::fs::read_to_string(path).unwrap();
        let format = if path.extension().is_some_and(|e| e == "json") { SceneFormat::Json } else { SceneFormat::Toml };
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15 ^ (k as u64 + 1).wrapping_mul(0x1234_5678_9abc_def1));
        for case in 0..MUTATIONS_PER_FILE {
            let text = mutate(&original, &mut rng);
            let result = std::panic::catch_unwind(|| load_scene_str(&text, "m", format));
            let Ok(result) = result else {
                panic!("{} case {case}: panicked on\n{text}", path.display());
            };
            match result {
                Ok(_) => ok += 1,
                Err(err) => {
                    failed += 1;
                    assert!(!err.issues.is_empty(), "{} case {case}: no issue for\n{text}", path.display());
                    let lines = text.lines().count().max(1) + 1;
                    for issue in &err.issues {
                        assert!(!issue.message.is_empty(), "{issue:?}");
                        if let Some(line) = issue.line {
                            assert!(line >= 1 && line <= lines, "{issue:?} in\n{text}");
                            assert!(issue.column.is_some_and(|c| c >= 1), "{issue:?}");
                        }
                    }
                    assert_eq!(err.to_string().lines().count(), err.issues.len());
                }
            }
        }
    }
    // The mutations are not all harmless, nor all fatal.
    assert!(ok > 0 && failed > ok, "ok {ok}, failed {failed}");
}

#[test]
fn the_mutator_finds_numbers() {
    assert_eq!(numbers("a = [1.5, -2e-3]\nb2 = 7"), [(5, 8), (10, 15), (22, 23)]);
}
