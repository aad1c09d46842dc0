//! `throng reproduce --plan --slurm` and `--submit`: the library's plan writer and job-list
//! check ([`crate::agents::slurm`]) called with the command line's own parser for a job line,
//! and what they did printed.

use super::args::{Cli, Command};
use crate::agents::slurm::{self, SlurmRequest, TrainJob};
use clap::Parser;
use std::path::Path;

/// A job line's words parsed as `throng <args>` is: its `train` arguments, `None` for another
/// subcommand, or clap's first line.
///
/// # Errors
/// clap's first line, without its `error: `.
pub fn parse_job(words: &[&str]) -> Result<Option<TrainJob>, String> {
    match Cli::try_parse_from(words) {
        Ok(Cli {
            command: Command::Train(t),
        }) => Ok(Some(TrainJob {
            config: t.config,
            out: t.out,
            resume: t.resume,
        })),
        Ok(_) => Ok(None),
        Err(e) => {
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("unreadable arguments");
            Err(first.trim().trim_start_matches("error: ").to_string())
        }
    }
}

/// Writes the plan folder and says how to submit it.
///
/// # Errors
/// Whatever check of [`slurm::write_plan`] fails.
pub fn write_plan(req: &SlurmRequest<'_>) -> anyhow::Result<()> {
    let w = slurm::write_plan(req)?;
    println!(
        "wrote {} ({} runs) and {}; submit with: throng reproduce --submit {}",
        w.jobs.display(),
        w.tasks,
        w.script.display(),
        w.runs.display()
    );
    Ok(())
}

/// Checks the plan's job list, submits it and says what to watch.
///
/// # Errors
/// A missing plan, a broken line, or `sbatch` missing or refusing the script.
pub fn submit(dir: &Path) -> anyhow::Result<()> {
    let s = slurm::submit(dir, &parse_job)?;
    println!(
        "submitted job {}: {} tasks, one per line of {}; watch with 'squeue -j {}'",
        s.id,
        s.tasks,
        s.jobs.display(),
        s.id
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agents::slurm::{check_jobs, check_line};
    use std::path::PathBuf;

    const GOOD: &str =
        "throng train --config assets/configs/sarl.toml --seed 42 --out r/sarl/seed_42";

    #[test]
    fn a_job_list_line_is_checked_as_the_task_runs_it() {
        assert_eq!(
            check_line(1, GOOD, &parse_job).unwrap().out,
            PathBuf::from("r/sarl/seed_42")
        );
        for (line, needle) in [
            ("", "jobs.txt line 3 is empty"),
            (
                "throng eval --policy orca",
                "does not start with 'throng train'",
            ),
            (
                "throng train --config assets/configs/sarl.toml --seed",
                "jobs.txt line 3: a value is required for '--seed <SEED>'",
            ),
            (
                "throng train --config assets/configs/sarl.toml --sed 4 --out r/x",
                "unexpected argument '--sed'",
            ),
            (
                "throng train --config assets/configs/sarl.toml --seed 42",
                "line 3 has no --out",
            ),
            (
                "throng train --config assets/configs/sarl.toml --seed 42 --out r/x --resume",
                "line 3 has --resume",
            ),
            (
                "throng train --config assets/configs/nope.toml --seed 42 --out r/x",
                "jobs.txt line 3: ",
            ),
        ] {
            let e = check_line(3, line, &parse_job).unwrap_err();
            assert!(e.contains(needle), "{line:?}: {e}");
            assert_eq!(e.lines().count(), 1, "{e}");
        }
    }

    #[test]
    fn the_checker_reads_a_line_as_the_batch_script_does() {
        let cfg = "--config assets/configs/sarl.toml --seed 42";
        for (line, needle) in [
            (format!("{GOOD}\r"), "carriage return"),
            (format!("throng train {cfg} --out=r/x"), "write --out PATH"),
            (
                format!("throng train {cfg}\u{a0}--out r/x"),
                "'\\u{a0}' at column",
            ),
            (format!("throng train {cfg}\t--out r/x"), "'\\t' at column"),
            (
                format!("throng train {cfg} --out r/\u{0}x"),
                "'\\0' at column",
            ),
            (
                format!("throng train {cfg} --out r/x\u{b}"),
                "'\\u{b}' at column",
            ),
        ] {
            let e = check_line(1, &line, &parse_job).unwrap_err();
            assert!(e.contains(needle), "{line:?}: {e}");
            assert_eq!(crate::cli::one_line(&e).lines().count(), 1, "{e}");
        }
        // a CRLF file: its first line is refused, not run with a trailing \r
        let e = check_jobs(&format!("{GOOD}\r\n{GOOD}\r\n"), &parse_job).unwrap_err();
        assert!(e.contains("line 1 ends in a carriage return"), "{e}");
        // spaces in any number still separate words, as `read -a` does
        assert!(check_line(1, &GOOD.replace(' ', "   "), &parse_job).is_ok());
    }

    #[test]
    fn two_lines_writing_one_folder_are_refused() {
        let e = check_jobs(&format!("{GOOD}\n{GOOD}\n"), &parse_job).unwrap_err();
        assert!(
            e.contains("lines 1 and 2 both write to r/sarl/seed_42"),
            "{e}"
        );
        assert!(
            check_jobs("", &parse_job)
                .unwrap_err()
                .contains("jobs.txt is empty")
        );
        assert_eq!(
            check_jobs(&format!("{GOOD}\n"), &parse_job).unwrap().len(),
            1
        );
    }
}
