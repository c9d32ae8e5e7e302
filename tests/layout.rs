//! The architecture, checked: every dependency between the library's modules
//! points down the pipeline that `src/lib.rs` lists; no two modules of one
//! folder use each other (no circle); only the experiment, the study layer
//! and batch run simulations; the report judges nothing; the simulation core
//! imports no command line, plotting, file system or `anyhow`; `unsafe` code
//! lives in the `ode` crate only, each block with its `// SAFETY:` reason;
//! the binary's `main.rs` only dispatches; no file refers to a description
//! outside the repository; and README's layout section names every module.

use std::path::{Path, PathBuf};

/// The library's top-level modules in pipeline order: each may use only
/// those before it (and itself).
const PIPELINE: [&str; 10] = [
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

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every `.rs` file under `dir`, recursively, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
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
fn code_lines(path: &Path) -> Vec<(usize, String)> {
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
fn statements(path: &Path) -> Vec<(usize, String)> {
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
fn paths_in(statement: &str) -> Vec<String> {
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
fn module_of(path: &Path) -> Option<String> {
    let rel = path.strip_prefix(root().join("src")).ok()?;
    let first = rel.components().next()?.as_os_str().to_string_lossy();
    let name = first.trim_end_matches(".rs").to_string();
    (name != "lib" && name != "bin").then_some(name)
}

/// Every `crate::NAME` in `line`.
fn crate_refs(line: &str) -> Vec<String> {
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

#[test]
fn every_dependency_points_down_the_pipeline() {
    let mut violations = Vec::new();
    for file in rust_files(&root().join("src")) {
        let Some(module) = module_of(&file) else {
            continue;
        };
        let Some(level) = PIPELINE.iter().position(|m| *m == module) else {
            violations.push(format!(
                "{}: module `{module}` is not in the pipeline of src/lib.rs",
                file.display()
            ));
            continue;
        };
        for (n, line) in statements(&file)
            .iter()
            .flat_map(|(n, s)| paths_in(s).into_iter().map(move |p| (*n, p)))
        {
            for used in crate_refs(&line) {
                match PIPELINE.iter().position(|m| *m == used) {
                    Some(l) if l <= level => {}
                    Some(_) => violations.push(format!(
                        "{}:{n}: `{module}` uses `crate::{used}`, which comes later in the pipeline",
                        file.display()
                    )),
                    None => violations.push(format!(
                        "{}:{n}: `crate::{used}` is not a module of the pipeline",
                        file.display()
                    )),
                }
            }
        }
    }
    assert!(violations.is_empty(), "{}", violations.join("\n"));
}

/// The paths and lines of a library file that are code outside its
/// `#[cfg(test)] mod` (which, as a test, may run what it checks); a
/// `#[cfg(test)]` on anything else hides nothing.
fn library_lines(path: &Path) -> Vec<(usize, String)> {
    let lines = statements(path);
    let end = lines
        .windows(2)
        .position(|w| w[0].1.trim() == "#[cfg(test)]" && w[1].1.trim_start().starts_with("mod "))
        .unwrap_or(lines.len());
    lines[..end]
        .iter()
        .flat_map(|(n, s)| paths_in(s).into_iter().map(move |p| (*n, p)))
        .collect()
}

/// The names of `crate::...` or `super::...` paths in `line`, resolved
/// against the module path `at` (`["batch", "sweep", "plan"]`).
fn module_refs(line: &str, at: &[String]) -> Vec<Vec<String>> {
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

#[test]
fn grouped_imports_are_read_whole() {
    assert_eq!(
        paths_in("use crate::{a::X, b::{Y, Z}};"),
        ["crate::a::X", "crate::b::Y", "crate::b::Z"]
    );
    assert_eq!(
        paths_in("pub(crate) use super::{plan::MAX, spec};"),
        ["super::plan::MAX", "super::spec"]
    );
    assert_eq!(
        paths_in("let x = crate::a::f();"),
        ["let x = crate::a::f();"]
    );
    // The pipeline's own files, read as statements: a multi-line import of
    // this crate is one statement naming each of its paths.
    let lines = statements(&root().join("src/batch/sweep/plan.rs"));
    let spec_import = lines
        .iter()
        .find(|(_, s)| s.starts_with("use super::spec::{"))
        .expect("plan.rs imports from spec");
    assert!(paths_in(&spec_import.1).len() >= 5, "{spec_import:?}");
}

#[test]
fn no_two_modules_of_a_folder_use_each_other() {
    // Every library module's path and the sibling modules it uses.
    let src = root().join("src");
    let mut modules: Vec<(Vec<String>, PathBuf)> = Vec::new();
    for file in rust_files(&src) {
        let rel = file.strip_prefix(&src).unwrap();
        let mut path: Vec<String> = rel
            .components()
            .map(|c| {
                c.as_os_str()
                    .to_string_lossy()
                    .trim_end_matches(".rs")
                    .to_string()
            })
            .collect();
        if path[0] == "bin" || path == ["lib"] {
            continue;
        }
        if path.last().is_some_and(|l| l == "mod") {
            path.pop();
        }
        modules.push((path, file));
    }
    let known: std::collections::BTreeSet<Vec<String>> =
        modules.iter().map(|(p, _)| p.clone()).collect();
    let mut edges: std::collections::BTreeSet<(Vec<String>, Vec<String>)> = Default::default();
    for (path, file) in &modules {
        // `super::` is the module's parent, in a mod.rs as elsewhere.
        let at = path.clone();
        for (_, line) in library_lines(file) {
            for r in module_refs(&line, &at) {
                let Some(target) = (1..=r.len())
                    .rev()
                    .map(|n| r[..n].to_vec())
                    .find(|p| known.contains(p))
                else {
                    continue;
                };
                // The siblings under the deepest common folder.
                let common = path.iter().zip(&target).take_while(|(a, b)| a == b).count();
                if common < path.len() && common < target.len() {
                    edges.insert((path[..=common].to_vec(), target[..=common].to_vec()));
                }
            }
        }
    }
    let reaches = |from: &Vec<String>, to: &Vec<String>| {
        let mut stack = vec![from.clone()];
        let mut seen = std::collections::BTreeSet::new();
        while let Some(m) = stack.pop() {
            if &m == to {
                return true;
            }
            if seen.insert(m.clone()) {
                stack.extend(
                    edges
                        .iter()
                        .filter(|(a, _)| *a == m)
                        .map(|(_, b)| b.clone()),
                );
            }
        }
        false
    };
    let circles: Vec<String> = edges
        .iter()
        .filter(|(a, b)| reaches(b, a))
        .map(|(a, b)| format!("{} uses {}, which leads back", a.join("::"), b.join("::")))
        .collect();
    assert!(circles.is_empty(), "circles: {circles:#?}");
    // Not vacuous: the folders' modules do use their siblings.
    assert!(edges.len() > 20, "{edges:?}");
}

/// Whether `line` names `name` as a whole (not `write_record(` for
/// `record(`).
fn names(line: &str, name: &str) -> bool {
    line.match_indices(name).any(|(k, _)| {
        let before = line[..k].chars().next_back();
        !before.is_some_and(|c| c.is_alphanumeric() || c == '_')
    })
}

/// Every line of the library modules `dirs` (outside their tests) that
/// names one of `names`.
fn uses_of(dirs: &[&str], wanted: &[&str]) -> Vec<String> {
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

#[test]
fn only_the_experiment_the_studies_and_batch_run_simulations() {
    // The ways into a simulation: the driver and the experiment's entry point.
    // (`experiment::run` also catches its import, `use crate::experiment::run`.)
    let runs = [
        "driver::run",
        "run_with(",
        "experiment::run",
        "RunOptions",
        "crate::run(",
    ];
    let found = uses_of(
        &["paper", "config", "analysis", "io", "report", "replication"],
        &runs,
    );
    assert!(
        found.is_empty(),
        "simulations run outside their layers: {found:#?}"
    );
    // Not vacuous: the study layer and batch do run them.
    assert!(uses_of(&["study"], &runs).len() >= 4);
    assert!(uses_of(&["batch"], &runs).len() >= 2);
}

#[test]
fn the_report_judges_nothing() {
    let judging = [
        "claims::evaluate",
        "evaluate(",
        "JudgedRuns::of",
        "judge(",
        "margins(",
        "assess(",
        "compare(",
        "record(",
        "decompose(",
        "compensation::per_cycle(",
        "holds_under_move(",
    ];
    let found = uses_of(&["report"], &judging);
    assert!(found.is_empty(), "the report judges: {found:#?}");
    assert!(!uses_of(&["replication", "study", "batch"], &judging).is_empty());
}

#[test]
fn the_simulation_core_imports_no_io_cli_plotting_or_anyhow() {
    const FORBIDDEN: [&str; 10] = [
        "anyhow",
        "clap",
        "plotters",
        "std::fs",
        "fs::",
        "csv::",
        "toml::",
        "rayon",
        "indicatif",
        "serde_json",
    ];
    let mut found = Vec::new();
    for file in rust_files(&root().join("src/sim")) {
        for (n, line) in code_lines(&file) {
            for f in FORBIDDEN {
                if line.contains(f) {
                    found.push(format!(
                        "{}:{n}: `{f}` in `{}`",
                        file.display(),
                        line.trim()
                    ));
                }
            }
        }
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
}

#[test]
fn unsafe_code_lives_in_the_ode_crate_with_its_reasons() {
    // No unsafe anywhere in the root crate: library, binary, tests, benches.
    let this = root().join("tests/layout.rs");
    let mut outside = Vec::new();
    for dir in ["src", "tests", "benches", "examples"] {
        for file in rust_files(&root().join(dir))
            .into_iter()
            .filter(|f| *f != this)
        {
            for (n, line) in code_lines(&file) {
                if line.contains("unsafe ") || line.contains("unsafe{") {
                    outside.push(format!("{}:{n}", file.display()));
                }
            }
        }
    }
    assert!(
        outside.is_empty(),
        "unsafe outside the ode crate: {outside:?}"
    );
    // Every unsafe block or impl of the wrapper says why it holds.
    let mut unjustified = Vec::new();
    for file in rust_files(&root().join("ode/src")) {
        let text = std::fs::read_to_string(&file).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (i, l) in lines.iter().enumerate() {
            let code = l.split("//").next().unwrap_or("");
            if !(code.contains("unsafe {") || code.contains("unsafe impl")) {
                continue;
            }
            // The reason is the comment block just above (or on the line).
            let above = lines[..i]
                .iter()
                .rev()
                .take_while(|p| p.trim_start().starts_with("//"))
                .any(|p| p.contains("SAFETY:"));
            if !(above || l.contains("SAFETY:")) {
                unjustified.push(format!("{}:{}", file.display(), i + 1));
            }
        }
    }
    assert!(
        unjustified.is_empty(),
        "unsafe without a `// SAFETY:` line: {unjustified:?}"
    );
}

#[test]
fn main_only_dispatches() {
    let main = root().join("src/bin/reach/main.rs");
    let code = code_lines(&main);
    assert!(
        code.len() <= 40,
        "main.rs has {} lines of code: subcommands belong in src/bin/reach/cmd/",
        code.len()
    );
    for (n, line) in &code {
        assert!(
            !line.contains("tacit_reach::"),
            "main.rs:{n} uses the library directly: {line}"
        );
    }
}

#[test]
fn no_source_file_is_oversized() {
    let mut big = Vec::new();
    for dir in ["src", "ode/src"] {
        for file in rust_files(&root().join(dir)) {
            let n = std::fs::read_to_string(&file).unwrap().lines().count();
            if n > 600 {
                big.push(format!("{} ({n} lines)", file.display()));
            }
        }
    }
    assert!(big.is_empty(), "split these by concern: {big:?}");
}

#[test]
fn the_repository_describes_itself() {
    // No pointer to a description outside the repository, in any text the
    // repository carries.
    let mut files = Vec::new();
    let mut stack = vec![root()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            if p.is_dir() {
                if !name.starts_with('.') && name != "target" && name != "corpus" {
                    stack.push(p);
                }
            } else if [".rs", ".md", ".toml", ".sh", ".c", ".h", "Makefile"]
                .iter()
                .any(|x| name.ends_with(x))
            {
                files.push(p);
            }
        }
    }
    // Spelled in pieces, so that this file does not match itself.
    let outside = [concat!("..", "/shared"), concat!("SPEC", ".md")];
    let mut refs = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap_or_default();
        for (i, line) in text.lines().enumerate() {
            if outside.iter().any(|o| line.contains(o)) {
                refs.push(format!("{}:{}", f.display(), i + 1));
            }
        }
    }
    assert!(
        refs.is_empty(),
        "references outside the repository: {refs:?}"
    );
    assert!(root().join("docs/model.md").is_file());
}

#[test]
fn readme_layout_names_every_module() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let layout = readme
        .split("## Layout")
        .nth(1)
        .expect("README has a `## Layout` section");
    let mut missing: Vec<String> = PIPELINE
        .iter()
        .map(|m| {
            if root().join("src").join(m).is_dir() {
                format!("src/{m}/")
            } else {
                format!("src/{m}.rs")
            }
        })
        .filter(|p| !layout.contains(p.as_str()))
        .collect();
    for p in [
        "ode-sys/",
        "ode/",
        "src/bin/reach/",
        "tests/",
        "docs/model.md",
    ] {
        if !layout.contains(p) {
            missing.push(p.to_string());
        }
    }
    assert!(missing.is_empty(), "README's layout misses {missing:?}");
}
