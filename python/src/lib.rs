//! `throng._native`: the Rust side of the Python package `throng`. The Python classes in
//! `throng/__init__.py` wrap these with the Gymnasium and SB3 interfaces; this module only
//! converts arguments, checks them, and calls `throng`'s public env API.

mod arrays;
mod config;
mod info;
mod multi;

use arrays::{Numpy, read_actions};
use config::{EnvArgs, single_config, vec_configs};
use info::{EnvInfo, InfoTemplates, reset_info};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use throng::env::{CrowdEnv, EnvConfig, EnvError, VecEnv};
use throng::obs::OBS_DIM;
use throng::reward::beta3;
use throng::sim::obstacles::ObstacleShape;
use throng::sim::pedestrian_model::PedestrianModel;

/// Gymnasium's `(obs, reward, terminated, truncated, info)`.
type GymStep<'py> = (Bound<'py, PyAny>, f64, bool, bool, Bound<'py, PyDict>);
/// SB3's `(obs, rewards, dones, infos)`.
type VecStepOut<'py> = (
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyList>,
);

fn env_error(e: EnvError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// What the Python layer reports per env (`get_attr`): the options as the env runs them.
fn env_attrs<'py>(py: Python<'py>, cfg: &EnvConfig) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    // NOTE: a file's path as given round-trips into `scenario=`; reset infos carry its name.
    let scenario = cfg.file.as_ref().map_or_else(
        || cfg.scenario.name().to_string(),
        |f| f.path.display().to_string(),
    );
    d.set_item("scenario", scenario)?;
    d.set_item("num_npcs", cfg.n_slots)?;
    d.set_item("density", cfg.density)?;
    d.set_item("max_steps", cfg.max_steps)?;
    let pedestrians = match cfg.pedestrians {
        PedestrianModel::Sfm => "sfm",
        PedestrianModel::Orca => "orca",
        PedestrianModel::Ttc => "ttc",
    };
    d.set_item("pedestrians", pedestrians)?;
    // `(rays, range)`: the observation space's bounds for the values after the 115.
    d.set_item("lidar", cfg.obs.lidar.map(|l| (l.rays, l.range)))?;
    // the base state (cos θ, sin θ, v, ω) follows the 115 values unless it is "holonomic"
    d.set_item("kinematics", cfg.kinematics.kind().name())?;
    d.set_item("obs_frame", cfg.obs.frame.name())?;
    Ok(d)
}

/// One environment without auto-reset (the Gymnasium env).
#[pyclass(module = "throng._native", name = "CrowdEnv")]
struct NativeCrowdEnv {
    env: CrowdEnv,
    /// Steps since construction: β3's progress, as a one-env `PSSSocialGlobalVecWrapper`.
    total_steps: u64,
    info: EnvInfo,
    templates: InfoTemplates,
    action: [[f32; 5]; 1],
    np: Numpy,
}

