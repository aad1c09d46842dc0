//! The `throng` binary: parses the command line and runs it (see `throng --help`).

fn main() -> std::process::ExitCode {
    match throng::cli::run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            // One line: the error and its causes, with any control character a value brought
            // in (a newline in a path, a key, a flag) escaped so the line stays one.
            eprintln!("error: {}", throng::cli::one_line(&format!("{err:#}")));
            std::process::ExitCode::FAILURE
        }
    }
}
