//! RVO2's static obstacles for ORCA (`RVO::Simulator::addObstacle`, `Agent::computeNewVelocity`,
//! obstacle part): polygons as rings of vertices in counter-clockwise order, a 2-point
//! obstacle a segment seen from both sides, obstacle lines built with `timeHorizonObst` before
//! the agent lines so that `linearProgram3` keeps them hard.
//!
//! Neighbours are found by brute force instead of RVO2's obstacle kd-tree. The tree visits
//! the same edges (an edge it prunes lies beyond a split line farther than the range), but
//! `processObstacles` splits edges that cross its split lines, which the brute force does not;
//! so results agree where no edge is split, and are not checked against Python-RVO2 traces.

use super::orca::{Line, OrcaAgent, OrcaParams, RVO_EPSILON};
use crate::sim::obstacles::ObstacleShape;
use glam::Vec2;

/// Vertices of the regular polygon that stands in for a disc obstacle (circumscribed, so the
/// polygon covers the disc).
pub const CIRCLE_VERTICES: usize = 16;

/// One obstacle vertex and the edge that leaves it (RVO2's `Obstacle`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrcaVertex {
    /// Vertex position, m.
    pub point: Vec2,
    /// Unit direction to the next vertex.
    pub direction: Vec2,
    /// Convex corner (always for 2-point obstacles).
    pub convex: bool,
    /// Index of the next vertex.
    pub next: usize,
    /// Index of the previous vertex.
    pub prev: usize,
}

/// Every obstacle as RVO2 holds them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OrcaObstacles {
    /// All vertices; each obstacle is a ring.
    pub vertices: Vec<OrcaVertex>,
}

fn det(a: Vec2, b: Vec2) -> f32 {
    a.x * b.y - a.y * b.x
}

fn dot(a: Vec2, b: Vec2) -> f32 {
    a.x * b.x + a.y * b.y
}

fn abs_sq(a: Vec2) -> f32 {
    dot(a, a)
}

fn normalize(a: Vec2) -> Vec2 {
    let inv = 1.0 / abs_sq(a).sqrt();
    Vec2::new(a.x * inv, a.y * inv)
}

/// RVO2 `leftOf(a, b, c)`: positive when c lies left of the line a → b.
fn left_of(a: Vec2, b: Vec2, c: Vec2) -> f32 {
    det(a - c, b - a)
}

/// RVO2 `distSqPointLineSegment(a, b, c)`.
fn dist_sq_point_segment(a: Vec2, b: Vec2, c: Vec2) -> f32 {
    let r = dot(c - a, b - a) / abs_sq(b - a);
    if r < 0.0 {
        abs_sq(c - a)
    } else if r > 1.0 {
        abs_sq(c - b)
    } else {
        abs_sq(c - (a + r * (b - a)))
    }
}

impl OrcaObstacles {
    /// RVO2 `addObstacle`: `points` counter-clockwise (2 points: a segment).
    pub fn add_polygon(&mut self, points: &[Vec2]) {
        let n = points.len();
        if n < 2 {
            return;
        }
        let base = self.vertices.len();
        for i in 0..n {
            let next = (i + 1) % n;
            let prev = (i + n - 1) % n;
            self.vertices.push(OrcaVertex {
                point: points[i],
                direction: normalize(points[next] - points[i]),
                convex: n == 2 || left_of(points[prev], points[i], points[next]) >= 0.0,
                next: base + next,
                prev: base + prev,
            });
        }
    }

