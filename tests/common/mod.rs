//! Helpers shared by the command-line integration tests (each test file that needs them
//! says `mod common;`).

use std::process::Command;

/// Exit code, standard output and standard error of `auvlab ARGS` (the binary under test).
pub fn auvlab(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_auvlab"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
