// What one evaluation of the constraint stack costs: the structured closed forms that run
// (guk.h, O(n + edges)) against the dense pseudo-inverse route they are tested against
// (guk_dense.h, O(dof³)), and a whole Fig. 3 run. Run: build/tests/guk_bench
// (add --benchmark_repetitions=5 --benchmark_report_aggregates_only=true for medians).

#include <random>

#include <benchmark/benchmark.h>

#include "engine/guk.h"
#include "engine/guk_dense.h"
#include "engine/presets.h"
#include "engine/simulation.h"
#include "tests/engine/test_scenarios.h"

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

}  // namespace
}  // namespace guk

BENCHMARK_MAIN();
