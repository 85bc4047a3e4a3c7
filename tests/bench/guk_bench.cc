// What one evaluation of the constraint stack costs: the structured closed forms that run
// (constraint_stack.h, O(n + edges)) against the dense pseudo-inverse route they are tested
// against (constraint_stack_dense.h, O(dof³)), and whole runs (Fig. 3, rings). Run:
// build/tests/guk_bench (add --benchmark_repetitions=5 --benchmark_report_aggregates_only=true for
// medians).

#include <algorithm>
#include <cstdio>
#include <numbers>
#include <optional>
#include <random>
#include <string_view>
#include <vector>

#include <benchmark/benchmark.h>

#include <nlohmann/json.hpp>

#include "engine/closest_pair.h"
#include "engine/constraint_stack.h"
#include "engine/constraint_stack_dense.h"
#include "engine/dynamics.h"
#include "engine/scenario/presets.h"
#include "engine/scenario/scenario_json.h"
#include "engine/simulation.h"
#include "server/process/heap_policy.h"
#include "tests/engine/test_scenarios.h"
#include "tests/support/ring_scenario.h"

namespace guk {
namespace {

Scenario BenchScenario(int followers, bool region) {
  std::mt19937_64 rng(followers);
  Scenario scenario = testing::RandomScenario(followers, rng, true);
  if (region) scenario.region = testing::TestRegion();
  return scenario;
}

struct Bench {
  Bench(int followers, bool region)
      : model(BuildModel(BenchScenario(followers, region))),
        controls(InitialControls(BenchScenario(followers, region))) {
    std::mt19937_64 rng(followers);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    for (int k = 0; k < model.dof; ++k) {
      q.push_back(k % 3 == 0 ? 20 + 29 * unit(rng) : k % 3 == 1 ? 14 * unit(rng) : unit(rng));
      q_dot.push_back(unit(rng));
    }
  }
  Model model;
  Controls controls;
  std::vector<double> q, q_dot;
};

void BM_StructuredStack(benchmark::State& state) {
  const bool region = state.range(1) != 0;
  Bench b(static_cast<int>(state.range(0)), region);
  Workspace ws(b.model);
  for (auto _ : state) {
    CalcAcceleration(b.model, b.controls, region, 1.0, b.q.data(), b.q_dot.data(), ws);
    benchmark::DoNotOptimize(ws.qddot.data());
  }
  state.counters["robots"] = static_cast<double>(state.range(0) + 1);
}
BENCHMARK(BM_StructuredStack)
    ->ArgsProduct({{4, 16, 64, 256, 1024, 16384}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

void BM_DenseStack(benchmark::State& state) {
  const bool region = state.range(1) != 0;
  Bench b(static_cast<int>(state.range(0)), region);
  Workspace ws(b.model);
  for (auto _ : state) {
    DenseStack dense =
        CalcDenseStack(b.model, b.controls, region, 1.0, b.q.data(), b.q_dot.data(), ws);
    benchmark::DoNotOptimize(dense.formation.data());
  }
  state.counters["robots"] = static_cast<double>(state.range(0) + 1);
}
BENCHMARK(BM_DenseStack)->ArgsProduct({{4, 16, 64}, {0, 1}})->Unit(benchmark::kMicrosecond);

void BM_Fig3Run(benchmark::State& state) {
  const ParseResult parsed = ParseScenario(*FindPreset("paper-fig3"));
  for (auto _ : state) {
    Simulation simulation(*parsed.scenario);
    while (!simulation.done()) simulation.Advance();
    benchmark::DoNotOptimize(simulation.frame().t);
  }
}
BENCHMARK(BM_Fig3Run)->Unit(benchmark::kMillisecond);

// One right-hand side evaluation (references, the stack, q̈) as the integrator calls it, for the
// shape a new user builds first: a `tree` topology and a rotating `circle` formation from the
// generators. The counter ns_per_robot is the issue-11 target (≤ 60 ns at n = 10⁵).
std::optional<Scenario> TreeCircleScenario(benchmark::State& state) {
  nlohmann::json doc = nlohmann::json::parse(R"({
    "version": 1,
    "robots": {"initial": {"generator": {"kind": "circle", "followers": 2, "radius": 50}}},
    "topology": {"generator": {"kind": "tree", "seed": 7}},
    "formation": {"params": {"w": 0.05},
                  "h": {"generator": {"kind": "circle", "radius": 50, "angular_velocity": "w"}}},
    "gains": {"alpha": 2, "beta": 1},
    "sim": {"t_end": 0.2, "dt_out": 0.2, "control_dt": 0.2}
  })");
  doc["robots"]["initial"]["generator"]["followers"] = state.range(0);
  ParseResult parsed = ParseScenario(doc);
  if (!parsed.scenario) state.SkipWithError(parsed.errors.front().message.c_str());
  return std::move(parsed.scenario);
}

// Times the right-hand side at the state x (q, then q̇) from the time t on.
void TimeRhs(benchmark::State& state, const Model& model, const Controls& controls, const State& x,
             double t) {
  Workspace ws(model);
  Dynamics dynamics{&model, &controls, &ws, false, nullptr};
  State dxdt(x.size(), 0.0);
  for (auto _ : state) {
    dynamics(x, dxdt, t);
    t += 1e-3;
    benchmark::DoNotOptimize(dxdt.data());
  }
  state.counters["robots"] = static_cast<double>(model.nodes);
  state.counters["ns_per_robot"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * model.nodes * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// At the robots' initial positions, headings and velocities zero.
void BM_TreeCircleRhs(benchmark::State& state) {
  const std::optional<Scenario> scenario = TreeCircleScenario(state);
  if (!scenario) return;
  const Model model = BuildModel(*scenario);
  State x(2 * model.dof, 0.0);
  for (int i = 0; i < model.nodes; ++i) {
    x[3 * i] = scenario->robots[i].x;
    x[3 * i + 1] = scenario->robots[i].y;
  }
  TimeRhs(state, model, InitialControls(*scenario), x, 0.0);
}
// Followers: 10³, 10⁴ and 10⁵ robots with the leader (10⁵ is the scenario limit).
BENCHMARK(BM_TreeCircleRhs)->Arg(999)->Arg(9999)->Arg(99999)->Unit(benchmark::kMicrosecond);

// The same at the state a run reaches at t = 0.2 s, robots turning and moving at their own
// speeds, as the integrator meets it (not set up: the run takes about 1 s at 10⁵).
void BM_TreeCircleRhsInMotion(benchmark::State& state) {
  const std::optional<Scenario> scenario = TreeCircleScenario(state);
  if (!scenario) return;
  Simulation simulation(*scenario);
  while (!simulation.done()) simulation.Advance();
  const Model& model = simulation.model();
  State x(2 * model.dof);
  for (int i = 0; i < model.nodes; ++i) {
    const RobotSample& robot = simulation.frame().robots[i];
    const double q[] = {robot.x, robot.y, robot.theta};
    const double q_dot[] = {robot.vx, robot.vy, robot.omega};
    std::copy(q, q + 3, x.begin() + 3 * i);
    std::copy(q_dot, q_dot + 3, x.begin() + model.dof + 3 * i);
  }
  TimeRhs(state, model, simulation.controls(), x, simulation.frame().t);
}
BENCHMARK(BM_TreeCircleRhsInMotion)->Arg(999)->Arg(99999)->Unit(benchmark::kMicrosecond);

// A whole run of a ring (issue 11 item 11: cost growth from 10³ to 10⁴ robots ≤ 12×): n robots
// start on a circle, off their rotating circle formation by a common offset, and run 2 s of
// simulated time with frames every 0.1 s (closest pair, metrics and all), as `guk run` would
// (without the CSV). Counters: steps, and CPU ns per robot per step.
void RingRun(benchmark::State& state, int followers, double radius) {
  const ParseResult parsed = ParseScenario(test_support::RingScenario(followers, radius));
  if (!parsed.scenario) {
    state.SkipWithError(parsed.errors.front().message.c_str());
    return;
  }
  long steps = 0;
  for (auto _ : state) {
    Simulation simulation(*parsed.scenario);
    while (!simulation.done()) simulation.Advance();
    steps = simulation.steps();
    benchmark::DoNotOptimize(simulation.frame().t);
  }
  state.counters["robots"] = followers + 1;
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["ns_per_robot_step"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * (followers + 1) * static_cast<double>(steps) * 1e-9,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
// 1 m spacing: the circle grows with n (159 m at 10³, 1 592 m at 10⁴), and with it the speed
// w·R of the reference; the error measure (engine/planar_error_checker.h) asks the same relative
// accuracy of it, so the steps stay the same.
void BM_RingRun(benchmark::State& state) {
  const int followers = static_cast<int>(state.range(0));
  RingRun(state, followers, test_support::OneMetreSpacing(followers + 1));
}
BENCHMARK(BM_RingRun)->Arg(999)->Arg(9999)->Unit(benchmark::kMillisecond);

// The same formation, 10× more robots: the 10³ ring's circle (159 m) at every n, so that the
// growth is the engine's, not that of the motion it is asked to follow.
void BM_RingRunSameCircle(benchmark::State& state) {
  RingRun(state, static_cast<int>(state.range(0)), test_support::OneMetreSpacing(1000));
}
BENCHMARK(BM_RingRunSameCircle)->Arg(999)->Arg(9999)->Unit(benchmark::kMillisecond);

// A frame's closest pair (min_robot_distance) on the ring of BM_RingRunSameCircle: robots on a
// curve, which fill few cells of their bounding box.
void BM_ClosestPairRing(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::vector<double> q(3 * n);
  for (int i = 0; i < n; ++i) {
    const double phi = 2 * std::numbers::pi * i / n;
    q[3 * i] = 159 * std::cos(phi);
    q[3 * i + 1] = 159 * std::sin(phi);
  }
  ClosestPairFinder finder;
  for (auto _ : state) benchmark::DoNotOptimize(finder.Find(q.data(), n));
  state.counters["pairs_per_robot"] = static_cast<double>(finder.pairs_compared()) / n;
  state.counters["ns_per_robot"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * n * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ClosestPairRing)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace guk

// As `guk` does, the process keeps the pages a run frees for the next
// (server/process/heap_policy.h);
// `--default_heap` leaves glibc's thresholds as they are, to compare.
int main(int argc, char** argv) {
  const auto end = std::remove(argv + 1, argv + argc, std::string_view("--default_heap"));
  const bool default_heap = end != argv + argc;
  argc = static_cast<int>(end - argv);
  argv[argc] = nullptr;
  if (!default_heap && !guk::KeepFreedHeap()) {
    std::fprintf(stderr, "the allocator did not take the heap policy\n");
    return 1;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
