//! `throng train`: headless PPO with a progress bar, `metrics.csv`, checkpoints and `--resume`.

use super::args::TrainArgs;
use crate::rl::DeviceKind;
use crate::rl::config::RunConfig;
use crate::rl::train::{TrainOptions, train};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_sigint(_: libc::c_int) {
    // NOTE: only an atomic store: async-signal-safe.
    STOP.store(true, Ordering::Relaxed);
}

/// Runs the command.
///
/// # Errors
/// A bad configuration, nothing to resume, or unwritable outputs.
pub fn run(args: TrainArgs) -> anyhow::Result<()> {
    super::allocator::tune_for_training();
    let mut cfg = RunConfig::load(&args.config)?;
    if let Some(t) = args.timesteps {
        cfg.train.total_timesteps = t;
    }
    if let Some(n) = args.n_envs {
        cfg.ppo.n_envs = n;
    }
    let device: DeviceKind = args.device.parse().map_err(anyhow::Error::msg)?;
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("runs")
            .join(cfg.name.to_lowercase())
            .join(format!("seed_{}", args.seed))
    });
    // on stdout: stderr is the one line of an error, should set-up refuse the run after all
    for note in budget_notes(&cfg, args.timesteps, args.resume, &out) {
        println!("note: {note}");
    }
    let stop = Arc::new(AtomicBool::new(false));
    // SAFETY: installs a handler that only stores to an atomic.
    unsafe {
        libc::signal(
            libc::SIGINT,
            on_sigint as extern "C" fn(libc::c_int) as libc::sighandler_t,
        );
    }
    let opts = TrainOptions {
        seed: args.seed,
        out: out.clone(),
        device,
        resume: args.resume,
        max_updates: None,
        write: true,
        stop: stop.clone(),
    };
    let bar = ProgressBar::new(cfg.train.total_timesteps).with_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {pos}/{len} steps {per_sec} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .build()
        .context("cannot start the thread pool")?;
    let watcher = {
        let stop = stop.clone();
        std::thread::spawn(move || {
            while !stop.load(Ordering::Relaxed) {
                if STOP.load(Ordering::Relaxed) {
                    stop.store(true, Ordering::Relaxed);
                }
                std::thread::sleep(std::time::Duration::from_millis(100));
            }
        })
    };
    let made_out = !out.exists();
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let rrd = out.join("training.rrd");
    let rrd_tmp = out.join(".training.rrd.tmp");
    let rec = if args.rerun {
        Some(
            rerun::RecordingStreamBuilder::new("throng_training")
                .save(&rrd_tmp)
                .with_context(|| format!("cannot write {}", rrd_tmp.display()))?,
        )
    } else {
        None
    };
    // piped or redirected, the bar is hidden: a line per update instead
    let lines = !std::io::stdout().is_terminal();
    let mut printed = 0;
    let summary = pool.install(|| {
        train(&cfg, &opts, &mut |p| {
            if let (Some(rec), Some(u)) = (rec.as_ref(), p.last_update.as_ref()) {
                log_update(rec, u);
            }
            if lines && p.updates > printed {
                printed = p.updates;
                println!(
                    "update {} | {} steps | safe success {:.2} | return {:.2} | β3 {:.2}",
                    p.updates, p.timesteps, p.safe_success, p.ep_return, p.beta3
                );
            }
            bar.set_position(p.timesteps);
            bar.set_message(format!(
                "update {} | safe success {:.2} | return {:.2} | β3 {:.2}",
                p.updates, p.safe_success, p.ep_return, p.beta3
            ));
        })
    });
    stop.store(true, Ordering::Relaxed);
    let _ = watcher.join();
    if let Some(rec) = rec {
        rec.flush_blocking().context("flushing training.rrd")?;
        drop(rec);
        std::fs::rename(&rrd_tmp, &rrd)
            .with_context(|| format!("cannot write {}", rrd.display()))?;
    }
    bar.finish_and_clear();
    // a run refused before it wrote anything leaves no empty folder behind
    if summary.is_err() && made_out && std::fs::read_dir(&out).is_ok_and(|mut d| d.next().is_none())
    {
        let _ = std::fs::remove_dir(&out);
    }
    let s = summary.with_context(|| format!("training into {}", out.display()))?;
    println!(
        "{} after {} steps ({} updates; rollout {:.0} s, update {:.0} s); best rolling safe success {:.3} at {} steps → {}",
        if s.interrupted {
            "stopped (checkpoint written; continue with --resume)"
        } else {
            "done"
        },
        s.timesteps,
        s.updates,
        s.rollout_s,
        s.update_s,
        s.best_score,
        s.best_at,
        out.display()
    );
    Ok(())
}

