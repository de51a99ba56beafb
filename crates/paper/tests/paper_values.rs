//! No paper value outside `hunting-paper`: the sources of every other crate of the workspace
//! (`crates/*/src`, `benches`, `examples`) are searched for the distinctive printed values of
//! Knudsen, Feldberg & True (1992) (paper-claims.md: the Hopf speed and period, the special
//! points of section 5, the speed of figure 14, the matrix A and its slope structure, table 2,
//! the entropy); each must come from `hunting_paper::claims`.
//!
//! Not searched, by design:
//! * comment and documentation lines (`//`, `//!`, `///`): the docs cite the paper;
//! * tests (`tests/` folders, `tests.rs` files, inline `#[cfg(test)] mod tests { .. }` at the
//!   end of a file): a regression test states its expected value itself instead of reading it
//!   from the code under test, and the analysis crate's unit tests cannot use this crate (it
//!   depends on them);
//! * Markdown and other non-Rust files (documentation and generated reports).

use std::path::{Path, PathBuf};

/// The paper's values as they would be written in Rust source: numbers not preceded or
/// followed by a digit or a dot, and texts.
const NUMBERS: [&str; 20] = [
    "10.05",
    "10.050",
    "10.056",
    "10.080",
    "10.32",
    "10.59",
    "13.81",
    "14.33",
    "14.38",
    "14.83",
    "17.23",
    "35.2",
    "35.20",
    "39.78",
    "40.58",
    "10.125",
    "1.64",
    "1.0870701",
    "2768033284",
    "138399030",
];
const TEXTS: [&str; 4] = [
    "00001,00011,11100,11111,00111",
    "[1, -1, -1, 1, -1]",
    "[4, 5, 3, 0, 5, 2]",
    "3 tr(A^{k-1}) - tr(A^{k-2})",
];

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if p.is_dir() {
            if name != "tests" && name != "target" {
                rust_files(&p, out);
            }
        } else if name.ends_with(".rs") && name != "tests.rs" {
            out.push(p);
        }
    }
}

/// Whether `hay` contains `number` with no digit or dot right before or after it.
fn has_number(hay: &str, number: &str) -> bool {
    let b = hay.as_bytes();
    hay.match_indices(number).any(|(i, _)| {
        let before = i.checked_sub(1).map(|k| b[k]);
        let after = b.get(i + number.len()).copied();
        let edge = |c: Option<u8>| c.is_none_or(|c| !(c.is_ascii_digit() || c == b'.'));
        edge(before) && edge(after)
    })
}

/// The lines of `text` that are code outside an inline test module.
fn code_lines(text: &str) -> Vec<(usize, &str)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let t = l.trim_start();
        if t.starts_with("#[cfg(test)]")
            && lines
                .get(i + 1)
                .is_some_and(|n| n.trim_start().starts_with("mod ") && n.trim_end().ends_with('{'))
        {
            break;
        }
        if !t.starts_with("//") {
            out.push((i + 1, *l));
        }
    }
    out
}

fn findings() -> Vec<String> {
    let root = workspace();
    let mut files = Vec::new();
    for entry in std::fs::read_dir(root.join("crates"))
        .expect("crates/ is readable")
        .flatten()
    {
        if entry.file_name() != "paper" {
            for sub in ["src", "benches", "examples"] {
                rust_files(&entry.path().join(sub), &mut files);
            }
        }
    }
    assert!(files.len() > 20, "found only {} source files", files.len());
    let mut found = Vec::new();
    for f in files {
        let rel = f
            .strip_prefix(&root)
            .unwrap_or(&f)
            .to_string_lossy()
            .replace('\\', "/");
        let rel = rel.trim_start_matches("./").to_string();
        let text = std::fs::read_to_string(&f).expect("a source file is readable");
        for (n, line) in code_lines(&text) {
            for v in NUMBERS.iter().filter(|v| has_number(line, v)) {
                found.push(format!("{rel}:{n}: {v} in `{}`", line.trim()));
            }
            for v in TEXTS.iter().filter(|v| line.contains(*v)) {
                found.push(format!("{rel}:{n}: {v} in `{}`", line.trim()));
            }
        }
    }
    found
}

#[test]
fn no_paper_value_outside_the_paper_crate() {
    let found = findings();
    assert!(
        found.is_empty(),
        "paper values outside hunting-paper (use hunting_paper::claims):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_search_finds_what_it_looks_for() {
    assert!(has_number("let v = 10.05;", "10.05"));
    assert!(!has_number("let v = 10.0504;", "10.05"));
    assert!(!has_number("let v = 110.05;", "10.05"));
    let code = "let a = 1;\n// 10.05\n#[cfg(test)]\nmod tests {\n    10.05\n}\n";
    assert_eq!(code_lines(code), vec![(1, "let a = 1;")]);
    // The claims themselves would be found.
    let claims = include_str!("../src/claims.rs");
    assert!(
        code_lines(claims)
            .iter()
            .any(|(_, l)| has_number(l, "10.056"))
    );
}
