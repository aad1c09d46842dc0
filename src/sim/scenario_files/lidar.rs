//! `[observation] lidar = { rays, range }`: the range sensor a scenario file asks for. The rays
//! themselves are cast by the observation (`obs::lidar`); the simulator only carries the setting.

use glam::Vec2;

/// Most rays a file may ask for (one per degree).
pub const MAX_RAYS: usize = 360;

/// `[observation] lidar = { rays, range }` of a scenario file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LidarConfig {
    /// Rays, evenly spaced over the full turn (1..=[`MAX_RAYS`]).
    pub rays: usize,
    /// Reach, m (finite, > 0); also the value of a ray that hits nothing.
    pub range: f32,
}

impl LidarConfig {
    /// Checks the values a file gave.
    ///
    /// # Errors
    /// A one-line reason naming the bad value.
    pub fn check(&self) -> Result<(), String> {
        if !(1..=MAX_RAYS).contains(&self.rays) {
            return Err(format!(
                "rays = {} must be between 1 and {MAX_RAYS}",
                self.rays
            ));
        }
        if !(self.range.is_finite() && self.range > 0.0) {
            return Err(format!(
                "range = {} must be a finite distance > 0 m",
                self.range
            ));
        }
        Ok(())
    }

    /// Unit direction of ray `k`, world frame.
    pub fn direction(&self, k: usize) -> Vec2 {
        let a = std::f32::consts::TAU * k as f32 / self.rays as f32;
        Vec2::new(a.cos(), a.sin())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_settings_are_one_line_errors() {
        for (rays, range) in [(0, 3.0), (361, 3.0), (8, 0.0), (8, f32::NAN), (8, -1.0)] {
            let e = LidarConfig { rays, range }.check().unwrap_err();
            assert!(!e.contains('\n'), "{e}");
        }
        assert!(
            LidarConfig {
                rays: 32,
                range: 3.0
            }
            .check()
            .is_ok()
        );
    }
}
