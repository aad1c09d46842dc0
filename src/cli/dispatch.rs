//! `throng <subcommand>`: the parsed command line handed to its subcommand, and clap's errors
//! as one line.

use super::{args, bench, eval, import_sb3, inspect, realism, record, reproduce, train};
use clap::Parser;
use clap::error::ErrorKind;

/// Parses `std::env::args` and runs the subcommand.
///
/// # Errors
/// Whatever the subcommand reports; `main` prints it on one line.
pub fn run() -> anyhow::Result<()> {
    let cli = match args::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e)
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) =>
        {
            e.exit()
        }
        Err(e) => {
            // One line, like every other error: clap's message up to its usage block.
            let text = e.render().to_string();
            let message: Vec<&str> = text
                .lines()
                .take_while(|l| !l.trim().is_empty())
                .map(str::trim)
                .collect();
            anyhow::bail!(
                "{}; see 'throng --help'",
                message.join(" ").trim_start_matches("error: ")
            );
        }
    };
    match cli.command {
        args::Command::Eval(e) => eval::run(e),
        args::Command::ImportSb3(a) => import_sb3::run(a),
        args::Command::Train(t) => train::run(t),
        args::Command::Record(r) => record::run(r),
        args::Command::Inspect(i) => inspect::run(i),
        args::Command::Bench(b) => bench::run(b),
        args::Command::Reproduce(r) => reproduce::run(r),
        args::Command::Realism(r) => realism::run(r),
        args::Command::Calibrate(c) => realism::calibrate(c),
    }
}

/// `text` on one line: control characters (a newline or carriage return inside a value the
/// user gave, a tab) written as their escapes.
pub fn one_line(text: &str) -> String {
    text.trim_end()
        .chars()
        .flat_map(|c| {
            let escaped: Vec<char> = if c.is_control() {
                c.escape_default().collect()
            } else {
                vec![c]
            };
            escaped
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_become_escapes() {
        assert_eq!(one_line("bad '--time 1\n2'\n"), "bad '--time 1\\n2'");
        assert_eq!(one_line("a\rb\tc"), "a\\rb\\tc");
        assert_eq!(one_line("§ ünïcode stays"), "§ ünïcode stays");
    }
}
