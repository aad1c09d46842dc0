//! `throng._native`: the Rust side of the Python package `throng`. The Python classes in
//! `throng/__init__.py` wrap these with the Gymnasium and SB3 interfaces; this module only
//! converts arguments, checks them, and calls `throng`'s public env API.

mod arrays;
mod config;
mod info;

use arrays::{Numpy, read_actions};
use config::{EnvArgs, env_config, single_scenario, vec_configs};
use info::{EpisodeStats, Rewards, info_template, step_info};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use throng::env::{CrowdEnv, EnvConfig, VecEnv};
use throng::obs::OBS_DIM;
use throng::reward::beta3;

/// Gymnasium's `(obs, reward, terminated, truncated, info)`.
type GymStep<'py> = (Bound<'py, PyAny>, f64, bool, bool, Bound<'py, PyDict>);
/// SB3's `(obs, rewards, dones, infos)`.
type VecStepOut<'py> = (
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyList>,
);

/// Reset info of the authors' env.
fn reset_info<'py>(
    py: Python<'py>,
    cfg: &EnvConfig,
    active: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("scenario", cfg.scenario.name())?;
    d.set_item("active_npc_count", active)?;
    Ok(d)
}

/// One environment without auto-reset (the Gymnasium env).
#[pyclass(module = "throng._native", name = "CrowdEnv")]
struct NativeCrowdEnv {
    env: CrowdEnv,
    /// Steps since construction: β3's progress, as a one-env `PSSSocialGlobalVecWrapper`.
    total_steps: u64,
    stats: EpisodeStats,
    action: [[f32; 5]; 1],
    np: Numpy,
    info: Py<PyDict>,
}

#[pymethods]
impl NativeCrowdEnv {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (num_npcs, scenario, rng, k_cap, sort, reward, max_steps, density, pedestrians, seed))]
    fn new(
        py: Python<'_>,
        num_npcs: usize,
        scenario: &str,
        rng: String,
        k_cap: usize,
        sort: bool,
        reward: String,
        max_steps: u32,
        density: Option<(usize, usize)>,
        pedestrians: String,
        seed: u64,
    ) -> PyResult<Self> {
        let args = EnvArgs {
            num_npcs,
            rng,
            k_cap,
            sort,
            reward,
            max_steps,
            density,
            pedestrians,
        };
        let cfg = env_config(&args, single_scenario(scenario)?)?;
        let env = CrowdEnv::new(cfg, seed).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Self {
            env,
            total_steps: 0,
            stats: EpisodeStats::default(),
            action: [[0.0; 5]],
            np: Numpy::new(py)?,
            info: info_template(py)?,
        })
    }

    /// `(obs, info)`; `seed` reseeds the layout stream, `None` continues it.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
        let obs = self.env.reset(seed);
        self.stats = EpisodeStats::default();
        Ok((
            self.np.obs(py, &obs)?,
            reset_info(py, self.env.config(), self.env.active_count())?,
        ))
    }

    /// `(obs, reward, terminated, truncated, info)` for a float32 action of shape (5,).
    fn step<'py>(&mut self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<GymStep<'py>> {
        read_actions(py, action, &[5], &mut self.action)?;
        let step = self.env.step(&self.action[0]);
        self.total_steps += 1;
        self.stats.update(&step.info, &step.reward);
        let cfg = &self.env.config().reward;
        let r = Rewards {
            terms: &step.reward,
            beta3: beta3(&cfg.beta3, self.total_steps),
            collision_penalty: cfg.collision_penalty,
        };
        let reward = step.reward.training(r.beta3, r.collision_penalty);
        let end = step.done().then_some(&self.stats);
        let info = step_info(py, self.info.bind(py), &step.info, &r, step.truncated, end)?;
        Ok((
            self.np.obs(py, &step.obs)?,
            reward,
            step.terminated,
            step.truncated,
            info,
        ))
    }

    /// Steps taken since construction (β3 runs on it).
    #[getter]
    fn total_steps(&self) -> u64 {
        self.total_steps
    }

    #[setter]
    fn set_total_steps(&mut self, steps: u64) {
        self.total_steps = steps;
    }

    /// Active pedestrians this episode.
    #[getter]
    fn active_npc_count(&self) -> usize {
        self.env.active_count()
    }

    /// Positions of the robot (row 0) and every pedestrian slot, m: `list[(x, y)]`.
    fn positions(&self) -> Vec<(f32, f32)> {
        self.env.state().pos.iter().map(|p| (p.x, p.y)).collect()
    }

    /// Goals, same order as `positions`.
    fn goals(&self) -> Vec<(f32, f32)> {
        self.env.state().goal.iter().map(|p| (p.x, p.y)).collect()
    }
}

/// `n` environments stepped in parallel with SB3's auto-reset (the SB3 VecEnv).
#[pyclass(module = "throng._native", name = "VecEnv")]
struct NativeVecEnv {
    venv: VecEnv,
    configs: Vec<EnvConfig>,
    pool: rayon::ThreadPool,
    stats: Vec<EpisodeStats>,
    actions: Vec<[f32; 5]>,
    np: Numpy,
    info: Py<PyDict>,
}

