//! The prediction protocol (docs/realism.md §1): for every window of 8 observed + 12 predicted
//! rows, the pedestrian is predicted from its last observed state while every other pedestrian
//! is replayed; ADE and FDE in metres over the 12 rows, and the share of predictions that come
//! within a fixed distance of a replayed neighbour beside the same share of the recorded
//! futures.
//!
//! The rule for a simulated pedestrian: it starts at its last observed position with its
//! observed velocity v_obs = (p_8 − p_7)/T (T the file's row period), heads for a goal far
//! along v_obs (its desired direction is its observed heading), at the desired speed its
//! model's rule gives (a fixed v0, or a factor times |v_obs|); positions at the row times are
//! read off the 0.1 s steps by linear interpolation.

use super::walker::{Body, Stepper};
use super::windows::{OBSERVED_ROWS, PREDICTED_ROWS, PresenceIndex, Window, track_windows};
use crate::sim::crowd_params::CrowdParams;
use crate::sim::recorded_crowds::track::lerp_sample;
use crate::sim::recorded_crowds::{Recording, Track};
use glam::{DVec2, Vec2};
use rayon::prelude::*;

/// How far ahead along its heading a simulated pedestrian's goal lies, scene units: beyond any
/// 12-row walk, so it never arrives.
const GOAL_AHEAD: f64 = 100.0;

/// What predicts a pedestrian.
#[derive(Clone, Debug)]
pub enum Predictor {
    /// Constant velocity: the last observed displacement repeated (Schöller et al. 2020).
    ConstantVelocity,
    /// A pedestrian model stepped as throng steps its crowd, at spatial scale `scale` (scene
    /// units per metre).
    Model {
        /// The model and its parameters.
        params: CrowdParams,
        /// Scene units per metre.
        scale: f64,
    },
}

/// One window's outcome.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WindowScore {
    /// Mean displacement over the predicted rows, m.
    pub ade: f64,
    /// Displacement at the last predicted row, m.
    pub fde: f64,
    /// Whether the prediction came within the collision distance of a replayed neighbour.
    pub predicted_collision: bool,
    /// Whether the recorded future did.
    pub recorded_collision: bool,
    /// The prediction's least centre distance to a replayed neighbour over the predicted
    /// rows, m (infinite with no neighbour).
    pub predicted_min_m: f64,
    /// The recorded future's, m.
    pub recorded_min_m: f64,
}

/// The collision distances every realism result reports a share at, m (docs/realism.md §2):
/// Trajnet++'s 0.2 m, and 0.45 and 0.6 m (two of throng's bodies, 0.3 m each, nearly and fully
/// touching).
pub const COLLISION_DISTANCES_M: [f64; 3] = [0.2, 0.45, 0.6];

/// The share of `scores` whose prediction, and whose recorded future, came closer than `d`
/// metres to a replayed neighbour: `(predicted, recorded)`.
pub fn shares_within(scores: &[WindowScore], d: f64) -> (f64, f64) {
    if scores.is_empty() {
        return (0.0, 0.0);
    }
    let n = scores.len() as f64;
    let count = |f: fn(&WindowScore) -> f64| scores.iter().filter(|s| f(s) < d).count() as f64 / n;
    (count(|s| s.predicted_min_m), count(|s| s.recorded_min_m))
}

/// A scene's scores.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PredictionScore {
    /// Windows scored.
    pub windows: usize,
    /// Mean ADE, m.
    pub ade: f64,
    /// Mean FDE, m.
    pub fde: f64,
    /// Share of predictions within the collision distance of a neighbour.
    pub collision_share: f64,
    /// The same share for the recorded futures.
    pub recorded_collision_share: f64,
    /// `(predicted, recorded)` shares within each of [`COLLISION_DISTANCES_M`].
    pub shares_at: [(f64, f64); 3],
}

/// Average displacement error over the predicted rows:
/// ```text
/// ADE = (1/n) Σ_j |p̂_j − p_j|,    FDE = |p̂_n − p_n|
/// ```
pub fn ade_fde(predicted: &[DVec2], truth: &[DVec2]) -> (f64, f64) {
    let d: Vec<f64> = predicted
        .iter()
        .zip(truth)
        .map(|(a, b)| a.distance(*b))
        .collect();
    let n = d.len().max(1) as f64;
    (d.iter().sum::<f64>() / n, d.last().copied().unwrap_or(0.0))
}

