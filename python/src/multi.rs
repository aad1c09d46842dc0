//! The native side of `throng.ParallelEnv`: K robots in one crowd ([`MultiCrowdEnv`]), each
//! robot's step as the Gymnasium env's, plus its robot contacts.

use crate::arrays::{Numpy, read_actions};
use crate::config::{EnvArgs, single_config};
use crate::env_error;
use crate::info::{EnvInfo, InfoTemplates, reset_info};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use throng::env::MultiCrowdEnv;
use throng::reward::beta3;

/// One robot's `(index, obs, reward, terminated, truncated, info)`.
type RobotOut<'py> = (
    usize,
    Bound<'py, PyAny>,
    f64,
    bool,
    bool,
    Bound<'py, PyDict>,
);

/// K robots in one crowd, without auto-reset.
#[pyclass(module = "throng._native", name = "MultiEnv")]
pub struct NativeMultiEnv {
    env: MultiCrowdEnv,
    /// Robot transitions since construction: β3's progress (every robot's step a sample).
    total_steps: u64,
    infos: Vec<EnvInfo>,
    templates: InfoTemplates,
    action: [[f32; 5]; 1],
    np: Numpy,
}

#[pymethods]
impl NativeMultiEnv {
    /// `args`: the options dict of `throng.ParallelEnv` (see `config::EnvArgs`).
    #[new]
    fn new(py: Python<'_>, args: EnvArgs, robots: usize, seed: u64) -> PyResult<Self> {
        let cfg = single_config(&args)?;
        let infos = vec![EnvInfo::new(&cfg); robots.max(1)];
        Ok(Self {
            env: MultiCrowdEnv::new(cfg, robots, seed).map_err(env_error)?,
            total_steps: 0,
            infos,
            templates: InfoTemplates::new(py)?,
            action: [[0.0; 5]],
            np: Numpy::new(py)?,
        })
    }

    /// Every robot's first observation, by robot, and the reset info.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Vec<Bound<'py, PyAny>>, Bound<'py, PyDict>)> {
        let obs = self.env.reset(seed);
        self.infos.iter_mut().for_each(EnvInfo::restart);
        let appended = self.appended();
        let obs = obs
            .iter()
            .map(|o| self.np.obs(py, o, &appended))
            .collect::<PyResult<Vec<_>>>()?;
        let single = self.env.single();
        Ok((obs, reset_info(py, single.config(), single.active_count())?))
    }

    /// Steps with `(robot, float32 action of shape (5,))` pairs, one for each robot still in
    /// the episode; returns one tuple per robot that acted.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: Vec<(usize, Bound<'py, PyAny>)>,
    ) -> PyResult<Vec<RobotOut<'py>>> {
        let mut read = Vec::with_capacity(actions.len());
        for (robot, a) in &actions {
            read_actions(py, a, &[5], &mut self.action)?;
            read.push((*robot, self.action[0]));
        }
        let step = self.env.step(&read).map_err(env_error)?;
        let appended = self.appended();
        let cfg = self.env.config().reward.clone();
        let mut out = Vec::with_capacity(step.robots.len());
        for r in &step.robots {
            self.total_steps += 1;
            let b3 = beta3(&cfg.beta3, self.total_steps);
            let reward = r.step.reward.training(b3, cfg.collision_penalty);
            let info = self.infos[r.robot].step(
                py,
                &self.templates,
                &r.step.info,
                &r.step.reward,
                b3,
                r.step.truncated,
            )?;
            info.set_item(intern!(py, "robot_collisions"), r.robot_collisions)?;
            info.set_item(
                intern!(py, "episode_robot_collisions"),
                r.episode_robot_collisions,
            )?;
            info.set_item(
                intern!(py, "min_dist_to_robot"),
                f64::from(r.min_robot_dist),
            )?;
            out.push((
                r.robot,
                self.np.obs(py, &r.step.obs, &appended)?,
                reward,
                r.step.terminated,
                r.step.truncated,
                info,
            ));
        }
        Ok(out)
    }

    /// K.
    #[getter]
    fn robots(&self) -> usize {
        self.env.robots()
    }

    /// Robot transitions since construction (β3 runs on it).
    #[getter]
    fn total_steps(&self) -> u64 {
        self.total_steps
    }

    /// Per robot: position and goal, m (`[(px, py, gx, gy)]`).
    fn bodies(&self) -> Vec<(f32, f32, f32, f32)> {
        (0..self.env.robots())
            .map(|k| {
                let b = self.env.body(k);
                (b.pos.x, b.pos.y, b.goal.x, b.goal.y)
            })
            .collect()
    }

    /// The options as this env runs them (see `CrowdEnv.attrs`).
    fn attrs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        crate::env_attrs(py, self.env.config())
    }
}

impl NativeMultiEnv {
    /// Values after the 115 (one robot's base state and lidar; none for several robots).
    fn appended(&self) -> Vec<f32> {
        match self.env.robots() {
            1 => self.env.single().appended(),
            _ => Vec::new(),
        }
    }
}