    /// The file's shapes as RVO2 obstacles: discs as circumscribed 16-gons, boxes and closed
    /// polylines as their counter-clockwise rings, open polylines as one segment per edge.
    pub fn from_shapes(shapes: &[ObstacleShape]) -> Self {
        let mut out = Self::default();
        for s in shapes {
            match s {
                ObstacleShape::Circle { center, radius } => {
                    let k = CIRCLE_VERTICES as f32;
                    let r = radius / (std::f32::consts::PI / k).cos();
                    let ring: Vec<Vec2> = (0..CIRCLE_VERTICES)
                        .map(|i| {
                            let a = i as f32 / k * std::f32::consts::TAU;
                            *center + r * Vec2::new(a.cos(), a.sin())
                        })
                        .collect();
                    out.add_polygon(&ring);
                }
                ObstacleShape::Box {
                    center,
                    half_extents,
                    angle,
                } => {
                    let rot = Vec2::from_angle(*angle);
                    let ring: Vec<Vec2> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                        .iter()
                        .map(|&(sx, sy)| {
                            *center
                                + rot.rotate(Vec2::new(sx * half_extents.x, sy * half_extents.y))
                        })
                        .collect();
                    out.add_polygon(&ring);
                }
                ObstacleShape::Polyline {
                    points,
                    closed: true,
                } => out.add_polygon(points),
                ObstacleShape::Polyline {
                    points,
                    closed: false,
                } => {
                    for w in points.windows(2) {
                        out.add_polygon(w);
                    }
                }
            }
        }
        out
    }

    /// RVO2 `computeObstacleNeighbors` + `insertObstacleNeighbor`: edges whose line is within
    /// the range with the agent on their right (outside), within the range as segments,
    /// ascending by squared distance (ties in vertex order).
    pub fn neighbors(&self, pos: Vec2, range_sq: f32) -> Vec<usize> {
        let mut out: Vec<(f32, usize)> = Vec::new();
        for (i, v) in self.vertices.iter().enumerate() {
            let p2 = self.vertices[v.next].point;
            let agent_left_of_line = left_of(v.point, p2, pos);
            let dist_sq_line = agent_left_of_line * agent_left_of_line / abs_sq(p2 - v.point);
            if dist_sq_line < range_sq && agent_left_of_line < 0.0 {
                let dist_sq = dist_sq_point_segment(v.point, p2, pos);
                if dist_sq < range_sq {
                    out.push((dist_sq, i));
                    let mut k = out.len() - 1;
                    while k != 0 && dist_sq < out[k - 1].0 {
                        out[k] = out[k - 1];
                        k -= 1;
                    }
                    out[k] = (dist_sq, i);
                }
            }
        }
        out.into_iter().map(|(_, i)| i).collect()
    }