#[pymethods]
impl NativeCrowdEnv {
    /// `args`: the options dict of `throng.CrowdEnv` (see `config::EnvArgs`).
    #[new]
    fn new(py: Python<'_>, args: EnvArgs, seed: u64) -> PyResult<Self> {
        let cfg = single_config(&args)?;
        Ok(Self {
            info: EnvInfo::new(&cfg),
            env: CrowdEnv::new(cfg, seed).map_err(env_error)?,
            total_steps: 0,
            templates: InfoTemplates::new(py)?,
            action: [[0.0; 5]],
            np: Numpy::new(py)?,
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
        self.info.restart();
        Ok((
            self.np.obs(py, &obs, &self.env.appended())?,
            reset_info(py, self.env.config(), self.env.active_count())?,
        ))
    }

    /// `(obs, reward, terminated, truncated, info)` for a float32 action of shape (5,).
    fn step<'py>(&mut self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<GymStep<'py>> {
        read_actions(py, action, &[5], &mut self.action)?;
        let step = self.env.step(&self.action[0]);
        self.total_steps += 1;
        let cfg = &self.env.config().reward;
        let b3 = beta3(&cfg.beta3, self.total_steps);
        let reward = step.reward.training(b3, cfg.collision_penalty);
        let info = self.info.step(
            py,
            &self.templates,
            &step.info,
            &step.reward,
            b3,
            step.truncated,
        )?;
        Ok((
            self.np.obs(py, &step.obs, &self.env.appended())?,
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

    /// The options as this env runs them (a scenario file's own crowd, steps and model).
    fn attrs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        env_attrs(py, self.env.config())
    }

    /// Positions of the robot (row 0) and every pedestrian slot, m: `list[(x, y)]`.
    fn positions(&self) -> Vec<(f32, f32)> {
        self.env.state().pos.iter().map(|p| (p.x, p.y)).collect()
    }

    /// Goals, same order as `positions`.
    fn goals(&self) -> Vec<(f32, f32)> {
        self.env.state().goal.iter().map(|p| (p.x, p.y)).collect()
    }

    /// A file scenario's static obstacles in file order, then its walls: one dict each, the
    /// shape as the file writes it (`kind` "circle" | "box" | "polyline"), m and rad.
    fn obstacles<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.env
            .obstacles()
            .iter()
            .map(|o| obstacle_dict(py, &o.shape))
            .collect()
    }
}

/// `(x, y)` of a glam vector.
fn xy(v: impl Into<[f32; 2]>) -> (f32, f32) {
    let [x, y] = v.into();
    (x, y)
}

fn obstacle_dict<'py>(py: Python<'py>, shape: &ObstacleShape) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match shape {
        ObstacleShape::Circle { center, radius } => {
            d.set_item("kind", "circle")?;
            d.set_item("center", xy(*center))?;
            d.set_item("radius", radius)?;
        }
        ObstacleShape::Box {
            center,
            half_extents,
            angle,
        } => {
            d.set_item("kind", "box")?;
            d.set_item("center", xy(*center))?;
            d.set_item("half_extents", xy(*half_extents))?;
            d.set_item("angle", angle)?;
        }
        ObstacleShape::Polyline { points, closed } => {
            d.set_item("kind", "polyline")?;
            d.set_item("points", points.iter().map(|p| xy(*p)).collect::<Vec<_>>())?;
            d.set_item("closed", closed)?;
        }
    }
    Ok(d)
}

/// `n` environments stepped in parallel with SB3's auto-reset (the SB3 VecEnv).
#[pyclass(module = "throng._native", name = "VecEnv")]
struct NativeVecEnv {
    venv: VecEnv,
    configs: Vec<EnvConfig>,
    pool: rayon::ThreadPool,
    infos: Vec<EnvInfo>,
    templates: InfoTemplates,
    actions: Vec<[f32; 5]>,
    /// Values after the 115 of every env (base state, lidar rays; the configs checked they
    /// agree); 0 for the reference's robot without a lidar.
    appended: usize,
    np: Numpy,
}

#[pymethods]
impl NativeVecEnv {
    /// `args`: the options dict of `throng.VecEnv` (see `config::EnvArgs`).
    #[new]
    #[pyo3(signature = (n_envs, args, seed, threads))]
    fn new(
        py: Python<'_>,
        n_envs: usize,
        args: EnvArgs,
        seed: u64,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        let configs = vec_configs(&args, n_envs)?;
        let venv = VecEnv::new(configs.clone(), seed).map_err(env_error)?;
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
            infos: configs.iter().map(EnvInfo::new).collect(),
            appended: configs[0].obs_dim() - OBS_DIM,
            configs,
            pool,
            templates: InfoTemplates::new(py)?,
            actions: vec![[0.0; 5]; n_envs],
            np: Numpy::new(py)?,
        })
    }

    /// Rebuilds every env with layout seed `seed + 1000·i` (`run_social.make_env_fn`'s stride).
    fn reseed(&mut self, seed: u64) -> PyResult<()> {
        self.venv = VecEnv::new(self.configs.clone(), seed).map_err(env_error)?;
        Ok(())
    }

    /// `(obs (n, obs_dim), reset_infos)`; resets β3's step count as the authors' `reset` does.
    fn reset<'py>(&mut self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyList>)> {
        let Self { venv, pool, .. } = self;
        py.detach(|| pool.install(|| venv.reset()));
        self.infos.iter_mut().for_each(EnvInfo::restart);
        let envs = self.venv.envs();
        let infos = envs
            .iter()
            .map(|e| reset_info(py, e.config(), e.active_count()))
            .collect::<PyResult<Vec<_>>>()?;
        Ok((
            self.np
                .obs_rows(py, self.venv.observations(), self.appended, |i| {
                    &self.venv.appended()[i]
                })?,
            PyList::new(py, infos)?,
        ))
    }

    /// `(obs (n, obs_dim) float32, rewards (n,) float32, dones (n,) bool, infos)`; done envs
    /// are already reset, their last observation in `infos[i]["terminal_observation"]`.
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
        for i in 0..n {
            let info = self.infos[i].step(
                py,
                &self.templates,
                &out.infos[i],
                &out.terms[i],
                out.beta3,
                out.truncated[i],
            )?;
            if let Some(last) = &out.terminal_obs[i] {
                let obs = self.np.obs(py, last, &out.terminal_appended[i])?;
                info.set_item("terminal_observation", obs)?;
            }
            dones.push(out.terminated[i] || out.truncated[i]);
            infos.push(info);
        }
        let rewards: Vec<f32> = out.rewards.iter().map(|&r| r as f32).collect();
        Ok((
            self.np
                .obs_rows(py, &out.obs, self.appended, |i| &out.appended[i])?,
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

    /// Per env: the options as it runs them (see `CrowdEnv.attrs`).
    fn attrs<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.configs.iter().map(|c| env_attrs(py, c)).collect()
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativeCrowdEnv>()?;
    m.add_class::<NativeVecEnv>()?;
    m.add_class::<multi::NativeMultiEnv>()?;
    m.add("OBS_DIM", OBS_DIM)?;
    m.add("MAX_ROBOTS", throng::sim::fleet::MAX_ROBOTS)?;
    m.add("MAX_NPCS", throng::sim::builtin_scenarios::MAX_PEDESTRIANS)?;
    Ok(())
}
