//! `throng reproduce --plan --slurm`: the sbatch script that runs the plan's job list as a
//! SLURM array, one task per line. A task writes its stdout and stderr into its run folder,
//! resumes from `periodic/` when an earlier attempt left one, and stops cleanly when SLURM
//! preempts or requeues it (SIGTERM) or its time limit nears (`--signal`): `throng train`
//! finishes its update and writes `periodic/`, and the task comes back with `--resume`.

use std::path::PathBuf;

/// File names inside the plan folder.
pub const JOBS_FILE: &str = "jobs.txt";
/// The sbatch script beside the job list.
pub const SCRIPT_FILE: &str = "train.sbatch";
/// SLURM's own log of each task (before the task knows its run folder), under the plan folder.
pub const LOG_DIR: &str = "slurm";
/// Seconds before the time limit at which SLURM signals a task to stop (`--signal`); SLURM may
/// signal up to 60 s early, and the run needs one update to finish.
pub const STOP_BEFORE_LIMIT_S: u64 = 300;

/// What the script is made of.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SlurmPlan {
    /// The plan folder (absolute): the job list, the script and `slurm/`.
    pub runs: PathBuf,
    /// The `throng` binary the tasks run (absolute; `$THRONG` overrides it at run time).
    pub throng: PathBuf,
    /// Lines of the job list (the array's size).
    pub tasks: usize,
    /// `--partition`; the cluster's default when `None`.
    pub partition: Option<String>,
    /// `--time` as SLURM writes it; the partition's default when `None`.
    pub time: Option<String>,
    /// `--cpus-per-task` (and the training's threads).
    pub cpus: usize,
}

/// Seconds of a SLURM time limit `[D-]HH:MM:SS`.
///
/// # Errors
/// Any other form, named with the fix.
pub fn time_limit_s(time: &str) -> Result<u64, String> {
    let bad = || {
        format!(
            "--time {}: not [D-]HH:MM:SS (D 0 to {MAX_DAYS} days, digits only); write e.g. --time 04:00:00 or 1-12:00:00",
            time.escape_debug()
        )
    };
    let digits = |p: &str| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit());
    let (days, hms) = match time.split_once('-') {
        Some((d, rest)) if digits(d) && d.len() <= 3 => {
            (d.parse::<u64>().map_err(|_| bad())?, rest)
        }
        Some(_) => return Err(bad()),
        None => (0, time),
    };
    let parts: Vec<&str> = hms.split(':').collect();
    if parts.len() != 3 || parts.iter().any(|p| p.len() != 2 || !digits(p)) {
        return Err(bad());
    }
    let n: Vec<u64> = parts
        .iter()
        .map(|p| p.parse::<u64>().map_err(|_| bad()))
        .collect::<Result<_, _>>()?;
    // SLURM reads a day's hours below 24 once days are given
    if n[1] > 59 || n[2] > 59 || days > MAX_DAYS || (time.contains('-') && n[0] > 23) {
        return Err(bad());
    }
    days.checked_mul(86_400)
        .and_then(|d| d.checked_add(n[0] * 3600 + n[1] * 60 + n[2]))
        .ok_or_else(bad)
}

/// The longest `--time` a plan takes, days.
pub const MAX_DAYS: u64 = 365;