    /// The obstacle half-planes of `me` (RVO2 `computeNewVelocity`, obstacle part), in the
    /// order RVO2 builds them.
    pub fn lines(&self, me: &OrcaAgent, radius: f32, p: &OrcaParams) -> Vec<Line> {
        let range = p.time_horizon_obst * p.max_speed + radius;
        let inv_th = 1.0 / p.time_horizon_obst;
        let mut lines: Vec<Line> = Vec::new();
        let position = me.pos;
        let velocity = me.vel;
        for i in self.neighbors(position, range * range) {
            let mut o1 = self.vertices[i];
            let mut o2 = self.vertices[o1.next];
            let rel1 = o1.point - position;
            let rel2 = o2.point - position;
            let covered = lines.iter().any(|l| {
                det(inv_th * rel1 - l.point, l.direction) - inv_th * radius >= -RVO_EPSILON
                    && det(inv_th * rel2 - l.point, l.direction) - inv_th * radius >= -RVO_EPSILON
            });
            if covered {
                continue;
            }
            let dist_sq1 = abs_sq(rel1);
            let dist_sq2 = abs_sq(rel2);
            let radius_sq = radius * radius;
            let obstacle_vector = o2.point - o1.point;
            let s = dot(-rel1, obstacle_vector) / abs_sq(obstacle_vector);
            let dist_sq_line = abs_sq(-rel1 - s * obstacle_vector);
            if s < 0.0 && dist_sq1 <= radius_sq {
                if o1.convex {
                    lines.push(Line {
                        point: Vec2::ZERO,
                        direction: normalize(Vec2::new(-rel1.y, rel1.x)),
                    });
                }
                continue;
            } else if s > 1.0 && dist_sq2 <= radius_sq {
                if o2.convex && det(rel2, o2.direction) >= 0.0 {
                    lines.push(Line {
                        point: Vec2::ZERO,
                        direction: normalize(Vec2::new(-rel2.y, rel2.x)),
                    });
                }
                continue;
            } else if (0.0..1.0).contains(&s) && dist_sq_line <= radius_sq {
                lines.push(Line {
                    point: Vec2::ZERO,
                    direction: -o1.direction,
                });
                continue;
            }
            let leg = |rel: Vec2, dist_sq: f32| {
                let l = (dist_sq - radius_sq).sqrt();
                let left = Vec2::new(rel.x * l - rel.y * radius, rel.x * radius + rel.y * l);
                let right = Vec2::new(rel.x * l + rel.y * radius, -rel.x * radius + rel.y * l);
                let inv = 1.0 / dist_sq;
                (left * inv, right * inv)
            };
            let (mut left_leg, mut right_leg);
            let same;
            if s < 0.0 && dist_sq_line <= radius_sq {
                if !o1.convex {
                    continue;
                }
                o2 = o1;
                (left_leg, right_leg) = leg(rel1, dist_sq1);
                same = true;
            } else if s > 1.0 && dist_sq_line <= radius_sq {
                if !o2.convex {
                    continue;
                }
                o1 = o2;
                (left_leg, right_leg) = leg(rel2, dist_sq2);
                same = true;
            } else {
                left_leg = if o1.convex {
                    leg(rel1, dist_sq1).0
                } else {
                    -o1.direction
                };
                right_leg = if o2.convex {
                    leg(rel2, dist_sq2).1
                } else {
                    o1.direction
                };
                same = false;
            }
            let left_neighbor = self.vertices[o1.prev];
            let mut left_foreign = false;
            let mut right_foreign = false;
            if o1.convex && det(left_leg, -left_neighbor.direction) >= 0.0 {
                left_leg = -left_neighbor.direction;
                left_foreign = true;
            }
            if o2.convex && det(right_leg, o2.direction) <= 0.0 {
                right_leg = o2.direction;
                right_foreign = true;
            }
            let left_cut = inv_th * (o1.point - position);
            let right_cut = inv_th * (o2.point - position);
            let cut_vec = right_cut - left_cut;
            let t = if same {
                0.5
            } else {
                dot(velocity - left_cut, cut_vec) / abs_sq(cut_vec)
            };
            let t_left = dot(velocity - left_cut, left_leg);
            let t_right = dot(velocity - right_cut, right_leg);
            if (t < 0.0 && t_left < 0.0) || (same && t_left < 0.0 && t_right < 0.0) {
                let unit_w = normalize(velocity - left_cut);
                lines.push(Line {
                    direction: Vec2::new(unit_w.y, -unit_w.x),
                    point: left_cut + radius * inv_th * unit_w,
                });
                continue;
            } else if t > 1.0 && t_right < 0.0 {
                let unit_w = normalize(velocity - right_cut);
                lines.push(Line {
                    direction: Vec2::new(unit_w.y, -unit_w.x),
                    point: right_cut + radius * inv_th * unit_w,
                });
                continue;
            }
            #[expect(
                clippy::manual_range_contains,
                reason = "a NaN t must compare as in RVO2 (false), which `contains` would not"
            )]
            let dist_sq_cutoff = if t < 0.0 || t > 1.0 || same {
                f32::INFINITY
            } else {
                abs_sq(velocity - (left_cut + t * cut_vec))
            };
            let dist_sq_left = if t_left < 0.0 {
                f32::INFINITY
            } else {
                abs_sq(velocity - (left_cut + t_left * left_leg))
            };
            let dist_sq_right = if t_right < 0.0 {
                f32::INFINITY
            } else {
                abs_sq(velocity - (right_cut + t_right * right_leg))
            };
            let along = |direction: Vec2, from: Vec2| Line {
                direction,
                point: from + radius * inv_th * Vec2::new(-direction.y, direction.x),
            };
            if dist_sq_cutoff <= dist_sq_left && dist_sq_cutoff <= dist_sq_right {
                lines.push(along(-o1.direction, left_cut));
            } else if dist_sq_left <= dist_sq_right {
                if !left_foreign {
                    lines.push(along(left_leg, left_cut));
                }
            } else if !right_foreign {
                lines.push(along(-right_leg, right_cut));
            }
        }
        lines
    }
}

