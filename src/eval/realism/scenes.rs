//! The five test sets of the ETH/UCY prediction benchmark (Pellegrini et al. 2009; Lerner et al.
//! 2007) as the field splits them (sgan, Trajectron++): ETH = `biwi_eth`, Hotel = `biwi_hotel`,
//! Univ = `students001` + `students003`, Zara1 = `crowds_zara01`, Zara2 = `crowds_zara02`. The UCY
//! files ship in `assets/recorded_crowds/ucy/`; the BIWI files are read from a folder the user
//! gives (checked by SHA-256, see `assets/recorded_crowds/README.md`).

use super::error::RealismError;
use crate::sim::recorded_crowds::{Recording, load_recording};
use std::path::{Path, PathBuf};

/// The test sets, by name, with their files.
pub const SCENES: [(&str, &[&str]); 5] = [
    ("eth", &["biwi_eth.txt"]),
    ("hotel", &["biwi_hotel.txt"]),
    ("univ", &["students001.txt", "students003.txt"]),
    ("zara1", &["crowds_zara01.txt"]),
    ("zara2", &["crowds_zara02.txt"]),
];

/// Every recording as a scene of its own, named by its file stem.
pub const FILE_SCENES: [&str; 8] = [
    "biwi_eth",
    "biwi_hotel",
    "students001",
    "students003",
    "crowds_zara01",
    "crowds_zara02",
    "crowds_zara03",
    "uni_examples",
];

/// The five standard test scenes, one recording each (`--scenes test`): for scoring only,
/// never fitted, selected or tuned on (docs/realism.md §4).
pub const TEST_FILES: [&str; 5] = [
    "biwi_eth",
    "biwi_hotel",
    "crowds_zara01",
    "crowds_zara02",
    "students003",
];

/// The training recordings (`--scenes train`): the only ones a fit may see.
pub const TRAINING_FILES: [&str; 3] = ["students001", "crowds_zara03", "uni_examples"];

/// The files of a scene name: a test set of [`SCENES`] or one recording of [`FILE_SCENES`].
pub fn scene_files(name: &str) -> Option<Vec<String>> {
    if let Some((_, files)) = SCENES.iter().find(|s| s.0 == name) {
        return Some(files.iter().map(|f| (*f).to_string()).collect());
    }
    FILE_SCENES
        .contains(&name)
        .then(|| vec![format!("{name}.txt")])
}

/// Whether a scene holds any recording of the five test scenes (the field's test sets and
/// their files: `students001` is in `univ`).
pub fn is_test_scene(name: &str) -> bool {
    SCENES.iter().any(|s| s.0 == name) || TEST_FILES.contains(&name)
}

/// One test set: its name and its recordings.
#[derive(Clone, Debug)]
pub struct Scene {
    /// `eth`, `hotel`, `univ`, `zara1`, `zara2` or a file stem of [`FILE_SCENES`].
    pub name: String,
    /// Its recordings (two for Univ).
    pub recordings: Vec<Recording>,
}

/// Where the data files are: the shipped UCY folder and the user's BIWI folder, if any.
#[derive(Clone, Debug)]
pub struct DataDirs {
    /// The UCY files (default `assets/recorded_crowds/ucy`).
    pub ucy: PathBuf,
    /// The BIWI files (`--biwi-dir` or `THRONG_BIWI_DIR`).
    pub biwi: Option<PathBuf>,
}

impl DataDirs {
    /// The shipped UCY folder under `root` and the BIWI folder of `THRONG_BIWI_DIR`.
    pub fn from_env(root: &Path) -> Self {
        Self {
            ucy: root.join("assets/recorded_crowds/ucy"),
            biwi: std::env::var_os("THRONG_BIWI_DIR").map(PathBuf::from),
        }
    }
}

/// Whether a scene's files are BIWI ones (not shipped).
pub fn needs_biwi(name: &str) -> bool {
    matches!(name, "eth" | "hotel" | "biwi_eth" | "biwi_hotel")
}

/// The names `--scenes` knows, for an error line.
fn known_names() -> String {
    format!(
        "{}, {}, all (the five test sets), test ({}) or train ({})",
        SCENES.map(|s| s.0).join(", "),
        FILE_SCENES.join(", "),
        TEST_FILES.join(", "),
        TRAINING_FILES.join(", ")
    )
}