/// The constant-velocity prediction: the last observed displacement repeated,
/// ```text
/// p̂_{8+j} = p_8 + j·(p_8 − p_7),    j = 1 … 12
/// ```
pub fn constant_velocity(prev: DVec2, last: DVec2, rows: usize) -> Vec<DVec2> {
    (1..=rows)
        .map(|j| last + (last - prev) * j as f64)
        .collect()
}

/// Every window of a scene's recordings (`stride` > 1 keeps every stride-th, as the fit does).
pub fn scene_windows(recordings: &[Recording], stride: usize) -> Vec<Window> {
    recordings
        .iter()
        .enumerate()
        .flat_map(|(i, r)| track_windows(r, i, OBSERVED_ROWS, PREDICTED_ROWS))
        .enumerate()
        .filter(|(k, _)| k % stride.max(1) == 0)
        .map(|(_, w)| w)
        .collect()
}

/// Scores `predictor` on `windows` of `recordings`, with collisions at `collision_m` metres
/// (centre to centre). Parallel over windows; the sums run in window order, so the result
/// does not depend on the thread count.
pub fn score_windows(
    recordings: &[Recording],
    windows: &[Window],
    predictor: &Predictor,
    collision_m: f64,
) -> PredictionScore {
    summarise(&window_scores(recordings, windows, predictor, collision_m))
}

/// Every window's score, in window order (parallel over windows).
pub fn window_scores(
    recordings: &[Recording],
    windows: &[Window],
    predictor: &Predictor,
    collision_m: f64,
) -> Vec<WindowScore> {
    let index: Vec<PresenceIndex> = recordings.iter().map(PresenceIndex::new).collect();
    windows
        .par_iter()
        .map(|w| {
            score_window(
                &recordings[w.recording],
                &index[w.recording],
                *w,
                predictor,
                collision_m,
            )
        })
        .collect()
}

/// Means and shares of window scores.
pub fn summarise(scores: &[WindowScore]) -> PredictionScore {
    let n = scores.len();
    if n == 0 {
        return PredictionScore::default();
    }
    let nf = n as f64;
    let share = |f: fn(&WindowScore) -> bool| scores.iter().filter(|s| f(s)).count() as f64 / nf;
    PredictionScore {
        windows: n,
        ade: scores.iter().map(|s| s.ade).sum::<f64>() / nf,
        fde: scores.iter().map(|s| s.fde).sum::<f64>() / nf,
        collision_share: share(|s| s.predicted_collision),
        recorded_collision_share: share(|s| s.recorded_collision),
        shares_at: COLLISION_DISTANCES_M.map(|d| shares_within(scores, d)),
    }
}

/// The predicted positions of window `w` (the 12 rows after its last observed one), metres.
pub fn predict_window(
    rec: &Recording,
    index: &PresenceIndex,
    w: Window,
    predictor: &Predictor,
) -> Vec<DVec2> {
    let track = &rec.tracks[w.track];
    let lo = w.last_observed();
    let row_times = &track.times[lo + 1..lo + 1 + PREDICTED_ROWS];
    match predictor {
        Predictor::ConstantVelocity => {
            constant_velocity(track.points[lo - 1], track.points[lo], PREDICTED_ROWS)
        }
        Predictor::Model { params, scale } => {
            let t_obs = track.times[lo];
            let neighbours = index.overlapping(rec, w.track, t_obs, row_times[PREDICTED_ROWS - 1]);
            simulate_window(
                rec,
                &neighbours,
                track.points[lo - 1],
                track.points[lo],
                t_obs,
                row_times,
                params,
                *scale,
            )
        }
    }
}

/// One window's prediction and its scores.
pub fn score_window(
    rec: &Recording,
    index: &PresenceIndex,
    w: Window,
    predictor: &Predictor,
    collision_m: f64,
) -> WindowScore {
    let track = &rec.tracks[w.track];
    let lo = w.last_observed();
    let truth = &track.points[lo + 1..lo + 1 + PREDICTED_ROWS];
    let row_times = &track.times[lo + 1..lo + 1 + PREDICTED_ROWS];
    let neighbours =
        index.overlapping(rec, w.track, track.times[lo], row_times[PREDICTED_ROWS - 1]);
    let predicted = predict_window(rec, index, w, predictor);
    let (ade, fde) = ade_fde(&predicted, truth);
    let closest = |path: &[DVec2]| {
        path.iter()
            .zip(row_times)
            .flat_map(|(p, &t)| {
                neighbours
                    .iter()
                    .filter_map(move |&k| rec.tracks[k].position_at(t).map(|q| q.distance(*p)))
            })
            .fold(f64::INFINITY, f64::min)
    };
    let (predicted_min_m, recorded_min_m) = (closest(&predicted), closest(truth));
    WindowScore {
        ade,
        fde,
        predicted_collision: predicted_min_m < collision_m,
        recorded_collision: recorded_min_m < collision_m,
        predicted_min_m,
        recorded_min_m,
    }
}

