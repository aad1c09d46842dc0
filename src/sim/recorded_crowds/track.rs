//! One recorded pedestrian: its samples in time and its position between them.

use glam::DVec2;

/// A pedestrian's samples, sorted by time (s since the recording's first frame), metres.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// Its id in the file.
    pub id: i64,
    /// Sample times, s, strictly increasing.
    pub times: Vec<f64>,
    /// Sample positions, m.
    pub points: Vec<DVec2>,
}

/// Linear interpolation between two samples:
/// ```text
/// p(t) = p_i + (t − t_i)/(t_{i+1} − t_i) · (p_{i+1} − p_i)
/// ```
pub fn lerp_sample(t: f64, (t_i, p_i): (f64, DVec2), (t_j, p_j): (f64, DVec2)) -> DVec2 {
    p_i + (p_j - p_i) * ((t - t_i) / (t_j - t_i))
}

impl Track {
    /// First sample time, s.
    pub fn first(&self) -> f64 {
        self.times[0]
    }

    /// Last sample time, s.
    pub fn last(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// Whether the pedestrian is in the scene at `t`: between its first and last sample.
    pub fn covers(&self, t: f64) -> bool {
        t >= self.first() && t <= self.last()
    }

    /// Its position at `t` ([`lerp_sample`] between the samples around `t`; across a gap in
    /// its samples too), `None` outside [first, last].
    pub fn position_at(&self, t: f64) -> Option<DVec2> {
        if !self.covers(t) {
            return None;
        }
        let j = self.times.partition_point(|&s| s < t);
        if j == 0 || self.times[j] == t {
            return Some(self.points[j]);
        }
        Some(lerp_sample(
            t,
            (self.times[j - 1], self.points[j - 1]),
            (self.times[j], self.points[j]),
        ))
    }

    /// Its velocity over the step that ends at `t` (backward difference, so that
    /// `p(t) = p(t − dt) + v·dt` as the simulator's Euler step has it); the forward difference
    /// at its first sample, zero for a pedestrian seen once:
    /// ```text
    /// v(t) = (p(t) − p(t − dt)) / dt
    /// ```
    pub fn velocity_at(&self, t: f64, dt: f64) -> Option<DVec2> {
        let p = self.position_at(t)?;
        if let Some(before) = self.position_at(t - dt) {
            return Some((p - before) / dt);
        }
        Some(
            self.position_at(t + dt)
                .map_or(DVec2::ZERO, |after| (after - p) / dt),
        )
    }

    /// Speeds between consecutive samples exactly `period` apart (a walker statistic: gaps in
    /// the track are left out), m/s.
    pub fn row_speeds(&self, period: f64) -> impl Iterator<Item = f64> + '_ {
        self.times
            .windows(2)
            .zip(self.points.windows(2))
            .filter(move |(t, _)| ((t[1] - t[0]) - period).abs() < 1e-6 * period)
            .map(|(t, p)| p[0].distance(p[1]) / (t[1] - t[0]))
    }
}
