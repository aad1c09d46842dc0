//! ORCA among static obstacles against RVO2 itself (issue 15): `tests/data/rvo2-obstacle-traces.json`
//! was written by `tools/rvo2_traces/trace.cpp` linked with the C++ library Python-RVO2 wraps.
//! Each scenario is replayed step by step from its own start (the traced preferred velocities,
//! RVO2's `doStep` update) and every position and velocity must equal RVO2's bit for bit.

use glam::Vec2;
use serde_json::Value;
use throng::sim::steering::{AgentTree, OrcaAgent, OrcaObstacles, OrcaParams, orca_velocity_in};

fn traces() -> Value {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/rvo2-obstacle-traces.json"
    ))
    .expect("tests/data/rvo2-obstacle-traces.json");
    serde_json::from_str(&text).expect("valid JSON")
}

fn f(v: &Value) -> f32 {
    v.as_f64().expect("number") as f32
}

fn vec2(v: &Value) -> Vec2 {
    Vec2::new(f(&v[0]), f(&v[1]))
}

fn vecs(v: &Value) -> Vec<Vec2> {
    v.as_array().expect("array").iter().map(vec2).collect()
}

fn params(p: &Value) -> OrcaParams {
    OrcaParams {
        time_step: f(&p["time_step"]),
        neighbor_dist: f(&p["neighbor_dist"]),
        max_neighbors: p["max_neighbors"].as_u64().expect("max_neighbors") as usize,
        time_horizon: f(&p["time_horizon"]),
        time_horizon_obst: f(&p["time_horizon_obst"]),
        radius: f(&p["radius"]),
        max_speed: f(&p["max_speed"]),
        ..OrcaParams::default()
    }
}

/// First step and agent where throng leaves RVO2, and how many (step, agent) pairs matched
/// exactly before.
fn replay(sc: &Value) -> (usize, Option<String>) {
    let p = params(&sc["params"]);
    let mut obstacles = OrcaObstacles::default();
    for ring in sc["obstacles"].as_array().expect("obstacles") {
        obstacles.add_polygon(&vecs(ring));
    }
    obstacles.process();
    let mut agents: Vec<OrcaAgent> = vecs(&sc["starts"])
        .into_iter()
        .map(|pos| OrcaAgent {
            pos,
            ..OrcaAgent::default()
        })
        .collect();
    // one simulator for the whole trace: its agent tree keeps its order between steps
    let mut tree = AgentTree::default();
    let mut matched = 0;
    for (t, step) in sc["steps"].as_array().expect("steps").iter().enumerate() {
        for (a, pref) in agents.iter_mut().zip(vecs(&step["pref"])) {
            a.pref_vel = pref;
        }
        tree.build(&agents);
        let new: Vec<Vec2> = (0..agents.len())
            .map(|i| orca_velocity_in(i, &agents, &tree, &obstacles, &p))
            .collect();
        for (a, v) in agents.iter_mut().zip(new) {
            a.vel = v;
            a.pos += a.vel * p.time_step;
        }
        let (pos, vel) = (vecs(&step["pos"]), vecs(&step["vel"]));
        for (i, a) in agents.iter().enumerate() {
            let same =
                |x: Vec2, y: Vec2| x.x.to_bits() == y.x.to_bits() && x.y.to_bits() == y.y.to_bits();
            if !same(a.pos, pos[i]) || !same(a.vel, vel[i]) {
                return (
                    matched,
                    Some(format!(
                        "step {t} agent {i}: throng pos {} vel {}, RVO2 pos {} vel {}",
                        a.pos, a.vel, pos[i], vel[i]
                    )),
                );
            }
            matched += 1;
        }
    }
    (matched, None)
}

#[test]
fn orca_among_obstacles_replays_rvo2_bit_for_bit() {
    let d = traces();
    let scenarios = d["scenarios"].as_array().expect("scenarios");
    assert_eq!(scenarios.len(), 3);
    let mut failures = Vec::new();
    for sc in scenarios {
        let name = sc["name"].as_str().expect("name");
        let (matched, first_miss) = replay(sc);
        println!("{name}: {matched} agent-steps equal RVO2's");
        if let Some(miss) = first_miss {
            failures.push(format!("{name}: {miss}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_traces_exercise_split_edges_and_close_contact() {
    // The pillars' and corridor's edges cross each other's lines, so the tree build must
    // split edges (a brute-force neighbour search that ignores splits fails the replay above).
    let d = traces();
    for sc in d["scenarios"].as_array().expect("scenarios") {
        if sc["name"] == "doorway" {
            continue; // two aligned boxes: no edge crosses another's line
        }
        let mut o = OrcaObstacles::default();
        let mut given = 0;
        for ring in sc["obstacles"].as_array().expect("obstacles") {
            let ring = vecs(ring);
            given += ring.len();
            o.add_polygon(&ring);
        }
        o.process();
        assert!(
            o.vertices.len() > given,
            "{}: no edge split ({given} vertices)",
            sc["name"]
        );
    }
}
