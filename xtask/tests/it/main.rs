//! Repository checks.
#![allow(clippy::unwrap_used, reason = "tests: a panic is the failure report")]

#[test]
fn architecture_table_matches_the_workspace_and_layers_point_down() {
    let problems = xtask::check(&xtask::repo_root()).unwrap();
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn a_missing_row_and_an_upward_dependency_are_found() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().to_path_buf();
    std::fs::write(
        dir.join("Cargo.toml"),
        "[workspace]\nmembers = [\"a\", \"b\"]\n",
    )
    .unwrap();
    for (n, deps) in [("a", "b = { path = \"../b\" }\n"), ("b", "")] {
        std::fs::create_dir_all(dir.join(n)).unwrap();
        std::fs::write(
            dir.join(n).join("Cargo.toml"),
            format!("[package]\nname = \"{n}\"\n[dependencies]\n{deps}"),
        )
        .unwrap();
    }
    std::fs::write(
        dir.join("ARCHITECTURE.md"),
        "| crate | layer | what |\n|---|---|---|\n| `a` | core | x |\n",
    )
    .unwrap();
    let p = xtask::check(&dir).unwrap();
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(p[0].contains("b (b) has no row"));
    std::fs::write(
        dir.join("ARCHITECTURE.md"),
        "| `a` | core | x |\n| `b` | app | y |\n",
    )
    .unwrap();
    let p = xtask::check(&dir).unwrap();
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(p[0].contains("must point down"), "{p:?}");
}
