// What constraints given as data cost per evaluation of the stack (engine/user_constraints.h):
// K interval rows at level region on n + 1 robots (the structured path, O(n + K)), and an
// equality at level safety (the dense path, O(dof³)). Compare with BM_StructuredStack of
// guk_bench.cc, the same stack without constraints. Run: build/tests/guk_bench
// --benchmark_filter=Constraint

#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "engine/constraint_stack.h"
#include "engine/user_constraints.h"
#include "tests/engine/test_scenarios.h"

namespace guk {
namespace {

struct ConstraintBench {
  ConstraintBench(int followers, int rows, ConstraintLevel level) {
    std::mt19937_64 rng(followers);
    scenario = testing::RandomScenario(followers, rng, true);
    ConstraintConfig c;
    if (level == ConstraintLevel::kRegion) {
      // A disc every robot is outside of the inner band of: one row per listed robot.
      c.name = "arena";
      c.kind = ConstraintKind::kInterval;
      c.robot_set = ConstraintRobots::kList;
      for (int i = 0; i < rows; ++i) c.robot_list.push_back(i);
      c.expression = "hypot(x - 20, y)";
      c.outer_hi = 1000;
      c.inner_hi = 0.001;
    } else {
      c.name = "bar";
      c.kind = ConstraintKind::kEquality;
      c.expression = "hypot(x[2] - x[1], y[2] - y[1]) - 2.5";
      c.alpha = 3;
      c.beta = 2;
    }
    c.level = level;
    scenario.constraints = {c};
    model = BuildModel(scenario);
    controls = InitialControls(scenario);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    for (int k = 0; k < model.dof; ++k) {
      q.push_back(k % 3 == 0 ? 20 + 29 * unit(rng) : k % 3 == 1 ? 14 * unit(rng) : unit(rng));
      q_dot.push_back(unit(rng));
    }
  }
  Scenario scenario;
  Model model;
  Controls controls;
  std::vector<double> q, q_dot;
};

void BM_ConstraintRowsRegion(benchmark::State& state) {
  const int followers = static_cast<int>(state.range(0));
  const int rows = static_cast<int>(state.range(1));
  ConstraintBench b(followers, rows, ConstraintLevel::kRegion);
  Workspace ws(b.model);
  ConstraintSolver solver(b.scenario, b.model);
  solver.SampleActivity(b.model, 1.0, b.q.data(), b.q_dot.data());
  for (auto _ : state) {
    solver.CalcAcceleration(b.model, b.controls, false, 1.0, b.q.data(), b.q_dot.data(), ws,
                            nullptr, nullptr);
    benchmark::DoNotOptimize(ws.qddot.data());
  }
  state.counters["robots"] = followers + 1;
  state.counters["rows"] = static_cast<double>(solver.rows(ConstraintLevel::kRegion).size());
}
BENCHMARK(BM_ConstraintRowsRegion)
    ->ArgsProduct({{1024}, {1, 16, 256, 1025}})
    ->Unit(benchmark::kMicrosecond);

void BM_ConstraintSafetyEquality(benchmark::State& state) {
  const int followers = static_cast<int>(state.range(0));
  ConstraintBench b(followers, 1, ConstraintLevel::kSafety);
  Workspace ws(b.model);
  ConstraintSolver solver(b.scenario, b.model);
  solver.SampleActivity(b.model, 1.0, b.q.data(), b.q_dot.data());
  for (auto _ : state) {
    solver.CalcAcceleration(b.model, b.controls, false, 1.0, b.q.data(), b.q_dot.data(), ws,
                            nullptr, nullptr);
    benchmark::DoNotOptimize(ws.qddot.data());
  }
  state.counters["robots"] = followers + 1;
}
BENCHMARK(BM_ConstraintSafetyEquality)->Arg(4)->Arg(16)->Arg(64)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace guk
