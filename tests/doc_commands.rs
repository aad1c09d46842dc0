//! Every `throng` command line of README.md and docs/ runs as written: each ```sh block's
//! `throng …` and `cargo run --release -- …` lines, in order, in a scratch folder that sees the
//! repository's `assets/` (so the relative paths of the docs hold), made small where a line
//! would run for minutes (one episode, one seed, one density, two updates; the flags a line
//! already gives are kept). A line that cannot run here is listed in [`SKIPPED`] with the reason,
//! and a skipped line that no longer exists fails the test, so the list cannot go stale.
//!
//! Also: every command throng prints for the user to run (the replay command of a recording,
//! of the failure index of a scenario file) runs.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Lines that do not run in a test, by a piece of their text, with the reason.
const SKIPPED: [(&str, &str); 6] = [
    (
        "import-sb3 ../shared",
        "reads the authors' checkpoints, which are not redistributed (tests/sb3_import_parity.rs runs it)",
    ),
    (
        "eval --policy checkpoints/pss_social_seed42",
        "evaluates the import above",
    ),
    (
        "--authors ~/pss-social",
        "needs a clone of the authors' repository",
    ),
    (
        "--models /shared/runs",
        "names a cluster's shared folder of trained runs",
    ),
    (
        "$work",
        "the SLURM walk-through, run for real by tools/slurm/test.sh in .ci/run",
    ),
    (
        "calibrate --model sfm --scenes all",
        "the full calibration (about 25 min, and ETH/Hotel need the BIWI files); the quick variant beside it runs",
    ),
];

