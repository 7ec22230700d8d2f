//! The `sinew` command-line tool; the logic is in the `sinew_cli` library.

use std::io::IsTerminal;
use std::process::ExitCode;

fn main() -> ExitCode {
    let terminal = std::io::stdout().is_terminal() && std::io::stderr().is_terminal();
    // Unlocked handles: the progress bar draws to stderr from worker threads.
    let code = sinew_cli::run(
        std::env::args_os(),
        &mut std::io::stdout(),
        &mut std::io::stderr(),
        terminal,
    );
    ExitCode::from(code)
}
