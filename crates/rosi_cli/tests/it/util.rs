//! A small harness that runs the real `rosi3d` binary in a temporary folder.

use std::path::PathBuf;
use std::process::Output;

/// A temporary working folder and the binary.
pub struct TestDir {
    dir: tempfile::TempDir,
}

/// The result of one run.
pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

impl Run {
    fn from(o: &Output) -> Self {
        Self {
            code: o.status.code().unwrap_or(-1),
            stdout: String::from_utf8_lossy(&o.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
        }
    }

    /// Panic with both streams unless the exit code is `code`.
    #[track_caller]
    pub fn expect_code(self, code: i32) -> Self {
        assert_eq!(
            self.code, code,
            "exit code {} (wanted {code})\n--- stdout\n{}\n--- stderr\n{}",
            self.code, self.stdout, self.stderr
        );
        self
    }
}

impl TestDir {
    pub fn new() -> Self {
        Self {
            dir: tempfile::tempdir().expect("tempdir"),
        }
    }

    pub fn join(&self, p: &str) -> PathBuf {
        self.dir.path().join(p)
    }

    /// Run `rosi3d ARGS` with this folder as the current directory.
    pub fn run(&self, args: &[&str]) -> Run {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_rosi3d"))
            .args(args)
            .current_dir(self.dir.path())
            .output()
            .expect("rosi3d runs");
        Run::from(&o)
    }

    pub fn read(&self, p: &str) -> Vec<u8> {
        std::fs::read(self.join(p)).unwrap_or_else(|e| panic!("{p}: {e}"))
    }

    pub fn json(&self, p: &str) -> serde_json::Value {
        serde_json::from_slice(&self.read(p)).unwrap_or_else(|e| panic!("{p}: {e}"))
    }
}
