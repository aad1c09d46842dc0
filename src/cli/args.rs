//! Command-line arguments (clap derive). Flag names follow config keys (`n_peds` ↔ `--n-peds`).

use clap::{Args, Parser, Subcommand, ValueEnum};

/// throng: simulate, train, evaluate and inspect robot navigation in dense crowds.
#[derive(Parser, Debug)]
#[command(name = "throng", version, about, long_about = None)]
pub struct Cli {
    /// What to run.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Evaluate policies over a density sweep with the paper's protocol and metrics.
    Eval(EvalArgs),
    /// Convert an SB3 checkpoint (model zip + VecNormalize pickle) to throng's format.
    #[command(name = "import-sb3")]
    ImportSb3(ImportSb3Args),
    /// Train a policy with PPO (headless), as the paper's protocol.
    Train(TrainArgs),
    /// Record evaluation episodes as Rerun recordings (.rrd), replayed exactly as the sweep ran them.
    Record(RecordArgs),
    /// Run the evaluation sweep and record every failure episode (collision, timeout, freezing).
    Inspect(InspectArgs),
    /// Measure throughput (env-steps/s).
    Bench(BenchArgs),
    /// The paper's whole evaluation (every agent, both ablations) as CSVs, figures and REPORT.md.
    Reproduce(ReproduceArgs),
    /// Score a pedestrian model against the ETH/UCY recordings (prediction, collisions, crowd distributions).
    Realism(RealismArgs),
    /// Fit a pedestrian model to the ETH/UCY recordings with CMA-ES, leaving one scene out.
    Calibrate(CalibrateArgs),
}

/// `throng realism`.
#[derive(Args, Debug)]
pub struct RealismArgs {
    /// The pedestrian model: cv (constant velocity), sfm, orca or ttc (the paper's settings unless --params).
    #[arg(long)]
    pub model: String,
    /// A crowd parameter file (`throng.crowd/1`, e.g. assets/crowds/ucy_sfm.toml) in place of the paper's settings.
    #[arg(long)]
    pub params: Option<std::path::PathBuf>,
    /// Scenes: eth, hotel, univ, zara1, zara2, all (those five), test (their five test recordings), train (students001, crowds_zara03, uni_examples) or a file stem.
    #[arg(long, value_delimiter = ',', default_values_t = ["all".to_string()])]
    pub scenes: Vec<String>,
    /// Data and units shared with `calibrate`.
    #[command(flatten)]
    pub data: RealismDataArgs,
    /// Output folder (realism.csv, fundamental_diagram.csv, summary.md).
    #[arg(long)]
    pub out: std::path::PathBuf,
    /// Also write the distribution plots (PNG + SVG).
    #[arg(long)]
    pub plot: bool,
    /// Skip the whole-crowd distributions (prediction and collisions only).
    #[arg(long)]
    pub no_distributions: bool,
    /// Also score --params with each fitted parameter back to its default in turn (ablation.csv, ablation.md).
    #[arg(long)]
    pub ablate: bool,
}

/// The recorded data and units of `realism` and `calibrate`.
#[derive(Args, Debug)]
pub struct RealismDataArgs {
    /// Folder holding biwi_eth.txt and biwi_hotel.txt (default: $THRONG_BIWI_DIR).
    #[arg(long)]
    pub biwi_dir: Option<std::path::PathBuf>,
    /// Centre distance to a replayed neighbour that counts as a collision, m.
    #[arg(long, default_value_t = 0.2)]
    pub collision_distance: f64,
    /// Scene units per metre (the paper's half-scale world: 0.5).
    #[arg(long, default_value_t = 0.5)]
    pub scale: f64,
}