/// The scene names of a comma list: `all` = the five test sets (eth, hotel, univ, zara1,
/// zara2), `test` = their five test recordings one scene each, `train` = the three training
/// recordings; a file stem names one recording.
///
/// # Errors
/// An unknown name, a name given twice, or an empty list.
pub fn parse_scene_list(list: &[String]) -> Result<Vec<String>, RealismError> {
    let mut out: Vec<String> = Vec::new();
    for s in list {
        let s = s.trim();
        let add: Vec<String> = match s {
            "all" => SCENES.iter().map(|x| x.0.to_string()).collect(),
            "test" => TEST_FILES.iter().map(|x| (*x).to_string()).collect(),
            "train" => TRAINING_FILES.iter().map(|x| (*x).to_string()).collect(),
            _ if scene_files(s).is_some() => vec![s.to_string()],
            _ => {
                return Err(RealismError::Input(format!(
                    "unknown scene '{}'; use {}",
                    s.escape_debug(),
                    known_names()
                )));
            }
        };
        // a repeated scene would be held out and fitted on at once, or counted twice
        for a in add {
            if out.contains(&a) {
                return Err(RealismError::Input(format!(
                    "scene {a} is named twice in the scene list; name each scene once"
                )));
            }
            out.push(a);
        }
    }
    if out.is_empty() {
        return Err(RealismError::Input(format!(
            "the scene list is empty; pass e.g. --scenes {}",
            SCENES.map(|s| s.0).join(",")
        )));
    }
    // a recording named twice, once alone and once in a test set (students003 and univ)
    let files: Vec<(String, String)> = out
        .iter()
        .flat_map(|n| {
            scene_files(n)
                .unwrap_or_default()
                .into_iter()
                .map(move |f| (n.clone(), f))
        })
        .collect();
    for (i, (a, f)) in files.iter().enumerate() {
        if let Some((b, _)) = files[..i].iter().find(|(_, g)| g == f) {
            return Err(RealismError::Input(format!(
                "scenes {b} and {a} both hold {f}; name each recording once"
            )));
        }
    }
    Ok(out)
}

/// Loads a test set's recordings.
///
/// # Errors
/// An unknown name, a BIWI scene without a BIWI folder, a missing or altered file.
pub fn load_scene(name: &str, dirs: &DataDirs) -> Result<Scene, RealismError> {
    let Some(files) = scene_files(name) else {
        return Err(RealismError::Input(format!(
            "unknown scene '{}'; use {}",
            name.escape_debug(),
            known_names()
        )));
    };
    let dir = if needs_biwi(name) {
        dirs.biwi.clone().ok_or_else(|| {
            RealismError::Input(format!(
                "scene {name} needs {}, which throng does not ship; pass --biwi-dir DIR or set THRONG_BIWI_DIR (see assets/recorded_crowds/README.md), or leave {name} out of --scenes",
                files.join(" and ")
            ))
        })?
    } else {
        dirs.ucy.clone()
    };
    if !dir.is_dir() {
        let whose = if needs_biwi(name) {
            "the BIWI folder (--biwi-dir or THRONG_BIWI_DIR)"
        } else {
            "the UCY folder"
        };
        return Err(RealismError::Input(format!(
            "{whose} {} is not a folder; pass the folder that holds {}",
            dir.display(),
            files.join(" and ")
        )));
    }
    let recordings = files
        .iter()
        .map(|f| load_recording(&dir.join(f.as_str())).map_err(RealismError::Recording))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Scene {
        name: name.to_string(),
        recordings,
    })
}

/// Refuses a scene the protocol cannot score: no pedestrian, or no window of 8 + 12
/// consecutive rows.
///
/// # Errors
/// The scene's name and what it lacks.
pub fn check_scene(scene: &Scene) -> Result<(), RealismError> {
    if scene.recordings.iter().all(|r| r.tracks.is_empty()) {
        return Err(RealismError::Input(format!(
            "scene {} has no pedestrians; give it a recording with some",
            scene.name
        )));
    }
    if super::prediction::scene_windows(&scene.recordings, 1).is_empty() {
        return Err(RealismError::Input(format!(
            "scene {} has no pedestrian seen on {} consecutive rows ({} observed + {} predicted), so the protocol has nothing to score",
            scene.name,
            super::windows::OBSERVED_ROWS + super::windows::PREDICTED_ROWS,
            super::windows::OBSERVED_ROWS,
            super::windows::PREDICTED_ROWS
        )));
    }
    Ok(())
}
