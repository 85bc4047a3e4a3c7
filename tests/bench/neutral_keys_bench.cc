// What a neutral non-ideal key costs: paper-fig6 over its first 60 s with each key present but
// neutral (plant = model, a zero disturbance, σ = 0 and delay 0, every topology entry `active`
// at every t; under `wheels`, a torque limit above every torque) against the same run without
// it. The samples are the same bytes (tests/engine); this measures the time. Run:
// build/tests/guk_bench --benchmark_filter=NeutralKey --benchmark_repetitions=9
// --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <nlohmann/json.hpp>

#include "engine/scenario/presets.h"
#include "engine/scenario/scenario_json.h"
#include "engine/simulation.h"

namespace guk {
namespace {

enum NeutralKey { kNone, kPlant, kDisturbance, kSensing, kActive, kAll, kWheels, kWheelsLimit };

nlohmann::json NeutralScenario(int key) {
  nlohmann::json doc = *FindPreset("paper-fig6");
  doc["sim"]["t_end"] = 60;
  const auto plant = [&] { doc["plant"] = {{"params", {{"m", 1}, {"J", 1}}}}; };
  const auto disturbance = [&] {
    doc["disturbance"] = {{"force", {"0", "0", "0"}},
                          {"noise", {{"sigma", {0, 0, 0}}, {"seed", 7}}}};
  };
  const auto sensing = [&] {
    doc["sensing"] = {{"noise", {{"position", 0}, {"heading", 0}, {"velocity", 0}, {"seed", 3}}},
                      {"delay", 0}};
  };
  const auto active = [&] {
    for (auto& edge : doc["topology"]["edges"]) edge["active"] = "t >= 0";
    for (auto& link : doc["topology"]["leader"]) link["active"] = "t >= 0";
  };
  switch (key) {
    case kPlant:
      plant();
      break;
    case kDisturbance:
      disturbance();
      break;
    case kSensing:
      sensing();
      break;
    case kActive:
      active();
      break;
    case kAll:
      plant();
      disturbance();
      sensing();
      active();
      break;
    case kWheels:
      doc["sim"]["actuation"] = "wheels";
      break;
    case kWheelsLimit:
      doc["sim"]["actuation"] = "wheels";
      doc["actuation"] = {{"torque_limit", 1e6}};
      break;
    default:
      break;
  }
  return doc;
}

void BM_NeutralKey(benchmark::State& state) {
  const ParseResult parsed = ParseScenario(NeutralScenario(static_cast<int>(state.range(0))));
  for (auto _ : state) {
    Simulation simulation(*parsed.scenario);
    while (!simulation.done()) simulation.Advance();
    benchmark::DoNotOptimize(simulation.frame().t);
  }
}
// 0 none, 1 plant, 2 disturbance, 3 sensing, 4 active, 5 all four; 6 wheels, 7 wheels + limit.
BENCHMARK(BM_NeutralKey)->DenseRange(0, 7)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace guk