/// One documented command: where it is and its words after `throng`.
#[derive(Debug)]
struct DocCommand {
    file: String,
    line: usize,
    text: String,
    args: Vec<String>,
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The markdown files: README.md and docs/*.md.
fn doc_files() -> Vec<PathBuf> {
    let mut files = vec![root().join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

/// Splits a shell line into words (quotes kept together; no expansion but `~`).
fn words(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quote: Option<char> = None;
    let mut any = false;
    for c in line.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => cur.push(c),
            (None, '"' | '\'') => {
                quote = Some(c);
                any = true;
            }
            (None, c) if c.is_whitespace() => {
                if any || !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
                any = false;
            }
            (None, c) => cur.push(c),
        }
    }
    if any || !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// The `throng` command lines of a markdown text's shell blocks.
fn commands_in(file: &str, text: &str) -> Vec<DocCommand> {
    let mut found = Vec::new();
    let mut in_block = false;
    let mut shell = false;
    let mut pending: Option<(usize, String)> = None;
    for (i, raw) in text.lines().enumerate() {
        let t = raw.trim();
        if let Some(lang) = t.strip_prefix("```") {
            in_block = !in_block;
            shell = in_block && matches!(lang.trim(), "sh" | "bash" | "shell" | "console");
            continue;
        }
        if !(in_block && shell) {
            continue;
        }
        let (start, joined) = match pending.take() {
            Some((s, mut j)) => {
                j.push(' ');
                j.push_str(t);
                (s, j)
            }
            None => (i + 1, t.to_string()),
        };
        if let Some(cont) = joined.strip_suffix('\\') {
            pending = Some((start, cont.trim_end().to_string()));
            continue;
        }
        // the comment, then a redirection, end the command
        let command = joined.split(" #").next().unwrap_or("").trim();
        let command = command.split(" > ").next().unwrap_or("").trim();
        let rest = command
            .strip_prefix("throng ")
            .or_else(|| command.strip_prefix("cargo run --release -- "));
        let Some(rest) = rest else { continue };
        found.push(DocCommand {
            file: file.to_string(),
            line: start,
            text: command.to_string(),
            args: words(rest),
        });
    }
    found
}

fn has(args: &[String], flag: &str) -> bool {
    args.iter()
        .any(|a| a == flag || a.starts_with(&format!("{flag}=")))
}

fn add(args: &mut Vec<String>, flag: &str, value: &str) {
    if !has(args, flag) {
        args.push(flag.to_string());
        args.push(value.to_string());
    }
}

/// The value of `flag` in `args`.
fn value<'a>(args: &'a [String], flag: &str) -> Option<&'a str> {
    args.iter()
        .position(|a| a == flag)
        .and_then(|i| args.get(i + 1))
        .map(String::as_str)
}

/// The line made small: the same command and flags, on a fraction of the work.
fn small(args: &[String]) -> Vec<String> {
    let mut a = args.to_vec();
    let sub = a.first().cloned().unwrap_or_default();
    let file_scenario = value(&a, "--scenario").is_some_and(|s| s.ends_with(".toml"));
    match sub.as_str() {
        "eval" | "inspect" => {
            add(&mut a, "--episodes", "1");
            add(&mut a, "--seeds", "42");
            if !file_scenario {
                add(&mut a, "--densities", "11");
            }
        }
        "reproduce" if !has(&a, "--plan") && !has(&a, "--submit") => {
            add(&mut a, "--episodes", "1");
            add(&mut a, "--seeds", "42");
            add(&mut a, "--densities", "11");
        }
        // two updates of sixteen envs (one more on --resume; sixteen: the navigator's mix of
        // eight entries, each at least one env, needs them)
        "train" => {
            let t = if has(&a, "--resume") {
                "98304"
            } else {
                "65536"
            };
            add(&mut a, "--timesteps", t);
            add(&mut a, "--n-envs", "16");
        }
        "calibrate" => {
            add(&mut a, "--generations", "1");
            add(&mut a, "--population", "2");
            add(&mut a, "--stride", "200");
        }
        _ => {}
    }
    a
}

/// A scratch folder whose `assets` is the repository's.
fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("throng-doc-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(root().join("assets"), dir.join("assets")).unwrap();
    dir
}

fn throng(dir: &Path, args: &[String]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_throng"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn last_line(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes)
        .lines()
        .rev()
        .find(|l| !l.trim().is_empty())
        .unwrap_or("")
        .to_string()
}

#[test]
fn the_command_parser_reads_the_docs_shapes() {
    let md = "text\n```sh\nthrong eval --policy orca   # a comment\ncargo run --release -- record \\\n  --policy sfm --out \"my dir/x.rrd\"\nthrong reproduce --plan > jobs.txt\npip install ./python\n```\n```text\nthrong not a shell block\n```\n";
    let found = commands_in("x.md", md);
    let args: Vec<Vec<String>> = found.iter().map(|c| c.args.clone()).collect();
    assert_eq!(
        args,
        [
            vec!["eval", "--policy", "orca"],
            vec!["record", "--policy", "sfm", "--out", "my dir/x.rrd"],
            vec!["reproduce", "--plan"],
        ]
    );
    assert_eq!(found[1].line, 4);
    let s = small(&words("eval --policy orca --seeds 9"));
    assert_eq!(
        s,
        words("eval --policy orca --seeds 9 --episodes 1 --densities 11")
    );
}

#[test]
fn every_documented_command_runs_as_written() {
    let mut failures = Vec::new();
    let mut ran = 0;
    let mut skipped_used = [false; SKIPPED.len()];
    for path in doc_files() {
        let rel = path.strip_prefix(root()).unwrap().display().to_string();
        let text = std::fs::read_to_string(&path).unwrap();
        let commands = commands_in(&rel, &text);
        if commands.is_empty() {
            continue;
        }
        let dir = scratch(&rel.replace(['/', '.'], "_"));
        for c in commands {
            if let Some(k) = SKIPPED.iter().position(|(p, _)| c.text.contains(p)) {
                skipped_used[k] = true;
                eprintln!("skip {}:{}: {} ({})", c.file, c.line, c.text, SKIPPED[k].1);
                continue;
            }
            let mut args = small(&c.args);
            // a two-update run may have no best checkpoint yet (the rule wants 20 episodes and
            // a strictly better safe success): its final/ stands in, as `reproduce` takes it
            for a in args.iter_mut() {
                if let Some(run) = a.strip_suffix("/best")
                    && !dir.join(a.as_str()).exists()
                    && dir.join(run).join("final").is_dir()
                {
                    *a = format!("{run}/final");
                }
            }
            let out = throng(&dir, &args);
            ran += 1;
            if !out.status.success() {
                failures.push(format!(
                    "{}:{}: `{}` (run as `throng {}`) → {}",
                    c.file,
                    c.line,
                    c.text,
                    args.join(" "),
                    last_line(&out.stderr)
                ));
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
    for (k, used) in skipped_used.iter().enumerate() {
        assert!(
            used,
            "SKIPPED names `{}`, which no documented command holds any more: remove it",
            SKIPPED[k].0
        );
    }
    assert!(ran >= 20, "only {ran} documented commands ran");
    assert!(
        failures.is_empty(),
        "documented commands that fail:\n{}",
        failures.join("\n")
    );
}

/// The replay commands of an index or a recording's metadata: `throng record …` up to the
/// end of its table cell or line.
fn replay_commands(text: &str) -> Vec<String> {
    text.match_indices("throng record ")
        .map(|(at, _)| {
            text[at..]
                .split(['|', '\n', '`'])
                .next()
                .unwrap_or("")
                .trim()
                .to_string()
        })
        .collect()
}

#[test]
fn the_replay_commands_throng_prints_run() {
    let dir = scratch("printed");
    let out = throng(
        &dir,
        &words(
            "inspect --policy orca --scenario assets/scenarios/doorway.toml --seeds 9 --episodes 4 --max-failures 2 --recordings rec",
        ),
    );
    assert!(out.status.success(), "{}", last_line(&out.stderr));
    let index = std::fs::read_to_string(dir.join("rec/orca/index.md")).unwrap();
    let commands = replay_commands(&index);
    assert!(
        !commands.is_empty(),
        "the index of a sweep with failures lists their replay commands:\n{index}"
    );
    for c in commands.iter().take(2) {
        let mut args = words(c.strip_prefix("throng ").unwrap());
        args.push("--out".into());
        args.push("again.rrd".into());
        let out = throng(&dir, &args);
        assert!(
            out.status.success(),
            "the printed `{c}` fails: {}",
            last_line(&out.stderr)
        );
        assert!(dir.join("again.rrd").is_file());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
