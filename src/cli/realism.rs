//! `throng realism`: a pedestrian model scored against the ETH/UCY recordings; `throng
//! calibrate`: a model fitted to them, leaving one scene out (docs/realism.md).

use super::args::{CalibrateArgs, RealismArgs};
use super::output_dir::prepare_output;
use crate::eval::calibration::ablation::{ablate, ablation_csv, ablation_table};
use crate::eval::calibration::fit::Objective;
use crate::eval::calibration::{self, Calibration, FitSpec};
use crate::eval::output_files::write_text;
use crate::eval::realism::scenes::{TRAINING_FILES, is_test_scene};
use crate::eval::realism::{
    DataDirs, Predictor, RealismError, Scene, SceneResult, check_scene, load_scene,
    parse_scene_list, score_scene, write_results,
};
use crate::sim::crowd_params::{CrowdParams, load_crowd_params};
use crate::sim::pedestrian_model::PedestrianModel;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The data folders: the shipped UCY files, the BIWI folder of the flag or the environment.
fn data_dirs(biwi: Option<PathBuf>) -> DataDirs {
    let mut dirs = DataDirs::from_env(Path::new("."));
    if biwi.is_some() {
        dirs.biwi = biwi;
    }
    dirs
}

/// `v` within `[lo, hi]` (finite), else one line naming the flag, its range and the fix.
fn check_range(name: &str, v: f64, (lo, hi): (f64, f64), what: &str) -> Result<(), RealismError> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(RealismError::Input(format!(
            "{name} {v}: {what} must lie in [{lo}, {hi}]; pass a value in that range"
        )))
    }
}

/// Scene units per metre that keep every position finite (the paper's 0.5; 1 = metres).
pub const SCALE_RANGE: (f64, f64) = (0.01, 100.0);
/// A collision's centre distance, m.
pub const COLLISION_RANGE: (f64, f64) = (0.01, 5.0);
/// The largest `--generations`, `--population` and `--stride` (a run stays minutes to hours,
/// its population in memory).
pub const MAX_GENERATIONS: usize = 1000;
/// See [`MAX_GENERATIONS`].
pub const MAX_POPULATION: usize = 1024;
/// See [`MAX_GENERATIONS`].
pub const MAX_STRIDE: usize = 100_000;

fn check_data(d: &crate::cli::args::RealismDataArgs) -> Result<(), RealismError> {
    check_range("--scale", d.scale, SCALE_RANGE, "scene units per metre")?;
    check_range(
        "--collision-distance",
        d.collision_distance,
        COLLISION_RANGE,
        "the collision distance in metres",
    )
}

/// A `--ship-name`: a plain file stem (letters, digits, `_`, `-`, `.`, not starting with `.`),
/// not the name of one of the run's leave-one-out fits.
fn check_ship_name(name: &str, model: &str, scenes: &[String]) -> Result<(), RealismError> {
    let plain = !name.is_empty()
        && !name.starts_with('.')
        && name.len() <= 100
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
    if !plain {
        return Err(RealismError::Input(format!(
            "--ship-name {name:?}: a file stem of letters, digits, '_', '-' and '.' (not starting with '.'), written as <out>/<name>.toml; pass e.g. --ship-name ucy_{model}"
        )));
    }
    if let Some(s) = scenes
        .iter()
        .find(|s| name == format!("{model}_without_{s}"))
    {
        return Err(RealismError::Input(format!(
            "--ship-name {name}: the leave-one-out fit without {s} is written under that name; pick another"
        )));
    }
    Ok(())
}

/// The predictor and its name in the results of `--model` and `--params`.
fn predictor(args: &RealismArgs) -> Result<(String, Predictor), RealismError> {
    if args.model == "cv" {
        if args.params.is_some() {
            return Err(RealismError::Input(
                "--params sets a model's parameters, and the constant-velocity model has none; drop --params or pass --model sfm|orca|ttc".into(),
            ));
        }
        return Ok(("cv".into(), Predictor::ConstantVelocity));
    }
    let model: PedestrianModel = args.model.parse().map_err(|e: String| {
        RealismError::Input(format!("{}; or 'cv' for the constant-velocity model", e))
    })?;
    let (name, params) = match &args.params {
        Some(path) => {
            let p = load_crowd_params(path)?;
            if p.model() != model {
                return Err(RealismError::Input(format!(
                    "{}: holds {:?} parameters but --model is {}; pass the matching --model",
                    path.display(),
                    p.model(),
                    args.model
                )));
            }
            let stem = path
                .file_stem()
                .map_or(args.model.clone(), |s| s.to_string_lossy().into_owned());
            (stem, p)
        }
        None => (args.model.clone(), CrowdParams::paper(model)),
    };
    Ok((
        name,
        Predictor::Model {
            params,
            scale: args.data.scale,
        },
    ))
}