#[cfg(test)]
mod tests {
    use super::super::orca::orca_velocity_with_obstacles;
    use super::*;

    fn lone(pos: Vec2, vel: Vec2, pref: Vec2) -> OrcaAgent {
        OrcaAgent {
            pos,
            vel,
            pref_vel: pref,
        }
    }

    /// A wall along x = 1 (a segment from (1, −2) to (1, 2)).
    fn wall() -> OrcaObstacles {
        let mut o = OrcaObstacles::default();
        o.add_polygon(&[Vec2::new(1.0, -2.0), Vec2::new(1.0, 2.0)]);
        o
    }

    #[test]
    fn ring_convexity_follows_counter_clockwise_order() {
        let mut o = OrcaObstacles::default();
        // an L-shaped hexagon, counter-clockwise: one reflex corner at (1, 1)
        o.add_polygon(&[
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 2.0),
            Vec2::new(0.0, 2.0),
        ]);
        let convex: Vec<bool> = o.vertices.iter().map(|v| v.convex).collect();
        assert_eq!(convex, [true, true, true, false, true, true]);
        assert_eq!(o.vertices[5].next, 0);
        assert_eq!(o.vertices[0].prev, 5);
    }

    #[test]
    fn a_segment_is_seen_from_both_sides() {
        let o = wall();
        // range 3·1 + 0.15: both sides within range see exactly one edge of the pair
        assert_eq!(o.neighbors(Vec2::new(0.0, 0.0), 3.15f32.powi(2)), vec![1]);
        assert_eq!(o.neighbors(Vec2::new(2.0, 0.0), 3.15f32.powi(2)), vec![0]);
        assert!(o.neighbors(Vec2::new(5.0, 0.0), 3.15f32.powi(2)).is_empty());
    }

    #[test]
    fn agent_heading_into_a_wall_stops_short_of_it() {
        let p = OrcaParams::default();
        let o = wall();
        // 0.5 m from the wall's face, wanting 1 m/s straight into it
        let a = [lone(
            Vec2::new(0.5, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 0.0),
        )];
        let v = orca_velocity_with_obstacles(0, &a, &o, &p);
        // obstacle lines hold within τ_obst = 3 s: the gap of 0.35 m is not closed in 3 s
        assert!(v.x * p.time_horizon_obst <= 0.35 + 1e-4, "{v}");
        // parallel to the wall the agent is free
        let a = [lone(Vec2::new(0.5, 0.0), Vec2::ZERO, Vec2::new(0.0, 1.0))];
        let v = orca_velocity_with_obstacles(0, &a, &o, &p);
        assert!((v - Vec2::new(0.0, 1.0)).length() < 1e-5, "{v}");
    }

    #[test]
    fn without_obstacles_it_is_plain_orca() {
        let p = OrcaParams::default();
        let a = [
            lone(Vec2::new(-1.0, 0.0), Vec2::X, Vec2::X),
            lone(Vec2::new(1.0, 0.0), -Vec2::X, -Vec2::X),
        ];
        let empty = OrcaObstacles::default();
        assert_eq!(
            orca_velocity_with_obstacles(0, &a, &empty, &p),
            super::super::orca_velocity(0, &a, &p)
        );
    }

    #[test]
    fn discs_become_circumscribed_polygons() {
        let o = OrcaObstacles::from_shapes(&[ObstacleShape::Circle {
            center: Vec2::ZERO,
            radius: 1.0,
        }]);
        assert_eq!(o.vertices.len(), CIRCLE_VERTICES);
        assert!(o.vertices.iter().all(|v| v.convex));
        // every edge's midpoint lies on or outside the disc
        for v in &o.vertices {
            let mid = 0.5 * (v.point + o.vertices[v.next].point);
            assert!(mid.length() >= 1.0 - 1e-5, "{mid}");
        }
    }
}
