//! Shared by the integration tests that run the `zpb` binary.

/// Runs the built `zpb` binary with `args` from the repository root.
pub fn zpb(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_zpb"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run zpb")
}