/// Runs `throng realism`.
///
/// # Errors
/// A bad flag, a missing or altered data file, an unwritable output folder.
pub fn run(args: RealismArgs) -> anyhow::Result<()> {
    check_data(&args.data)?;
    let (name, predictor) = predictor(&args)?;
    if args.ablate && (args.params.is_none() || args.no_distributions) {
        return Err(RealismError::Input(
            "--ablate sets each parameter of a fitted set back to its default and scores every metric; pass --params FILE and leave out --no-distributions".into(),
        )
        .into());
    }
    let names = parse_scene_list(&args.scenes)?;
    let dirs = data_dirs(args.data.biwi_dir.clone());
    let scenes = names
        .iter()
        .map(|n| load_scene(n, &dirs))
        .collect::<Result<Vec<Scene>, _>>()?;
    scenes.iter().try_for_each(check_scene)?;
    prepare_output(&args.out)?;
    let started = Instant::now();
    let mut results: Vec<SceneResult> = Vec::new();
    for scene in &scenes {
        let r = score_scene(
            scene,
            &name,
            &predictor,
            args.data.collision_distance,
            !args.no_distributions,
        );
        eprintln!(
            "{name} {}: ADE {:.3} m, FDE {:.3} m over {} windows ({:.1} s horizon)",
            r.scene,
            r.prediction.ade,
            r.prediction.fde,
            r.prediction.windows,
            r.horizon_s()
        );
        results.push(r);
    }
    write_results(&args.out, &results, args.plot)?;
    if args.ablate
        && let Predictor::Model { params, scale } = &predictor
    {
        let rows = ablate(&scenes, params, *scale, args.data.collision_distance);
        write_text(&args.out.join("ablation.csv"), &ablation_csv(&name, &rows))?;
        write_text(&args.out.join("ablation.md"), &ablation_table(&name, &rows))?;
    }
    print!("{}", crate::eval::realism::report::summary_table(&results));
    eprintln!(
        "{} scenes in {:.1} s; wrote {}",
        results.len(),
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(())
}

/// Runs `throng calibrate`.
///
/// # Errors
/// A bad flag, fewer than two scenes, a missing or altered data file, an unwritable output.
pub fn calibrate(args: CalibrateArgs) -> anyhow::Result<()> {
    check_data(&args.data)?;
    let model: PedestrianModel = args
        .model
        .parse()
        .map_err(|e: String| RealismError::Input(e))?;
    if !(1..=MAX_GENERATIONS).contains(&args.generations)
        || !(2..=MAX_POPULATION).contains(&args.population)
        || !(1..=MAX_STRIDE).contains(&args.stride)
    {
        return Err(RealismError::Input(format!(
            "--generations {}, --population {}, --stride {}: pass --generations 1..={MAX_GENERATIONS}, --population 2..={MAX_POPULATION}, --stride 1..={MAX_STRIDE}",
            args.generations, args.population, args.stride
        ))
        .into());
    }
    let names = parse_scene_list(&args.scenes)?;
    if names.len() < 2 {
        return Err(RealismError::Input(
            "leave-one-scene-out needs at least two scenes in --scenes".into(),
        )
        .into());
    }
    let ship_names = if args.ship_on.is_empty() {
        Vec::new()
    } else {
        parse_scene_list(&args.ship_on)?
    };
    let objective: Objective = args.objective.parse().map_err(RealismError::Input)?;
    if !args.fit_on_test_scenes
        && let Some(t) = names.iter().chain(&ship_names).find(|n| is_test_scene(n))
    {
        return Err(RealismError::Input(format!(
            "scene {t} is a test scene (biwi_eth, biwi_hotel, crowds_zara01, crowds_zara02, students003 and the sets holding them), which no fit may see; fit on {} (--scenes train), or pass --fit-on-test-scenes to regenerate the first pass's in-sample sets",
            TRAINING_FILES.join(", ")
        ))
        .into());
    }
    if let Some(n) = &args.ship_name {
        check_ship_name(n, &args.model, &names)?;
    }
    let dirs = data_dirs(args.data.biwi_dir.clone());
    let mut all: Vec<String> = names.clone();
    all.extend(ship_names.iter().filter(|n| !names.contains(n)).cloned());
    let loaded = all
        .iter()
        .map(|n| load_scene(n, &dirs))
        .collect::<Result<Vec<Scene>, _>>()?;
    loaded.iter().try_for_each(check_scene)?;
    prepare_output(&args.out)?;
    let spec = FitSpec {
        generations: args.generations,
        population: args.population,
        stride: args.stride,
        collision_m: args.data.collision_distance,
        objective,
        ..FitSpec::standard(model, args.seed, args.data.scale)
    };
    let scenes: Vec<Scene> = loaded
        .iter()
        .filter(|s| names.contains(&s.name))
        .cloned()
        .collect();
    let ship: Vec<&Scene> = loaded
        .iter()
        .filter(|s| ship_names.contains(&s.name))
        .collect();
    let table = calibration::calibrate(&Calibration {
        model_name: &args.model,
        spec,
        scenes: &scenes,
        ship: &ship,
        ship_name: args.ship_name.as_deref(),
        out: &args.out,
    })?;
    print!("{table}");
    Ok(())
}
