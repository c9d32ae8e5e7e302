//! Reading the project's Rust sources as text, for the tests of its
//! architecture and house rules (tests/layout.rs, tests/house_rules.rs):
//! the files, their code lines and statements, the paths a `use` names, the
//! module a file belongs to, and its code outside its tests.

use std::path::{Path, PathBuf};

/// The library's top-level modules in pipeline order: each may use only
/// those before it (and itself).
pub const PIPELINE: [&str; 10] = [
    "paper",
    "sim",
    "config",
    "analysis",
    "io",
    "experiment",
    "study",
    "batch",
    "report",
    "replication",
];

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every `.rs` file under `dir`, recursively, sorted.
pub fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The lines of a Rust file that are code: comments (`//`, `///`, `//!`)
/// removed, so that a doc link is not counted as a dependency.
pub fn code_lines(path: &Path) -> Vec<(usize, String)> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .enumerate()
        .filter_map(|(i, l)| {
            let code = match l.find("//") {
                Some(k) => &l[..k],
                None => l,
            };
            (!code.trim().is_empty()).then(|| (i + 1, code.to_string()))
        })
        .collect()
}

/// A file's code as statements: [`code_lines`] with each `use` that spans
/// lines joined into one, so that a grouped import is read whole.
pub fn statements(path: &Path) -> Vec<(usize, String)> {
    let mut out: Vec<(usize, String)> = Vec::new();
    let mut open: Option<(usize, String)> = None;
    for (n, line) in code_lines(path) {
        if let Some((start, mut text)) = open.take() {
            text.push(' ');
            text.push_str(line.trim());
            if line.contains(';') {
                out.push((start, text));
            } else {
                open = Some((start, text));
            }
            continue;
        }
        let t = line.trim_start();
        let is_use = t.starts_with("use ") || (t.starts_with("pub") && t.contains(" use "));
        if is_use && !line.contains(';') {
            open = Some((n, line.trim().to_string()));
        } else {
            out.push((n, line));
        }
    }
    out.extend(open);
    out
}

/// The paths a statement names: each path of a `use` tree expanded
/// (`use crate::{a::X, b::{Y, Z}};` names `crate::a::X`, `crate::b::Y` and
/// `crate::b::Z`), or the statement itself.
pub fn paths_in(statement: &str) -> Vec<String> {
    let t = statement.trim();
    let Some(k) = t.find("use ").filter(|_| t.ends_with(';')) else {
        return vec![statement.to_string()];
    };
    fn expand(tree: &str) -> Vec<String> {
        let tree = tree.trim();
        let Some(open) = tree.find('{') else {
            return vec![tree.to_string()];
        };
        let prefix = &tree[..open];
        let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
        let (mut parts, mut depth, mut start) = (Vec::new(), 0, 0);
        for (i, c) in inner.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    parts.push(&inner[start..i]);
                    start = i + 1;
                }
                _ => {}
            }
        }
        parts.push(&inner[start..]);
        parts
            .into_iter()
            .filter(|p| !p.trim().is_empty())
            .flat_map(|p| expand(p).into_iter().map(|e| format!("{prefix}{e}")))
            .collect()
    }
    expand(&t[k + "use ".len()..t.len() - 1])
}

/// The top-level module a library file belongs to (`src/sim/engine/rigid.rs`
/// belongs to `sim`); `None` for `lib.rs` and the binary.
pub fn module_of(path: &Path) -> Option<String> {
    let rel = path.strip_prefix(root().join("src")).ok()?;
    let first = rel.components().next()?.as_os_str().to_string_lossy();
    let name = first.trim_end_matches(".rs").to_string();
    (name != "lib" && name != "bin").then_some(name)
}

/// Every `crate::NAME` in `line`.
pub fn crate_refs(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(k) = rest.find("crate::") {
        let after = &rest[k + "crate::".len()..];
        let name: String = after
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        // `$crate::` inside a macro is the crate itself, not a module path.
        let preceded_by_dollar = k > 0 && rest.as_bytes()[k - 1] == b'$';
        if !name.is_empty() && !preceded_by_dollar {
            out.push(name);
        }
        rest = after;
    }
    out
}

/// The paths and lines of a library file that are code outside its
/// `#[cfg(test)] mod tests { ... }` (which, as a test, may run what it
/// checks); none of a test module's own file (`tests.rs`, declared
/// `#[cfg(test)] mod tests;`); a `#[cfg(test)]` on anything else hides
/// nothing.
pub fn library_lines(path: &Path) -> Vec<(usize, String)> {
    if path.file_name().is_some_and(|n| n == "tests.rs") {
        return Vec::new();
    }
    let lines = statements(path);
    let end = lines
        .windows(2)
        .position(|w| {
            let next = w[1].1.trim();
            w[0].1.trim() == "#[cfg(test)]" && next.starts_with("mod ") && next.ends_with('{')
        })
        .unwrap_or(lines.len());
    lines[..end]
        .iter()
        .flat_map(|(n, s)| paths_in(s).into_iter().map(move |p| (*n, p)))
        .collect()
}

/// The names of `crate::...` or `super::...` paths in `line`, resolved
/// against the module path `at` (`["batch", "sweep", "plan"]`).
pub fn module_refs(line: &str, at: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let words = |s: &str| -> Vec<String> {
        s.split("::")
            .map(|w| {
                w.chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect::<String>()
            })
            .take_while(|w| !w.is_empty() && w.chars().next().unwrap().is_lowercase())
            .collect()
    };
    for (k, _) in line.match_indices("crate::") {
        if k > 0 && line.as_bytes()[k - 1] == b'$' {
            continue;
        }
        out.push(words(&line[k + "crate::".len()..]));
    }
    let mut rest = line;
    while let Some(k) = rest.find("super::") {
        let preceded = k > 0 && rest.as_bytes()[k - 1] == b':';
        let mut tail = &rest[k..];
        let mut ups = 0;
        while let Some(t) = tail.strip_prefix("super::") {
            ups += 1;
            tail = t;
        }
        if !preceded && ups <= at.len() {
            let mut p = at[..at.len() - ups].to_vec();
            p.extend(words(tail));
            out.push(p);
        }
        rest = tail;
    }
    out
}

/// Whether `line` names `name` as a whole (not `write_record(` for
/// `record(`).
pub fn names(line: &str, name: &str) -> bool {
    line.match_indices(name).any(|(k, _)| {
        let before = line[..k].chars().next_back();
        !before.is_some_and(|c| c.is_alphanumeric() || c == '_')
    })
}

/// Every line of the library modules `dirs` (outside their tests) that
/// names one of `names`.
pub fn uses_of(dirs: &[&str], wanted: &[&str]) -> Vec<String> {
    let mut found = Vec::new();
    for dir in dirs {
        let path = root().join("src").join(dir);
        let files = if path.is_dir() {
            rust_files(&path)
        } else {
            vec![path.with_extension("rs")]
        };
        for file in files {
            for (n, line) in library_lines(&file) {
                if let Some(name) = wanted.iter().find(|x| names(&line, x)) {
                    found.push(format!("{}:{n}: `{name}`", file.display()));
                }
            }
        }
    }
    found
}
