//! The command line: argument parsing and one module per subcommand.

pub mod args;
pub mod bench;

use clap::Parser;

/// Parses `std::env::args` and runs the subcommand.
///
/// # Errors
/// Whatever the subcommand reports; `main` prints it on one line.
pub fn run() -> anyhow::Result<()> {
    let cli = match args::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version go to stdout with success; usage errors keep clap's format.
            e.exit();
        }
    };
    match cli.command {
        args::Command::Bench(b) => bench::run(b),
    }
}
