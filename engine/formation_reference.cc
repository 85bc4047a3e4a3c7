#include "engine/formation_reference.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <string>

#include "engine/expr/jet_math.h"

namespace guk {

std::array<double, 2> FormationGridSlot(int i, long long columns) {
  const long long k = i - 1;
  const long long row = k / columns;
  const long long col = k % columns;
  return {-static_cast<double>(row + 1), static_cast<double>(col) - (columns - 1) / 2.0};
}

std::array<long long, 2> CircleOffsetFraction(int i, int followers) {
  const long long p = 2LL * (i - 1);
  const long long q = followers;
  if (p == 0) return {0, 1};
  const long long g = std::gcd(p, q);
  return {p / g, q / g};
}

double CircleOffsetValue(int i, int followers) {
  const auto [p, q] = CircleOffsetFraction(i, followers);
  // The text is "pi", "p*pi", "pi/q" or "p*pi/q"; its constants fold in this order.
  const double numerator = p == 1 ? std::numbers::pi : static_cast<double>(p) * std::numbers::pi;
  return q == 1 ? numerator : numerator / static_cast<double>(q);
}

std::optional<double> PlainNumber(std::string_view source) {
  const bool plain = !source.empty() && std::all_of(source.begin(), source.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c)) || c == '.';
  });
  if (!plain) return std::nullopt;
  double value = 0;
  const auto [end, error] = std::from_chars(source.data(), source.data() + source.size(), value);
  if (error != std::errc() || end != source.data() + source.size()) return std::nullopt;
  return value;
}

References::References() : expressions_({}, {}) {}
References::~References() = default;
References::References(References&&) noexcept = default;
References& References::operator=(References&&) noexcept = default;

References::References(const Scenario& scenario)
    : expressions_(scenario.formation.params, scenario.formation.lets, ExprLimits{}),
      followers_(scenario.followers()) {
  const FormationConfig& formation = scenario.formation;
  if (formation.generator) {
    const FormationGenerator& g = *formation.generator;
    if (g.followers != followers_) {
      throw std::invalid_argument("formation generator for " + std::to_string(g.followers) +
                                  " followers in a scenario of " + std::to_string(followers_));
    }
    const auto add = [&](const std::string& source, const char* key) {
      return expressions_.Add(source, g.path + "/" + key);
    };
    shape_ = g.shape;
    coefficients_.resize(static_cast<std::size_t>(followers_));
    if (g.shape == FormationShape::kCircle) {
      radius_ = add(g.radius, "radius");
      // "0" is left out of the angle's text, so it is left out here.
      if (g.angular_velocity != "0")
        angular_velocity_ = add(g.angular_velocity, "angular_velocity");
      if (g.phase != "0") phase_ = add(g.phase, "phase");
      if (angular_velocity_ >= 0 || phase_ >= 0) {
        // sin and cos of the base angle ω t + phase, as the expanded text has them (follower
        // 1's angle); every other angle is the base plus a constant, so its sin and cos come
        // by angle addition from these, as the graph computes the text's.
        std::string base;
        if (angular_velocity_ >= 0) base = "(" + g.angular_velocity + ")*t";
        if (phase_ >= 0) base += (base.empty() ? "(" : " + (") + g.phase + ")";
        const char* key = angular_velocity_ >= 0 ? "angular_velocity" : "phase";
        sin_base_ = add("sin(" + base + ")", key);
        cos_base_ = add("cos(" + base + ")", key);
      }
      offsets_.resize(static_cast<std::size_t>(followers_));
      for (int i = 2; i <= followers_; ++i) {
        offsets_[i - 1] = CircleOffsetValue(i, followers_);
        coefficients_[i - 1] = {std::cos(offsets_[i - 1]), std::sin(offsets_[i - 1])};
      }
    } else {
      spacing_number_ = PlainNumber(g.spacing);
      if (!spacing_number_) spacing_ = add(g.spacing, "spacing");
      theta_ = add(g.theta, "theta");
      for (int i = 1; i <= followers_; ++i) {
        coefficients_[i - 1] = g.shape == FormationShape::kLine
                                   ? std::array{i * g.direction[0], i * g.direction[1]}
                                   : FormationGridSlot(i, g.columns);
      }
    }
  } else {
    const auto& h = formation.h;
    if (h.size() != static_cast<std::size_t>(followers_)) {
      throw std::invalid_argument("formation with " + std::to_string(h.size()) + " entries for " +
                                  std::to_string(followers_) + " followers");
    }
    for (std::size_t i = 0; i < h.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        const bool has_path = i < formation.h_paths.size();
        const std::string path =
            has_path ? formation.h_paths[i][k]
                     : "/formation/h/" + std::to_string(i) + "/" + std::to_string(k);
        expressions_.Add(h[i][k], path);
      }
    }
  }
  if (scenario.leader.mode == LeaderMode::kReference) {
    leader_at_ = expressions_.size();
    for (int k = 0; k < 3; ++k) {
      expressions_.Add(scenario.leader.q[k], "/leader/q/" + std::to_string(k));
    }
  }
}

