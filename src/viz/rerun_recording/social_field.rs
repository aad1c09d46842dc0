//! The social-navigation views of a recording (docs/visual-debugging.md, "Cost field and
//! time-to-collision"): the reward's personal-space cost as a field of points around the robot
//! in every frame, and the robot's time-to-collision as a time series.

use super::chunk_sink::ChunkSink;
use super::entity_paths as paths;
use super::error::RecordingError;
use super::record_episode::{EpisodeRecording, Frame};
use crate::eval::social_metrics::time_to_collision;
use crate::reward::pss_potential::{PssParams, potential};
use glam::{DVec2, Vec2};
use rerun::{Color, Points2D, Scalars, SeriesLines};

/// Spacing of the cost field's grid, m.
pub const FIELD_STEP: f32 = 0.1;

/// The proxemic cost the reward charges a robot centred at `x` among `peds`: the social terms
/// of Φ (docs/reference-mode.md §7.1) at that position,
/// ```text
/// c(x) = η(n(x))·( w_I·Σ_j intimate(d_j(x)) + w_P·Σ_j personal(d_j(x)) ),   d_j(x) = ‖q_j − x‖
/// ```
/// computed by the reward's own [`potential`] (so it is the cost −Φ's social part charges).
pub fn proxemic_cost(x: Vec2, peds: &[Vec2], pss: &PssParams) -> f32 {
    let t = potential(x, x, peds, pss);
    t.intimate + t.personal
}

/// The grid offsets of the field: every `(i·s, k·s)` with `|i|, |k| ≤ ⌈extent / s⌉`,
/// `s` = [`FIELD_STEP`], row by row.
pub fn field_offsets(extent: f32) -> Vec<Vec2> {
    let n = (extent / FIELD_STEP).ceil() as i32;
    (-n..=n)
        .flat_map(|k| (-n..=n).map(move |i| Vec2::new(i as f32, k as f32) * FIELD_STEP))
        .collect()
}

/// The colour of cost `c` > 0: from yellow (personal) to red (intimate), more opaque as it
/// grows, `t = c / (c + c_half)`; `c_half` is the cost drawn half-way.
pub fn cost_color(c: f32, c_half: f32) -> Color {
    let t = c / (c + c_half);
    let lerp = |a: f32, b: f32| (a + (b - a) * t).round() as u8;
    Color::from_unmultiplied_rgba(
        lerp(240.0, 235.0),
        lerp(205.0, 40.0),
        lerp(40.0, 40.0),
        lerp(50.0, 220.0),
    )
}

/// The positive time-to-collision of the robot with its nearest-in-time pedestrian in a frame
/// (the post-step state and the velocities the next step moves by, as `min_ttc` of
/// `episodes.csv` measures it), s; `None` when no pedestrian is on a collision course.
pub(super) fn frame_ttc(fr: &Frame, contact: f64) -> Option<f64> {
    let d = |v: [f32; 2]| DVec2::new(f64::from(v[0]), f64::from(v[1]));
    let (p, v) = (d(fr.robot_pos), d(fr.robot_vel));
    fr.ped_pos
        .iter()
        .zip(&fr.ped_vel)
        .filter_map(|(&q, &u)| time_to_collision(d(q) - p, d(u) - v, contact))
        .min_by(f64::total_cmp)
}

