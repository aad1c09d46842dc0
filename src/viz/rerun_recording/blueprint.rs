//! The viewer layout of an episode recording, built with Rerun's Rust blueprint API from the
//! entity paths of [`super::entity_paths`]:
//! ```text
//! ┌──────────────────────────┬──────────────────────┐
//! │                          │ r_env and its terms  │
//! │  crowd (2-D):            ├──────────────────────┤
//! │  world/** and obs/**     │ Φ terms and r_pss    │
//! │  (arena, agents, trails, ├──────────────────────┤
//! │  zones, arrows, slots)   │ η and n_t(r_s)       │
//! │                          ├──────────────────────┤
//! │                          │ robot metrics        │
//! │                          ├──────────────────────┤
//! │                          │ events | episode     │
//! └──────────────────────────┴──────────────────────┘
//! ```
//! The time panel opens on the `step` timeline at 10 steps/s (real time: dt = 0.1 s). The
//! blueprint panel (entity tree) stays open: it is where entity groups are toggled.

use super::entity_paths as paths;
use rerun::blueprint::{
    Blueprint, ContainerLike, Horizontal, Spatial2DView, Tabs, TextDocumentView, TextLogView,
    TimePanel, TimeSeriesView, Vertical,
};

/// Steps per second of playback (one step is dt = 0.1 s of simulated time).
pub const PLAYBACK_FPS: f64 = 10.0;

/// The 2-D crowd view: everything under `world/` and `obs/`.
pub fn crowd_view() -> Spatial2DView {
    Spatial2DView::new("crowd")
        .with_origin("/")
        .with_contents([format!("{}/**", paths::WORLD), format!("{}/**", paths::OBS)])
}

/// The time-series column beside the crowd view.
pub fn series_column() -> Vertical {
    let series = |name: &str, contents: Vec<String>| -> ContainerLike {
        TimeSeriesView::new(name).with_contents(contents).into()
    };
    Vertical::new([
        series("r_env", vec![paths::REWARD_ENV.to_string()]),
        series(
            "Φ and r_pss",
            vec![paths::REWARD_PHI.to_string(), paths::REWARD_PSS.to_string()],
        ),
        series("η and n_t(r_s)", vec![paths::REWARD_DENSITY.to_string()]),
        series("robot", vec![format!("{}/**", paths::METRICS)]),
        Tabs::new([
            TextLogView::new("events")
                .with_contents([paths::EVENTS.to_string()])
                .into(),
            TextDocumentView::new("episode")
                .with_contents([paths::EPISODE_SUMMARY.to_string()])
                .into(),
        ])
        .into(),
    ])
}

/// The layout of one episode: the crowd view beside the time series (3 : 2).
pub fn episode_blueprint() -> Blueprint {
    Blueprint::new(
        Horizontal::new([crowd_view().into(), series_column().into()])
            .with_column_shares([3.0, 2.0]),
    )
    .with_time_panel(
        TimePanel::new()
            .with_timeline(paths::STEP)
            .with_fps(PLAYBACK_FPS),
    )
}
