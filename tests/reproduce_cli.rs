//! `throng reproduce`: the authors' CSV schemas, the summary, the report, the plan, the authors'
//! repository layout, and one-line errors that write nothing.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn throng(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_throng"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run throng");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("throng-reproduce-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn header(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .next()
        .unwrap_or_default()
        .to_string()
}

fn rows(path: &Path) -> Vec<Vec<String>> {
    csv::Reader::from_path(path)
        .unwrap()
        .records()
        .map(|r| r.unwrap().iter().map(str::to_string).collect())
        .collect()
}

#[test]
fn a_small_reproduce_writes_the_authors_schemas_summary_report_and_figures() {
    let out = tmp("small");
    let o = out.to_str().unwrap();
    let (ok, stdout, err) = throng(&[
        "reproduce",
        "--episodes",
        "3",
        "--densities",
        "11,19",
        "--seeds",
        "9,42",
        "--out",
        o,
    ]);
    assert!(ok, "{err}");
    assert!(stdout.contains("REPORT.md"), "{stdout}");
    for f in [
        "results_random.csv",
        "pss_ablation_random_results.csv",
        "kcap_ablation_random.csv",
    ] {
        assert_eq!(
            header(&out.join(f)),
            header(&common::data_path(f)),
            "{f}: the authors' columns"
        );
    }
    // shipped: PSS_Social, Baseline, PSS_Only_V0; analytic: ORCA, SFM
    let main = rows(&out.join("results_random.csv"));
    let agents: std::collections::BTreeSet<&str> = main.iter().map(|r| r[0].as_str()).collect();
    assert!(agents.contains("PSS_Social") && agents.contains("ORCA") && agents.contains("SFM"));
    assert!(main.iter().all(|r| r[11] == "3"), "3 episodes per row");
    // learned: one row per (density, own seed); analytic: every seed
    let pss: Vec<_> = main.iter().filter(|r| r[0] == "PSS_Social").collect();
    assert_eq!(pss.len(), 2 * 2);
    assert_eq!(main.iter().filter(|r| r[0] == "ORCA").count(), 2 * 2);
    let kcap = rows(&out.join("kcap_ablation_random.csv"));
    let pss_k: Vec<_> = kcap.iter().filter(|r| r[0] == "PSS_Social").collect();
    assert_eq!(
        pss_k.len(),
        4 * 2 * 2,
        "four conditions × densities × seeds"
    );
    // Kcap+Sort rows of T9 are the main table's rows
    for r in pss_k.iter().filter(|r| r[4] == "Kcap+Sort") {
        let m = pss.iter().find(|m| m[1] == r[1] && m[3] == r[3]).unwrap();
        assert_eq!(&m[4..], &r[5..]);
    }
    // at N = 11 (≤ K_cap) the cap changes nothing
    let at = |c: &str, n: &str, s: &str| {
        pss_k
            .iter()
            .find(|r| r[4] == c && r[1] == n && r[3] == s)
            .map(|r| r[5..].to_vec())
            .unwrap()
    };
    assert_eq!(at("Kcap+Sort", "11", "42"), at("NoKcap+Sort", "11", "42"));
    let abl = rows(&out.join("pss_ablation_random_results.csv"));
    assert!(abl.iter().any(|r| r[0] == "Baseline") && abl.iter().any(|r| r[0] == "PSS_Only_V0"));

    assert_eq!(
        header(&out.join("summary.csv")),
        "agent,condition,density,metric,mean,std,paper_mean,paper_std"
    );
    let summary = rows(&out.join("summary.csv"));
    let cell = summary
        .iter()
        .find(|r| r[0] == "ORCA" && r[1] == "main" && r[2] == "11" && r[3] == "safe_success_rate")
        .expect("ORCA's safe success at N = 11");
    // the paper's seeds 9 and 42 at N = 11 (tests/data/results_random.csv)
    let paper: Vec<f64> = rows(&common::data_path("results_random.csv"))
        .iter()
        .filter(|r| r[0] == "ORCA" && r[1] == "11" && (r[3] == "9" || r[3] == "42"))
        .map(|r| r[5].parse().unwrap())
        .collect();
    let paper_mean: f64 = cell[6].parse().unwrap();
    assert!((paper_mean - paper.iter().sum::<f64>() / 2.0).abs() < 1e-12);
    assert!(summary.iter().any(|r| r[1] == "NoKcap+NoSort"));

    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    for needle in ["commit:", "wall time:", "**T1.", "**T8.", "**T9."] {
        assert!(report.contains(needle), "REPORT.md lacks '{needle}'");
    }
    // a shipped agent is in the tables, one not shipped (yet) has a note
    for (dir, name) in [
        ("sarl", "SARL"),
        ("ds_rnn", "DS_RNN"),
        ("lstm_rl", "LSTM_RL"),
    ] {
        let shipped = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("assets/policies")
            .join(dir)
            .is_dir();
        let noted = report.contains(&format!("{name} not evaluated"));
        assert_eq!(noted, !shipped, "{name}: shipped {shipped}, noted {noted}");
        assert_eq!(
            agents.contains(name),
            shipped,
            "{name} in results_random.csv"
        );
    }
    for f in ["safe_success", "metrics", "outcomes", "kcap_ablation"] {
        for ext in ["png", "svg"] {
            let p = out.join("figures").join(format!("{f}.{ext}"));
            let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
            assert!(len > 10_000, "{}: {len} bytes", p.display());
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn the_authors_seed_42_checkpoint_replays_their_rows_through_their_layout() {
    let Some(reference) = common::reference_dir(
        "the_authors_seed_42_checkpoint_replays_their_rows_through_their_layout",
    ) else {
        return;
    };
    let authors = tmp("authors-layout");
    let seed = authors.join("runs_PSS_fix/PSS_Social/seed_42");
    std::fs::create_dir_all(&seed).unwrap();
    for f in ["best_model.zip", "best_vecnorm.pkl"] {
        std::os::unix::fs::symlink(
            reference.join("checkpoints/pss_social_seed42").join(f),
            seed.join(f),
        )
        .unwrap();
    }
    let out = tmp("authors-out");
    let (ok, _, err) = throng(&[
        "reproduce",
        "--authors",
        authors.to_str().unwrap(),
        "--agents",
        "pss_social",
        "--seeds",
        "42",
        "--densities",
        "11,21",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let ours = rows(&out.join("authors/results_random.csv"));
    let paper = rows(&common::data_path("results_random.csv"));
    assert_eq!(ours.len(), 2);
    for r in &ours {
        let p = paper
            .iter()
            .find(|p| p[0] == "PSS_Social" && p[1] == r[1] && p[3] == "42")
            .unwrap();
        // success, safe success, collisions and length exactly as the authors measured (docs/reference-mode.md §14)
        assert_eq!(&r[4..8], &p[4..8], "N = {}", r[1]);
    }
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(report.contains("The authors' checkpoints, evaluated by throng"));
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&authors);
}

#[test]
fn bad_folders_and_missing_models_are_one_line_errors_that_write_nothing() {
    let models = tmp("half");
    std::fs::create_dir_all(models.join("baseline/seed_9")).unwrap();
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("assets/policies/baseline/seed_9/checkpoint.toml"),
        models.join("baseline/seed_9/checkpoint.toml"),
    )
    .unwrap();
    let out = tmp("never");
    let o = out.to_str().unwrap();
    let m = models.to_str().unwrap();
    let cases: [(&[&str], &str); 5] = [
        (
            &["--models", "/nonexistent/models"],
            "--models /nonexistent/models: no such folder",
        ),
        (
            &["--models", m, "--seeds", "9,10"],
            "Baseline: seed 10 has no model",
        ),
        (&["--models", m, "--agents", "sarl"], "no SARL model in"),
        (
            &["--agents", "pss_socal"],
            "--agents: unknown agent 'pss_socal'",
        ),
        (
            &["--authors", m],
            "holds neither runs_PSS_fix/ nor runs_PSS_baseline_v0/",
        ),
    ];
    for (args, expect) in cases {
        let mut a = vec![
            "reproduce",
            "--out",
            o,
            "--episodes",
            "1",
            "--densities",
            "11",
        ];
        a.extend_from_slice(args);
        let (ok, _, err) = throng(&a);
        assert!(!ok, "{args:?} should fail");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: one line: {err}");
        assert!(err.contains(expect), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.exists(), "{args:?} wrote {o}");
    }
    let _ = std::fs::remove_dir_all(&models);
}

#[test]
fn the_plan_is_one_train_command_per_agent_and_seed() {
    let (ok, stdout, err) = throng(&["reproduce", "--plan", "--runs", "/shared/runs"]);
    assert!(ok, "{err}");
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 6 * 5, "{stdout}");
    assert!(
        lines
            .iter()
            .all(|l| l.starts_with("throng train --config assets/configs/"))
    );
    assert!(lines.contains(
        &"throng train --config assets/configs/baseline.toml --seed 123 --out /shared/runs/baseline/seed_123"
    ));
}