/// `throng calibrate`.
#[derive(Args, Debug)]
pub struct CalibrateArgs {
    /// The model to fit: sfm, orca or ttc.
    #[arg(long)]
    pub model: String,
    /// Scenes taking part: each is held out once and fitted on the others (train = students001, crowds_zara03, uni_examples; or file stems).
    #[arg(long, value_delimiter = ',', default_values_t = ["train".to_string()])]
    pub scenes: Vec<String>,
    /// Also fit once on these scenes together and write the set as <out>/<name>.toml (e.g. train).
    #[arg(long, value_delimiter = ',')]
    pub ship_on: Vec<String>,
    /// What the fit minimises: interaction (ADE + nearest-neighbour W1 + energy KS + collision gaps at 0.2/0.45/0.6 m) or ade_collision (ADE + the gap at --collision-distance).
    #[arg(long, default_value = "interaction")]
    pub objective: String,
    /// Allow fitting on the five test scenes (eth, hotel, univ, zara1, zara2 and their files): only to regenerate the first pass's in-sample sets.
    #[arg(long)]
    pub fit_on_test_scenes: bool,
    /// File stem of the shipped set (default: ucy_<model>).
    #[arg(long)]
    pub ship_name: Option<String>,
    /// Data and units shared with `realism`.
    #[command(flatten)]
    pub data: RealismDataArgs,
    /// CMA-ES seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// CMA-ES generations.
    #[arg(long, default_value_t = 15)]
    pub generations: usize,
    /// Candidates per generation.
    #[arg(long, default_value_t = 8)]
    pub population: usize,
    /// Every stride-th window enters the objective.
    #[arg(long, default_value_t = 10)]
    pub stride: usize,
    /// Output folder (fits.csv, heldout.csv, summary.md, one <model>_without_<scene>.toml per fit).
    #[arg(long)]
    pub out: std::path::PathBuf,
}

/// `throng train`.
#[derive(Args, Debug)]
pub struct TrainArgs {
    /// Run configuration (reward, PPO, protocol).
    #[arg(long, default_value = "assets/configs/pss_social.toml")]
    pub config: std::path::PathBuf,
    /// Seed of envs, initialisation, sampling and minibatches.
    #[arg(long, default_value_t = 42)]
    pub seed: u64,
    /// Transitions to train (default: the config's `train.total_timesteps`).
    #[arg(long)]
    pub timesteps: Option<u64>,
    /// Parallel envs (default: the config's `ppo.n_envs`; the authors' DS-RNN used 32 for seeds
    /// 42, 123, 456 and 64 for 9, 10).
    #[arg(long)]
    pub n_envs: Option<usize>,
    /// Output folder (default: runs/<config name>/seed_<seed>).
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Continue from <out>/periodic.
    #[arg(long)]
    pub resume: bool,
    /// Also stream the training curves into <out>/training.rrd (Rerun time series).
    #[arg(long)]
    pub rerun: bool,
    /// burn device: flex or ndarray.
    #[arg(long, default_value = "flex")]
    pub device: String,
}

/// `throng import-sb3`.
#[derive(Args, Debug)]
pub struct ImportSb3Args {
    /// The SB3 model zip (`best_model.zip`).
    pub model_zip: std::path::PathBuf,
    /// The VecNormalize pickle saved with it (`best_vecnorm.pkl`).
    pub vecnorm: std::path::PathBuf,
    /// Output checkpoint folder (default: checkpoints/<agent>_seed<seed>).
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Agent name for result CSVs (default: `exp_name` of meta.json beside the zip).
    #[arg(long)]
    pub name: Option<String>,
}

/// The sweep's crowd sizes without `--densities` (docs/reference-mode.md §12.1's N = 11…21).
pub const DEFAULT_DENSITIES: &str = "11,13,15,17,19,21";

/// The evaluation protocol's flags, shared by `eval` and `inspect`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    /// Pedestrian counts, comma-separated, each 0..=24 (0 only in the random scenario)
    /// [default: 11,13,15,17,19,21]; a scenario file sets its own crowd, so not with one.
    #[arg(long)]
    pub densities: Option<String>,
    /// Layout seeds, comma-separated (the reference RNG seeded per seed, docs/reference-mode.md §12.1).
    #[arg(long, default_value = "9,10,42,123,456")]
    pub seeds: String,
    /// Episodes per (density, seed) [default: 100; with --tasks, one per row].
    #[arg(long)]
    pub episodes: Option<usize>,
    /// Scenario and observation ablations.
    #[command(flatten)]
    pub env: EnvArgs,
}

