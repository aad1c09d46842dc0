// Traces RVO2 (the C++ library Python-RVO2 wraps) among static obstacles, for
// tests/orca_obstacle_parity.rs. Build and run with generate.sh; writes JSON on stdout.
// Each scenario lists its parameters, obstacles (vertex rings as passed to addObstacle) and
// start positions; each step the preferred velocities set and the positions and velocities
// after doStep. Floats are printed with 9 significant digits, which round-trips an f32.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "RVO.h"

using RVO::Vector2;

struct Params {
  float time_step, neighbor_dist;
  size_t max_neighbors;
  float time_horizon, time_horizon_obst, radius, max_speed, pref_speed;
};

struct Scenario {
  std::string name;
  Params p;
  std::vector<std::vector<Vector2>> obstacles;
  std::vector<Vector2> starts, goals;
  int steps;
};

static void pt(const Vector2 &v) { std::printf("[%.9g,%.9g]", v.x(), v.y()); }

static void pts(const std::vector<Vector2> &vs) {
  std::printf("[");
  for (size_t i = 0; i < vs.size(); ++i) {
    if (i) std::printf(",");
    pt(vs[i]);
  }
  std::printf("]");
}

static std::vector<Vector2> box(float cx, float cy, float hx, float hy, float angle) {
  const float c = std::cos(angle), s = std::sin(angle);
  const float corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  std::vector<Vector2> out;
  for (auto &k : corners) {
    const float x = k[0] * hx, y = k[1] * hy;
    out.push_back(Vector2(cx + c * x - s * y, cy + s * x + c * y));
  }
  return out;
}

static std::vector<Vector2> ngon(float cx, float cy, float r, int n) {
  std::vector<Vector2> out;
  for (int i = 0; i < n; ++i) {
    const float a = 6.28318530718f * i / n;
    out.push_back(Vector2(cx + r * std::cos(a), cy + r * std::sin(a)));
  }
  return out;
}

static void run(const Scenario &sc, bool first) {
  const Params &p = sc.p;
  RVO::RVOSimulator sim(p.time_step, p.neighbor_dist, p.max_neighbors, p.time_horizon,
                        p.time_horizon_obst, p.radius, p.max_speed);
  for (auto &o : sc.obstacles) sim.addObstacle(o);
  sim.processObstacles();
  for (auto &s : sc.starts) sim.addAgent(s);
  std::printf("%s{\"name\":\"%s\",\"params\":{\"time_step\":%.9g,\"neighbor_dist\":%.9g,"
              "\"max_neighbors\":%zu,\"time_horizon\":%.9g,\"time_horizon_obst\":%.9g,"
              "\"radius\":%.9g,\"max_speed\":%.9g},\n\"obstacles\":[",
              first ? "" : ",\n", sc.name.c_str(), p.time_step, p.neighbor_dist, p.max_neighbors,
              p.time_horizon, p.time_horizon_obst, p.radius, p.max_speed);
  for (size_t i = 0; i < sc.obstacles.size(); ++i) {
    if (i) std::printf(",");
    pts(sc.obstacles[i]);
  }
  std::printf("],\n\"starts\":");
  pts(sc.starts);
  std::printf(",\n\"steps\":[");
  const size_t n = sc.starts.size();
  for (int t = 0; t < sc.steps; ++t) {
    std::vector<Vector2> pref(n), pos(n), vel(n);
    for (size_t i = 0; i < n; ++i) {
      Vector2 to_goal = sc.goals[i] - sim.getAgentPosition(i);
      const float d = RVO::abs(to_goal);
      pref[i] = d > p.pref_speed ? to_goal * (p.pref_speed / d) : to_goal;
      sim.setAgentPrefVelocity(i, pref[i]);
    }
    sim.doStep();
    for (size_t i = 0; i < n; ++i) {
      pos[i] = sim.getAgentPosition(i);
      vel[i] = sim.getAgentVelocity(i);
    }
    std::printf("%s\n{\"pref\":", t ? "," : "");
    pts(pref);
    std::printf(",\"pos\":");
    pts(pos);
    std::printf(",\"vel\":");
    pts(vel);
    std::printf("}");
  }
  std::printf("]}");
}