/// Logs one update's metrics as Rerun time series on the `update` and `timesteps` timelines
/// (entity paths `train/<metric>`, the names of `metrics.csv`).
fn log_update(rec: &rerun::RecordingStream, u: &crate::rl::train::UpdateRecord) {
    rec.set_time_sequence("update", u.update as i64);
    rec.set_time_sequence("timesteps", u.timesteps as i64);
    let series = [
        ("fps", u.fps),
        ("rollout_s", u.rollout_s),
        ("update_s", u.update_s),
        ("losses/policy", u.policy_loss),
        ("losses/value", u.value_loss),
        ("losses/entropy", u.entropy),
        ("losses/approx_kl", u.approx_kl),
        ("losses/clip_fraction", u.clip_fraction),
        ("losses/explained_variance", u.explained_variance),
        ("beta3", u.beta3),
        ("episodes/safe_success", u.safe_success),
        ("episodes/success", u.success),
        ("episodes/collisions", u.collisions),
        ("episodes/length", u.episode_length),
        ("episodes/return", u.episode_return),
        ("episodes/best_safe_success", u.best_safe_success),
    ];
    for (name, v) in series {
        // NOTE: a failed log only loses a point of a curve; training goes on.
        let _ = rec.log(format!("train/{name}"), &rerun::Scalars::new([v]));
    }
}

/// What the run is about to do where a user could not tell from the flags: a budget below one
/// update (trained as one), a budget that is not a whole number of updates (rounded up), and a
/// resumed run's remaining budget.
fn budget_notes(cfg: &RunConfig, timesteps: Option<u64>, resume: bool, out: &Path) -> Vec<String> {
    let p = &cfg.ppo;
    // a config that training refuses gets its one error line, not notes first
    if !p.sizes_are_set() {
        return Vec::new();
    }
    let per_update = (p.n_envs * p.n_steps) as u64;
    let total = cfg.train.total_timesteps;
    let mut notes = Vec::new();
    // a config's own budget is the paper's protocol (SB3 rounds it up the same way); a
    // `--timesteps` that is not whole updates, or any budget below one, is said
    if (timesteps.is_some() || total < per_update) && !total.is_multiple_of(per_update) {
        let updates = total.div_ceil(per_update);
        notes.push(format!(
            "{total} transitions is {} {per_update} ({} envs × {} steps); training {updates} update{} ({} transitions)",
            if total < per_update {
                "less than one update of"
            } else {
                "not a whole number of updates of"
            },
            cfg.ppo.n_envs,
            cfg.ppo.n_steps,
            if updates == 1 { "" } else { "s" },
            updates * per_update
        ));
    }
    if resume {
        let done = std::fs::read_to_string(out.join("periodic").join("trainer.toml"))
            .ok()
            .and_then(|t| t.parse::<toml::Table>().ok())
            .and_then(|t| t.get("timesteps").and_then(toml::Value::as_integer))
            .and_then(|d| u64::try_from(d).ok());
        if let Some(done) = done {
            let whose = if timesteps.is_some() {
                "--timesteps"
            } else {
                "the config's train.total_timesteps"
            };
            notes.push(if done >= total {
                format!("the run is at {done} transitions, already {whose} ({total}); nothing left to train (pass a larger --timesteps to go on)")
            } else {
                format!("resuming at {done} transitions toward {whose} ({total}): {} to go", total - done)
            });
        }
    }
    notes
}
