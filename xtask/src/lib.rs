//! Repository checks: the crate table of `ARCHITECTURE.md` against the workspace, and the layer
//! rule (dependencies between our crates point to the same or a lower layer).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context};

/// The layers, lowest first.
pub const LAYERS: [&str; 4] = ["core", "algo", "io", "app"];

/// The repository root (the folder of the workspace `Cargo.toml`).
#[must_use]
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A workspace crate: its name, manifest folder and the workspace crates it depends on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Member {
    /// Package name.
    pub name: String,
    /// Folder relative to the root.
    pub path: String,
    /// Names of the workspace crates among its normal dependencies.
    pub deps: Vec<String>,
}

/// The workspace members with their internal dependencies.
///
/// # Errors
/// Unreadable or malformed manifests.
pub fn workspace_members(root: &Path) -> anyhow::Result<Vec<Member>> {
    let text = std::fs::read_to_string(root.join("Cargo.toml"))?;
    let ws: toml::Table = toml::from_str(&text)?;
    let members = ws
        .get("workspace")
        .and_then(|w| w.get("members"))
        .and_then(|m| m.as_array())
        .ok_or_else(|| anyhow!("no [workspace] members"))?;
    let mut manifests = Vec::new();
    for m in members {
        let path = m
            .as_str()
            .ok_or_else(|| anyhow!("member is not a string"))?
            .to_owned();
        let text = std::fs::read_to_string(root.join(&path).join("Cargo.toml"))
            .with_context(|| format!("{path}/Cargo.toml"))?;
        let t: toml::Table = toml::from_str(&text).with_context(|| format!("{path}/Cargo.toml"))?;
        let name = t
            .get("package")
            .and_then(|p| p.get("name"))
            .and_then(|n| n.as_str())
            .ok_or_else(|| anyhow!("{path}: no package name"))?
            .to_owned();
        manifests.push((name, path, t));
    }
    let names: Vec<String> = manifests.iter().map(|(n, _, _)| n.clone()).collect();
    Ok(manifests
        .into_iter()
        .map(|(name, path, t)| {
            let deps = t
                .get("dependencies")
                .and_then(|d| d.as_table())
                .map(|d| d.keys().filter(|k| names.contains(k)).cloned().collect())
                .unwrap_or_default();
            Member { name, path, deps }
        })
        .collect())
}

/// The crate → layer table of `ARCHITECTURE.md` (rows `| \`name\` | layer | ... |`).
///
/// # Errors
/// A row with an unknown layer or a crate listed twice.
pub fn architecture_table(text: &str) -> anyhow::Result<BTreeMap<String, String>> {
    let mut out = BTreeMap::new();
    for line in text.lines() {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        if cells.len() < 4 || !cells[1].starts_with('`') {
            continue;
        }
        let name = cells[1].trim_matches('`').to_owned();
        let layer = cells[2].to_owned();
        if !LAYERS.contains(&layer.as_str()) {
            bail!("ARCHITECTURE.md: crate {name} has unknown layer '{layer}'");
        }
        if out.insert(name.clone(), layer).is_some() {
            bail!("ARCHITECTURE.md: crate {name} is listed twice");
        }
    }
    Ok(out)
}

/// Check the table against the workspace and the layer rule; returns every problem found.
///
/// # Errors
/// Unreadable files.
pub fn check(root: &Path) -> anyhow::Result<Vec<String>> {
    let members = workspace_members(root)?;
    let table = architecture_table(&std::fs::read_to_string(root.join("ARCHITECTURE.md"))?)?;
    let mut problems = Vec::new();
    for m in &members {
        if !table.contains_key(&m.name) {
            problems.push(format!(
                "workspace crate {} ({}) has no row in ARCHITECTURE.md",
                m.name, m.path
            ));
        }
    }
    for name in table.keys() {
        if !members.iter().any(|m| &m.name == name) {
            problems.push(format!(
                "ARCHITECTURE.md lists {name}, which is not a workspace crate"
            ));
        }
    }
    let rank = |n: &str| {
        table
            .get(n)
            .and_then(|l| LAYERS.iter().position(|x| x == l))
    };
    for m in &members {
        let Some(r) = rank(&m.name) else { continue };
        for d in &m.deps {
            if let Some(rd) = rank(d) {
                if rd > r {
                    problems.push(format!(
                        "{} ({}) depends on {} ({}): dependencies must point down",
                        m.name, LAYERS[r], d, LAYERS[rd]
                    ));
                }
            }
        }
    }
    Ok(problems)
}
