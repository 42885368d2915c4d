//! The crate's structure: layers from the ground up, no import running back up, no circle
//! among the submodules of a module, one module style, no file over 800 lines.
//!
//! The layer order is the `# Layout` map at the top of `src/lib.rs`: each bullet names one
//! layer's modules (in backticked rustdoc links), ground first. This test reads that map and
//! every file under `src/`, and refuses any `crate::<module>` path (in code or in a rustdoc
//! link) that names a module of the same or a higher layer than the file's own. So the map
//! cannot drift from the code, and a cycle between modules cannot form.
//!
//! Inside a module (a folder with `mod.rs`) the submodules have no map, so the check there is
//! the graph itself: an edge from child `a` to child `b` for each code line of `a` that uses
//! `super::b` (or `super::{b, ..}`) or `crate::<module path>::b`, and no cycle. Doc links may
//! point either way (they are navigation, not dependencies).

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

const MAX_LINES: usize = 800;

fn src_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Module → layer rank (0 = ground), from the bullets of `src/lib.rs`'s `# Layout`.
fn layers() -> BTreeMap<String, usize> {
    let lib = fs::read_to_string(src_dir().join("lib.rs")).expect("src/lib.rs");
    let map = lib
        .split("# Layout")
        .nth(1)
        .expect("src/lib.rs has a # Layout section");
    let mut ranks = BTreeMap::new();
    let mut rank = 0;
    for line in map.lines().skip(1).take_while(|l| l.starts_with("//!")) {
        let text = line.trim_start_matches("//!");
        if !text.starts_with(" - ") {
            continue;
        }
        for name in first_clause_modules(text) {
            ranks.entry(name).or_insert(rank);
        }
        rank += 1;
    }
    ranks
}

/// The modules a bullet places: the backticked names before its first colon.
fn first_clause_modules(bullet: &str) -> Vec<String> {
    let head = bullet.split(": ").next().unwrap_or("");
    head.split('`')
        .skip(1)
        .step_by(2)
        .map(|m| m.trim_start_matches("crate::").to_string())
        .filter(|m| m.chars().all(|c| c.is_ascii_lowercase() || c == '_'))
        .collect()
}

/// The top-level modules `src/lib.rs` declares.
fn declared_modules() -> Vec<String> {
    let lib = fs::read_to_string(src_dir().join("lib.rs")).expect("src/lib.rs");
    lib.lines()
        .filter_map(|l| {
            let l = l.trim();
            let rest = l
                .strip_prefix("pub mod ")
                .or_else(|| l.strip_prefix("mod "))?;
            Some(rest.trim_end_matches(';').to_string())
        })
        .collect()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).expect("read src") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The top-level module a file belongs to; `None` for `lib.rs` and the binaries.
fn owner(file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src_dir()).ok()?;
    let first = rel.components().next()?.as_os_str().to_str()?;
    match first {
        "lib.rs" | "bin" => None,
        f => Some(f.trim_end_matches(".rs").to_string()),
    }
}

/// Every `crate::<name>` a line refers to (also each name of `crate::{a, b::c}`).
fn crate_paths(line: &str) -> Vec<String> {
    let name = |t: &str| -> String {
        t.trim_start()
            .chars()
            .take_while(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '_')
            .collect()
    };
    let mut out = Vec::new();
    for (i, _) in line.match_indices("crate::") {
        let before = line[..i].chars().next_back();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let rest = &line[i + "crate::".len()..];
        match rest.strip_prefix('{') {
            Some(group) => out.extend(group.split('}').next().unwrap_or("").split(',').map(name)),
            None => out.push(name(rest)),
        }
    }
    out.retain(|m| !m.is_empty());
    out
}

#[test]
fn the_layout_map_places_every_module() {
    let ranks = layers();
    let missing: Vec<_> = declared_modules()
        .into_iter()
        .filter(|m| !ranks.contains_key(m))
        .collect();
    assert!(
        missing.is_empty(),
        "modules missing from the # Layout map of src/lib.rs: {missing:?}"
    );
    assert!(
        ranks.len() >= 20,
        "the map names too few modules: {ranks:?}"
    );
}

#[test]
fn no_module_refers_to_its_own_or_a_higher_layer() {
    let ranks = layers();
    let mut files = Vec::new();
    rust_files(&src_dir(), &mut files);
    let mut upward = Vec::new();
    for file in &files {
        let Some(own) = owner(file) else { continue };
        let own_rank = ranks[&own];
        let text = fs::read_to_string(file).expect("source");
        for (n, line) in text.lines().enumerate() {
            for target in crate_paths(line) {
                if target == own {
                    continue;
                }
                let Some(&rank) = ranks.get(&target) else {
                    continue;
                };
                if rank >= own_rank {
                    let rel = file.strip_prefix(src_dir()).unwrap_or(file);
                    upward.push(format!("{}:{}: {own} → {target}", rel.display(), n + 1));
                }
            }
        }
    }
    assert!(
        upward.is_empty(),
        "references up or across a layer:\n{}",
        upward.join("\n")
    );
}

#[test]
fn no_source_file_is_longer_than_800_lines() {
    let mut files = Vec::new();
    rust_files(&src_dir(), &mut files);
    let long: Vec<_> = files
        .iter()
        .filter_map(|f| {
            let n = fs::read_to_string(f).expect("source").lines().count();
            (n > MAX_LINES).then(|| format!("{}: {n}", f.display()))
        })
        .collect();
    assert!(
        long.is_empty(),
        "files over {MAX_LINES} lines:\n{}",
        long.join("\n")
    );
}

