//! The layering rule of `src/lib.rs`, checked on the source text: no module names a layer above its
//! own (every `crate::…` path in a file, in `use` lines and inline). The expected order is the one
//! lib.rs documents; a violation names the file, the line and the two layers.

use std::path::{Path, PathBuf};

/// Layers from the bottom up; a file may name its own layer and any below it.
const LAYERS: [&str; 9] =
    ["environment", "balloon", "control", "sim", "config", "planner", "analysis", "output", "reproduce"];

/// The rank of a top-level module: the layers, and the modules beside them (ranked by what they may
/// import: `paper`, `progress` and `warning` nothing of the crate; `error` the simulation's error, so it sits
/// with `config`; the root re-exports (`crate::fly`, `crate::Scenario`, …) with `config`).
fn rank(module: &str) -> Option<usize> {
    match module {
        "paper" | "progress" | "numerics" | "objects" | "warning" => Some(0),
        "error" | "fly" | "Scenario" | "Strategy" | "ZpbError" | "simulate" | "Flight" | "FlightOutcome"
        | "SimOptions" | "Summary" => Some(4),
        m => LAYERS.iter().position(|l| *l == m),
    }
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The crate modules a line names: `crate::a::…` and the items of `crate::{a, b::c}`.
fn named_modules(line: &str) -> Vec<String> {
    let mut found = Vec::new();
    let mut rest = line;
    while let Some(k) = rest.find("crate::") {
        let after = &rest[k + "crate::".len()..];
        if let Some(group) = after.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for item in group[..end].split(',') {
                let name: String = item.trim().chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
                if !name.is_empty() {
                    found.push(name);
                }
            }
        } else {
            let name: String = after.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            found.push(name);
        }
        rest = after;
    }
    found
}

#[test]
fn no_module_imports_a_layer_above_its_own() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut violations = Vec::new();
    let mut checked = 0;
    for f in &files {
        let rel = f.strip_prefix(&src).unwrap();
        let top = rel.components().next().unwrap().as_os_str().to_string_lossy().trim_end_matches(".rs").to_string();
        // The crate root re-exports the layers; `src/tests/` holds tests that span layers (moved from
        // tests/ when the modules became private): neither is a layer.
        if top == "lib" || top == "bin" || top == "tests" {
            continue;
        }
        let own =
            rank(&top).unwrap_or_else(|| panic!("{}: module `{top}` has no layer; add it to LAYERS", rel.display()));
        for (n, line) in std::fs::read_to_string(f).unwrap().lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for m in named_modules(code) {
                checked += 1;
                let theirs =
                    rank(&m).unwrap_or_else(|| panic!("{}:{}: `crate::{m}` has no layer", rel.display(), n + 1));
                if theirs > own {
                    violations.push(format!("{}:{}: layer `{top}` names `crate::{m}` above it", rel.display(), n + 1));
                }
            }
        }
    }
    assert!(checked > 200, "only {checked} crate paths found: is the scan reading the sources?");
    assert!(violations.is_empty(), "imports pointing up:\n{}", violations.join("\n"));
}

#[test]
fn the_environment_never_names_the_balloon() {
    // The rule above already forbids it; this states it on its own because docs/MODEL.md's split depends on
    // it (the ambient conditions are computed without any balloon parameter).
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/environment");
    let mut files = Vec::new();
    rust_files(&dir, &mut files);
    assert!(files.len() >= 10);
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        assert!(!text.contains("crate::balloon"), "{} names the balloon", f.display());
    }
}

#[test]
fn the_scanner_sees_groups_and_inline_paths() {
    // The scanner itself, on made-up lines: a grouped import, an inline path, a comment-free line.
    assert_eq!(named_modules("use crate::{simulate, Scenario};"), vec!["simulate", "Scenario"]);
    assert_eq!(named_modules("let x = crate::output::plots::chart(a, crate::sim::y);"), vec!["output", "sim"]);
    assert!(named_modules("let crate_name = 1;").is_empty());
}

#[test]
fn a_controller_cannot_name_the_true_state() {
    // The flight computer (src/control: the controller, its estimator, its law, its predictor
    // interface) is handed `Measurement`s and answers commands; the simulator's state and setup are
    // out of its reach. The layer rule above forbids `crate::sim` in control; this also rules out the
    // names themselves (a re-export or a path that the scan's `crate::` prefix would miss). (A
    // compile-fail doctest of the estimator refusing a `FlightState` proved nothing once the modules
    // became private to the crate: it failed on the private path. A unit test of control::measurement
    // runs the estimator on a `Measurement` alone.)
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/control");
    let mut files = Vec::new();
    rust_files(&dir, &mut files);
    for name in ["measurement.rs", "estimation.rs", "predictor.rs", "controller.rs", "closed_loop.rs"] {
        assert!(files.iter().any(|f| f.ends_with(name)), "src/control/{name} is scanned");
    }
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let code: String = text.lines().filter(|l| !l.trim_start().starts_with("//")).collect::<Vec<_>>().join("\n");
        for banned in ["crate::sim", "zpb::sim", "FlightState", "FlightSetup", "sim::"] {
            assert!(!code.contains(banned), "{} names `{banned}`", f.display());
        }
    }
    let doc = std::fs::read_to_string(dir.join("measurement.rs")).unwrap();
    assert!(doc.contains("fn an_estimator_runs_on_a_measurement_alone"), "the measurement-only unit test is in place");
}
