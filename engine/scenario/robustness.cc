// The scenario keys of robots that differ from the model (engine/robustness_config.h): read
// with every violation under its JSON pointer, and written back.

#include <algorithm>
#include <set>

#include "engine/scenario/reader.h"
#include "engine/scenario/sections.h"

namespace guk::detail {

namespace {

using nlohmann::json;

void ReadPlantKeys(const ObjectReader& r, std::optional<double>& m, std::optional<double>& inertia,
                   std::optional<double>& d, std::optional<double>& l) {
  m = r.Number("m", Bound::kPositive);
  inertia = r.Number("J", Bound::kPositive);
  d = r.Number("d", Bound::kPositive);
  l = r.Number("l", Bound::kPositive);
}

void ReadPlant(const json& plant_json, int followers, Scenario& scenario, Errors& errors) {
  if (!ExpectObject(plant_json, "/plant", "{params, robots}", errors)) return;
  ObjectReader r(plant_json, "/plant", errors);
  r.RejectUnknownKeys({"params", "robots"});
  PlantConfig& plant = scenario.plant.emplace();
  if (const json* params = r.Find("params")) {
    if (ExpectObject(*params, r.PathOf("params"), "{m, J, d, l}", errors)) {
      const ObjectReader p(*params, r.PathOf("params"), errors);
      p.RejectUnknownKeys({"m", "J", "d", "l"});
      ReadPlantKeys(p, plant.m, plant.inertia, plant.d, plant.l);
    }
  }
  const json* robots = r.Find("robots");
  if (robots == nullptr) return;
  if (!robots->is_array()) {
    errors.push_back(
        {r.PathOf("robots"), "must be an array of {robot, m, J, d, l}, got " + Describe(*robots)});
    return;
  }
  std::set<long long> seen;
  for (std::size_t k = 0; k < robots->size(); ++k) {
    const std::string path = Pointer(r.PathOf("robots"), k);
    const json& entry = (*robots)[k];
    if (!ExpectObject(entry, path, "{robot, m, J, d, l}", errors)) continue;
    const ObjectReader e(entry, path, errors);
    e.RejectUnknownKeys({"robot", "m", "J", "d", "l"});
    PlantRobotOverride override_entry;
    ReadPlantKeys(e, override_entry.m, override_entry.inertia, override_entry.d, override_entry.l);
    const json* robot = e.Require("robot");
    if (robot == nullptr) continue;
    const auto id = ReadInteger(*robot, e.PathOf("robot"), errors);
    if (!id) continue;
    if (*id < 0 || (followers >= 0 && *id > followers)) {
      errors.push_back(
          {e.PathOf("robot"), "must be a robot id 0.." +
                                  (followers >= 0 ? std::to_string(followers) : std::string("n")) +
                                  " (0 is the leader), got " + std::to_string(*id)});
      continue;
    }
    if (!seen.insert(*id).second) {
      errors.push_back({e.PathOf("robot"),
                        "robot " + std::to_string(*id) + " is listed twice in /plant/robots"});
      continue;
    }
    override_entry.robot = static_cast<int>(*id);
    plant.robots.push_back(override_entry);
  }
}

// {"sigma": [σ_x, σ_y, σ_θ] (each ≥ 0), "seed": integer ≥ 0}.
std::optional<NoiseConfig> ReadNoise(const json& noise_json, const std::string& path,
                                     Errors& errors) {
  if (!ExpectObject(noise_json, path, "{sigma, seed}", errors)) return std::nullopt;
  ObjectReader r(noise_json, path, errors);
  r.RejectUnknownKeys({"sigma", "seed"});
  NoiseConfig noise;
  bool ok = true;
  if (const json* sigma = r.Require("sigma")) {
    if (!sigma->is_array() || sigma->size() != 3) {
      const std::string got =
          sigma->is_array() ? std::to_string(sigma->size()) + " entries" : Describe(*sigma);
      errors.push_back(
          {r.PathOf("sigma"),
           "must be an array of 3 standard deviations (the rows of eq. (1)), got " + got});
      ok = false;
    } else {
      for (std::size_t k = 0; k < 3; ++k) {
        const std::string at = Pointer(r.PathOf("sigma"), k);
        const auto value = ReadNumber((*sigma)[k], at, Bound::kAny, errors);
        if (value && *value < 0) {
          errors.push_back({at, "must be ≥ 0 (a standard deviation), got " + FormatNumber(*value)});
        }
        ok = ok && value && *value >= 0;
        if (value) noise.sigma[k] = *value;
      }
    }
  } else {
    ok = false;
  }
  if (const json* seed = r.Require("seed")) {
    const auto value = ReadInteger(*seed, r.PathOf("seed"), errors);
    if (value && *value < 0) {
      errors.push_back({r.PathOf("seed"), "must be an integer ≥ 0, got " + std::to_string(*value)});
    }
    ok = ok && value && *value >= 0;
    if (value) noise.seed = static_cast<std::uint64_t>(*value);
  } else {
    ok = false;
  }
  if (!ok) return std::nullopt;
  return noise;
}

void ReadDisturbance(const json& disturbance_json, const Scenario& scenario,
                     const ExprLimits& limits, Scenario& out, Errors& errors) {
  if (!ExpectObject(disturbance_json, "/disturbance", "{force}", errors)) return;
  ObjectReader r(disturbance_json, "/disturbance", errors);
  r.RejectUnknownKeys({"force", "noise"});
  DisturbanceConfig& disturbance = out.disturbance.emplace();
  if (const json* noise = r.Find("noise")) {
    disturbance.noise = ReadNoise(*noise, r.PathOf("noise"), errors);
  }
  const json* force = r.Find("force");
  if (force == nullptr) return;
  const std::string path = r.PathOf("force");
  if (!force->is_array() || force->size() != 3) {
    const std::string got =
        force->is_array() ? std::to_string(force->size()) + " entries" : Describe(*force);
    errors.push_back({path,
                      "must be an array of 3 expressions of t and i (the rows of eq. (1)), "
                      "got " +
                          got});
    return;
  }
  bool ok = true;
  for (std::size_t k = 0; k < 3; ++k) {
    auto source = ReadExpression((*force)[k], Pointer(path, k), errors);
    ok = ok && source.has_value();
    disturbance.force[k] = source.value_or("0");
  }
  if (!ok) return;
  // `i` is the node index in these expressions: a param or let of that name would hide it.
  const FormationConfig& formation = scenario.formation;
  for (const NamedValue& param : formation.params) {
    if (param.name == "i") {
      errors.push_back({"/formation/params/i",
                        "'i' is the node index in /disturbance/force: rename this param"});
      return;
    }
  }
  for (const NamedSource& let : formation.lets) {
    if (let.name == "i") {
      errors.push_back({let.path, "'i' is the node index in /disturbance/force: rename this let"});
      return;
    }
  }
  // Compiled once here so that an error is found before the run (the lets' own errors are
  // the formation's to report).
  try {
    std::vector<NamedValue> params = formation.params;
    params.push_back({"i", 0.0, "/disturbance/force"});
    ExpressionSet set(std::move(params), formation.lets, limits);
    for (int k = 0; k < 3; ++k) {
      try {
        set.Add(disturbance.force[k], disturbance.force_paths[k]);
      } catch (const ExprError& e) {
        errors.push_back({e.path().empty() ? path : e.path(), e.message()});
      }
    }
  } catch (const ExprError&) {
    // A broken param or let: reported under /formation.
  }
}

// {"noise": {"position", "heading", "velocity" (each ≥ 0, default 0), "seed"}, "delay": d ≥ 0}.
void ReadSensing(const json& sensing_json, Scenario& scenario, Errors& errors) {
  if (!ExpectObject(sensing_json, "/sensing", "{noise, delay}", errors)) return;
  ObjectReader r(sensing_json, "/sensing", errors);
  r.RejectUnknownKeys({"noise", "delay"});
  SensingConfig sensing;
  if (const json* noise = r.Find("noise")) {
    if (ExpectObject(*noise, r.PathOf("noise"), "{position, heading, velocity, seed}", errors)) {
      const ObjectReader n(*noise, r.PathOf("noise"), errors);
      n.RejectUnknownKeys({"position", "heading", "velocity", "seed"});
      const auto sigma = [&n, &errors](const char* key, double& out) {
        const auto value = n.Number(key);
        if (value && *value < 0) {
          errors.push_back(
              {n.PathOf(key), "must be ≥ 0 (a standard deviation), got " + FormatNumber(*value)});
        }
        if (value) out = *value;
      };
      sigma("position", sensing.position);
      sigma("heading", sensing.heading);
      sigma("velocity", sensing.velocity);
      if (const json* seed = n.Require("seed")) {
        const auto value = ReadInteger(*seed, n.PathOf("seed"), errors);
        if (value && *value < 0) {
          errors.push_back(
              {n.PathOf("seed"), "must be an integer ≥ 0, got " + std::to_string(*value)});
        }
        if (value && *value >= 0) sensing.seed = static_cast<std::uint64_t>(*value);
      }
    }
  }
  if (const json* delay = r.Find("delay")) {
    const std::string path = r.PathOf("delay");
    if (!delay->is_number_integer() && !delay->is_number_unsigned()) {
      errors.push_back({path, "must be an integer ≥ 0 (control periods), got " + Describe(*delay)});
    } else if (const auto value = ReadInteger(*delay, path, errors)) {
      if (*value < 0) {
        errors.push_back(
            {path, "must be an integer ≥ 0 (control periods), got " + std::to_string(*value)});
      } else {
        sensing.delay = static_cast<long>(*value);
      }
    }
  }
  if (!scenario.constraints.empty() && !sensing.neutral()) {
    errors.push_back({"/sensing",
                      "is not supported with /constraints: the constraint stack given as data "
                      "is evaluated from the exact state"});
  }
  scenario.sensing = sensing;
}

void ReadActuation(const json& actuation_json, Scenario& scenario, Errors& errors) {
  if (!ExpectObject(actuation_json, "/actuation", "{torque_limit}", errors)) return;
  ObjectReader r(actuation_json, "/actuation", errors);
  r.RejectUnknownKeys({"torque_limit"});
  scenario.actuation.torque_limit = r.Number("torque_limit", Bound::kPositive);
  if (scenario.actuation.torque_limit && scenario.sim.actuation != Actuation::kWheels) {
    errors.push_back({r.PathOf("torque_limit"),
                      "needs sim.actuation \"wheels\": under \"ideal\" the robot also feels a "
                      "force no wheel makes, which no torque limit bounds"});
  }
}

}  // namespace

void ReadRobustness(const json& doc, const ExprLimits& limits, Scenario& scenario, Errors& errors) {
  const int followers = scenario.robots.empty() ? -1 : scenario.followers();
  if (auto it = doc.find("plant"); it != doc.end()) ReadPlant(*it, followers, scenario, errors);
  if (auto it = doc.find("disturbance"); it != doc.end()) {
    ReadDisturbance(*it, scenario, limits, scenario, errors);
  }
  if (auto it = doc.find("sensing"); it != doc.end()) ReadSensing(*it, scenario, errors);
  if (auto it = doc.find("actuation"); it != doc.end()) ReadActuation(*it, scenario, errors);
}

void RobustnessToJson(const Scenario& scenario, json& doc) {
  if (scenario.plant) {
    const auto keys = [](json& out, const std::optional<double>& m,
                         const std::optional<double>& inertia, const std::optional<double>& d,
                         const std::optional<double>& l) {
      if (m) out["m"] = *m;
      if (inertia) out["J"] = *inertia;
      if (d) out["d"] = *d;
      if (l) out["l"] = *l;
    };
    const PlantConfig& plant = *scenario.plant;
    json params = json::object();
    keys(params, plant.m, plant.inertia, plant.d, plant.l);
    json robots = json::array();
    for (const PlantRobotOverride& entry : plant.robots) {
      json robot = {{"robot", entry.robot}};
      keys(robot, entry.m, entry.inertia, entry.d, entry.l);
      robots.push_back(std::move(robot));
    }
    doc["plant"] = {{"params", std::move(params)}, {"robots", std::move(robots)}};
  }
  if (scenario.disturbance) {
    const auto& force = scenario.disturbance->force;
    doc["disturbance"] = {{"force", json::array({force[0], force[1], force[2]})}};
    if (const auto& noise = scenario.disturbance->noise) {
      doc["disturbance"]["noise"] = {
          {"sigma", json::array({noise->sigma[0], noise->sigma[1], noise->sigma[2]})},
          {"seed", noise->seed}};
    }
  }
  if (const auto& sensing = scenario.sensing) {
    doc["sensing"] = {{"noise",
                       {{"position", sensing->position},
                        {"heading", sensing->heading},
                        {"velocity", sensing->velocity},
                        {"seed", sensing->seed}}},
                      {"delay", sensing->delay}};
  }
  if (scenario.actuation.torque_limit) {
    doc["actuation"] = {{"torque_limit", *scenario.actuation.torque_limit}};
  }
}

}  // namespace guk::detail
