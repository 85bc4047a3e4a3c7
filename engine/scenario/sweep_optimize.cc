// Reading an optimisation study's definition and scoring an evaluated run against it.

#include "engine/scenario/sweep_optimize.h"

#include <cmath>
#include <limits>
#include <string_view>

#include "engine/expr/expr.h"
#include "engine/scenario/reader.h"
#include "engine/scenario/sweep.h"
#include "engine/scenario/sweep_random.h"
#include "engine/scenario/sweep_summary.h"

namespace guk {

namespace {

using detail::Describe;
using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A whole number ≥ 0 (parsed text gives unsigned, a built document signed integers).
bool IsCount(const json& v) {
  return v.is_number_unsigned() || (v.is_number_integer() && v.get<std::int64_t>() >= 0);
}

// A figure of a run's summary (kSweepFigureColumns); NaN when the run has none.
double FigureOf(const json& summary, std::string_view column) {
  const json* value = nullptr;
  if (column == "breach_t" || column == "breach_robot") {
    const auto breach = summary.find("breach");
    if (breach == summary.end() || !breach->is_object()) return kNaN;
    const auto it = breach->find(column == "breach_t" ? "t" : "robot");
    if (it != breach->end()) value = &*it;
  } else if (const auto it = summary.find(std::string(column)); it != summary.end()) {
    value = &*it;
  }
  return value && value->is_number() ? value->get<double>() : kNaN;
}

// The figures as the expressions' named values, each at value (0 to check, or the run's).
std::vector<NamedValue> Figures(const json* summary) {
  std::vector<NamedValue> values;
  for (const char* column : kSweepFigureColumns) {
    values.push_back({column, summary ? FigureOf(*summary, column) : 0.0});
  }
  return values;
}

std::string FigureList() {
  std::string out;
  for (const char* column : kSweepFigureColumns)
    out += (out.empty() ? "" : ", ") + std::string(column);
  return out;
}

// Compiles source over the figures; an ExprError becomes an error at path (column shifted by
// offset when source is one side of a constraint).
bool CheckExpression(const std::string& source, const std::string& path, int offset,
                     std::vector<ValidationError>& errors) {
  try {
    ExpressionSet set(Figures(nullptr), {});
    set.Add(source, path);
  } catch (const ExprError& e) {
    std::string message =
        e.column() > 0 ? "col " + std::to_string(e.column() + offset) + ": " : std::string();
    const std::string& text = e.message();
    const std::size_t colon = text.find(": ");
    message += e.column() > 0 && colon != std::string::npos ? text.substr(colon + 2) : text;
    if (message.find("unknown name") != std::string::npos) {
      message += "; the figures are " + FigureList();
    }
    errors.push_back({path, message});
    return false;
  }
  return true;
}

double Evaluate(const std::string& source, const std::vector<NamedValue>& figures) {
  ExpressionSet set(figures, {});
  set.Add(source, "");
  Jet out;
  ExpressionSet::Scratch scratch;
  set.Evaluate(0.0, &out, scratch);
  return out.v;
}

std::optional<OptimizeConstraint> ReadConstraint(const json& value, const std::string& path,
                                                 std::vector<ValidationError>& errors) {
  const char* const hint = "must be \"EXPRESSION >= EXPRESSION\" or \"EXPRESSION <= EXPRESSION\"";
  if (!value.is_string()) {
    errors.push_back({path, std::string(hint) + ", got " + Describe(value)});
    return std::nullopt;
  }
  const std::string text = value.get<std::string>();
  const std::size_t ge = text.find(">=");
  const std::size_t le = text.find("<=");
  const std::size_t at = ge != std::string::npos ? ge : le;
  const std::size_t count =
      (ge != std::string::npos) + (le != std::string::npos) +
      (at != std::string::npos &&
       text.find(ge != std::string::npos ? ">=" : "<=", at + 2) != std::string::npos);
  if (count != 1) {
    errors.push_back({path, std::string(hint) + " with one comparison, got " + Describe(value)});
    return std::nullopt;
  }
  OptimizeConstraint c{text.substr(0, at), text.substr(at + 2), ge != std::string::npos, path};
  const bool lhs = CheckExpression(c.lhs, path, 0, errors);
  const bool rhs = CheckExpression(c.rhs, path, static_cast<int>(at) + 2, errors);
  if (!lhs || !rhs) return std::nullopt;
  return c;
}

}  // namespace

std::optional<OptimizeSpec> ReadOptimize(const json& optimize, std::size_t max_points,
                                         std::vector<ValidationError>& errors) {
  const std::size_t before = errors.size();
  if (!optimize.is_object()) {
    errors.push_back({"/optimize",
                      "must be an object {\"parameters\", \"objective\", \"constraints\", "
                      "\"algorithm\", \"budget\", \"starts\", \"seed\"}, got " +
                          Describe(optimize)});
    return std::nullopt;
  }
  static constexpr std::string_view kKeys[] = {"parameters", "objective", "constraints",
                                               "algorithm",  "budget",    "starts",
                                               "seed",       "tolerance"};
  for (const auto& [key, value] : optimize.items()) {
    bool known = false;
    for (std::string_view k : kKeys) known = known || key == k;
    if (!known) {
      errors.push_back({"/optimize/" + ParameterToken(key),
                        "unknown key; valid: parameters, objective, constraints, algorithm, "
                        "budget, starts, seed, tolerance"});
    }
  }
  OptimizeSpec spec;
  const auto parameters = optimize.find("parameters");
  if (parameters == optimize.end() || !parameters->is_object() || parameters->empty()) {
    errors.push_back({"/optimize/parameters",
                      "must be an object of bounds, e.g. {\"alpha\": [0.5, 12], \"beta\": "
                      "[0.05, 4]}"});
  } else {
    for (const auto& [key, value] : parameters->items()) {
      const std::string at = "/optimize/parameters/" + ParameterToken(key);
      const bool gain = key == "alpha" || key == "beta" || key == "gamma1" || key == "gamma2";
      if (!gain && !IsPointerParameter(key)) {
        errors.push_back({at, "unknown parameter '" + key +
                                  "'; an optimisation varies alpha, beta, gamma1, gamma2 or a "
                                  "JSON pointer to one number of the scenario"});
      }
    }
    for (const std::string& key : CanonicalParameters(*parameters)) {
      if (key.starts_with("initial.")) continue;  // refused above
      const std::string at = "/optimize/parameters/" + ParameterToken(key);
      if (IsPointerParameter(key)) {
        try {
          (void)json::json_pointer(key);
        } catch (const json::exception&) {
          errors.push_back(
              {at, "is not a JSON pointer (RFC 6901): '~' must be followed by 0 or 1"});
          continue;
        }
      }
      const json& bounds = (*parameters)[key];
      if (!bounds.is_array() || bounds.size() != 2 || !bounds[0].is_number() ||
          !bounds[1].is_number() || !std::isfinite(bounds[0].get<double>()) ||
          !std::isfinite(bounds[1].get<double>()) ||
          !(bounds[0].get<double>() < bounds[1].get<double>()) ||
          !std::isfinite(bounds[1].get<double>() - bounds[0].get<double>())) {
        errors.push_back({at,
                          "must be [lower, upper], two finite numbers with lower < upper and "
                          "upper - lower finite, got " +
                              Describe(bounds)});
        continue;
      }
      spec.parameters.push_back({key, bounds[0].get<double>(), bounds[1].get<double>()});
    }
  }
  const auto objective = optimize.find("objective");
  if (objective == optimize.end() || !objective->is_string()) {
    errors.push_back({"/optimize/objective",
                      "must be an expression over the figures to minimise, e.g. "
                      "\"settling_time\"; the figures are " +
                          FigureList()});
  } else if (CheckExpression(*objective, "/optimize/objective", 0, errors)) {
    spec.objective = *objective;
  }
  if (const auto it = optimize.find("constraints"); it != optimize.end()) {
    if (!it->is_array()) {
      errors.push_back({"/optimize/constraints",
                        "must be a list of \"EXPRESSION >= EXPRESSION\" or \"… <= …\""});
    } else {
      for (std::size_t i = 0; i < it->size(); ++i) {
        auto c = ReadConstraint((*it)[i], "/optimize/constraints/" + std::to_string(i), errors);
        if (c) spec.constraints.push_back(std::move(*c));
      }
    }
  }
  if (const auto it = optimize.find("algorithm"); it != optimize.end()) {
    bool known = false;
    std::string valid;
    for (const char* name : kOptimizeAlgorithms) {
      known = known || (it->is_string() && *it == name);
      valid += (valid.empty() ? "" : ", ") + std::string(name);
    }
    if (!known) {
      errors.push_back(
          {"/optimize/algorithm", "unknown algorithm " + Describe(*it) + "; valid: " + valid});
    } else {
      spec.algorithm = *it;
    }
  }
  if (const auto it = optimize.find("budget"); it != optimize.end()) {
    if (!IsCount(*it) || it->get<std::uint64_t>() < 1 || it->get<std::uint64_t>() > max_points) {
      errors.push_back(
          {"/optimize/budget",
           "must be an integer in [1, " + std::to_string(max_points) + "], got " + Describe(*it)});
    } else {
      spec.budget = it->get<std::size_t>();
    }
  }
  if (const auto it = optimize.find("starts"); it != optimize.end()) {
    if (!IsCount(*it) || it->get<std::uint64_t>() < 1 || it->get<std::uint64_t>() > 64) {
      errors.push_back({"/optimize/starts", "must be an integer in [1, 64], got " + Describe(*it)});
    } else {
      spec.starts = it->get<int>();
    }
  }
  if (spec.budget < static_cast<std::size_t>(spec.starts)) {
    errors.push_back({"/optimize/budget", "must be at least one evaluation per start (" +
                                              std::to_string(spec.starts) + ")"});
  }
  if (const auto it = optimize.find("seed"); it != optimize.end()) {
    if (!IsCount(*it)) {
      errors.push_back({"/optimize/seed", "must be an integer >= 0, got " + Describe(*it)});
    } else {
      spec.seed = it->get<std::uint64_t>();
    }
  }
  if (const auto it = optimize.find("tolerance"); it != optimize.end()) {
    if (!it->is_number() || !(it->get<double>() > 0) || !(it->get<double>() < 1)) {
      errors.push_back({"/optimize/tolerance", "must be a number in (0, 1), got " + Describe(*it)});
    } else {
      spec.tolerance = it->get<double>();
    }
  }
  if (errors.size() != before) return std::nullopt;
  return spec;
}

OptimizeFigures EvaluateFigures(const OptimizeSpec& spec, const json& summary) {
  OptimizeFigures out;
  out.margins.assign(spec.constraints.size(), kNaN);
  out.objective = kNaN;
  if (!summary.is_object()) return out;
  out.completed =
      summary.value("status", json()) == "completed" && summary.value("breach", json()).is_null();
  const std::vector<NamedValue> figures = Figures(&summary);
  out.objective = Evaluate(spec.objective, figures);
  bool within = true;
  for (std::size_t i = 0; i < spec.constraints.size(); ++i) {
    const OptimizeConstraint& c = spec.constraints[i];
    const double lhs = Evaluate(c.lhs, figures);
    const double rhs = Evaluate(c.rhs, figures);
    out.margins[i] = c.at_least ? rhs - lhs : lhs - rhs;
    within = within && out.margins[i] <= 0;  // false for NaN
  }
  out.feasible = out.completed && std::isfinite(out.objective) && within;
  return out;
}

std::vector<std::vector<double>> StartPoints(const OptimizeSpec& spec) {
  std::vector<std::vector<double>> starts;
  std::vector<double> middle;
  for (const OptimizeParameter& p : spec.parameters) middle.push_back(0.5 * (p.lower + p.upper));
  starts.push_back(std::move(middle));
  SweepRandom random(spec.seed);
  for (int s = 1; s < spec.starts; ++s) {
    std::vector<double> x;
    for (const OptimizeParameter& p : spec.parameters) {
      x.push_back(random.Draw({Distribution::kUniform, p.lower, p.upper}));
    }
    starts.push_back(std::move(x));
  }
  return starts;
}

json OptimizePointParameters(const OptimizeSpec& spec, const std::vector<double>& x) {
  json params = json::object();
  for (std::size_t i = 0; i < spec.parameters.size(); ++i) params[spec.parameters[i].key] = x[i];
  return params;
}

}  // namespace guk
