//! RVO2's static obstacles for ORCA (`RVO::Simulator::addObstacle`, `processObstacles`,
//! `Agent::computeNewVelocity`, obstacle part): polygons as rings of vertices in
//! counter-clockwise order, a 2-point obstacle a segment seen from both sides, obstacle lines
//! built with `timeHorizonObst` before the agent lines so that `linearProgram3` keeps them hard.
//!
//! Neighbours come from RVO2's obstacle kd-tree (`KdTree::buildObstacleTreeRecursive`,
//! `queryObstacleTreeRecursive`), ported as it is: the build splits edges that cross a split
//! line into new vertices, and those split edges and the query's visiting order (which breaks
//! distance ties) change which lines ORCA builds. `tests/orca_obstacle_parity.rs` replays
//! RVO2 traces (`tools/rvo2_traces/`) bit for bit.

use super::agent::{Line, OrcaAgent, OrcaParams, RVO_EPSILON};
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

/// A node of RVO2's obstacle kd-tree: the edge leaving `vertex` splits the plane; `left` holds
/// the edges left of its line.
#[derive(Clone, Copy, Debug, PartialEq)]
struct TreeNode {
    vertex: usize,
    left: Option<usize>,
    right: Option<usize>,
}

/// Every obstacle as RVO2 holds them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OrcaObstacles {
    /// All vertices; each obstacle is a ring. After [`Self::process`] this includes the
    /// vertices the kd-tree build inserted where it split edges.
    pub vertices: Vec<OrcaVertex>,
    nodes: Vec<TreeNode>,
    root: Option<usize>,
    processed: bool,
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
    /// RVO2 `addObstacle`: `points` counter-clockwise (2 points: a segment). Call
    /// [`Self::process`] after the last one.
    pub fn add_polygon(&mut self, points: &[Vec2]) {
        let n = points.len();
        if n < 2 {
            return;
        }
        self.processed = false;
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
        out.process();
        out
    }

    /// RVO2 `processObstacles`: builds the obstacle kd-tree over every vertex's edge (in the
    /// order they were added), splitting edges as RVO2 does.
    pub fn process(&mut self) {
        self.nodes.clear();
        self.root = self.build((0..self.vertices.len()).collect());
        self.processed = true;
    }

    /// `(max, min)` of a split's two sides, RVO2's balance key (compared lexicographically).
    fn balance(left: usize, right: usize) -> (usize, usize) {
        (left.max(right), left.min(right))
    }

    /// Which side of edge `i`'s line edge `j` lies on: `(left, right)`; both when it crosses.
    fn sides(&self, i: usize, j: usize) -> (f32, f32) {
        let (i1, i2) = (
            self.vertices[i].point,
            self.vertices[self.vertices[i].next].point,
        );
        let (j1, j2) = (
            self.vertices[j].point,
            self.vertices[self.vertices[j].next].point,
        );
        (left_of(i1, i2, j1), left_of(i1, i2, j2))
    }

    /// RVO2 `KdTree::buildObstacleTreeRecursive`.
    fn build(&mut self, edges: Vec<usize>) -> Option<usize> {
        if edges.is_empty() {
            return None;
        }
        let (mut optimal, mut min_left, mut min_right) = (0, edges.len(), edges.len());
        for (a, &i) in edges.iter().enumerate() {
            let (mut left, mut right) = (0, 0);
            for (b, &j) in edges.iter().enumerate() {
                if a == b {
                    continue;
                }
                let (j1, j2) = self.sides(i, j);
                if j1 >= -RVO_EPSILON && j2 >= -RVO_EPSILON {
                    left += 1;
                } else if j1 <= RVO_EPSILON && j2 <= RVO_EPSILON {
                    right += 1;
                } else {
                    left += 1;
                    right += 1;
                }
                if Self::balance(left, right) >= Self::balance(min_left, min_right) {
                    break;
                }
            }
            if Self::balance(left, right) < Self::balance(min_left, min_right) {
                (optimal, min_left, min_right) = (a, left, right);
            }
        }
        let i = edges[optimal];
        let (mut lefts, mut rights) = (Vec::with_capacity(min_left), Vec::with_capacity(min_right));
        for (b, &j) in edges.iter().enumerate() {
            if b == optimal {
                continue;
            }
            let (j1_left, j2_left) = self.sides(i, j);
            if j1_left >= -RVO_EPSILON && j2_left >= -RVO_EPSILON {
                lefts.push(j);
            } else if j1_left <= RVO_EPSILON && j2_left <= RVO_EPSILON {
                rights.push(j);
            } else {
                // split edge j where it crosses edge i's line
                let i1 = self.vertices[i].point;
                let i2 = self.vertices[self.vertices[i].next].point;
                let j1 = self.vertices[j].point;
                let j2_index = self.vertices[j].next;
                let j2 = self.vertices[j2_index].point;
                let t = det(i2 - i1, j1 - i1) / det(i2 - i1, j1 - j2);
                let split = self.vertices.len();
                self.vertices.push(OrcaVertex {
                    point: j1 + t * (j2 - j1),
                    direction: self.vertices[j].direction,
                    convex: true,
                    next: j2_index,
                    prev: j,
                });
                self.vertices[j].next = split;
                self.vertices[j2_index].prev = split;
                if j1_left > 0.0 {
                    lefts.push(j);
                    rights.push(split);
                } else {
                    rights.push(j);
                    lefts.push(split);
                }
            }
        }
        let node = self.nodes.len();
        self.nodes.push(TreeNode {
            vertex: i,
            left: None,
            right: None,
        });
        self.nodes[node].left = self.build(lefts);
        self.nodes[node].right = self.build(rights);
        Some(node)
    }

    /// RVO2 `computeObstacleNeighbors` (`queryObstacleTreeRecursive` + `insertObstacleNeighbor`):
    /// edges within the range as segments whose line has the agent on its right (outside),
    /// ascending by squared distance, ties in the tree's visiting order.
    pub fn neighbors(&self, pos: Vec2, range_sq: f32) -> Vec<usize> {
        debug_assert!(
            self.processed || self.vertices.is_empty(),
            "OrcaObstacles::process must follow add_polygon"
        );
        let mut out: Vec<(f32, usize)> = Vec::new();
        self.query(self.root, pos, range_sq, &mut out);
        out.into_iter().map(|(_, i)| i).collect()
    }

    /// RVO2 `KdTree::queryObstacleTreeRecursive`.
    fn query(&self, node: Option<usize>, pos: Vec2, range_sq: f32, out: &mut Vec<(f32, usize)>) {
        let Some(node) = node.map(|n| self.nodes[n]) else {
            return;
        };
        let v = self.vertices[node.vertex];
        let p2 = self.vertices[v.next].point;
        let agent_left_of_line = left_of(v.point, p2, pos);
        let (near, far) = if agent_left_of_line >= 0.0 {
            (node.left, node.right)
        } else {
            (node.right, node.left)
        };
        self.query(near, pos, range_sq, out);
        let dist_sq_line = agent_left_of_line * agent_left_of_line / abs_sq(p2 - v.point);
        if dist_sq_line < range_sq {
            if agent_left_of_line < 0.0 {
                let dist_sq = dist_sq_point_segment(v.point, p2, pos);
                if dist_sq < range_sq {
                    out.push((dist_sq, node.vertex));
                    let mut k = out.len() - 1;
                    while k != 0 && dist_sq < out[k - 1].0 {
                        out[k] = out[k - 1];
                        k -= 1;
                    }
                    out[k] = (dist_sq, node.vertex);
                }
            }
            self.query(far, pos, range_sq, out);
        }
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
    use super::super::velocity::orca_velocity_with_obstacles;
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
        o.process();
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
            super::super::velocity::orca_velocity(0, &a, &p)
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