/// The scenario and the observation ablations of an evaluation env (`eval`, `inspect`, `record`).
#[derive(Args, Debug)]
pub struct EnvArgs {
    /// Scenario: random, circle, corridor, intersection, or a scenario file (a `.toml` path,
    /// e.g. assets/scenarios/doorway.toml; docs/scenario-files.md).
    #[arg(long, default_value = "random")]
    pub scenario: String,
    /// Filled observation slots (K-cap ablation: 24 = no cap).
    #[arg(long, default_value_t = 16)]
    pub k_cap: usize,
    /// Fill slots in spawn order instead of by distance (sort ablation).
    #[arg(long)]
    pub no_sort: bool,
    /// Observation frame: paper (docs/reference-mode.md §8) or ego (robot-centred,
    /// goal-aligned; docs/training.md "The ego frame"). Default: the frame the first
    /// checkpoint was trained on, else paper.
    #[arg(long, value_parser = crate::obs::ObsFrame::from_name)]
    pub obs_frame: Option<crate::obs::ObsFrame>,
    /// Robot base: holonomic (the paper's point mass), unicycle or diff_drive, with the
    /// default limits of docs/kinematics.md. Default: the scenario's own (a scenario file's
    /// `[robot] kinematics`, else holonomic).
    #[arg(long, value_parser = crate::sim::kinematics::KinematicsKind::from_name)]
    pub kinematics: Option<crate::sim::kinematics::KinematicsKind>,
    /// Pedestrian parameter set for a built-in scenario's crowd (`throng.crowd/1`, e.g.
    /// `assets/crowds/ucy_sfm.toml`, fitted to recorded crowds: docs/realism.md). Default: the
    /// paper's SFM; a scenario file names its own (`[crowd] params`).
    #[arg(long)]
    pub crowd: Option<std::path::PathBuf>,
    /// A replay scenario's episodes as a CSV list, one row per episode (recording,
    /// start_time_s, start_x, start_y, goal_x, goal_y, time_limit_s; the recording's metres and
    /// seconds), in place of the task rule's draws (docs/evaluation.md, "Task lists").
    #[arg(long)]
    pub tasks: Option<std::path::PathBuf>,
    /// The rules episodes are judged by, a protocol profile (`throng.protocol/1`, e.g.
    /// assets/protocols/holonomic_1p75.toml: speed cap, collision distance, goal tolerance,
    /// whether a collision ends the episode, the time limit). Default: the paper's
    /// (assets/protocols/paper.toml; docs/evaluation.md, "Protocol profiles").
    #[arg(long)]
    pub protocol: Option<std::path::PathBuf>,
}

impl EnvArgs {
    /// The `--crowd` parameter set, read and checked.
    ///
    /// # Errors
    /// The file is missing, malformed or out of bounds (one line naming it).
    pub fn crowd(&self) -> anyhow::Result<Option<crate::sim::crowd_params::CrowdFile>> {
        self.crowd
            .as_deref()
            .map(|p| {
                crate::sim::crowd_params::load_crowd_file(p)
                    .map_err(|e| anyhow::anyhow!("--crowd: {e}"))
            })
            .transpose()
    }
    /// The `--tasks` list, read and checked against the scenario `file` (every row before any
    /// work). Each bad row is one line: all but the last printed on stderr here, the last
    /// returned.
    ///
    /// # Errors
    /// No replay scenario, or a refused list.
    pub fn tasks(
        &self,
        file: Option<&crate::sim::scenario_files::ScenarioFile>,
    ) -> anyhow::Result<Option<std::sync::Arc<crate::sim::recorded_crowds::TaskList>>> {
        let Some(path) = self.tasks.as_deref() else {
            return Ok(None);
        };
        let Some(file) = file else {
            anyhow::bail!(
                "--tasks {}: a task list gives a recorded crowd's episodes, but --scenario {} is built in; pass a replay scenario such as assets/scenarios/real_crowds/zara01.toml",
                path.display(),
                self.scenario
            );
        };
        match crate::sim::scenario_files::load_file_tasks(file, path) {
            Ok(list) => Ok(Some(std::sync::Arc::new(list))),
            Err(e) => {
                let (last, rest) = e
                    .lines
                    .split_last()
                    .map_or(("", &[][..]), |(l, r)| (l.as_str(), r));
                for line in rest {
                    eprintln!("error: --tasks {}", super::dispatch::one_line(line));
                }
                anyhow::bail!("--tasks {last}")
            }
        }
    }