#[test]
fn the_checker_sees_an_upward_path() {
    assert_eq!(
        crate_paths("use crate::engine::Engine; // crate::dds"),
        ["engine", "dds"]
    );
    assert_eq!(crate_paths("metro_crate::x"), Vec::<String>::new());
    assert_eq!(
        crate_paths("use crate::{engine::Engine, dds};"),
        ["engine", "dds"]
    );
    assert_eq!(
        first_clause_modules(" - [`advice`] and [`exposure`]: the speed band, [`evaluate`]"),
        ["advice", "exposure"]
    );
}

#[test]
fn no_file_module_sits_beside_a_folder_of_the_same_name() {
    let mut files = Vec::new();
    rust_files(&src_dir(), &mut files);
    let mixed: Vec<_> = files
        .iter()
        .filter(|f| f.file_name().is_some_and(|n| n != "mod.rs") && f.with_extension("").is_dir())
        .map(|f| f.display().to_string())
        .collect();
    assert!(
        mixed.is_empty(),
        "x.rs beside x/ (use x/mod.rs):\n{}",
        mixed.join("\n")
    );
}

/// The children of the folder module `dir`: each `x.rs` (not `mod.rs`, `tests.rs`) and each
/// `x/` with its files.
fn children(dir: &Path) -> BTreeMap<String, Vec<PathBuf>> {
    let mut out = BTreeMap::new();
    for entry in fs::read_dir(dir).expect("read dir") {
        let path = entry.expect("entry").path();
        let name = path
            .file_stem()
            .and_then(|n| n.to_str())
            .unwrap_or("")
            .to_string();
        if path.is_dir() {
            let mut files = Vec::new();
            rust_files(&path, &mut files);
            out.insert(name, files);
        } else if path.extension().is_some_and(|e| e == "rs") && name != "mod" && name != "tests" {
            out.insert(name, vec![path]);
        }
    }
    out
}

/// The identifiers a code line names right after `prefix` (`prefix::a` or `prefix::{a, b::c}`).
fn names_after(line: &str, prefix: &str) -> Vec<String> {
    let ident = |t: &str| -> String {
        t.trim()
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    let mut out = Vec::new();
    for (i, _) in line.match_indices(prefix) {
        let before = line[..i].chars().next_back();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        let rest = &line[i + prefix.len()..];
        match rest.strip_prefix('{') {
            Some(group) => {
                let group = group.split('}').next().unwrap_or("");
                out.extend(group.split(',').map(ident));
            }
            None => out.push(ident(rest)),
        }
    }
    out.retain(|n| !n.is_empty());
    out
}

/// The sibling edges of one folder module: child → the children it uses in code.
fn sibling_edges(dir: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let kids = children(dir);
    let rel = dir.strip_prefix(src_dir()).unwrap_or(dir);
    let module_path: Vec<_> = rel
        .components()
        .filter_map(|c| c.as_os_str().to_str())
        .collect();
    let crate_prefix = format!("crate::{}::", module_path.join("::"));
    let mut edges = BTreeMap::new();
    for (child, files) in &kids {
        let mut uses = BTreeSet::new();
        for file in files {
            // `super::` names a sibling only in the child's own top file.
            let top = file.parent() == Some(dir) || file.ends_with(format!("{child}/mod.rs"));
            let text = fs::read_to_string(file).expect("source");
            for line in text.lines().map(str::trim).filter(|l| !l.starts_with("//")) {
                let mut named = names_after(line, &crate_prefix);
                if top {
                    named.extend(names_after(line, "super::"));
                }
                uses.extend(
                    named
                        .into_iter()
                        .filter(|n| n != child && kids.contains_key(n)),
                );
            }
        }
        edges.insert(child.clone(), uses);
    }
    edges
}

/// A cycle of `edges`, if there is one.
fn find_cycle(edges: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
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
    let mut done = BTreeSet::new();
    edges
        .keys()
        .find_map(|n| visit(n, edges, &mut Vec::new(), &mut done))
}

fn folder_modules(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).expect("read dir") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            if path.join("mod.rs").is_file() {
                out.push(path.clone());
            }
            folder_modules(&path, out);
        }
    }
}

#[test]
fn no_circle_among_the_submodules_of_a_module() {
    let mut dirs = Vec::new();
    folder_modules(&src_dir(), &mut dirs);
    assert!(dirs.len() >= 15, "too few folder modules found: {dirs:?}");
    let cycles: Vec<_> = dirs
        .iter()
        .filter_map(|d| {
            let cycle = find_cycle(&sibling_edges(d))?;
            Some(format!("{}: {}", d.display(), cycle.join(" → ")))
        })
        .collect();
    assert!(cycles.is_empty(), "circles:\n{}", cycles.join("\n"));
}

#[test]
fn the_circle_finder_sees_a_circle_and_grouped_uses() {
    assert_eq!(
        names_after("use super::{centre::View, web};", "super::"),
        ["centre", "web"]
    );
    assert_eq!(names_after("x = super::super::a;", "super::"), ["super"]);
    let edges: BTreeMap<String, BTreeSet<String>> = [
        ("a", vec!["b"]),
        ("b", vec!["c"]),
        ("c", vec!["a"]),
        ("d", vec![]),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v.into_iter().map(String::from).collect()))
    .collect();
    assert_eq!(
        find_cycle(&edges),
        Some(vec!["a".into(), "b".into(), "c".into(), "a".into()])
    );
    let mut acyclic = edges.clone();
    acyclic.insert("c".into(), BTreeSet::new());
    assert_eq!(find_cycle(&acyclic), None);
}
