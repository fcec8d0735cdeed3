//! The layer order: every path `crate::<module>` in a module's code (a `use` line or a path
//! written inline, outside comments) must name the module itself or one on a lower layer. The
//! order is read from the `layers` block of ARCHITECTURE.md, top layer first, so it is written
//! once; every top-level module of `src/` must be placed in it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Module name -> layer (0 at the bottom), from ARCHITECTURE.md's ```layers block.
fn layers() -> BTreeMap<String, usize> {
    let text = std::fs::read_to_string(repo().join("ARCHITECTURE.md")).unwrap();
    let block = text
        .split("```layers\n")
        .nth(1)
        .and_then(|rest| rest.split("```").next())
        .expect("ARCHITECTURE.md has a ```layers block");
    let rows: Vec<&str> = block.lines().filter(|l| !l.trim().is_empty()).collect();
    let mut out = BTreeMap::new();
    for (i, row) in rows.iter().enumerate() {
        let layer = rows.len() - 1 - i;
        for module in row.split_whitespace() {
            assert!(
                out.insert(module.to_string(), layer).is_none(),
                "ARCHITECTURE.md places `{module}` twice"
            );
        }
    }
    out
}

/// The top-level module a source file belongs to (`src/aero/vortex/lattice.rs` -> `aero`).
fn module_of(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).unwrap();
    let first = rel
        .components()
        .next()
        .unwrap()
        .as_os_str()
        .to_string_lossy();
    first.trim_end_matches(".rs").to_string()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Every `crate::name` on the non-comment lines of `text`, with its line number.
fn crate_paths(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            let after = &rest[i + "crate::".len()..];
            let name: String = after
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            // `flapsim_crate::` or `$crate::` are not paths into this crate's modules
            let before = rest[..i].chars().last();
            if !name.is_empty()
                && !before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$')
            {
                out.push((n + 1, name));
            }
            rest = after;
        }
    }
    out
}

#[test]
fn no_module_imports_from_a_higher_layer() {
    let layers = layers();
    let src = repo().join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut wrong = Vec::new();
    for file in &files {
        let module = module_of(&src, file);
        if module == "lib" || module == "main" {
            continue;
        }
        let Some(&own) = layers.get(&module) else {
            panic!("src/{module} is not placed in ARCHITECTURE.md's layers block");
        };
        let text = std::fs::read_to_string(file).unwrap();
        for (line, target) in crate_paths(&text) {
            if target == module {
                continue;
            }
            let Some(&theirs) = layers.get(&target) else {
                panic!(
                    "{}:{line}: `crate::{target}` is not placed in the layers block",
                    file.display()
                );
            };
            if theirs >= own {
                wrong.push(format!(
                    "{}:{line}: `{module}` (layer {own}) uses `crate::{target}` (layer {theirs})",
                    file.strip_prefix(repo()).unwrap().display()
                ));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "imports that do not point down:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_layer_scan_finds_an_upward_import() {
    // the scanner itself: an inline path is found, a comment is not, `$crate::` is not
    let text = "use crate::sim::Row;\n// crate::sweep is only named here\nlet x = crate::render::plot::f();\nmacro_rules! m { () => { $crate::x } }\n";
    let found: Vec<String> = crate_paths(text).into_iter().map(|(_, m)| m).collect();
    assert_eq!(found, ["sim", "render"]);
}