    /// The `--protocol` profile, read and checked (`None`: the paper's).
    ///
    /// # Errors
    /// The file is missing, malformed, or a value out of bounds (one line naming line and key).
    pub fn protocol(
        &self,
    ) -> anyhow::Result<Option<std::sync::Arc<crate::sim::protocol::Protocol>>> {
        self.protocol
            .as_deref()
            .map(|p| {
                crate::sim::protocol::load_protocol(p)
                    .map(std::sync::Arc::new)
                    .map_err(|e| anyhow::anyhow!("--protocol {e}"))
            })
            .transpose()
    }

    /// The `--kinematics` base with its default limits (`None`: the scenario's own).
    pub fn kinematics(&self) -> Option<crate::sim::kinematics::Kinematics> {
        self.kinematics.map(|k| k.with_defaults())
    }
}

/// `throng eval`.
#[derive(Args, Debug)]
pub struct EvalArgs {
    /// Policy to evaluate (repeatable): `orca`, `sfm`, a throng checkpoint folder, or an SB3
    /// `best_model.zip` (its `best_vecnorm.pkl` beside it). Default: the shipped PSS_Social
    /// policy, `assets/policies/pss_social/seed_42`.
    #[arg(long = "policy")]
    pub policies: Vec<String>,
    /// CSV agent name for the policy at the same position (repeatable; defaults: ORCA, SFM, …).
    #[arg(long = "name")]
    pub names: Vec<String>,
    /// The sweep: densities, seeds, episodes, scenario, observation ablations.
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// Output folder (default: results/<policies>[_<scenario>][_<base>][_<crowd>][_k<cap>]: an
    /// oracle by name, a checkpoint by its path, the rest only where the run leaves the paper's
    /// protocol).
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Replace the results of another run in the output folder (without it, a folder another
    /// command wrote is refused).
    #[arg(long)]
    pub force: bool,
    /// burn device for learned policies: flex or ndarray.
    #[arg(long, default_value = "flex")]
    pub device: String,
    /// Also record the failure episodes as .rrd files with an index (see `throng inspect`).
    #[arg(long)]
    pub record_failures: bool,
    /// Also measure the robot's impact on the crowd: each episode run again without the robot
    /// (pedestrians' extra path and delay, social work; about doubles the sweep's time).
    #[arg(long)]
    pub counterfactual: bool,
    /// Robots in each crowd, 1..=8 (docs/multi-robot.md): every robot driven by its own
    /// instance of the policy; K ≥ 2 writes per-robot and team metrics
    /// (multi_robot_summary.md) instead of the paper's tables.
    #[arg(long, default_value_t = 1)]
    pub robots: usize,
    /// Failure selection and output (with --record-failures).
    #[command(flatten)]
    pub triage: TriageArgs,
}

/// Which failures to record, and where (`throng inspect`, `throng eval --record-failures`).
#[derive(Args, Debug)]
pub struct TriageArgs {
    /// Most failure recordings per density and policy (inspect, eval --record-failures).
    #[arg(long, default_value_t = crate::viz::triage::DEFAULT_MAX_PER_DENSITY)]
    pub max_failures: usize,
    /// Freezing counts as a failure above this fraction of an episode's steps (inspect, eval
    /// --record-failures).
    #[arg(long, default_value_t = crate::viz::triage::DEFAULT_FREEZING_THRESHOLD, allow_hyphen_values = true)]
    pub freezing_threshold: f64,
    /// Recordings folder: files and index go to <recordings>/<policy>/ (inspect, eval
    /// --record-failures).
    #[arg(long, default_value = "recordings")]
    pub recordings: std::path::PathBuf,
}

/// `throng record`.
#[derive(Args, Debug)]
pub struct RecordArgs {
    /// Policy: `orca`, `sfm`, a throng checkpoint folder or an SB3 `best_model.zip`.
    #[arg(long)]
    pub policy: String,
    /// Pedestrians N (0..=24; 0 only in the random scenario) [default: 21]; a scenario file sets
    /// its own crowd, so not with one.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_density)]
    pub density: Option<usize>,
    /// Layout seed of the evaluation cell.
    #[arg(long, default_value_t = 42, allow_hyphen_values = true, value_parser = parse_seed)]
    pub seed: u64,
    /// Episode index within the (density, seed) cell, from 0 (default 0).
    #[arg(long, conflicts_with = "episodes", allow_hyphen_values = true, value_parser = parse_index)]
    pub episode: Option<usize>,
    /// Record episodes 0..n of the cell instead of one.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_count)]
    pub episodes: Option<usize>,
    /// Scenario and observation ablations (as in `throng eval`).
    #[command(flatten)]
    pub env: EnvArgs,
    /// Output: a `.rrd` file (one episode) or a folder (default: recordings/), where files are
    /// named {policy}_n{N}_s{seed}_e{ep}.rrd.
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Robots in the crowd, 1..=8 (docs/multi-robot.md): each driven by its own instance of
    /// the policy, each drawn with its own colour, goal, trail and zones.
    #[arg(long, default_value_t = 1)]
    pub robots: usize,
}

fn parse_density(s: &str) -> Result<usize, String> {
    s.trim()
        .parse::<usize>()
        .map_err(|_| format!("'{s}' is not a pedestrian count; pass a whole number from 0 to 24"))
}

fn parse_seed(s: &str) -> Result<u64, String> {
    s.trim()
        .parse::<u64>()
        .map_err(|_| format!("'{s}' is not a seed; pass a whole number, 0 or larger"))
}

fn parse_index(s: &str) -> Result<usize, String> {
    s.trim()
        .parse::<usize>()
        .map_err(|_| format!("'{s}' is not an episode index; pass 0 or a larger whole number"))
}

fn parse_count(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(n) if n > 0 => Ok(n),
        _ => Err(format!(
            "'{s}' is not an episode count; pass 1 or a larger whole number"
        )),
    }
}

