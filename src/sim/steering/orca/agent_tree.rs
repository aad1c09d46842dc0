//! RVO2's agent kd-tree (`KdTree::buildAgentTree`, `queryAgentTreeRecursive`,
//! `Agent::insertAgentNeighbor`), ported as it is because its visiting order breaks ties
//! between equally distant neighbours, and the order of ORCA's lines changes the solution.
//!
//! RVO2 keeps the tree's agent order between steps and re-partitions it in place, so a
//! long-lived simulator's ties depend on its history: [`AgentTree::build`] does the same on a
//! kept tree, and [`AgentTree::fresh`] is a new simulator's tree (agents in the order added).

use super::agent::OrcaAgent;

/// RVO2's `MAX_LEAF_SIZE`.
const MAX_LEAF_SIZE: usize = 10;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Node {
    begin: usize,
    end: usize,
    left: usize,
    right: usize,
    min_x: f32,
    max_x: f32,
    min_y: f32,
    max_y: f32,
}

/// The agent kd-tree over one step's agents.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AgentTree {
    /// Agent indices as the tree's leaves hold them (RVO2's `agents_`).
    order: Vec<usize>,
    nodes: Vec<Node>,
}

fn sqr(x: f32) -> f32 {
    x * x
}

/// `std::max(0.0f, x)`.
fn pos_part(x: f32) -> f32 {
    if 0.0 < x { x } else { 0.0 }
}

impl AgentTree {
    /// The tree a new RVO2 simulator builds over `agents` added in index order.
    pub fn fresh(agents: &[OrcaAgent]) -> Self {
        let mut t = Self::default();
        t.build(agents);
        t
    }

    /// RVO2 `buildAgentTree`: agents added since the last build join the end of the kept
    /// order, then the order is partitioned in place. A smaller crowd than the kept order
    /// (RVO2 never removes agents) starts a fresh order.
    pub fn build(&mut self, agents: &[OrcaAgent]) {
        let n = agents.len();
        if self.order.len() > n {
            self.order.clear();
        }
        if self.order.len() < n {
            self.order.extend(self.order.len()..n);
            self.nodes.resize(2 * n - 1, Node::default());
        }
        if n > 0 {
            self.build_node(agents, 0, n, 0);
        }
    }

    fn build_node(&mut self, agents: &[OrcaAgent], begin: usize, end: usize, node: usize) {
        let p = |k: usize| agents[self.order[k]].pos;
        let mut b = Node {
            begin,
            end,
            min_x: p(begin).x,
            max_x: p(begin).x,
            min_y: p(begin).y,
            max_y: p(begin).y,
            ..Node::default()
        };
        for k in begin + 1..end {
            // std::max / std::min argument order, so NaN handling matches
            b.max_x = if b.max_x < p(k).x { p(k).x } else { b.max_x };
            b.min_x = if p(k).x < b.min_x { p(k).x } else { b.min_x };
            b.max_y = if b.max_y < p(k).y { p(k).y } else { b.max_y };
            b.min_y = if p(k).y < b.min_y { p(k).y } else { b.min_y };
        }
        self.nodes[node] = b;
        if end - begin <= MAX_LEAF_SIZE {
            return;
        }
        let vertical = b.max_x - b.min_x > b.max_y - b.min_y;
        let split = if vertical {
            0.5 * (b.max_x + b.min_x)
        } else {
            0.5 * (b.max_y + b.min_y)
        };
        let key = |tree: &Self, k: usize| {
            let q = agents[tree.order[k]].pos;
            if vertical { q.x } else { q.y }
        };
        let (mut left, mut right) = (begin, end);
        while left < right {
            while left < right && key(self, left) < split {
                left += 1;
            }
            while right > left && key(self, right - 1) >= split {
                right -= 1;
            }
            if left < right {
                self.order.swap(left, right - 1);
                left += 1;
                right -= 1;
            }
        }
        if left == begin {
            left += 1;
        }
        self.nodes[node].left = node + 1;
        self.nodes[node].right = node + 2 * (left - begin);
        self.build_node(agents, begin, left, node + 1);
        self.build_node(agents, left, end, node + 2 * (left - begin));
    }

