//! The architecture, checked: every dependency between the library's modules
//! points down the pipeline that `src/lib.rs` lists; no two modules of one
//! folder use each other (no circle); only the experiment, the study layer
//! and batch run simulations; the report judges nothing; the simulation core
//! imports no command line, plotting, file system or `anyhow`; the binary's
//! `main.rs` only dispatches; and docs/architecture.md names every module.
//! The house rules (sizes, `unsafe`, the public face) are
//! tests/house_rules.rs.

mod common;

use std::path::PathBuf;

use common::source::*;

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
fn the_architecture_page_names_every_module() {
    let page = std::fs::read_to_string(root().join("docs/architecture.md")).unwrap();
    let mut missing: Vec<String> = PIPELINE
        .iter()
        .map(|m| {
            if root().join("src").join(m).is_dir() {
                format!("src/{m}/")
            } else {
                format!("src/{m}.rs")
            }
        })
        .filter(|p| !page.contains(p.as_str()))
        .collect();
    for p in [
        "ode-sys/",
        "ode/",
        "src/bin/reach/",
        "tests/",
        "python/",
        "docs/model.md",
        "src/config/laws/",
    ] {
        if !page.contains(p) {
            missing.push(p.to_string());
        }
    }
    assert!(
        missing.is_empty(),
        "docs/architecture.md misses {missing:?}"
    );
}