void References::PrepareScratch(Scratch& scratch) const {
  expressions_.PrepareScratch(scratch.expr);
  expressions_.PrepareScratch(scratch.lanes);
}

void References::Expect(const double* t, int count, Scratch& scratch) const {
  scratch.expected_count = std::clamp(count, 0, JetLanes::kCount);
  std::copy(t, t + scratch.expected_count, scratch.expected);
  scratch.lanes_computed = false;
}

namespace {

// A jet with what the expression graph knows of it: a folded constant or a computed node. The
// graph folds an operation on constants into a constant (with +0 derivatives, whatever signs
// the operation gave them), so the closed form must fold where it does to give the same bits.
struct Term {
  Jet jet;
  bool constant = false;
};

Term Fold(const Jet& result, bool operands_constant) {
  if (operands_constant && result.d == 0.0 && result.dd == 0.0) {
    return {Jet::Constant(result.v), true};
  }
  return {result, false};
}

Term operator*(const Term& a, const Term& b) {
  return Fold(a.jet * b.jet, a.constant && b.constant);
}
Term operator+(const Term& a, const Term& b) {
  return Fold(a.jet + b.jet, a.constant && b.constant);
}
Term operator-(const Term& a) { return Fold(-a.jet, a.constant); }
Term Constant(double value) { return {Jet::Constant(value), true}; }

// c·s as the text expansion writes it (engine/scenario/generators.cc Scaled): a plain number is
// multiplied out and printed, so −0 prints as 0; otherwise "0", "s", "-s" or "c*(s)".
Term Scaled(double c, const std::optional<double>& number, const Term& s) {
  if (number) {
    const double value = c * *number;
    return Constant(value == 0 ? 0.0 : value);
  }
  if (c == 0) return Constant(0.0);
  if (c == 1) return s;
  if (c == -1) return -s;
  return Constant(c) * s;
}

void Store(const Jet& jet, int idx, double* h, double* h_dot, double* h_ddot) {
  h[idx] = jet.v;
  h_dot[idx] = jet.d;
  h_ddot[idx] = jet.dd;
}

}  // namespace

