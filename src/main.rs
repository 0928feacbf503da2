//! `auvlab` binary: the desktop dashboard when started without arguments, the headless
//! command line (`auvlab reproduce`, `auvlab run`, …) with a subcommand, and the web app's
//! entry point when compiled to wasm32 (Trunk builds this binary).

// No `windows_subsystem = "windows"`: the same binary is the command line, whose output a
// Windows console would then never show. The desktop app opens beside a console there.

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    auvlab::cli::main()
}

#[cfg(target_arch = "wasm32")]
fn main() {
    auvlab::web::start();
}
