//! The whole crowd simulated (docs/realism.md §3): every recorded pedestrian enters at its
//! recorded entry time and position with its recorded velocity, heads for its recorded exit
//! point at the desired speed its model's rule gives (a fixed v0, or a factor times its mean
//! recorded speed), meets only the other simulated pedestrians, and leaves on arriving
//! (within [`ARRIVAL_M`]) or, if it never arrives, at twice its recorded time in the scene.
//! The result is sampled on the recording's own rows, so that recorded and simulated crowds are
//! measured alike.

use super::walker::{Body, Stepper};
use crate::sim::crowd_params::CrowdParams;
use crate::sim::recorded_crowds::{Recording, Track};
use glam::{DVec2, Vec2};

/// Distance to its exit at which a simulated pedestrian has arrived, m.
pub const ARRIVAL_M: f64 = 0.5;

/// A pedestrian's mean recorded speed (path length over time in the scene), m/s; 0 for one
/// seen once.
pub fn mean_speed(track: &Track) -> f64 {
    let duration = track.last() - track.first();
    if duration <= 0.0 {
        return 0.0;
    }
    let length: f64 = track.points.windows(2).map(|p| p[0].distance(p[1])).sum();
    length / duration
}

/// The crowd of `rec` simulated with `params` at `scale` scene units per metre: one track per
/// recorded track seen at least twice (same order and ids), sampled at the recording's row
/// times, metres.
pub fn simulate_crowd(rec: &Recording, params: &CrowdParams, scale: f64) -> Vec<Track> {
    let stepper = Stepper::new(params);
    let dt = stepper.dt();
    let origin = (rec.min + rec.max) * 0.5;
    let to_scene = |p: DVec2| ((p - origin) * scale).as_vec2();
    let rule = params.speed_rule();
    let arrival = (ARRIVAL_M * scale) as f32;
    let reach = stepper.reach();
    struct Walker {
        track: usize,
        body: Body,
        goal: Vec2,
        v0: f64,
        leave_at: f64,
        times: Vec<f64>,
        points: Vec<DVec2>,
    }
    let mut order: Vec<usize> = (0..rec.tracks.len())
        .filter(|&k| rec.tracks[k].times.len() > 1)
        .collect();
    order.sort_by(|&a, &b| {
        rec.tracks[a]
            .first()
            .total_cmp(&rec.tracks[b].first())
            .then(a.cmp(&b))
    });
    let end = order
        .iter()
        .map(|&k| {
            let t = &rec.tracks[k];
            2.0 * t.last() - t.first()
        })
        .fold(0.0, f64::max);
    let mut next = 0;
    let mut active: Vec<Walker> = Vec::new();
    let mut done: Vec<Walker> = Vec::new();
    let steps = (end / dt).ceil() as usize + 1;
    let mut actions: Vec<[f32; 5]> = Vec::new();
    let mut others: Vec<Body> = Vec::new();
    for i in 0..=steps {
        let t = i as f64 * dt;
        // entries: every track whose first sample is at or before t, if still in the scene
        while let Some(&k) = order.get(next) {
            let tr = &rec.tracks[k];
            if tr.first() > t {
                break;
            }
            next += 1;
            let (Some(p), Some(v)) = (tr.position_at(t), tr.velocity_at(t, dt)) else {
                continue;
            };
            let last = tr.points[tr.points.len() - 1];
            active.push(Walker {
                track: k,
                body: Body {
                    pos: to_scene(p),
                    vel: (v * scale).as_vec2(),
                },
                goal: to_scene(last),
                v0: rule.speed(mean_speed(tr) * scale),
                leave_at: 2.0 * tr.last() - tr.first(),
                times: vec![t],
                points: vec![p],
            });
        }
        if next >= order.len() && active.is_empty() {
            break;
        }
        // every active pedestrian steers on the pre-step state
        actions.clear();
        for (a, w) in active.iter().enumerate() {
            others.clear();
            others.extend(
                active
                    .iter()
                    .enumerate()
                    .filter(|(b, o)| {
                        let d = o.body.pos - w.body.pos;
                        *b != a && d.x.abs() <= reach && d.y.abs() <= reach
                    })
                    .map(|(_, o)| o.body),
            );
            actions.push(stepper.action(w.body, w.goal, w.v0, &others));
        }
        let t_next = t + dt;
        for (w, n) in active.iter_mut().zip(&actions) {
            w.body = stepper.integrate(w.body, n);
            w.times.push(t_next);
            w.points.push(origin + w.body.pos.as_dvec2() / scale);
        }
        // departures: arrived, or out of time
        let (gone, stay): (Vec<Walker>, Vec<Walker>) = active
            .drain(..)
            .partition(|w| (w.body.pos - w.goal).length() < arrival || t_next >= w.leave_at);
        active = stay;
        done.extend(gone);
    }
    done.extend(active);
    done.sort_by_key(|w| w.track);
    let period = rec.row_period_s;
    done.into_iter()
        .map(|w| {
            let stepped = Track {
                id: rec.tracks[w.track].id,
                times: w.times,
                points: w.points,
            };
            on_rows(&stepped, period)
        })
        .collect()
}

/// A track resampled at the row times k·period inside its span.
pub fn on_rows(track: &Track, period: f64) -> Track {
    let k0 = (track.first() / period - 1e-9).ceil() as i64;
    let k1 = (track.last() / period + 1e-9).floor() as i64;
    let mut times = Vec::new();
    let mut points = Vec::new();
    for k in k0..=k1 {
        let t = k as f64 * period;
        if let Some(p) = track.position_at(t.clamp(track.first(), track.last())) {
            times.push(t);
            points.push(p);
        }
    }
    Track {
        id: track.id,
        times,
        points,
    }
}
