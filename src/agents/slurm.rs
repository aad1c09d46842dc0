//! `throng reproduce --plan --slurm` and `--submit` as library steps: the plan as a folder
//! holding the job list and its sbatch script (written whole or not at all), and the job list
//! checked line by line before anything reaches the scheduler. A line's words are parsed by the
//! caller's parser (the command line's own), so a line is checked as its task will run it.

use crate::eval::reproduce::plan::{Budget, TRAINED, plan};
use crate::eval::reproduce::slurm_script::{
    JOBS_FILE, LOG_DIR, SCRIPT_FILE, STOP_BEFORE_LIMIT_S, SlurmPlan, sbatch_script, time_limit_s,
};
use crate::rl::config::RunConfig;
use anyhow::{Context, bail};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// What `--plan --slurm` was asked for.
pub struct SlurmRequest<'a> {
    /// `--seeds`.
    pub seeds: &'a [u64],
    /// `--runs`: the plan folder, where the runs write too.
    pub runs: &'a Path,
    /// `--timesteps`, `--n-envs`.
    pub budget: Budget,
    /// `--partition`.
    pub partition: Option<&'a str>,
    /// `--time`.
    pub time: Option<&'a str>,
    /// `--cpus`.
    pub cpus: usize,
}

/// What [`write_plan`] wrote.
#[derive(Debug)]
pub struct PlanWritten {
    /// The plan folder (absolute).
    pub runs: PathBuf,
    /// Its job list.
    pub jobs: PathBuf,
    /// Its sbatch script.
    pub script: PathBuf,
    /// Lines of the job list (array tasks).
    pub tasks: usize,
}

/// Writes `<runs>/jobs.txt`, `<runs>/train.sbatch` and `<runs>/slurm/`; every check runs first.
///
/// # Errors
/// A folder that holds other files, a path the job list cannot carry, a bad `--time` or
/// `--cpus`, an unknown partition, missing configs, or an unwritable folder.
pub fn write_plan(req: &SlurmRequest<'_>) -> anyhow::Result<PlanWritten> {
    if req.seeds.is_empty() {
        bail!("the seed list is empty; pass e.g. --seeds 42");
    }
    if req.budget.timesteps == Some(0) || req.budget.n_envs == Some(0) {
        bail!("--timesteps and --n-envs must be at least 1");
    }
    if req.cpus == 0 {
        bail!("--cpus 0: a task needs at least one CPU; pass e.g. --cpus 2");
    }
    if let Some(t) = req.time {
        let secs = time_limit_s(t).map_err(anyhow::Error::msg)?;
        if secs < 2 * STOP_BEFORE_LIMIT_S {
            bail!(
                "--time {t}: under 00:10:00; a task is told to stop {STOP_BEFORE_LIMIT_S} s before its limit, so give it at least --time 00:10:00"
            );
        }
    }
    let cwd = std::env::current_dir().context("cannot read the working folder")?;
    let runs = cwd.join(req.runs);
    one_word("--runs", &runs)?;
    let configs = cwd.join("assets").join("configs");
    one_word("the repository root", &cwd)?;
    for a in TRAINED {
        let c = configs.join(format!("{}.toml", a.key()));
        if !c.is_file() {
            bail!(
                "assets/configs/{}.toml not found under {}; run --plan --slurm from throng's repository root (the job list names the configs by their full path)",
                a.key(),
                cwd.display()
            );
        }
    }
    empty_or_absent(&runs)?;
    if let Some(p) = req.partition {
        check_partition(p)?;
    }
    let throng = std::env::current_exe().context("cannot find the throng binary")?;
    let lines = plan(req.seeds, &configs, &runs, &req.budget);
    let script = sbatch_script(&SlurmPlan {
        runs: runs.clone(),
        throng,
        tasks: lines.len(),
        partition: req.partition.map(str::to_string),
        time: req.time.map(str::to_string),
        cpus: req.cpus,
    });
    write_folder(&runs, &lines, &script)?;
    Ok(PlanWritten {
        jobs: runs.join(JOBS_FILE),
        script: runs.join(SCRIPT_FILE),
        tasks: lines.len(),
        runs,
    })
}

/// The job list's words are separated by blanks, so a path in it must hold none.
fn one_word(what: &str, path: &Path) -> anyhow::Result<()> {
    if path.to_string_lossy().chars().any(char::is_whitespace) {
        bail!(
            "{what} {}: the path holds a blank, and the job list separates its words by blanks; use a folder whose path has none",
            path.display()
        );
    }
    Ok(())
}

