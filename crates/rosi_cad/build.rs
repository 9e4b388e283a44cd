//! Compiles the C++ OpenCASCADE bridge (`cpp/rosi_occt.cpp`) and links the OCCT toolkits.
//!
//! Finds OCCT's headers in `OCCT_INCLUDE_DIR` or the usual system places, and its libraries in
//! `OCCT_LIB_DIR` or the usual system places. Fails with a message naming the Debian package when
//! they are missing.
#![expect(
    clippy::print_stderr,
    reason = "build scripts explain failures on stderr"
)]

use std::env;
use std::path::{Path, PathBuf};

/// The OCCT toolkits the bridge calls into (transitive ones come with the shared libraries).
const TOOLKITS: &[&str] = &[
    "TKernel",
    "TKMath",
    "TKG2d",
    "TKG3d",
    "TKGeomBase",
    "TKBRep",
    "TKGeomAlgo",
    "TKTopAlgo",
    "TKShHealing",
    "TKMesh",
    "TKXSBase",
    "TKSTEP",
    "TKIGES",
];

const HELP: &str = "OpenCASCADE (OCCT 7.6 or newer) development files are needed to build rosi_cad.\n\
On Debian/Ubuntu: apt-get install g++ libocct-data-exchange-dev\n\
(it brings libocct-foundation-dev, libocct-modeling-data-dev and libocct-modeling-algorithms-dev).\n\
For a custom OCCT install set OCCT_INCLUDE_DIR (the folder holding STEPControl_Reader.hxx) and\n\
OCCT_LIB_DIR (the folder holding libTKSTEP.so).";

fn fail(what: &str) -> ! {
    eprintln!("\nerror: {what}\n\n{HELP}\n");
    std::process::exit(1);
}

fn find_include() -> PathBuf {
    if let Some(dir) = env::var_os("OCCT_INCLUDE_DIR") {
        let dir = PathBuf::from(dir);
        if !dir.join("STEPControl_Reader.hxx").is_file() {
            fail(&format!(
                "OCCT_INCLUDE_DIR={} holds no STEPControl_Reader.hxx",
                dir.display()
            ));
        }
        return dir;
    }
    let candidates = [
        "/usr/include/opencascade",
        "/usr/local/include/opencascade",
        "/opt/homebrew/include/opencascade",
        "/usr/include/occt",
    ];
    candidates
        .iter()
        .map(PathBuf::from)
        .find(|d| d.join("STEPControl_Reader.hxx").is_file())
        .unwrap_or_else(|| {
            fail(&format!(
                "OpenCASCADE headers not found (looked for STEPControl_Reader.hxx in {})",
                candidates.join(", ")
            ))
        })
}

fn has_lib(dir: &Path) -> bool {
    ["libTKSTEP.so", "libTKSTEP.dylib", "TKSTEP.lib"]
        .iter()
        .any(|f| dir.join(f).exists())
}

fn find_lib() -> Option<PathBuf> {
    if let Some(dir) = env::var_os("OCCT_LIB_DIR") {
        let dir = PathBuf::from(dir);
        if !has_lib(&dir) {
            fail(&format!(
                "OCCT_LIB_DIR={} holds no libTKSTEP",
                dir.display()
            ));
        }
        return Some(dir);
    }
    let arch = env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_default();
    let candidates = [
        format!("/usr/lib/{arch}-linux-gnu"),
        "/usr/lib64".to_owned(),
        "/usr/lib".to_owned(),
        "/usr/local/lib".to_owned(),
        "/opt/homebrew/lib".to_owned(),
    ];
    match candidates.iter().map(PathBuf::from).find(|d| has_lib(d)) {
        Some(d) => Some(d),
        None => fail(&format!(
            "OpenCASCADE libraries not found (looked for libTKSTEP in {})",
            candidates.join(", ")
        )),
    }
}

fn main() {
    println!("cargo:rerun-if-changed=cpp/rosi_occt.cpp");
    println!("cargo:rerun-if-changed=cpp/rosi_occt.h");
    println!("cargo:rerun-if-env-changed=OCCT_INCLUDE_DIR");
    println!("cargo:rerun-if-env-changed=OCCT_LIB_DIR");

    let include = find_include();
    let lib = find_lib();

    cc::Build::new()
        .cpp(true)
        .file("cpp/rosi_occt.cpp")
        .include("cpp")
        .include(&include)
        .flag_if_supported("-std=c++17")
        .flag_if_supported("-Wno-deprecated-declarations")
        .flag_if_supported("-Wno-unused-parameter")
        .try_compile("rosi_occt")
        .unwrap_or_else(|e| {
            fail(&format!(
                "compiling the C++ bridge cpp/rosi_occt.cpp failed: {e}"
            ))
        });

    if let Some(lib) = lib {
        println!("cargo:rustc-link-search=native={}", lib.display());
        if env::var_os("OCCT_LIB_DIR").is_some() {
            // A custom install is not on the loader path: remember it in our binaries.
            println!("cargo:rustc-link-arg=-Wl,-rpath,{}", lib.display());
        }
    }
    for tk in TOOLKITS {
        println!("cargo:rustc-link-lib=dylib={tk}");
    }
}