    /// RVO2 `computeAgentNeighbors` for agent `i`: the `max` nearest with
    /// `|p_i − p_j|² < range²`, ascending by squared distance, ties in the tree's order.
    pub fn neighbors(&self, i: usize, agents: &[OrcaAgent], range: f32, max: usize) -> Vec<usize> {
        let mut out: Vec<(f32, usize)> = Vec::with_capacity(max.min(agents.len()));
        if max > 0 && !self.nodes.is_empty() {
            let mut range_sq = range * range;
            self.query(i, agents, &mut range_sq, 0, max, &mut out);
        }
        out.into_iter().map(|(_, j)| j).collect()
    }

    /// Squared distance from `pos` to a node's bounding box, summed as RVO2 does.
    fn box_dist_sq(&self, node: usize, agent: &OrcaAgent) -> f32 {
        let b = &self.nodes[node];
        let (x, y) = (agent.pos.x, agent.pos.y);
        sqr(pos_part(b.min_x - x))
            + sqr(pos_part(x - b.max_x))
            + sqr(pos_part(b.min_y - y))
            + sqr(pos_part(y - b.max_y))
    }

    fn query(
        &self,
        i: usize,
        agents: &[OrcaAgent],
        range_sq: &mut f32,
        node: usize,
        max: usize,
        out: &mut Vec<(f32, usize)>,
    ) {
        let b = self.nodes[node];
        if b.end - b.begin <= MAX_LEAF_SIZE {
            for &j in &self.order[b.begin..b.end] {
                insert_neighbor(i, j, agents, range_sq, max, out);
            }
            return;
        }
        let me = &agents[i];
        let (dl, dr) = (self.box_dist_sq(b.left, me), self.box_dist_sq(b.right, me));
        let (near, d_near, far, d_far) = if dl < dr {
            (b.left, dl, b.right, dr)
        } else {
            (b.right, dr, b.left, dl)
        };
        if d_near < *range_sq {
            self.query(i, agents, range_sq, near, max, out);
            if d_far < *range_sq {
                self.query(i, agents, range_sq, far, max, out);
            }
        }
    }
}

/// RVO2 `Agent::insertAgentNeighbor`: an insertion into the sorted list, which once full
/// shrinks the search range to its farthest member.
fn insert_neighbor(
    i: usize,
    j: usize,
    agents: &[OrcaAgent],
    range_sq: &mut f32,
    max: usize,
    out: &mut Vec<(f32, usize)>,
) {
    if i == j {
        return;
    }
    let d = agents[i].pos - agents[j].pos;
    let dist_sq = d.x * d.x + d.y * d.y;
    if dist_sq < *range_sq {
        if out.len() < max {
            out.push((dist_sq, j));
        }
        let mut k = out.len() - 1;
        while k != 0 && dist_sq < out[k - 1].0 {
            out[k] = out[k - 1];
            k -= 1;
        }
        out[k] = (dist_sq, j);
        if out.len() == max {
            *range_sq = out[max - 1].0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    fn at(x: f32, y: f32) -> OrcaAgent {
        OrcaAgent {
            pos: Vec2::new(x, y),
            ..OrcaAgent::default()
        }
    }

    #[test]
    fn ties_follow_the_tree_order_not_the_index_order() {
        // 12 agents (more than a leaf holds) split at x = 4.5: agent 0 at x = 4 has agents 1
        // (x = 5, right half) and 11 (x = 3, swapped into the left half) at distance 1. The
        // query visits its own half first, so 11 comes before 1 (index order: [1, 11]).
        let xs = [
            4.0, 5.0, -1.0, 6.0, 7.0, 8.0, 9.0, 10.0, 10.0, 10.0, 10.0, 3.0,
        ];
        let a: Vec<OrcaAgent> = xs.iter().map(|&x| at(x, 0.0)).collect();
        let tree = AgentTree::fresh(&a);
        assert_eq!(tree.neighbors(0, &a, 20.0, 2), vec![11, 1]);
        assert_eq!(tree.neighbors(0, &a, 20.0, 3), vec![11, 1, 3]);
    }

    #[test]
    fn small_crowds_are_one_leaf_in_index_order() {
        let a = [at(0.0, 0.0), at(1.0, 0.0), at(-1.0, 0.0), at(0.0, 0.5)];
        let tree = AgentTree::fresh(&a);
        assert_eq!(tree.neighbors(0, &a, 5.0, 20), vec![3, 1, 2]);
        assert_eq!(tree.neighbors(0, &a, 5.0, 2), vec![3, 1]);
        assert!(tree.neighbors(0, &a, 5.0, 0).is_empty());
    }
}
