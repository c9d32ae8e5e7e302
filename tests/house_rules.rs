//! The house rules, checked: no source file over 600 lines (src/, tests/,
//! ode/, python/src) and no function over 120 lines in src/; `unsafe` code
//! in the `ode` crate only, each block with its `// SAFETY:` reason; the
//! library's documented face (`cargo doc`) is what src/lib.rs lists (every
//! top-level module hidden from the documentation but the simulation core);
//! and no file refers to a description outside the repository.

mod common;

use common::source::*;

#[test]
fn unsafe_code_lives_in_the_ode_crate_with_its_reasons() {
    // No unsafe anywhere in the root crate: library, binary, tests, benches.
    let this = root().join("tests/house_rules.rs");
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
fn no_source_file_is_oversized() {
    let mut big = Vec::new();
    for dir in [
        "src",
        "tests",
        "ode/src",
        "ode/tests",
        "ode-sys/src",
        "python/src",
        "benches",
    ] {
        for file in rust_files(&root().join(dir)) {
            let n = std::fs::read_to_string(&file).unwrap().lines().count();
            if n > 600 {
                big.push(format!("{} ({n} lines)", file.display()));
            }
        }
    }
    assert!(big.is_empty(), "split these by concern: {big:?}");
}

/// Each function of `text` that is longer than `max` lines, with its
/// length: a line starting with `fn` (after any `pub`, `const`, ...) opens
/// one, and the braces of its code (strings and comments aside) close it.
fn long_functions(text: &str, max: usize) -> Vec<(String, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let t = line.trim_start();
        let t = t
            .trim_start_matches("pub(crate) ")
            .trim_start_matches("pub(super) ")
            .trim_start_matches("pub ")
            .trim_start_matches("const ");
        let Some(rest) = t.strip_prefix("fn ") else {
            continue;
        };
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let (mut depth, mut opened) = (0i64, false);
        for (j, l) in lines[i..].iter().enumerate() {
            let code = strip_strings(l);
            let code = code.split("//").next().unwrap_or("");
            for c in code.chars() {
                match c {
                    '{' => {
                        depth += 1;
                        opened = true;
                    }
                    '}' => depth -= 1,
                    _ => {}
                }
            }
            if !opened && code.trim_end().ends_with(';') {
                break;
            }
            if opened && depth <= 0 {
                if j + 1 > max {
                    out.push((name.clone(), j + 1));
                }
                break;
            }
        }
    }
    out
}

/// `line` with the contents of its string and character literals removed.
fn strip_strings(line: &str) -> String {
    let (mut out, mut in_str, mut escaped) = (String::new(), false, false);
    for c in line.chars() {
        if in_str {
            if escaped {
                escaped = false;
            } else if c == '\\' {
                escaped = true;
            } else if c == '"' {
                in_str = false;
                out.push(c);
            }
        } else {
            if c == '"' {
                in_str = true;
            }
            out.push(c);
        }
    }
    out.replace("'{'", "").replace("'}'", "")
}

#[test]
fn no_function_is_over_120_lines() {
    let mut long = Vec::new();
    for file in rust_files(&root().join("src")) {
        let text = std::fs::read_to_string(&file).unwrap();
        for (name, n) in long_functions(&text, 120) {
            long.push(format!("{}: fn {name} ({n} lines)", file.display()));
        }
    }
    assert!(long.is_empty(), "split these into steps: {long:#?}");
    // Not vacuous: the scanner sees a function's length.
    let sample = "fn a() {\n    let s = \"{\";\n    x();\n}\nfn b();\n";
    assert_eq!(long_functions(sample, 3), [("a".to_string(), 4)]);
    assert!(long_functions(sample, 4).is_empty());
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
fn the_documentation_shows_the_face_only() {
    let lib = std::fs::read_to_string(root().join("src/lib.rs")).unwrap();
    let lines: Vec<&str> = lib.lines().collect();
    let mut shown = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        if let Some(m) = l.strip_prefix("pub mod ") {
            let hidden = i > 0 && lines[i - 1].trim() == "#[doc(hidden)]";
            if !hidden {
                shown.push(m.trim_end_matches(';').to_string());
            }
        }
    }
    assert_eq!(shown, ["sim"], "documented modules beyond the face");
    // The face is re-exported at the root, the laws' module among it.
    for item in [
        "pub use config::laws;",
        "Law,",
        "Lineup",
        "Plan,",
        "compute,",
    ] {
        assert!(lib.contains(item), "{item}");
    }
}