/// The model's walk from the last observed state among the replayed `neighbours`, read at
/// `row_times`, metres.
#[expect(clippy::too_many_arguments, reason = "one window's whole context")]
fn simulate_window(
    rec: &Recording,
    neighbours: &[usize],
    prev: DVec2,
    last: DVec2,
    t_obs: f64,
    row_times: &[f64],
    params: &CrowdParams,
    scale: f64,
) -> Vec<DVec2> {
    let stepper = Stepper::new(params);
    let dt = stepper.dt();
    // scene frame centred on the last observed position (f32 positions stay exact)
    let to_scene = |p: DVec2| ((p - last) * scale).as_vec2();
    let v_obs = (last - prev) / rec.row_period_s * scale;
    let heading = v_obs.normalize_or_zero();
    let goal = (heading * GOAL_AHEAD).as_vec2();
    let v0 = params.speed_rule().speed(v_obs.length());
    let mut me = Body {
        pos: Vec2::ZERO,
        vel: v_obs.as_vec2(),
    };
    let horizon = row_times[row_times.len() - 1] - t_obs;
    let steps = (horizon / dt).ceil() as usize + 1;
    let reach = stepper.reach();
    let mut path: Vec<Vec2> = Vec::with_capacity(steps + 1);
    path.push(me.pos);
    let mut others: Vec<Body> = Vec::with_capacity(neighbours.len());
    let mut cursors: Vec<Cursor> = neighbours.iter().map(|&k| Cursor::new(k)).collect();
    for i in 0..steps {
        let t = t_obs + i as f64 * dt;
        others.clear();
        for c in &mut cursors {
            let tr = &rec.tracks[c.track];
            if let Some((p, v)) = c.state_at(tr, t, dt) {
                let q = to_scene(p);
                let d = q - me.pos;
                if d.x.abs() <= reach && d.y.abs() <= reach {
                    others.push(Body {
                        pos: q,
                        vel: (v * scale).as_vec2(),
                    });
                }
            }
        }
        let n = stepper.action(me, goal, v0, &others);
        me = stepper.integrate(me, &n);
        path.push(me.pos);
    }
    row_times
        .iter()
        .map(|&t| {
            let x = (t - t_obs) / dt;
            let i = (x.floor() as usize).min(path.len() - 2);
            let f = x - i as f64;
            let q = path[i].as_dvec2() + (path[i + 1].as_dvec2() - path[i].as_dvec2()) * f;
            last + q / scale
        })
        .collect()
}

/// A replayed neighbour read at increasing step times: its sample index moves forward only,
/// and its velocity over a step is the difference to the position it had one step before
/// ([`Track::velocity_at`]'s backward difference), so each step costs one interpolation.
#[derive(Clone, Copy, Debug)]
struct Cursor {
    track: usize,
    sample: usize,
    prev: Option<DVec2>,
}

impl Cursor {
    fn new(track: usize) -> Self {
        Self {
            track,
            sample: 0,
            prev: None,
        }
    }

    /// Position and velocity at `t` (one step of `dt` after the last call), `None` outside
    /// the track.
    fn state_at(&mut self, tr: &Track, t: f64, dt: f64) -> Option<(DVec2, DVec2)> {
        if !tr.covers(t) {
            self.prev = None;
            return None;
        }
        while self.sample + 1 < tr.times.len() && tr.times[self.sample + 1] <= t {
            self.sample += 1;
        }
        let j = self.sample;
        let p = if j + 1 < tr.times.len() && tr.times[j] < t {
            lerp_sample(
                t,
                (tr.times[j], tr.points[j]),
                (tr.times[j + 1], tr.points[j + 1]),
            )
        } else {
            tr.points[j]
        };
        let v = match self.prev {
            Some(before) => (p - before) / dt,
            None => tr.velocity_at(t, dt).unwrap_or(DVec2::ZERO),
        };
        self.prev = Some(p);
        Some((p, v))
    }
}
