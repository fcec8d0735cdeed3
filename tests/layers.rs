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

/// The sibling modules that the non-comment lines of `text` name: `super::name` (one level
/// up) and `crate::<dir>::name` where `<dir>` is the siblings' own folder, for each `name` in
/// `siblings`.
fn sibling_paths(text: &str, dir_path: &str, siblings: &[String]) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let prefixes = ["super::".to_string(), format!("crate::{dir_path}::")];
    for (n, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        for prefix in &prefixes {
            if prefix == "crate::::" {
                continue;
            }
            let mut from = 0;
            while let Some(i) = code[from..].find(prefix.as_str()).map(|i| i + from) {
                let before = code[..i].chars().last();
                let after = &code[i + prefix.len()..];
                let name: String = after
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                // `super::super::` climbs further than the siblings' folder
                let climbs = before == Some(':');
                if !climbs && siblings.contains(&name) && !out.iter().any(|(_, m)| *m == name) {
                    out.push((n + 1, name));
                }
                from = i + prefix.len();
            }
        }
    }
    out
}

/// A cycle in the graph `edges` (node -> the nodes it uses), as the nodes in order, if any.
fn find_cycle(edges: &BTreeMap<String, Vec<String>>) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        edges: &BTreeMap<String, Vec<String>>,
        path: &mut Vec<String>,
        done: &mut std::collections::BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(at) = path.iter().position(|p| p == node) {
            let mut cycle = path[at..].to_vec();
            cycle.push(node.to_string());
            return Some(cycle);
        }
        if done.contains(node) {
            return None;
        }
        path.push(node.to_string());
        for next in edges.get(node).into_iter().flatten() {
            if let Some(c) = visit(next, edges, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(node.to_string());
        None
    }
    let mut done = std::collections::BTreeSet::new();
    for node in edges.keys() {
        if let Some(c) = visit(node, edges, &mut Vec::new(), &mut done) {
            return Some(c);
        }
    }
    None
}

/// The sibling files of each folder of `src/` (a `name.rs` or a `name/` folder, `mod.rs` left
/// out: a parent declaring and re-exporting its children is not a sibling) and whom each uses.
fn sibling_graphs(src: &Path) -> Vec<(PathBuf, BTreeMap<String, Vec<String>>)> {
    let mut dirs = vec![src.to_path_buf()];
    let mut out = Vec::new();
    while let Some(dir) = dirs.pop() {
        let mut modules: Vec<(String, PathBuf)> = Vec::new();
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                dirs.push(path.clone());
                let name = path.file_name().unwrap().to_string_lossy().to_string();
                let file = if path.join("mod.rs").exists() {
                    path.join("mod.rs")
                } else {
                    dir.join(format!("{name}.rs"))
                };
                if !modules.iter().any(|(n, _)| *n == name) {
                    modules.push((name, file));
                }
            } else if path.extension().is_some_and(|e| e == "rs") {
                let name = path.file_stem().unwrap().to_string_lossy().to_string();
                if name != "mod" && !modules.iter().any(|(n, _)| *n == name) {
                    modules.push((name, path));
                }
            }
        }
        let names: Vec<String> = modules.iter().map(|(n, _)| n.clone()).collect();
        let rel = dir
            .strip_prefix(src)
            .unwrap()
            .to_string_lossy()
            .replace('/', "::");
        let mut edges = BTreeMap::new();
        for (name, file) in &modules {
            // a folder module's own mod.rs: its `super::` is the siblings' parent too
            let Ok(text) = std::fs::read_to_string(file) else {
                continue;
            };
            let others: Vec<String> = names.iter().filter(|n| *n != name).cloned().collect();
            let used = sibling_paths(&text, &rel, &others)
                .into_iter()
                .map(|(_, m)| m)
                .collect();
            edges.insert(name.clone(), used);
        }
        out.push((dir, edges));
    }
    out
}

#[test]
fn no_two_sibling_files_use_each_other() {
    let src = repo().join("src");
    let mut circles = Vec::new();
    for (dir, edges) in sibling_graphs(&src) {
        if let Some(cycle) = find_cycle(&edges) {
            circles.push(format!(
                "{}: {}",
                dir.strip_prefix(repo()).unwrap().display(),
                cycle.join(" -> ")
            ));
        }
    }
    assert!(
        circles.is_empty(),
        "sibling files that use each other (move what both need into a third):\n{}",
        circles.join("\n")
    );
}

#[test]
fn the_sibling_scan_finds_a_circle() {
    let siblings = ["run".to_string(), "free".to_string()];
    let free = "use super::run::SimError;\n// super::run in a comment\n";
    let run = "use super::free::{FreeFlight, advance};\nlet b = crate::sim::free::BASE;\n";
    let mut edges = BTreeMap::new();
    let of = |text: &str, own: &str| -> Vec<String> {
        let others: Vec<String> = siblings.iter().filter(|s| *s != own).cloned().collect();
        sibling_paths(text, "sim", &others)
            .into_iter()
            .map(|(_, m)| m)
            .collect()
    };
    edges.insert("free".to_string(), of(free, "free"));
    edges.insert("run".to_string(), of(run, "run"));
    assert_eq!(edges["run"], ["free"]);
    assert_eq!(
        find_cycle(&edges),
        Some(vec![
            "free".to_string(),
            "run".to_string(),
            "free".to_string()
        ])
    );
    // `super::super::run` climbs past the siblings
    assert!(sibling_paths("use super::super::run::X;", "sim", &siblings).is_empty());
    edges.insert("free".to_string(), Vec::new());
    assert_eq!(find_cycle(&edges), None);
}