#[pymethods]
impl NativeVecEnv {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (n_envs, num_npcs, scenario, rng, k_cap, sort, reward, max_steps, density, pedestrians, seed, threads))]
    fn new(
        py: Python<'_>,
        n_envs: usize,
        num_npcs: usize,
        scenario: &str,
        rng: String,
        k_cap: usize,
        sort: bool,
        reward: String,
        max_steps: u32,
        density: Option<(usize, usize)>,
        pedestrians: String,
        seed: u64,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        let args = EnvArgs {
            num_npcs,
            rng,
            k_cap,
            sort,
            reward,
            max_steps,
            density,
            pedestrians,
        };
        let configs = vec_configs(&args, scenario, n_envs)?;
        let venv =
            VecEnv::new(configs.clone(), seed).map_err(|e| PyValueError::new_err(e.to_string()))?;
        if threads == Some(0) {
            return Err(PyValueError::new_err(
                "threads must be at least 1 (or None for one per core)",
            ));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.unwrap_or(0))
            .build()
            .map_err(|e| PyValueError::new_err(format!("cannot start {threads:?} threads: {e}")))?;
        Ok(Self {
            venv,
            configs,
            pool,
            stats: vec![EpisodeStats::default(); n_envs],
            actions: vec![[0.0; 5]; n_envs],
            np: Numpy::new(py)?,
            info: info_template(py)?,
        })
    }

    /// Rebuilds every env with layout seed `seed + 1000·i` (`run_social.make_env_fn`'s stride).
    fn reseed(&mut self, seed: u64) -> PyResult<()> {
        self.venv = VecEnv::new(self.configs.clone(), seed)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(())
    }

    /// `(obs (n, 115), reset_infos)`; resets β3's step count as the authors' `reset` does.
    fn reset<'py>(&mut self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyList>)> {
        let Self { venv, pool, .. } = self;
        py.detach(|| pool.install(|| venv.reset()));
        self.stats.fill(EpisodeStats::default());
        let obs = self.venv.observations();
        let infos = self
            .venv
            .envs()
            .iter()
            .map(|e| reset_info(py, e.config(), e.active_count()))
            .collect::<PyResult<Vec<_>>>()?;
        Ok((
            self.np
                .f32_array(py, &[obs.len(), OBS_DIM], obs.as_flattened())?,
            PyList::new(py, infos)?,
        ))
    }

    /// `(obs (n, 115) float32, rewards (n,) float32, dones (n,) bool, infos)`; done envs are
    /// already reset, their last observation in `infos[i]["terminal_observation"]`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<VecStepOut<'py>> {
        let n = self.actions.len();
        read_actions(py, actions, &[n, 5], &mut self.actions)?;
        let Self {
            venv,
            pool,
            actions,
            ..
        } = self;
        // The GIL is released while Rust steps: other Python threads run meanwhile.
        let out = py.detach(|| pool.install(|| venv.step(actions)));
        let mut dones = Vec::with_capacity(n);
        let mut infos = Vec::with_capacity(n);
        let template = self.info.bind(py);
        for i in 0..n {
            let done = out.terminated[i] || out.truncated[i];
            let penalty = self.configs[i].reward.collision_penalty;
            self.stats[i].update(&out.infos[i], &out.terms[i]);
            let r = Rewards {
                terms: &out.terms[i],
                beta3: out.beta3,
                collision_penalty: penalty,
            };
            let end = done.then_some(&self.stats[i]);
            let info = step_info(py, template, &out.infos[i], &r, out.truncated[i], end)?;
            if let Some(last) = &out.terminal_obs[i] {
                info.set_item("terminal_observation", self.np.obs(py, last)?)?;
                self.stats[i] = EpisodeStats::default();
            }
            dones.push(done);
            infos.push(info);
        }
        let rewards: Vec<f32> = out.rewards.iter().map(|&r| r as f32).collect();
        Ok((
            self.np
                .f32_array(py, &[n, OBS_DIM], out.obs.as_flattened())?,
            self.np.f32_array(py, &[n], &rewards)?,
            self.np.bool_array(py, &dones)?,
            PyList::new(py, infos)?,
        ))
    }

    /// Global transition count (β3 runs on it).
    #[getter]
    fn total_steps(&self) -> u64 {
        self.venv.total_steps()
    }

    #[setter]
    fn set_total_steps(&mut self, steps: u64) {
        self.venv.set_total_steps(steps);
    }

    /// Worker threads stepping the envs.
    #[getter]
    fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Per env: active pedestrians this episode.
    fn active_npc_counts(&self) -> Vec<usize> {
        self.venv
            .envs()
            .iter()
            .map(CrowdEnv::active_count)
            .collect()
    }

    /// Per env: its scenario's name.
    fn scenarios(&self) -> Vec<&'static str> {
        self.configs.iter().map(|c| c.scenario.name()).collect()
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativeCrowdEnv>()?;
    m.add_class::<NativeVecEnv>()?;
    m.add("OBS_DIM", OBS_DIM)?;
    m.add("MAX_NPCS", throng::sim::scenarios::MAX_PEDESTRIANS)?;
    Ok(())
}