int main() {
  std::vector<Scenario> all;
  {  // a wall with a 1 m door; two groups cross it from both sides
    Scenario sc{"doorway", {0.1f, 5.0f, 20, 3.0f, 3.0f, 0.15f, 1.0f, 1.0f}, {}, {}, {}, 150};
    sc.obstacles.push_back(box(0.0f, -2.5f, 0.1f, 2.0f, 0.0f));
    sc.obstacles.push_back(box(0.0f, 2.5f, 0.1f, 2.0f, 0.0f));
    for (int i = 0; i < 8; ++i) {
      const float y = -1.4f + 0.4f * i;
      sc.starts.push_back(Vector2(-2.0f - 0.3f * (i % 3), y));
      sc.goals.push_back(Vector2(3.0f, -y));
      sc.starts.push_back(Vector2(2.2f + 0.3f * (i % 2), y + 0.1f));
      sc.goals.push_back(Vector2(-3.0f, y));
    }
    all.push_back(sc);
  }
  {  // pillars (16-gons), a concave L, a free segment; 20 agents swap across a circle
    Scenario sc{"pillars", {0.1f, 5.0f, 20, 3.0f, 3.0f, 0.15f, 1.0f, 0.5f}, {}, {}, {}, 180};
    sc.obstacles.push_back(ngon(0.0f, 0.0f, 0.5f, 16));
    sc.obstacles.push_back(ngon(1.5f, 1.2f, 0.3f, 16));
    sc.obstacles.push_back(ngon(-1.4f, -1.0f, 0.35f, 16));
    sc.obstacles.push_back({Vector2(-2.0f, 1.0f), Vector2(-1.0f, 1.0f), Vector2(-1.0f, 1.4f),
                            Vector2(-1.6f, 1.4f), Vector2(-1.6f, 2.2f), Vector2(-2.0f, 2.2f)});
    sc.obstacles.push_back({Vector2(1.0f, -2.0f), Vector2(2.2f, -1.1f)});
    for (int i = 0; i < 20; ++i) {
      const float a = 6.28318530718f * i / 20 + 0.05f;
      const Vector2 s(3.5f * std::cos(a), 3.5f * std::sin(a));
      sc.starts.push_back(s);
      sc.goals.push_back(-s);
    }
    all.push_back(sc);
  }
  {  // a corridor of 1 m wall segments (collinear edges), a rotated box; bidirectional flow,
     // larger agents and a neighbour cap below the crowd size
    Scenario sc{"corridor", {0.1f, 4.0f, 6, 2.0f, 1.5f, 0.25f, 1.2f, 1.0f}, {}, {}, {}, 180};
    for (int k = -5; k < 5; ++k) {
      sc.obstacles.push_back({Vector2(float(k), -1.2f), Vector2(float(k + 1), -1.2f)});
      sc.obstacles.push_back({Vector2(float(k + 1), 1.2f), Vector2(float(k), 1.2f)});
    }
    sc.obstacles.push_back(box(0.5f, 0.1f, 0.3f, 0.15f, 0.5236f));
    for (int i = 0; i < 6; ++i) {
      const float y = -0.75f + 0.3f * i;
      sc.starts.push_back(Vector2(-4.5f + 0.4f * (i % 2), y));
      sc.goals.push_back(Vector2(4.5f, y));
      sc.starts.push_back(Vector2(4.4f - 0.4f * (i % 2), -y + 0.05f));
      sc.goals.push_back(Vector2(-4.5f, -y));
    }
    all.push_back(sc);
  }
  std::printf("{\"source\":\"tools/rvo2_traces/trace.cpp on RVO2 2.0 from Python-RVO2 "
              "(sybrenstuvel/Python-RVO2 c2c46ba), g++ -O2\",\"scenarios\":[\n");
  for (size_t i = 0; i < all.size(); ++i) run(all[i], i == 0);
  std::printf("]}\n");
}