fn empty_or_absent(dir: &Path) -> anyhow::Result<()> {
    if !dir.exists() {
        return Ok(());
    }
    if !dir.is_dir() {
        bail!(
            "--runs {}: a file, not a folder; pass a new or empty folder for the plan and its runs",
            dir.display()
        );
    }
    let first = std::fs::read_dir(dir)
        .with_context(|| format!("cannot read --runs {}", dir.display()))?
        .next();
    if let Some(entry) = first {
        let name = entry
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .unwrap_or_default();
        bail!(
            "--runs {} already holds files (e.g. '{name}'); write the plan to a new or empty folder (its runs go there too), or remove this one",
            dir.display()
        );
    }
    Ok(())
}

/// `sinfo` lists the partitions where it runs; where it does not, the check is left to
/// `sbatch`, visibly.
fn check_partition(p: &str) -> anyhow::Result<()> {
    let names: Vec<&str> = p.split(',').collect();
    if let Some(bad) = names.iter().find(|n| {
        n.is_empty()
            || !n
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
    }) {
        bail!(
            "--partition {p}: '{bad}' is not a partition name (letters, digits, '_', '-', '.'; several separated by commas)"
        );
    }
    let cannot = |why: String| {
        eprintln!(
            "note: --partition {p} not checked: {why}; sbatch checks it when the plan is submitted"
        );
    };
    match std::process::Command::new("sinfo")
        .args(["--noheader", "--format=%R"])
        .output()
    {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            cannot("sinfo is not on PATH here".into());
        }
        Err(e) => cannot(format!("sinfo did not run ({e})")),
        Ok(o) if !o.status.success() => {
            let err = String::from_utf8_lossy(&o.stderr);
            cannot(format!(
                "sinfo failed ({})",
                err.lines().last().unwrap_or("no message").trim()
            ));
        }
        Ok(o) => {
            let listed = String::from_utf8_lossy(&o.stdout);
            let known: Vec<&str> = listed
                .lines()
                .map(str::trim)
                .filter(|l| !l.is_empty())
                .collect();
            if let Some(unknown) = names.iter().find(|n| !known.contains(n)) {
                bail!(
                    "--partition {unknown}: no such partition on this cluster (sinfo lists {}); pass one of them",
                    if known.is_empty() {
                        "none".to_string()
                    } else {
                        known.join(", ")
                    }
                );
            }
        }
    }
    Ok(())
}

/// The plan folder written beside its final place, then renamed into it (an empty folder is
/// replaced), so a failure leaves nothing half written.
fn write_folder(runs: &Path, lines: &[String], script: &str) -> anyhow::Result<()> {
    let parent = runs
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent)
        .with_context(|| format!("cannot create {}", parent.display()))?;
    let name = runs
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = parent.join(format!(".tmp{}-{name}", std::process::id()));
    let written = (|| -> std::io::Result<()> {
        std::fs::create_dir_all(tmp.join(LOG_DIR))?;
        std::fs::write(tmp.join(JOBS_FILE), lines.join("\n") + "\n")?;
        std::fs::write(tmp.join(SCRIPT_FILE), script)?;
        std::fs::rename(&tmp, runs)
    })();
    if let Err(e) = written {
        let _ = std::fs::remove_dir_all(&tmp);
        bail!("cannot write the plan into {}: {e}", runs.display());
    }
    Ok(())
}

/// One checked line of a job list: where the run writes.
#[derive(Debug)]
pub struct Job {
    /// `--out`.
    pub out: PathBuf,
}

/// A job line's `throng train` arguments, as the command line parses them.
#[derive(Clone, Debug)]
pub struct TrainJob {
    /// `--config`.
    pub config: PathBuf,
    /// `--out`.
    pub out: Option<PathBuf>,
    /// `--resume`.
    pub resume: bool,
}

/// How a job line's words are parsed: the command line's own parser. `Ok(None)`: a valid
/// command that is not `throng train`; `Err`: the parser's first line.
pub type ParseJob<'a> = &'a dyn Fn(&[&str]) -> Result<Option<TrainJob>, String>;