/// `s` as one shell word.
fn quoted(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// The sbatch script.
pub fn sbatch_script(p: &SlurmPlan) -> String {
    let runs = p.runs.display().to_string();
    let mut head = vec![
        "#SBATCH --job-name=throng-plan".to_string(),
        format!("#SBATCH --array=1-{}", p.tasks),
        format!("#SBATCH --cpus-per-task={}", p.cpus),
    ];
    if let Some(part) = &p.partition {
        head.push(format!("#SBATCH --partition={part}"));
    }
    if let Some(t) = &p.time {
        head.push(format!("#SBATCH --time={t}"));
    }
    head.extend([
        "#SBATCH --requeue".to_string(),
        format!("#SBATCH --signal=B:USR1@{STOP_BEFORE_LIMIT_S}"),
        "#SBATCH --open-mode=append".to_string(),
        format!("#SBATCH --output={runs}/{LOG_DIR}/%A_%a.out"),
        format!("#SBATCH --error={runs}/{LOG_DIR}/%A_%a.out"),
    ]);
    format!(
        r#"#!/bin/bash
# The paper's training runs as a SLURM array, written by `throng reproduce --plan --slurm`:
# task i runs line i of {JOBS_FILE} (beside this script). Submit with
#   throng reproduce --submit {runs}
# which checks {JOBS_FILE} first and sizes the array to its lines (plain `sbatch` works too).
# Each run folder gets slurm.out and slurm.err (every attempt appended). A preempted or requeued
# task (SIGTERM), or one whose time limit nears (SIGUSR1, --signal), lets `throng train` finish
# its update and write periodic/; the next attempt resumes from it with --resume.
{head}
set -u
runs={runs_q}
default_bin={throng_q}
throng_bin="${{THRONG:-$default_bin}}"
task="${{SLURM_ARRAY_TASK_ID:?run this script with sbatch: each array task reads its line of {JOBS_FILE}}}"
line="$(sed -n "${{task}}p" "$runs/{JOBS_FILE}")"
case "$line" in
  *$'\r'*) echo "{JOBS_FILE} line $task ends in a carriage return (a CRLF file); convert it with dos2unix and check it with 'throng reproduce --submit $runs'" >&2
    exit 2 ;;
esac
read -r -a words <<<"$line"
if [ "${{words[0]:-}}" != throng ] || [ "${{words[1]:-}}" != train ]; then
  echo "{JOBS_FILE} line $task is not a 'throng train' command: '$line'; check it with 'throng reproduce --submit $runs'" >&2
  exit 2
fi
out=""
for ((i = 2; i + 1 < ${{#words[@]}}; i++)); do
  if [ "${{words[i]}}" = --out ]; then out="${{words[i + 1]}}"; fi
done
if [ -z "$out" ]; then
  echo "{JOBS_FILE} line $task has no --out; check it with 'throng reproduce --submit $runs'" >&2
  exit 2
fi
mkdir -p "$out" || exit 1
echo "task $task: the run's output goes to $out/slurm.out and $out/slurm.err"
exec >>"$out/slurm.out" 2>>"$out/slurm.err"
args=("${{words[@]:1}}")
if [ -f "$out/final/checkpoint.toml" ]; then
  echo "== task $task (job ${{SLURM_ARRAY_JOB_ID:-?}}): finished before ($out/final); nothing to do"
  exit 0
fi
if [ -f "$out/periodic/checkpoint.toml" ]; then
  args+=(--resume)
fi
echo "== $(date -u +%FT%TZ) task $task of job ${{SLURM_ARRAY_JOB_ID:-?}}, restart ${{SLURM_RESTART_COUNT:-0}}, on $(hostname): throng ${{args[*]}}"
# the training's threads: the CPUs SLURM gave the task (the results do not depend on them)
export RAYON_NUM_THREADS="${{SLURM_CPUS_PER_TASK:-{cpus}}}"
pid=""
near_limit=0
stop() {{ if [ -n "$pid" ]; then kill -INT "$pid" 2>/dev/null; fi; }}
trap 'stop' TERM
trap 'near_limit=1; stop' USR1
# SIGTERM reaches every process of the task; the training ignores it and stops on the SIGINT
# this script sends, after its current update, with periodic/ written.
( trap '' TERM; exec "$throng_bin" "${{args[@]}}" ) &
pid=$!
while kill -0 "$pid" 2>/dev/null; do wait "$pid"; done
wait "$pid"
rc=$?
echo "== $(date -u +%FT%TZ) throng train exited with $rc"
if [ "$near_limit" = 1 ] && [ "$rc" = 0 ] && [ ! -f "$out/final/checkpoint.toml" ]; then
  echo "== the time limit nears: periodic/ written; requeueing the task"
  scontrol requeue "${{SLURM_ARRAY_JOB_ID}}_${{task}}"
fi
exit "$rc"
"#,
        head = head.join("\n"),
        runs_q = quoted(&runs),
        throng_q = quoted(&p.throng.display().to_string()),
        cpus = p.cpus,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example() -> SlurmPlan {
        SlurmPlan {
            runs: PathBuf::from("/shared/runs"),
            throng: PathBuf::from("/opt/throng/bin/throng"),
            tasks: 30,
            partition: Some("gpu".into()),
            time: Some("04:00:00".into()),
            cpus: 4,
        }
    }

    #[test]
    fn the_script_is_an_array_over_the_job_list_that_requeues_and_resumes() {
        let s = sbatch_script(&example());
        for line in [
            "#SBATCH --array=1-30",
            "#SBATCH --cpus-per-task=4",
            "#SBATCH --partition=gpu",
            "#SBATCH --time=04:00:00",
            "#SBATCH --requeue",
            "#SBATCH --signal=B:USR1@300",
            "#SBATCH --output=/shared/runs/slurm/%A_%a.out",
            "runs='/shared/runs'",
            "default_bin='/opt/throng/bin/throng'",
            "throng_bin=\"${THRONG:-$default_bin}\"",
            "  args+=(--resume)",
            "exec >>\"$out/slurm.out\" 2>>\"$out/slurm.err\"",
        ] {
            assert!(s.lines().any(|l| l == line), "no line '{line}' in:\n{s}");
        }
        // sbatch reads directives only before the first command
        let first_command = s.lines().position(|l| l == "set -u").unwrap();
        assert!(
            s.lines()
                .enumerate()
                .all(|(i, l)| !l.starts_with("#SBATCH") || i < first_command)
        );
    }

    #[test]
    fn without_partition_or_time_the_cluster_defaults_apply() {
        let s = sbatch_script(&SlurmPlan {
            partition: None,
            time: None,
            ..example()
        });
        assert!(!s.contains("--partition") && !s.contains("--time"), "{s}");
    }

    #[test]
    fn time_limits_in_slurms_form_only() {
        assert_eq!(time_limit_s("04:00:00"), Ok(4 * 3600));
        assert_eq!(time_limit_s("1-00:10:05"), Ok(86_400 + 605));
        assert_eq!(time_limit_s("365-23:59:59"), Ok(365 * 86_400 + 86_399));
        for bad in [
            "4h",
            "4:00:00",
            "00:60:00",
            "x-01:00:00",
            "01:00",
            "",
            "+1:00:00",
            "+1-00:10:00",
            "18446744073709551615-00:00:00",
            "144115188075855872-00:10:00",
            "366-00:00:00",
            "1-24:00:00",
            "01:+0:00",
            "01:00:00\n",
        ] {
            let e = time_limit_s(bad).unwrap_err();
            assert!(e.contains("not [D-]HH:MM:SS"), "{bad}: {e}");
            assert_eq!(e.lines().count(), 1, "{bad:?}: {e}");
        }
    }

    #[test]
    fn quoting_survives_a_quote() {
        assert_eq!(quoted("a'b"), r"'a'\''b'");
    }
}
