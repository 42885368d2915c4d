//! Generates the Rust message types from the `.msg` files under `msg/`, the one source of the
//! wire format: `build/msgdef.rs` reads them, `build/rustgen.rs` writes `$OUT_DIR/messages.rs`,
//! which `src/msg/mod.rs` includes.

#[path = "build/msgdef.rs"]
mod msgdef;
#[path = "build/rustgen.rs"]
mod rustgen;

use std::path::PathBuf;

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").map_err(|e| e.to_string())?);
    let out_dir = PathBuf::from(std::env::var("OUT_DIR").map_err(|e| e.to_string())?);
    // A directory here makes cargo rerun on any change below it.
    println!("cargo:rerun-if-changed=msg");
    println!("cargo:rerun-if-changed=build");
    println!("cargo:rerun-if-changed=build.rs");
    let registry = msgdef::Registry::load(&root.join("msg"))?;
    let code = rustgen::generate(&registry)?;
    let path = out_dir.join("messages.rs");
    std::fs::write(&path, code).map_err(|e| format!("{}: {e}", path.display()))
}