/// Logs the cost field ([`paths::ROBOT_COST_FIELD`]: the grid points within r_s = 2·d_P of the
/// robot where [`proxemic_cost`] is positive, coloured by [`cost_color`]) in every frame, and
/// the time-to-collision ([`paths::METRICS_TTC`], NaN where there is none) from step 1 on.
///
/// # Errors
/// The Rerun SDK fails to build the columns (a bug).
pub fn log_social_views(rec: &EpisodeRecording, out: &mut ChunkSink) -> Result<(), RecordingError> {
    let f = &rec.frames;
    if f.is_empty() {
        return Ok(());
    }
    let s = &rec.scene;
    let offsets = field_offsets(s.density_radius);
    // half-way colour: half the largest personal term of one pedestrian
    let c_half = (0.5
        * s.pss.personal_w
        * s.pss.kappa_personal
        * (s.pss.personal_space - s.pss.intimate_space))
        .max(1e-3);
    let (mut points, mut colors, mut counts) = (Vec::new(), Vec::new(), Vec::new());
    let mut peds: Vec<Vec2> = Vec::new();
    for fr in f {
        peds.clear();
        peds.extend(fr.ped_pos.iter().map(|q| Vec2::from(*q)));
        let robot = Vec2::from(fr.robot_pos);
        let before = points.len();
        for o in &offsets {
            let x = robot + *o;
            if o.length() > s.density_radius {
                continue;
            }
            let c = proxemic_cost(x, &peds, &s.pss);
            if c > 0.0 {
                points.push([x.x, x.y]);
                colors.push(cost_color(c, c_half));
            }
        }
        counts.push(points.len() - before);
    }
    let n = points.len();
    out.send_columns(
        paths::ROBOT_COST_FIELD,
        rec.times(0..f.len()),
        Points2D::update_fields()
            .with_positions(points)
            .with_colors(colors)
            .with_radii(std::iter::repeat_n(0.45 * FIELD_STEP, n))
            .columns(counts)?,
    )?;
    let rows = f.len() - 1;
    if rows > 0 {
        let ttc = f[1..]
            .iter()
            .map(|fr| frame_ttc(fr, f64::from(s.contact)).unwrap_or(f64::NAN));
        let styles = SeriesLines::update_fields()
            .with_names(std::iter::repeat_n("min TTC s", rows))
            .with_colors(std::iter::repeat_n(Color::from_rgb(255, 120, 60), rows))
            .columns(std::iter::repeat_n(1usize, rows))?;
        out.send_columns(
            paths::METRICS_TTC,
            rec.times(1..f.len()),
            Scalars::new(ttc)
                .columns(std::iter::repeat_n(1usize, rows))?
                .chain(styles),
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cost_is_the_rewards_social_terms() {
        let p = PssParams::default();
        // one pedestrian 0.4 m away: personal only, η = 1 (n = 1 < 3):
        // w_P·κ_P·(d_P − d) = 1.2·2·(0.5 − 0.4) = 0.24
        let c = proxemic_cost(Vec2::ZERO, &[Vec2::new(0.4, 0.0)], &p);
        assert!((c - 0.24).abs() < 1e-5, "{c}");
        // outside d_P: no cost
        assert_eq!(proxemic_cost(Vec2::ZERO, &[Vec2::new(0.6, 0.0)], &p), 0.0);
        // inside d_I = 0.3 at 0.2: w_I·k_rep·exp((0.3 − 0.2)/0.1) = 8·5·e
        let c = proxemic_cost(Vec2::ZERO, &[Vec2::new(0.2, 0.0)], &p);
        assert!((c - 40.0 * std::f32::consts::E).abs() < 1e-3, "{c}");
        // six pedestrians at 0.4 m: n = 6, η = 1/2, 6·0.24/2
        let six: Vec<Vec2> = (0..6).map(|k| Vec2::from_angle(k as f32) * 0.4).collect();
        let c = proxemic_cost(Vec2::ZERO, &six, &p);
        assert!((c - 0.72).abs() < 1e-4, "{c}");
    }

    #[test]
    fn the_grid_covers_the_extent_and_colours_grow_with_the_cost() {
        let g = field_offsets(1.0);
        assert_eq!(g.len(), 21 * 21);
        assert!(g.contains(&Vec2::ZERO));
        assert!((g[0] - Vec2::new(-1.0, -1.0)).length() < 1e-6);
        let (a, b) = (cost_color(0.01, 0.24), cost_color(100.0, 0.24));
        let [_, ga, _, aa] = a.to_array();
        let [_, gb, _, ab] = b.to_array();
        assert!(gb < ga && ab > aa, "{a:?} {b:?}");
    }

    #[test]
    fn ttc_is_the_minimum_over_pedestrians() {
        let fr = Frame {
            robot_pos: [0.0, 0.0],
            robot_vel: [1.0, 0.0],
            // head-on at 2 m closing at 2 m/s: (2 − 0.3)/2 = 0.85 s; behind, receding: none;
            // 1 m ahead, standing: (1 − 0.3)/1 = 0.7 s
            ped_pos: vec![[2.0, 0.0], [-1.0, 0.0], [1.0, 0.0]],
            ped_vel: vec![[-1.0, 0.0], [0.0, 0.0], [0.0, 0.0]],
            ..Frame::default()
        };
        assert!((frame_ttc(&fr, 0.3).unwrap() - 0.7).abs() < 1e-9);
        let far = Frame {
            ped_pos: vec![[-1.0, 0.0]],
            ped_vel: vec![[0.0, 0.0]],
            ..fr
        };
        assert_eq!(frame_ttc(&far, 0.3), None);
    }
}
