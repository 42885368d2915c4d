//! The crate's structure: layers from the ground up, no import running back up, no file over
//! 800 lines.
//!
//! The layer order is the `# Layout` map at the top of `src/lib.rs`: each bullet names one
//! layer's modules (in backticked rustdoc links), ground first. This test reads that map and
//! every file under `src/`, and refuses any `crate::<module>` path (in code or in a rustdoc
//! link) that names a module of the same or a higher layer than the file's own. So the map
//! cannot drift from the code, and a cycle between modules cannot form.

use std::collections::BTreeMap;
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

/// Every `crate::<name>` a line refers to.
fn crate_paths(line: &str) -> Vec<String> {
    line.match_indices("crate::")
        .filter(|(i, _)| {
            let before = line[..*i].chars().next_back();
            !before.is_some_and(|c| c.is_alphanumeric() || c == '_')
        })
        .map(|(i, _)| {
            line[i + "crate::".len()..]
                .chars()
                .take_while(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '_')
                .collect::<String>()
        })
        .filter(|m| !m.is_empty())
        .collect()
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
        first_clause_modules(" - [`advice`] and [`exposure`]: the speed band, [`evaluate`]"),
        ["advice", "exposure"]
    );
}
