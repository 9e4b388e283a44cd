//! Partial problems that do not stop a stage: collected, then shown by the CLI and the web app.

use serde::{Deserialize, Serialize};

/// One structured warning.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Warning {
    /// The stage that raised it (`import`, `repair`, `segment`, ...).
    pub stage: String,
    /// A stable machine-readable code (`non_manifold_edges`, `degenerate_faces_dropped`, ...).
    pub code: String,
    /// The human-readable message.
    pub message: String,
}

/// The warning reporter passed to every stage.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Warnings {
    items: Vec<Warning>,
}

impl Warnings {
    /// An empty reporter.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Report a warning.
    pub fn push(&mut self, stage: &str, code: &str, message: impl Into<String>) {
        self.items.push(Warning {
            stage: stage.to_owned(),
            code: code.to_owned(),
            message: message.into(),
        });
    }

    /// The warnings in the order they were reported.
    #[must_use]
    pub fn items(&self) -> &[Warning] {
        &self.items
    }

    /// Whether no warning was reported.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// The number of warnings.
    #[must_use]
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// Move all warnings of `other` into `self`.
    pub fn extend(&mut self, other: Warnings) {
        self.items.extend(other.items);
    }
}
