//! `throng realism`: a pedestrian model scored against the ETH/UCY recordings; `throng
//! calibrate`: a model fitted to them, leaving one scene out (docs/realism.md).

use super::args::{CalibrateArgs, RealismArgs};
use super::output_dir::prepare_output;
use crate::eval::calibration::{self, Calibration, FitSpec};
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

fn check_positive(name: &str, v: f64) -> Result<(), RealismError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(RealismError::Input(format!(
            "{name} must be a positive number, got {v}"
        )))
    }
}

/// The predictor and its name in the results of `--model` and `--params`.
fn predictor(args: &RealismArgs) -> Result<(String, Predictor), RealismError> {
    if args.model == "cv" {
        if args.params.is_some() {
            return Err(RealismError::Input(
                "--params sets a model's parameters, and the constant-velocity model has none; drop --params or pass --model sfm|orca".into(),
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
    check_positive("--scale", args.data.scale)?;
    check_positive("--collision-distance", args.data.collision_distance)?;
    let (name, predictor) = predictor(&args)?;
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
    check_positive("--scale", args.data.scale)?;
    check_positive("--collision-distance", args.data.collision_distance)?;
    let model: PedestrianModel = args
        .model
        .parse()
        .map_err(|e: String| RealismError::Input(e))?;
    if args.generations == 0 || args.population < 2 || args.stride == 0 {
        return Err(RealismError::Input(
            "--generations and --stride must be at least 1, --population at least 2".into(),
        )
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
