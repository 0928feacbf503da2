//! `auvlab` binary: the desktop dashboard when started without arguments, the headless
//! command line (`auvlab reproduce`, `auvlab run`, …) with a subcommand, and the web app's
//! entry point when compiled to wasm32 (Trunk builds this binary).

// No `windows_subsystem = "windows"`: the same binary is the command line, whose output a
// Windows console would then never show. The desktop app opens beside a console there.

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    match auvlab::cli::parse_args() {
        Ok(Some(command)) => auvlab::cli::run(command),
        Ok(None) => open_app(),
        Err(code) => code,
    }
}

#[cfg(all(not(target_arch = "wasm32"), feature = "gui"))]
fn open_app() -> std::process::ExitCode {
    match auvlab::desktop::run_native() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: could not open the desktop app: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

#[cfg(all(not(target_arch = "wasm32"), not(feature = "gui")))]
fn open_app() -> std::process::ExitCode {
    eprintln!(
        "error: this build has no GUI (built without the `gui` feature); try `auvlab --help`"
    );
    std::process::ExitCode::FAILURE
}

#[cfg(target_arch = "wasm32")]
fn main() {
    auvlab::web::start();
}
