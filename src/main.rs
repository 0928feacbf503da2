//! `auvlab` binary: the desktop dashboard when started without arguments, the headless
//! command line (`auvlab reproduce`, `auvlab run`, …) with a subcommand, and the web app's
//! entry point when compiled to wasm32 (Trunk builds this binary).

// Hide the console window on Windows in release builds.
#![cfg_attr(not(debug_assertions), windows_subsystem = "windows")]

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    auvlab::cli::main()
}

#[cfg(target_arch = "wasm32")]
fn main() {
    auvlab::web::start();
}
