//! Static obstacles of file scenarios: parry2d shapes held as ECS entities, and the one query
//! everything else asks of them, the closest surface point of a body centre.
//!
//! The reference scenarios have none, so every system that reads [`Obstacle`] is a no-op there.

use bevy_ecs::prelude::*;
use glam::Vec2;
use parry2d::math::Pose;
use parry2d::query::{PointQuery, Ray, RayCast};
use parry2d::shape::{Ball, Cuboid, Polyline};

/// An obstacle as a scenario file describes it, world frame, m.
#[derive(Clone, Debug, PartialEq)]
pub enum ObstacleShape {
    /// A solid disc.
    Circle {
        /// Centre, m.
        center: Vec2,
        /// Radius, m (> 0).
        radius: f32,
    },
    /// A solid rectangle rotated by `angle` (rad, counter-clockwise) about its centre.
    Box {
        /// Centre, m.
        center: Vec2,
        /// Half extents along the box's own axes, m (> 0).
        half_extents: Vec2,
        /// Rotation, rad.
        angle: f32,
    },
    /// A chain of segments; `closed` makes it a solid polygon, counter-clockwise (normalised at
    /// load, as RVO2 and parry's solid-interior projection both expect).
    Polyline {
        /// Vertices, m (≥ 2; ≥ 3 when closed).
        points: Vec<Vec2>,
        /// Joins the last point to the first and fills the inside.
        closed: bool,
    },
}

/// Where a body centre stands relative to an obstacle's surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceProjection {
    /// The closest surface point, m.
    pub point: Vec2,
    /// Signed centre–surface distance, m: negative inside a solid shape.
    pub distance: f32,
    /// Unit direction from the surface towards the centre (out of the shape), world frame.
    /// Falls back to the direction from the shape's reference point when the centre lies on
    /// the surface, and to +x when that is degenerate too.
    pub normal: Vec2,
}

/// A static obstacle entity: the shape as written, and its parry2d form with its pose.
#[derive(Component, Clone, Debug)]
pub struct Obstacle {
    /// Index in the scenario file's `[[obstacle]]` list (walls follow the listed ones).
    pub index: usize,
    /// The shape as written.
    pub shape: ObstacleShape,
    query: QueryShape,
    pose: Pose,
    aabb: (Vec2, Vec2),
}

#[derive(Clone, Debug)]
enum QueryShape {
    Ball(Ball),
    Cuboid(Cuboid),
    Polyline { line: Polyline, solid: bool },
}