/// Line `n` (1-based) of a job list, checked as the task will run it.
///
/// # Errors
/// One line naming the line's problem and the fix.
pub fn check_line(n: usize, line: &str, parse: ParseJob<'_>) -> Result<Job, String> {
    let fix = "each line is a `throng train` command as 'throng reproduce --plan --slurm' wrote it";
    // one grammar with the batch script's `read -a`: printable ASCII words, ASCII spaces
    if line.ends_with('\r') {
        return Err(format!(
            "{JOBS_FILE} line {n} ends in a carriage return (a CRLF file), which the batch script would pass on to throng; convert the file with dos2unix"
        ));
    }
    if let Some((col, c)) = line
        .chars()
        .enumerate()
        .find(|&(_, c)| c != ' ' && !c.is_ascii_graphic())
    {
        return Err(format!(
            "{JOBS_FILE} line {n} holds {:?} at column {}, which the batch script splits otherwise; use printable ASCII words separated by spaces ({fix})",
            c,
            col + 1
        ));
    }
    let words: Vec<&str> = line.split(' ').filter(|w| !w.is_empty()).collect();
    if words.iter().any(|w| w.starts_with("--out=")) {
        return Err(format!(
            "{JOBS_FILE} line {n} writes --out=PATH; write --out PATH, two words: the batch script finds the run folder by the word --out"
        ));
    }
    if words.is_empty() {
        return Err(format!("{JOBS_FILE} line {n} is empty; delete it ({fix})"));
    }
    if words.len() < 2 || words[0] != "throng" || words[1] != "train" {
        return Err(format!(
            "{JOBS_FILE} line {n} does not start with 'throng train' ('{}'); {fix}",
            line.trim()
        ));
    }
    let t = match parse(&words) {
        Ok(Some(t)) => t,
        Ok(None) => {
            return Err(format!(
                "{JOBS_FILE} line {n} is not a `throng train` command; {fix}"
            ));
        }
        Err(first) => return Err(format!("{JOBS_FILE} line {n}: {first}; {fix}")),
    };
    let Some(out) = t.out else {
        return Err(format!(
            "{JOBS_FILE} line {n} has no --out; each run needs its own folder (--out <runs>/<agent>/seed_<s>)"
        ));
    };
    if t.resume {
        return Err(format!(
            "{JOBS_FILE} line {n} has --resume; leave it out: a task adds it when its run folder holds periodic/"
        ));
    }
    RunConfig::load(&t.config).map_err(|e| format!("{JOBS_FILE} line {n}: {e}"))?;
    Ok(Job { out })
}

/// Every line of `text`, with the first problem found.
///
/// # Errors
/// The first problem, as [`check_line`] words it, or two lines writing one folder.
pub fn check_jobs(text: &str, parse: ParseJob<'_>) -> Result<Vec<Job>, String> {
    let mut jobs: Vec<Job> = Vec::new();
    let mut outs: HashMap<PathBuf, usize> = HashMap::new();
    // split on '\n' only, as `sed -n Np` does: a CR stays on its line and is refused there
    let lines: Vec<&str> = text
        .strip_suffix('\n')
        .unwrap_or(text)
        .split('\n')
        .collect();
    let lines = if text.is_empty() { Vec::new() } else { lines };
    for (i, line) in lines.into_iter().enumerate() {
        let job = check_line(i + 1, line, parse)?;
        if let Some(first) = outs.insert(job.out.clone(), i + 1) {
            return Err(format!(
                "{JOBS_FILE} lines {first} and {} both write to {}; give each run its own --out",
                i + 1,
                job.out.display()
            ));
        }
        jobs.push(job);
    }
    if jobs.is_empty() {
        return Err(format!(
            "{JOBS_FILE} is empty; write the plan with 'throng reproduce --plan --slurm'"
        ));
    }
    Ok(jobs)
}

/// What [`submit`] handed to SLURM.
#[derive(Debug)]
pub struct Submitted {
    /// The array job's id.
    pub id: String,
    /// Its tasks.
    pub tasks: usize,
    /// The job list they run.
    pub jobs: PathBuf,
}

/// `--submit <dir>`: checks `<dir>/jobs.txt`, then `sbatch --array=1-<lines> <dir>/train.sbatch`.
///
/// # Errors
/// A missing plan, a broken line, or `sbatch` missing or refusing the script.
pub fn submit(dir: &Path, parse: ParseJob<'_>) -> anyhow::Result<Submitted> {
    let jobs_path = dir.join(JOBS_FILE);
    let script = dir.join(SCRIPT_FILE);
    if !jobs_path.is_file() || !script.is_file() {
        bail!(
            "--submit {}: no {JOBS_FILE} and {SCRIPT_FILE} there; write them with 'throng reproduce --plan --slurm --runs {}'",
            dir.display(),
            dir.display()
        );
    }
    let text = crate::sim::read_file::read_regular_to_string(&jobs_path)
        .with_context(|| format!("cannot read {}", jobs_path.display()))?;
    let jobs = check_jobs(&text, parse).map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?;
    let out = match std::process::Command::new("sbatch")
        .arg("--parsable")
        .arg(format!("--array=1-{}", jobs.len()))
        .arg(&script)
        .output()
    {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => bail!(
            "sbatch not found: SLURM's commands are not on PATH here; submit from a machine of the cluster"
        ),
        Err(e) => bail!("sbatch did not run: {e}"),
        Ok(o) => o,
    };
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        bail!(
            "sbatch refused {}: {}",
            script.display(),
            err.lines()
                .map(str::trim)
                .filter(|l| !l.is_empty())
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    let id = String::from_utf8_lossy(&out.stdout);
    let id = id.trim().split(';').next().unwrap_or("").to_string();
    Ok(Submitted {
        id,
        tasks: jobs.len(),
        jobs: jobs_path,
    })
}