template <class Output>
void References::WriteGenerated(double t, const Output& output, double* h, double* h_dot,
                                double* h_ddot) const {
  const int n = followers_;
  const auto term = [&](int expression) {
    return Term{output(expression), expressions_.IsConstant(expression)};
  };
  if (*shape_ == FormationShape::kCircle) {
    // φ_i = ((ω t) + phase) + offset_i, left to right as the text "w*t + phase + 2*pi/3".
    const Term radius = term(radius_);
    Term base;
    const bool has_base = angular_velocity_ >= 0 || phase_ >= 0;
    if (angular_velocity_ >= 0) base = term(angular_velocity_) * Term{Jet::Time(t), false};
    if (phase_ >= 0) base = angular_velocity_ >= 0 ? base + term(phase_) : term(phase_);
    const double sin_base = has_base ? output(sin_base_).v : 0.0;
    const double cos_base = has_base ? output(cos_base_).v : 0.0;
    for (int i = 1; i <= n; ++i) {
      Term angle, sin_angle, cos_angle;
      if (i == 1) {
        angle = has_base ? base : Constant(0.0);
      } else {
        const Term offset = Constant(offsets_[i - 1]);
        angle = has_base ? base + offset : offset;
      }
      if (has_base && i == 1) {
        sin_angle = term(sin_base_);
        cos_angle = term(cos_base_);
      } else if (!angle.constant) {
        // φ_i = base + offset_i: angle addition on the base's pair (ShiftedSin), no sin or cos.
        const auto& [cos_offset, sin_offset] = coefficients_[i - 1];
        sin_angle = {ShiftedSin(angle.jet, sin_base, cos_base, cos_offset, sin_offset), false};
        cos_angle = {ShiftedCos(angle.jet, sin_base, cos_base, cos_offset, sin_offset), false};
      } else {
        // A constant angle folds, as the graph folds sin and cos of a constant.
        double s, c;
        SinCos(angle.jet.v, s, c);
        sin_angle = Fold(ChainRule(angle.jet, s, c, -s), true);
        cos_angle = Fold(ChainRule(angle.jet, c, -s, -c), true);
      }
      const int idx = 3 * (i - 1);
      Store((radius * sin_angle).jet, idx, h, h_dot, h_ddot);      // R sin φ_i
      Store((radius * cos_angle).jet, idx + 1, h, h_dot, h_ddot);  // R cos φ_i
      Store(angle.jet, idx + 2, h, h_dot, h_ddot);
    }
    return;
  }
  const Term spacing = spacing_ >= 0 ? term(spacing_) : Constant(0.0);
  const Jet theta = output(theta_);
  for (int i = 1; i <= n; ++i) {
    const int idx = 3 * (i - 1);
    const auto& c = coefficients_[i - 1];
    Store(Scaled(c[0], spacing_number_, spacing).jet, idx, h, h_dot, h_ddot);
    Store(Scaled(c[1], spacing_number_, spacing).jet, idx + 1, h, h_dot, h_ddot);
    Store(theta, idx + 2, h, h_dot, h_ddot);
  }
}

template <class Output>
void References::Write(double t, const Output& output, double* h, double* h_dot, double* h_ddot,
                       Jet* leader) const {
  if (shape_) {
    WriteGenerated(t, output, h, h_dot, h_ddot);
  } else {
    for (int k = 0; k < 3 * followers_; ++k) Store(output(k), k, h, h_dot, h_ddot);
  }
  if (leader_at_ >= 0 && leader != nullptr) {
    for (int k = 0; k < 3; ++k) leader[k] = output(leader_at_ + k);
  }
}

void References::Evaluate(double t, Scratch& scratch, double* h, double* h_dot, double* h_ddot,
                          Jet* leader) const {
  // An announced time (bit for bit: 0 and −0 differ in sin) reads its lane.
  for (int lane = 0; lane < scratch.expected_count; ++lane) {
    if (std::bit_cast<std::uint64_t>(scratch.expected[lane]) != std::bit_cast<std::uint64_t>(t)) {
      continue;
    }
    if (!scratch.lanes_computed) {
      expressions_.ComputeLanes(scratch.expected, scratch.expected_count, scratch.lanes);
      scratch.lanes_computed = true;
    }
    ++scratch.read_from_lanes;
    const auto output = [&](int i) { return expressions_.Output(i, scratch.lanes, lane); };
    Write(t, output, h, h_dot, h_ddot, leader);
    return;
  }
  ++scratch.computed_alone;
  expressions_.Compute(t, scratch.expr);  // sizes the scratch on first use only
  const auto output = [&](int i) { return expressions_.Output(i, scratch.expr); };
  Write(t, output, h, h_dot, h_ddot, leader);
}

void References::PiecesAt(double t, Scratch& scratch, std::uint64_t* words) const {
  expressions_.Compute(t, scratch.expr);
  expressions_.Pieces(scratch.expr, words);
}

std::optional<ExpressionSet::NonFinite> References::FirstNonFiniteAt(double t,
                                                                     Scratch& scratch) const {
  expressions_.Compute(t, scratch.expr);
  return expressions_.FirstNonFinite(scratch.expr);
}

}  // namespace guk