/// `throng inspect`.
#[derive(Args, Debug)]
pub struct InspectArgs {
    /// Policy to inspect (repeatable): `orca`, `sfm`, a checkpoint folder or an SB3 zip.
    #[arg(long = "policy", required = true)]
    pub policies: Vec<String>,
    /// The sweep: densities, seeds, episodes, scenario, observation ablations.
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// Failure selection and output.
    #[command(flatten)]
    pub triage: TriageArgs,
    /// Robots in each crowd, 1..=8 (docs/multi-robot.md): with K ≥ 2 the failed team episodes
    /// are recorded, each index row naming the robot that failed first.
    #[arg(long, default_value_t = 1)]
    pub robots: usize,
}

/// `throng bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// What to measure.
    #[arg(value_enum)]
    pub target: BenchTarget,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Seconds to measure each figure (after a short warm-up).
    #[arg(long, default_value_t = 2.0)]
    pub seconds: f64,
    /// Pedestrian counts to measure.
    #[arg(long, value_delimiter = ',', default_values_t = [11usize, 16, 21])]
    pub densities: Vec<usize>,
    /// Envs in the vectorised figure.
    #[arg(long, default_value_t = 64)]
    pub n_envs: usize,
    /// Updates for `bench train`.
    #[arg(long, default_value_t = 2)]
    pub updates: usize,
    /// burn device for `bench train`: flex or ndarray.
    #[arg(long, default_value = "flex")]
    pub device: String,
    /// Training configuration for `bench train`.
    #[arg(long, default_value = "assets/configs/pss_social.toml")]
    pub config: std::path::PathBuf,
    /// `bench train`: override the config's gradient implementation (fused or burn).
    #[arg(long)]
    pub learner: Option<String>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Robot counts for `bench robots`, each 1..=8.
    #[arg(long, value_delimiter = ',', default_values_t = [1usize, 2, 4, 8])]
    pub robots: Vec<usize>,
    /// `bench env`: a scenario file whose crowd is resized to each of `--densities` (default:
    /// the paper's random scenario).
    #[arg(long)]
    pub scenario: Option<String>,
    /// `bench replay`: the SFM crowd to compare with, a scenario file resized to the replay's N
    /// (default: the paper's random scenario, N ≤ 24).
    #[arg(long)]
    pub against: Option<String>,
}

