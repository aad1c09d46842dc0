//! The `throng` binary: parses the command line and runs it (see `throng --help`).

fn main() -> std::process::ExitCode {
    match throng::cli::run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            // One line: the error and its causes.
            eprintln!("error: {err:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
