#include "engine/sweep.h"

#include <array>
#include <string_view>

#include "engine/samples_csv.h"

namespace guk {

namespace {

constexpr std::array<const char*, 4> kGainKeys = {"alpha", "beta", "gamma1", "gamma2"};

bool IsGainKey(const std::string& key) {
  for (const char* gain : kGainKeys) {
    if (key == gain) return true;
  }
  return false;
}

std::string LabelOf(const nlohmann::json& point) {
  std::string label;
  for (const auto& [key, value] : point.items()) {
    if (!label.empty()) label += ',';
    label += key + "=";
    if (value.is_number()) {
      AppendNumber(label, value.get<double>());
    } else {
      label += value.dump();
    }
  }
  return label.empty() ? "base" : label;
}

}  // namespace

bool IsSweep(const nlohmann::json& doc) {
  return doc.is_object() && doc.contains("kind") && doc["kind"] == "sweep";
}

SweepExpansion ExpandPoints(const nlohmann::json& scenario, const nlohmann::json& points) {
  SweepExpansion out;
  out.name = scenario.is_object() ? scenario.value("name", std::string("scenario")) : "scenario";
  if (!points.is_array() || points.empty()) {
    out.errors.push_back({"/points", "must be a non-empty array of gain objects"});
    return out;
  }
  for (std::size_t k = 0; k < points.size(); ++k) {
    const std::string at = "/points/" + std::to_string(k);
    const nlohmann::json& point = points[k];
    if (!point.is_object()) {
      out.errors.push_back({at, "must be an object of gains, e.g. {\"alpha\": 2, \"beta\": 1}"});
      continue;
    }
    nlohmann::json doc = scenario;
    bool point_ok = true;
    for (const auto& [key, value] : point.items()) {
      if (!IsGainKey(key)) {
        out.errors.push_back({at + "/" + key, "unknown gain '" + key +
                                                  "'; valid gains: alpha, beta, gamma1, gamma2"});
        point_ok = false;
      } else if (!value.is_number()) {
        out.errors.push_back({at + "/" + key, "must be a number, got " + value.dump()});
        point_ok = false;
      } else {
        doc["gains"][key] = value;
      }
    }
    if (!point_ok) continue;
    const std::string label = LabelOf(point);
    doc["name"] = out.name + " [" + label + "]";
    ParseResult parsed = ParseScenario(doc);
    if (!parsed.scenario) {
      for (const ValidationError& error : parsed.errors) {
        // A gain the point set is the point's error; anything else is the scenario's.
        constexpr std::string_view kGains = "/gains/";
        const std::string key =
            error.path.starts_with(kGains) ? error.path.substr(kGains.size()) : "";
        if (!key.empty() && point.contains(key)) {
          out.errors.push_back({at + "/" + key, error.message});
        } else {
          out.errors.push_back(
              {"/scenario" + error.path, error.message + " (point " + label + ")"});
        }
      }
      continue;
    }
    out.points.push_back({label, point, std::move(doc), std::move(*parsed.scenario)});
  }
  return out;
}

SweepExpansion ExpandSweep(const nlohmann::json& sweep, const ScenarioResolver& resolve) {
  const nlohmann::json* scenario = sweep.contains("scenario") ? &sweep["scenario"] : nullptr;
  std::optional<nlohmann::json> resolved;
  if (scenario && scenario->is_string()) {
    resolved = resolve(scenario->get<std::string>());
    if (!resolved) {
      return {{}, {}, {{"/scenario", "no scenario named '" + scenario->get<std::string>() + "'"}}};
    }
    scenario = &*resolved;
  }
  if (!scenario || !scenario->is_object()) {
    return {{}, {}, {{"/scenario", "must be a scenario name or a scenario object"}}};
  }
  SweepExpansion out =
      ExpandPoints(*scenario, sweep.contains("points") ? sweep["points"] : nlohmann::json());
  if (sweep.contains("name") && sweep["name"].is_string()) out.name = sweep["name"];
  return out;
}

}  // namespace guk