/// `throng reproduce`.
#[derive(Args, Debug)]
pub struct ReproduceArgs {
    /// throng's models: `<dir>/<agent>/seed_<s>/`, each a checkpoint folder or a training run
    /// folder (its `best/`, else `final/`). Agents with no folder are left out, visibly.
    #[arg(long, default_value = "assets/policies")]
    pub models: std::path::PathBuf,
    /// Also evaluate the authors' checkpoints, laid out as in their repository
    /// (`runs_PSS_fix/<Agent>/seed_<s>/best_model.zip` + `best_vecnorm.pkl`, `runs_PSS_baseline_v0/…`).
    #[arg(long)]
    pub authors: Option<std::path::PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "results/reproduce")]
    pub out: std::path::PathBuf,
    /// Only these agents, comma-separated (pss_social, orca, sfm, sarl, ds_rnn, lstm_rl,
    /// baseline, pss_only); each must then have its models.
    #[arg(long)]
    pub agents: Option<String>,
    /// Pedestrian counts, comma-separated.
    #[arg(long, default_value = "11,13,15,17,19,21,23")]
    pub densities: String,
    /// Seeds: each learned agent's seed-s model on layout seed s; ORCA and SFM on every seed.
    #[arg(long, default_value = "9,10,42,123,456")]
    pub seeds: String,
    /// Episodes per cell.
    #[arg(long, default_value_t = 100)]
    pub episodes: usize,
    /// Print the training runs behind the models, one `throng train` command per line, and exit.
    #[arg(long)]
    pub plan: bool,
    /// With --plan: the folder the runs write to (then `--models <runs>` collects them).
    #[arg(long, default_value = "runs")]
    pub runs: std::path::PathBuf,
    /// With --plan: each run's transitions (`throng train --timesteps`), e.g. a few updates to
    /// try the plan out [default: each config's].
    #[arg(long, requires = "plan")]
    pub timesteps: Option<u64>,
    /// With --plan: each run's parallel envs (`throng train --n-envs`, DS-RNN's too)
    /// [default: each config's].
    #[arg(long, requires = "plan")]
    pub n_envs: Option<usize>,
    /// With --plan: write the job list `<runs>/jobs.txt` and the sbatch script
    /// `<runs>/train.sbatch` (a SLURM array, one task per run, requeued and resumed when
    /// preempted) into the new or empty folder --runs, instead of printing the plan.
    #[arg(long, requires = "plan")]
    pub slurm: bool,
    /// With --slurm: the partition (checked with `sinfo` where it runs) [default: the cluster's].
    #[arg(long, requires = "slurm")]
    pub partition: Option<String>,
    /// With --slurm: each task's time limit, [D-]HH:MM:SS, at least 00:10:00 [default: the
    /// partition's]; a task that reaches it stops, writes periodic/ and is requeued.
    #[arg(long, requires = "slurm")]
    pub time: Option<String>,
    /// With --slurm: CPUs per task (the training's threads).
    #[arg(long, requires = "slurm", default_value_t = 2)]
    pub cpus: usize,
    /// Check the job list of a `--plan --slurm` folder, line by line, and submit its sbatch
    /// script with one array task per line (`sbatch --array=1-<lines>`).
    #[arg(long, conflicts_with = "plan")]
    pub submit: Option<std::path::PathBuf>,
    /// burn device for learned policies: flex or ndarray.
    #[arg(long, default_value = "flex")]
    pub device: String,
}

/// Benchmarks.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum BenchTarget {
    /// The environment: one thread, then a VecEnv on all cores.
    Env,
    /// One policy's full paper sweep (6 densities × 5 seeds × 100 episodes) for ORCA and SFM.
    Eval,
    /// End-to-end PPO training with the paper's settings for a few updates.
    Train,
    /// Recording one 100-step ORCA episode at N = 21 against simulating it, its file size, and
    /// ORCA's paper sweep with its failures recorded (`inspect`) against the sweep alone.
    Record,
    /// A recorded crowd (`--scenario`, a `[crowd] replay` file) replayed against an SFM crowd of
    /// the same N (`--against`, default the paper's random scenario), one thread, in one run.
    Replay,
    /// The stratified bootstrap (50,000 resamples) at the sizes the reports use it, and the
    /// intervals of `throng eval`'s summary.md for a three-agent paper sweep.
    Stats,
    /// `throng realism` per model (cv, the paper's SFM and ORCA) on the test sets at hand: every
    /// prediction window and the whole-crowd distributions.
    Realism,
    /// Several robots in one crowd (docs/multi-robot.md): env-steps/s and robot-steps/s at each
    /// `--robots` K (default 1, 2, 4, 8) and `--densities` N, one thread, beside the
    /// single-robot env in the same run.
    Robots,
}
