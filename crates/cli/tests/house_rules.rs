//! The size rules of the workspace (issue 24, `docs/architecture.md`): no library source file
//! over 900 lines and no non-test function over 120 lines, in every crate's `src`, `examples`
//! and `benches`.
//!
//! Not counted, by design: test code (`tests/` folders, `tests.rs` files, and everything from
//! an inline `#[cfg(test)]` at the start of a line to the end of its file) and files outside
//! those folders. A function is a line whose first word after its visibility is `fn` (with
//! `const` or `unsafe` allowed) that does not end in `;`; it ends at the first later line that
//! is a `}` at the same indentation, as `rustfmt` writes it. Its length counts both lines.

use std::path::{Path, PathBuf};

/// The most lines of a library source file.
const MAX_FILE_LINES: usize = 900;
/// The most lines of a function, from its `fn` line to its closing brace.
const MAX_FN_LINES: usize = 120;

/// The workspace's `crates` folder.
fn crates_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("crates/cli has a parent")
        .to_path_buf()
}

/// The non-test Rust files below `dir`, recursively.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        let name = e.file_name();
        if p.is_dir() {
            if name != "tests" && name != "target" {
                rust_files(&p, out);
            }
        } else if p.extension().is_some_and(|x| x == "rs") && name != "tests.rs" {
            out.push(p);
        }
    }
}

/// Every non-test Rust source of the workspace's crates.
fn sources() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for c in std::fs::read_dir(crates_dir())
        .expect("crates folder")
        .flatten()
    {
        for sub in ["src", "examples", "benches"] {
            rust_files(&c.path().join(sub), &mut files);
        }
    }
    assert!(files.len() > 100, "found only {} sources", files.len());
    files
}

/// The lines of a file before its inline test module.
fn non_test_lines(text: &str) -> Vec<&str> {
    text.lines()
        .take_while(|l| !l.starts_with("#[cfg(test)]"))
        .collect()
}

/// Whether `line` opens a function body (see the module docs); returns its indentation.
fn fn_start(line: &str) -> Option<usize> {
    let indent = line.len() - line.trim_start().len();
    let mut words = line.split_whitespace().peekable();
    if words.peek().is_some_and(|w| w.starts_with("pub")) {
        words.next();
    }
    while words
        .peek()
        .is_some_and(|w| *w == "const" || *w == "unsafe")
    {
        words.next();
    }
    (words.next() == Some("fn") && !line.trim_end().ends_with(';')).then_some(indent)
}

/// `(first line, length)` of every function of `lines` (1-based first lines).
fn functions(lines: &[&str]) -> Vec<(usize, usize)> {
    let mut found = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let Some(indent) = fn_start(l) else { continue };
        let close = format!("{}}}", " ".repeat(indent));
        if let Some(k) = lines[i + 1..].iter().position(|m| m.trim_end() == close) {
            found.push((i + 1, k + 2));
        }
    }
    found
}

#[test]
fn the_function_finder_measures_a_known_function() {
    let text = "impl A {\n    pub fn f(&self) -> u8 {\n        if x {\n        }\n        1\n    }\n    fn g();\n}\n";
    assert_eq!(functions(&non_test_lines(text)), vec![(2, 5)]);
    let with_tests = "fn a() {\n}\n#[cfg(test)]\nmod tests {\n    fn b() {\n    }\n}\n";
    assert_eq!(functions(&non_test_lines(with_tests)), vec![(1, 2)]);
}

#[test]
fn no_library_file_is_over_900_lines() {
    let long: Vec<String> = sources()
        .iter()
        .filter(|p| p.components().any(|c| c.as_os_str() == "src"))
        .filter_map(|p| {
            let n = std::fs::read_to_string(p).ok()?.lines().count();
            (n > MAX_FILE_LINES).then(|| format!("{} ({n} lines)", p.display()))
        })
        .collect();
    assert!(long.is_empty(), "over {MAX_FILE_LINES} lines: {long:#?}");
}

#[test]
fn no_function_is_over_120_lines() {
    let mut long = Vec::new();
    for p in sources() {
        let text = std::fs::read_to_string(&p).expect("readable source");
        for (line, n) in functions(&non_test_lines(&text)) {
            if n > MAX_FN_LINES {
                long.push(format!("{}:{line} ({n} lines)", p.display()));
            }
        }
    }
    assert!(
        long.is_empty(),
        "functions over {MAX_FN_LINES} lines: {long:#?}"
    );
}
