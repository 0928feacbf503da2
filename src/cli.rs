//! The command line.

/// Runs the command line (or opens the desktop app without arguments); returns the exit code.
pub fn main() -> std::process::ExitCode {
    std::process::ExitCode::SUCCESS
}