impl Obstacle {
    /// The parry2d form of `shape`.
    pub fn new(index: usize, shape: ObstacleShape) -> Self {
        let (query, pose) = match &shape {
            ObstacleShape::Circle { center, radius } => (
                QueryShape::Ball(Ball::new(*radius)),
                Pose::from_translation(*center),
            ),
            ObstacleShape::Box {
                center,
                half_extents,
                angle,
            } => (
                QueryShape::Cuboid(Cuboid::new(*half_extents)),
                Pose::new(*center, *angle),
            ),
            ObstacleShape::Polyline { points, closed } => {
                let n = points.len() as u32;
                let segments = if *closed { n } else { n.saturating_sub(1) };
                let indices = (0..segments).map(|i| [i, (i + 1) % n]).collect();
                (
                    QueryShape::Polyline {
                        line: Polyline::new(points.clone(), Some(indices)),
                        solid: *closed,
                    },
                    Pose::IDENTITY,
                )
            }
        };
        let mut o = Self {
            index,
            shape,
            query,
            pose,
            aabb: (Vec2::ZERO, Vec2::ZERO),
        };
        let outline = o.outline();
        o.aabb = outline.iter().fold(
            (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        if let ObstacleShape::Circle { center, radius } = &o.shape {
            o.aabb = (
                *center - Vec2::splat(*radius),
                *center + Vec2::splat(*radius),
            );
        }
        o
    }

    /// A lower bound of the centre–surface distance from `p`: its distance to the shape's
    /// bounding box (0 inside), for skipping far obstacles before the exact projection.
    pub fn distance_lower_bound(&self, p: Vec2) -> f32 {
        let (lo, hi) = self.aabb;
        (lo - p).max(p - hi).max(Vec2::ZERO).length()
    }

    /// The closest surface point to `p` (parry2d point projection on the boundary, with the
    /// inside flag of the solid shape), signed distance and outward normal.
    pub fn project(&self, p: Vec2) -> SurfaceProjection {
        let (point, inside) = match &self.query {
            QueryShape::Ball(b) => {
                let pr = b.project_point(&self.pose, p, false);
                (pr.point, pr.is_inside)
            }
            QueryShape::Cuboid(c) => {
                let pr = c.project_point(&self.pose, p, false);
                (pr.point, pr.is_inside)
            }
            QueryShape::Polyline { line, solid: true } => {
                let (pr, _) = line.project_local_point_assuming_solid_interior_ccw(p);
                (pr.point, pr.is_inside)
            }
            QueryShape::Polyline { line, solid: false } => {
                let pr = line.project_local_point(p, false);
                (pr.point, false)
            }
        };
        // NOTE: parry projects a ball's exact centre to NaN; any boundary point is closest.
        let (point, inside) = if point.is_finite() {
            (point, inside)
        } else {
            (self.reference_point() + self.extent() * Vec2::X, true)
        };
        let delta = p - point;
        let len = delta.length();
        let distance = if inside { -len } else { len };
        let normal = if len > 1e-6 {
            if inside { -delta / len } else { delta / len }
        } else {
            (p - self.reference_point())
                .try_normalize()
                .unwrap_or(Vec2::X)
        };
        SurfaceProjection {
            point,
            distance,
            normal,
        }
    }

    /// Distance along the unit direction `dir` from `origin` to the surface, if it is hit within
    /// `max` m (parry2d ray cast). Solid shapes — discs, boxes, closed polygons — give 0 from
    /// inside, as a range sensor buried in a wall reads nothing but the wall; an open polyline is
    /// a thin wall with two sides.
    pub fn cast_ray(&self, origin: Vec2, dir: Vec2, max: f32) -> Option<f32> {
        let ray = Ray::new(origin, dir);
        match &self.query {
            QueryShape::Ball(b) => b.cast_ray(&self.pose, &ray, max, true),
            QueryShape::Cuboid(c) => c.cast_ray(&self.pose, &ray, max, true),
            QueryShape::Polyline { line, solid } => {
                // NOTE: parry's polyline has no interior; the closed ring's inside is tested here.
                if *solid && self.project(origin).distance <= 0.0 {
                    return Some(0.0);
                }
                line.cast_local_ray(&ray, max, false)
            }
        }
    }

    /// Signed centre–surface distance minus `radius`: the clearance of a disc at `p`, m.
    pub fn clearance(&self, p: Vec2, radius: f32) -> f32 {
        self.project(p).distance - radius
    }

    /// Distance from [`Obstacle::reference_point`] to the surface along +x for a disc (its
    /// radius); 0 for the other shapes, whose projections are always finite.
    fn extent(&self) -> f32 {
        match &self.shape {
            ObstacleShape::Circle { radius, .. } => *radius,
            _ => 0.0,
        }
    }

    /// A point inside or on the shape (centre, or the vertex mean of a polyline).
    pub fn reference_point(&self) -> Vec2 {
        match &self.shape {
            ObstacleShape::Circle { center, .. } | ObstacleShape::Box { center, .. } => *center,
            ObstacleShape::Polyline { points, .. } => {
                points.iter().copied().sum::<Vec2>() / points.len().max(1) as f32
            }
        }
    }

    /// The outline as world points, closed loops repeating their first point (for drawing).
    pub fn outline(&self) -> Vec<Vec2> {
        match &self.shape {
            ObstacleShape::Circle { center, radius } => (0..=32)
                .map(|k| {
                    let a = k as f32 / 32.0 * std::f32::consts::TAU;
                    *center + *radius * Vec2::new(a.cos(), a.sin())
                })
                .collect(),
            ObstacleShape::Box {
                center,
                half_extents,
                angle,
            } => {
                let rot = Vec2::from_angle(*angle);
                [
                    (-1.0, -1.0),
                    (1.0, -1.0),
                    (1.0, 1.0),
                    (-1.0, 1.0),
                    (-1.0, -1.0),
                ]
                .iter()
                .map(|&(sx, sy)| {
                    *center + rot.rotate(Vec2::new(sx * half_extents.x, sy * half_extents.y))
                })
                .collect()
            }
            ObstacleShape::Polyline { points, closed } => {
                let mut v = points.clone();
                if *closed && let Some(first) = points.first() {
                    v.push(*first);
                }
                v
            }
        }
    }
}

/// Twice the signed area of a polygon (shoelace): positive when counter-clockwise.
pub fn signed_area2(points: &[Vec2]) -> f32 {
    let n = points.len();
    (0..n)
        .map(|i| {
            let (a, b) = (points[i], points[(i + 1) % n]);
            a.x * b.y - a.y * b.x
        })
        .sum()
}

/// The query bodies of a file's obstacle shapes, indexed as listed.
pub fn obstacle_bodies(shapes: &[ObstacleShape]) -> Vec<Obstacle> {
    shapes
        .iter()
        .enumerate()
        .map(|(i, s)| Obstacle::new(i, s.clone()))
        .collect()
}

/// Spawns one entity per obstacle.
pub fn spawn_obstacles(world: &mut World, obstacles: &[ObstacleShape]) {
    for (index, shape) in obstacles.iter().enumerate() {
        world.spawn(Obstacle::new(index, shape.clone()));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f32, b: f32) -> bool {
        (a - b).abs() < 1e-5
    }

    #[test]
    fn ball_distance_is_centre_distance_minus_radius() {
        let o = Obstacle::new(
            0,
            ObstacleShape::Circle {
                center: Vec2::new(1.0, 1.0),
                radius: 0.5,
            },
        );
        // (1, 1) → (4, 5): 5 m away, 4.5 m from the surface.
        let pr = o.project(Vec2::new(4.0, 5.0));
        assert!(close(pr.distance, 4.5), "{pr:?}");
        assert!((pr.normal - Vec2::new(0.6, 0.8)).length() < 1e-6);
        assert!((pr.point - Vec2::new(1.3, 1.4)).length() < 1e-6);
        // 0.2 m inside the rim.
        let pr = o.project(Vec2::new(1.3, 1.0));
        assert!(close(pr.distance, -0.2), "{pr:?}");
        assert!((pr.normal - Vec2::X).length() < 1e-6);
        assert!(close(o.clearance(Vec2::new(4.0, 5.0), 0.15), 4.35));
        // The exact centre, where parry's projection divides by zero.
        let pr = o.project(Vec2::new(1.0, 1.0));
        assert!(close(pr.distance, -0.5) && pr.normal.is_finite(), "{pr:?}");
    }

    #[test]
    fn rotated_box_distance_by_hand() {
        // A 2×1 box turned by 90°: it spans x ∈ [−0.5, 0.5], y ∈ [−1, 1].
        let o = Obstacle::new(
            0,
            ObstacleShape::Box {
                center: Vec2::ZERO,
                half_extents: Vec2::new(1.0, 0.5),
                angle: std::f32::consts::FRAC_PI_2,
            },
        );
        assert!(close(o.project(Vec2::new(2.0, 0.0)).distance, 1.5));
        assert!(close(o.project(Vec2::new(0.0, 3.0)).distance, 2.0));
        // Corner region: from (0.5, 1) to (3.5, 5) is 5 m.
        assert!(close(o.project(Vec2::new(3.5, 5.0)).distance, 5.0));
        let pr = o.project(Vec2::new(0.3, 0.0));
        assert!(
            close(pr.distance, -0.2) && (pr.normal - Vec2::X).length() < 1e-5,
            "{pr:?}"
        );
    }

    #[test]
    fn bounding_box_distance_never_exceeds_the_true_distance() {
        let shapes = [
            ObstacleShape::Circle {
                center: Vec2::new(1.0, 0.0),
                radius: 0.5,
            },
            ObstacleShape::Box {
                center: Vec2::ZERO,
                half_extents: Vec2::new(1.0, 0.2),
                angle: 0.7,
            },
            ObstacleShape::Polyline {
                points: vec![Vec2::new(-1.0, 0.0), Vec2::new(1.0, 1.0)],
                closed: false,
            },
        ];
        for s in shapes {
            let o = Obstacle::new(0, s);
            for k in 0..64 {
                let a = k as f32 * 0.4;
                let p = Vec2::new(a.cos(), a.sin()) * (0.2 + k as f32 * 0.07);
                let d = o.project(p).distance.max(0.0);
                assert!(o.distance_lower_bound(p) <= d + 1e-5, "{p} {d}");
            }
        }
        let far = Obstacle::new(
            0,
            ObstacleShape::Circle {
                center: Vec2::ZERO,
                radius: 1.0,
            },
        );
        assert!((far.distance_lower_bound(Vec2::new(4.0, 0.0)) - 3.0).abs() < 1e-6);
    }

    #[test]
    fn open_polyline_is_a_wall_with_two_sides() {
        let o = Obstacle::new(
            0,
            ObstacleShape::Polyline {
                points: vec![Vec2::new(-1.0, 0.0), Vec2::new(1.0, 0.0)],
                closed: false,
            },
        );
        let above = o.project(Vec2::new(0.25, 0.4));
        let below = o.project(Vec2::new(0.25, -0.4));
        assert!(close(above.distance, 0.4) && close(below.distance, 0.4));
        assert!((above.normal - Vec2::Y).length() < 1e-6);
        assert!((below.normal + Vec2::Y).length() < 1e-6);
        // Past the end: the distance to the end point, 3-4-5.
        assert!(close(o.project(Vec2::new(4.0, 4.0)).distance, 5.0));
    }

    #[test]
    fn closed_ccw_polygon_is_solid() {
        let square = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 2.0),
            Vec2::new(0.0, 2.0),
        ];
        assert!(signed_area2(&square) > 0.0);
        let o = Obstacle::new(
            0,
            ObstacleShape::Polyline {
                points: square,
                closed: true,
            },
        );
        let inside = o.project(Vec2::new(1.0, 0.5));
        assert!(close(inside.distance, -0.5), "{inside:?}");
        assert!((inside.normal + Vec2::Y).length() < 1e-6, "{inside:?}");
        assert!(close(o.project(Vec2::new(3.0, 1.0)).distance, 1.0));
    }
}
