//! Embeds the built front end (`web/dist`, made by `npm run build` in `web/`) when it exists.
//! Without it the crate still builds and serves a small built-in page that says so: the Rust
//! side never needs a JavaScript build step.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn collect(dir: &Path, rel: &str, out: &mut Vec<(String, PathBuf)>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<_> = entries.filter_map(Result::ok).collect();
    entries.sort_by_key(std::fs::DirEntry::file_name);
    for e in entries {
        let Ok(ft) = e.file_type() else { continue };
        let name = e.file_name().to_string_lossy().into_owned();
        let path = if rel.is_empty() {
            name.clone()
        } else {
            format!("{rel}/{name}")
        };
        if ft.is_dir() {
            collect(&e.path(), &path, out);
        } else if ft.is_file() {
            out.push((path, e.path()));
        }
    }
}

fn main() {
    println!("cargo:rerun-if-env-changed=ROSI_WEB_DIST");
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let web = manifest.join("../../web");
    let dist = std::env::var_os("ROSI_WEB_DIST").map_or_else(|| web.join("dist"), PathBuf::from);
    let mut files = Vec::new();
    if dist.join("index.html").is_file() {
        println!("cargo:rerun-if-changed={}", dist.display());
        collect(&dist, "", &mut files);
        files.sort();
    } else if web.is_dir() {
        // Re-run when `web/dist` appears (cargo scans the folder for changes).
        println!("cargo:rerun-if-changed={}", web.display());
    }
    let mut code =
        String::from("/// The files of `web/dist` at build time: (path, bytes), sorted by path.\n");
    code.push_str("pub static EMBEDDED: &[(&str, &[u8])] = &[\n");
    for (rel, path) in &files {
        let abs = path.canonicalize().unwrap_or_else(|_| path.clone());
        let _ = writeln!(
            code,
            "    ({rel:?}, include_bytes!({:?})),",
            abs.to_string_lossy()
        );
    }
    code.push_str("];\n");
    let out = PathBuf::from(std::env::var_os("OUT_DIR").unwrap_or_default()).join("embedded.rs");
    if let Err(e) = std::fs::write(&out, code) {
        println!("cargo:warning=cannot write {}: {e}", out.display());
    }
}
