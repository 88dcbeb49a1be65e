//! Shared by the integration tests that run the `zpb` binary.

/// The repository root (the workspace root, one folder above this crate).
pub const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

/// Runs the built `zpb` binary with `args` from the repository root.
pub fn zpb(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_zpb")).args(args).current_dir(ROOT).output().expect("run zpb")
}

/// A scratch folder under the system's temporary folder (`zpb-PREFIX-PID-NAME`, emptied first), removed
/// when dropped, so that a test leaves nothing behind.
#[allow(dead_code)] // not every test file that shares this module needs one
pub struct Scratch(std::path::PathBuf);

#[allow(dead_code)]
impl Scratch {
    pub fn new(prefix: &str, name: &str) -> Self {
        let d = std::env::temp_dir().join(format!("zpb-{prefix}-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        Self(d)
    }
}

impl std::ops::Deref for Scratch {
    type Target = std::path::Path;
    fn deref(&self) -> &std::path::Path {
        &self.0
    }
}

impl AsRef<std::path::Path> for Scratch {
    fn as_ref(&self) -> &std::path::Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
