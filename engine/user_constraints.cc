#include "engine/user_constraints.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>

#include <Eigen/Dense>

#include "engine/constraint_stack.h"
#include "engine/robot.h"
#include "engine/user_constraints_dense.h"

namespace guk {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Relative rank tolerance of the region level's 3×3 normal matrix G = J_cᵀJ_c: eigenvalues below
// kGramTolerance·λ_max (singular values below 1e-7·σ_max) are taken as zero.
constexpr double kGramTolerance = 1e-14;

// A level's rows hold when ‖J q̈ − target‖ stays below this, relative to 1 + ‖target‖.
constexpr double kConflictTolerance = 1e-6;

}  // namespace

MapJet EvalIntervalMap(const CompiledConstraint& c, double g) {
  switch (c.map) {
    case IntervalMap::kTwoSided: {
      // (45): ξ = tan(k(g − c)), k = π/(g_f − g_o), c = (g_o + g_f)/2.
      const double k = std::numbers::pi / (c.outer_hi - c.outer_lo);
      const double xi = std::tan(k * (g - 0.5 * (c.outer_lo + c.outer_hi)));
      const double sec2 = 1.0 + xi * xi;
      return {xi, k * sec2, 2.0 * k * k * sec2 * xi};
    }
    case IntervalMap::kLower: {
      // ξ = ln((g − g_o)/(g_b − g_o)).
      const double r = g - c.outer_lo;
      return {std::log(r / (c.inner_lo - c.outer_lo)), 1.0 / r, -1.0 / (r * r)};
    }
    case IntervalMap::kUpper: {
      // ξ = −ln((g_f − g)/(g_f − g_c)).
      const double r = c.outer_hi - g;
      return {-std::log(r / (c.outer_hi - c.inner_hi)), 1.0 / r, 1.0 / (r * r)};
    }
  }
  return {};
}

UserConstraints::UserConstraints(const Scenario& scenario) {
  const FormationConfig& formation = scenario.formation;
  std::vector<std::string> let_names;
  for (const NamedSource& let : formation.lets) let_names.push_back(let.name);
  let_count_ = let_names.size();
  if (!formation.lets.empty()) {
    lets_.emplace(formation.params, formation.lets);
    for (const NamedSource& let : formation.lets) lets_->Add(let.name, let.path);
  }
  std::map<std::string, int> groups;
  for (const ConstraintConfig& config : scenario.constraints) {
    CompiledConstraint c;
    c.name = config.name;
    c.kind = config.kind;
    c.level = config.level;
    if (!config.group.empty()) {
      c.group = groups.emplace(config.group, static_cast<int>(groups.size())).first->second;
    }
    c.robots = config.Robots(scenario.nodes());
    c.outer_lo = config.outer_lo.value_or(-kInf);
    c.outer_hi = config.outer_hi.value_or(kInf);
    c.inner_lo = config.inner_lo.value_or(-kInf);
    c.inner_hi = config.inner_hi.value_or(kInf);
    c.map = config.outer_lo && config.outer_hi ? IntervalMap::kTwoSided
            : config.outer_lo                  ? IntervalMap::kLower
                                               : IntervalMap::kUpper;
    c.alpha = config.alpha;
    c.beta = config.beta;
    c.gamma1 = config.gamma1.value_or(scenario.gains.gamma1);
    c.gamma2 = config.gamma2.value_or(scenario.gains.gamma2);
    if (c.kind != ConstraintKind::kSeparation) {
      const std::string path = config.path + (c.kind == ConstraintKind::kEquality ? "/phi" : "/g");
      c.expression.emplace(config.expression, path, formation.params, let_names,
                           c.kind == ConstraintKind::kInterval, scenario.nodes(), ExprLimits{});
      max_stack_ = std::max(max_stack_, c.expression->stack_size());
    }
    constraints_.push_back(std::move(c));
  }
  group_count_ = static_cast<int>(groups.size());
}

void UserConstraints::EvalLets(double t, ExpressionSet::Scratch& scratch,
                               std::vector<Jet>& values) const {
  values.resize(let_count_);
  if (!lets_) return;
  lets_->Compute(t, scratch);
  for (std::size_t i = 0; i < let_count_; ++i)
    values[i] = lets_->Output(static_cast<int>(i), scratch);
}

ConstraintSolver::ConstraintSolver(const Scenario& scenario, const Model& model)
    : constraints_(scenario),
      stack_(static_cast<std::size_t>(constraints_.max_stack()) + 1),
      equality_accel_(static_cast<std::size_t>(model.dof), 0.0),
      inequality_accel_(static_cast<std::size_t>(model.dof), 0.0),
      whole_accel_(static_cast<std::size_t>(model.dof), 0.0),
      figures_(constraints_.constraints().size()) {
  const auto& list = constraints_.constraints();
  activity_.robot_outside.resize(list.size());
  activity_.pairs.resize(list.size());
  activity_.active.assign(list.size(), 0);
  activity_.group_active.assign(static_cast<std::size_t>(constraints_.group_count()), 0);
  for (std::size_t k = 0; k < list.size(); ++k) {
    if (list[k].kind == ConstraintKind::kInterval) {
      activity_.robot_outside[k].assign(list[k].robots.size(), 0);
    }
  }
}

StateJet ConstraintSolver::EvalExpression(const CompiledConstraint& c, double t, const double* q,
                                          const double* q_dot, int robot) {
  if (!lets_t_ || std::bit_cast<std::uint64_t>(*lets_t_) != std::bit_cast<std::uint64_t>(t)) {
    constraints_.EvalLets(t, let_scratch_, let_values_);
    lets_t_ = t;
  }
  return c.expression->Evaluate(t, q, q_dot, robot, let_values_.data(), stack_.data());
}

double ConstraintSolver::MinPairDistance(const CompiledConstraint& c, const double* q, int& first,
                                         int& second) {
  subset_q_.resize(3 * c.robots.size());
  for (std::size_t k = 0; k < c.robots.size(); ++k) {
    for (int j = 0; j < 3; ++j) subset_q_[3 * k + j] = q[3 * c.robots[k] + j];
  }
  const ClosestPair pair = pair_finder_.Find(subset_q_.data(), static_cast<int>(c.robots.size()));
  first = pair.first >= 0 ? c.robots[static_cast<std::size_t>(pair.first)] : -1;
  second = pair.second >= 0 ? c.robots[static_cast<std::size_t>(pair.second)] : -1;
  return pair.distance;
}

bool ConstraintSolver::SampleActivity(const Model& /*model*/, double t, const double* q,
                                      const double* q_dot) {
  const ConstraintActivity before = activity_;
  const auto& list = constraints_.constraints();
  std::fill(activity_.group_active.begin(), activity_.group_active.end(), 0);
  for (std::size_t k = 0; k < list.size(); ++k) {
    const CompiledConstraint& c = list[k];
    switch (c.kind) {
      case ConstraintKind::kEquality:
        activity_.active[k] = 1;
        break;
      case ConstraintKind::kInterval: {
        bool any = false;
        for (std::size_t r = 0; r < c.robots.size(); ++r) {
          const double g = EvalExpression(c, t, q, q_dot, c.robots[r]).along.v;
          const bool outside = !c.InsideInner(g);
          activity_.robot_outside[k][r] = outside ? 1 : 0;
          any = any || outside;
        }
        activity_.active[k] = any ? 1 : 0;
        if (any && c.group >= 0) activity_.group_active[static_cast<std::size_t>(c.group)] = 1;
        break;
      }
      case ConstraintKind::kSeparation: {
        subset_q_.resize(3 * c.robots.size());
        for (std::size_t r = 0; r < c.robots.size(); ++r) {
          for (int j = 0; j < 3; ++j) subset_q_[3 * r + j] = q[3 * c.robots[r] + j];
        }
        pair_finder_.PairsWithin(subset_q_.data(), static_cast<int>(c.robots.size()), c.inner_lo,
                                 pair_scratch_);
        auto& pairs = activity_.pairs[k];
        pairs.clear();
        for (const auto& [a, b] : pair_scratch_) {
          pairs.emplace_back(c.robots[static_cast<std::size_t>(a)],
                             c.robots[static_cast<std::size_t>(b)]);
        }
        activity_.active[k] = pairs.empty() ? 0 : 1;
        break;
      }
    }
  }
  // A group acts as a whole: every member's every row.
  for (std::size_t k = 0; k < list.size(); ++k) {
    if (list[k].group >= 0 && activity_.group_active[static_cast<std::size_t>(list[k].group)]) {
      activity_.active[k] = 1;
    }
  }
  return !(activity_ == before);
}

void ConstraintSolver::ActivateAll(const Model& model, double t, const double* q,
                                   const double* q_dot) {
  SampleActivity(model, t, q, q_dot);
  const auto& list = constraints_.constraints();
  for (std::size_t k = 0; k < list.size(); ++k) {
    if (list[k].kind == ConstraintKind::kInterval) {
      std::fill(activity_.robot_outside[k].begin(), activity_.robot_outside[k].end(), 1);
      activity_.active[k] = 1;
    }
    if (list[k].kind == ConstraintKind::kEquality) activity_.active[k] = 1;
  }
}

void ConstraintSolver::AddIntervalRow(int index, const CompiledConstraint& c, double t,
                                      const double* q, const double* q_dot, int robot,
                                      SimWarnings* warnings) {
  const StateJet g = EvalExpression(c, t, q, q_dot, robot);
  if (!c.StrictlyInsideOuter(g.along.v)) {
    last_wrap_constraint_ = index;
    if (warnings != nullptr) warnings->Record(WarningKind::kTanWrap, t, robot);
  }
  const MapJet m = EvalIntervalMap(c, g.along.v);
  ConstraintRow row;
  row.constraint = index;
  row.robot = robot;
  row.count = c.expression->variable_count();
  for (int k = 0; k < row.count; ++k) {
    row.dof[k] = c.expression->DofOf(k, robot);
    row.coefficient[k] = m.d1 * g.grad[k];  // J = ∂ξ/∂q = m'(g) ∂g/∂q
  }
  const double xi_dot = m.d1 * g.along.d;
  // ξ̈ = J q̈ + m'' ġ² + m' g̈|_{q̈=0}; (48) asks ξ̈ = −γ₁ξ̇ − γ₂ξ.
  const double drift = m.d2 * g.along.d * g.along.d + m.d1 * g.along.dd;
  row.target = -c.gamma1 * xi_dot - c.gamma2 * m.xi - drift;
  rows_[static_cast<int>(c.level)].push_back(row);
}

void ConstraintSolver::AddSeparationRow(int index, const CompiledConstraint& c, double t,
                                        const double* q, const double* q_dot, int first, int second,
                                        SimWarnings* warnings) {
  // g = ‖pᵢ − pⱼ‖ with ġ = Δ·Δ̇/g and g̈|_{q̈=0} = (‖Δ̇‖² − ġ²)/g.
  const double dx = q[3 * first] - q[3 * second], dy = q[3 * first + 1] - q[3 * second + 1];
  const double vx = q_dot[3 * first] - q_dot[3 * second];
  const double vy = q_dot[3 * first + 1] - q_dot[3 * second + 1];
  const double g = std::hypot(dx, dy);
  if (!c.StrictlyInsideOuter(g)) {
    last_wrap_constraint_ = index;
    if (warnings != nullptr) warnings->Record(WarningKind::kTanWrap, t, first);
  }
  const double g_dot = (dx * vx + dy * vy) / g;
  const double g_ddot = (vx * vx + vy * vy - g_dot * g_dot) / g;
  const MapJet m = EvalIntervalMap(c, g);
  ConstraintRow row;
  row.constraint = index;
  row.robot = first;
  row.other = second;
  row.count = 4;
  row.dof = {3 * first, 3 * first + 1, 3 * second, 3 * second + 1};
  row.coefficient = {m.d1 * dx / g, m.d1 * dy / g, -m.d1 * dx / g, -m.d1 * dy / g};
  const double xi_dot = m.d1 * g_dot;
  row.target = -c.gamma1 * xi_dot - c.gamma2 * m.xi - (m.d2 * g_dot * g_dot + m.d1 * g_ddot);
  rows_[static_cast<int>(c.level)].push_back(row);
}

void ConstraintSolver::AddEqualityRow(int index, const CompiledConstraint& c, double t,
                                      const double* q, const double* q_dot) {
  const StateJet phi = EvalExpression(c, t, q, q_dot, -1);
  ConstraintRow row;
  row.constraint = index;
  row.count = c.expression->variable_count();
  for (int k = 0; k < row.count; ++k) {
    row.dof[k] = c.expression->DofOf(k, 0);
    row.coefficient[k] = phi.grad[k];
  }
  // φ̈ = ∂φ/∂q q̈ + φ̈|_{q̈=0} = −α_c φ̇ − β_c φ.
  row.target = -c.alpha * phi.along.d - c.beta * phi.along.v - phi.along.dd;
  rows_[static_cast<int>(c.level)].push_back(row);
}

void ConstraintSolver::BuildRows(const Model& /*model*/, const Controls& /*controls*/, double t,
                                 const double* q, const double* q_dot, SimWarnings* warnings) {
  for (auto& level : rows_) level.clear();
  const auto& list = constraints_.constraints();
  for (std::size_t k = 0; k < list.size(); ++k) {
    if (!activity_.active[k]) continue;
    const CompiledConstraint& c = list[k];
    const int index = static_cast<int>(k);
    switch (c.kind) {
      case ConstraintKind::kEquality:
        AddEqualityRow(index, c, t, q, q_dot);
        break;
      case ConstraintKind::kInterval: {
        const bool whole =
            c.group >= 0 && activity_.group_active[static_cast<std::size_t>(c.group)];
        for (std::size_t r = 0; r < c.robots.size(); ++r) {
          if (whole || activity_.robot_outside[k][r]) {
            AddIntervalRow(index, c, t, q, q_dot, c.robots[r], warnings);
          }
        }
        break;
      }
      case ConstraintKind::kSeparation:
        for (const auto& [a, b] : activity_.pairs[k]) {
          AddSeparationRow(index, c, t, q, q_dot, a, b, warnings);
        }
        break;
    }
  }
}

namespace {

// s = −G⁺h for the symmetric 3×3 G, and the projector I − G⁺G onto what G leaves.
void SolveCommon(const Eigen::Matrix3d& gram, const Eigen::Vector3d& h, Eigen::Vector3d& s,
                 Eigen::Matrix3d& left) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(gram);
  const Eigen::Vector3d& lambda = eigen.eigenvalues();
  const double cutoff = kGramTolerance * std::max(lambda.cwiseAbs().maxCoeff(), 0.0);
  Eigen::Matrix3d pinv = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d range = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 3; ++k) {
    if (lambda(k) > cutoff && lambda(k) > 0) {
      const Eigen::Vector3d v = eigen.eigenvectors().col(k);
      pinv += v * v.transpose() / lambda(k);
      range += v * v.transpose();
    }
  }
  s = -pinv * h;
  left = Eigen::Matrix3d::Identity() - range;
}

}  // namespace

void ConstraintSolver::CalcAcceleration(const Model& model, const Controls& controls,
                                        bool region_active, double t, const double* q,
                                        const double* q_dot, Workspace& ws, double* qddot,
                                        SimWarnings* warnings, const WheelMode* held_wheel_modes) {
  if (qddot == nullptr) qddot = ws.qddot.data();
  EvalReferences(model, t, ws);
  BuildRows(model, controls, t, q, q_dot, warnings);
  const int nodes = model.nodes;
  dense_ = !rows(ConstraintLevel::kSafety).empty() || !rows(ConstraintLevel::kFormation).empty();
  if (dense_) {
    const DenseConstrainedStack dense =
        CalcDenseConstrainedStack(model, controls, region_active, *this, t, q, q_dot, ws);
    level_residual_ = {dense.safety_residual, dense.formation_residual};
    for (int i = 0; i < model.dof; ++i) {
      equality_accel_[i] = dense.formation(i) + dense.leader(i);
      inequality_accel_[i] = dense.safety(i) + dense.region(i);
    }
    if (model.plant) {
      MovePlant(model, t, q, q_dot, held_wheel_modes, ws, qddot);
      return;
    }
    for (int i = 0; i < nodes; ++i) {
      const int at = 3 * i;
      const Vec3 free_accel = FreeAccelerationOf(q_dot + at);
      Vec3 correction;
      for (int k = 0; k < 3; ++k)
        correction[k] = equality_accel_[at + k] + inequality_accel_[at + k];
      if (model.actuation == Actuation::kWheels) {
        correction = RealizableCorrection(q[at + 2], correction);
      }
      for (int k = 0; k < 3; ++k) qddot[at + k] = free_accel[k] + correction[k];
    }
    return;
  }
  level_residual_ = {0.0, 0.0};

  // Level 1 in closed form (30), then level 2 as a common motion s: the least-squares fit of
  // J_c s = target − J q̈₁ over the built-in region's rows and the region-level rows.
  CalcFormationCorrection(model, controls, q, q_dot, ws);
  const double* accel_formation = ws.accel_formation.data();
  Eigen::Matrix3d gram = Eigen::Matrix3d::Zero();
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  bool any_rows = false;
  if (region_active && controls.region) {
    // The box of Theorem 2: rows ∂ξ/∂x of each robot and axis, as CalcRegionCorrection has them.
    const Box& outer = controls.region->outer;
    const double bounds[2][2] = {{outer.x_lo, outer.x_hi}, {outer.y_lo, outer.y_hi}};
    for (int axis = 0; axis < 2; ++axis) {
      const double k = std::numbers::pi / (bounds[axis][1] - bounds[axis][0]);
      const double centre = 0.5 * (bounds[axis][0] + bounds[axis][1]);
      for (int i = 0; i < nodes; ++i) {
        const int idx = 3 * i + axis;
        const double xi = std::tan(k * (q[idx] - centre));
        const double sec2 = 1.0 + xi * xi;
        const double slope = k * sec2;
        const double v = q_dot[idx];
        const double p1 = 2.0 * k * k * sec2 * xi * v * v +
                          slope * (FreeAccelerationOf(q_dot + 3 * i)[axis] + accel_formation[idx]);
        const double w = p1 + controls.gains.gamma1 * slope * v + controls.gains.gamma2 * xi;
        gram(axis, axis) += slope * slope;
        h(axis) += slope * w;
      }
    }
    any_rows = true;
  }
  for (const ConstraintRow& row : rows(ConstraintLevel::kRegion)) {
    Eigen::Vector3d column_sum = Eigen::Vector3d::Zero();
    double w = -row.target;
    for (int e = 0; e < row.count; ++e) {
      const int idx = row.dof[e];
      column_sum(idx % 3) += row.coefficient[e];
      w += row.coefficient[e] *
           (FreeAccelerationOf(q_dot + 3 * (idx / 3))[idx % 3] + accel_formation[idx]);
    }
    gram += column_sum * column_sum.transpose();
    h += column_sum * w;
    any_rows = true;
  }
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  Eigen::Matrix3d left = Eigen::Matrix3d::Identity();
  if (any_rows) SolveCommon(gram, h, s, left);
  ws.accel_region = {s(0), s(1), s(2)};

  // Level 3: the leader's residual along the common motions the levels above leave.
  if (model.leader_mode == LeaderMode::kReference) {
    const Vec3 free_accel = FreeAccelerationOf(q_dot);
    Eigen::Vector3d residual;
    for (int k = 0; k < 3; ++k) {
      const double b3 = ws.leader_ref_ddot[k] -
                        controls.AlphaLeader() * (q_dot[k] - ws.leader_ref_dot[k]) -
                        controls.BetaLeader() * (q[k] - ws.leader_ref[k]);
      residual(k) = b3 - (free_accel[k] + accel_formation[k] + s(k));
    }
    const Eigen::Vector3d leader = left * residual;
    ws.accel_leader = {leader(0), leader(1), leader(2)};
  } else {
    ws.accel_leader = {0.0, 0.0, 0.0};
  }
  for (int i = 0; i < nodes; ++i) {
    const int at = 3 * i;
    const Vec3 free_accel = FreeAccelerationOf(q_dot + at);
    Vec3 correction;
    for (int k = 0; k < 3; ++k) {
      equality_accel_[at + k] = accel_formation[at + k] + ws.accel_leader[k];
      inequality_accel_[at + k] = ws.accel_region[k];
      correction[k] = equality_accel_[at + k] + inequality_accel_[at + k];
    }
    if (model.plant) continue;
    if (model.actuation == Actuation::kWheels) {
      correction = RealizableCorrection(q[at + 2], correction);
    }
    for (int k = 0; k < 3; ++k) qddot[at + k] = free_accel[k] + correction[k];
  }
  if (model.plant) MovePlant(model, t, q, q_dot, held_wheel_modes, ws, qddot);
}

void ConstraintSolver::MovePlant(const Model& model, double t, const double* q, const double* q_dot,
                                 const WheelMode* held_wheel_modes, Workspace& ws, double* qddot) {
  // The plant under the whole correction aᶜ = equality + inequality parts, given as one per-dof
  // term (the common motions are in it already).
  for (int i = 0; i < model.dof; ++i) whole_accel_[i] = equality_accel_[i] + inequality_accel_[i];
  CalcPlantAcceleration(model, *model.plant, t, q, q_dot, held_wheel_modes, ws.plant,
                        whole_accel_.data(), Vec3{0.0, 0.0, 0.0}, Vec3{0.0, 0.0, 0.0}, qddot);
}

void ConstraintSolver::NoteConflict(int level, double t, double residual) {
  const char* level_name = level == 0 ? "safety" : "formation";
  std::vector<std::string> names;
  const auto& list = constraints_.constraints();
  for (int l = 0; l <= level; ++l) {
    for (const ConstraintRow& row : rows_[static_cast<std::size_t>(l)]) {
      const std::string& name = list[static_cast<std::size_t>(row.constraint)].name;
      if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
    }
  }
  if (level == 1) names.push_back("formation");
  for (ConstraintConflict& conflict : conflicts_) {
    if (conflict.level == level_name && conflict.names == names) {
      conflict.max_residual = std::max(conflict.max_residual, residual);
      ++conflict.count;
      return;
    }
  }
  conflicts_.push_back({level_name, names, residual, t, 1});
}

void ConstraintSolver::RecordFrame(const Model& model, double t, const double* q,
                                   const double* q_dot, Frame& frame) {
  for (int i = 0; i < model.nodes; ++i) {
    const Heading heading = Heading::Of(q[3 * i + 2]);
    const RobotParams& params = model.robot_params[static_cast<std::size_t>(i)];
    Vec3 equality, inequality;
    for (int k = 0; k < 3; ++k) {
      equality[k] = equality_accel_[3 * i + k];
      inequality[k] = inequality_accel_[3 * i + k];
    }
    const WheelTorques uce = TorquesFromForce(ControlForce(params, heading, equality));
    const WheelTorques uci = TorquesFromForce(ControlForce(params, heading, inequality));
    RobotSample& sample = frame.robots[static_cast<std::size_t>(i)];
    sample.uce_r = uce.right;
    sample.uce_l = uce.left;
    sample.uci_r = uci.right;
    sample.uci_l = uci.left;
  }
  if (dense_) {
    for (int level = 0; level < 2; ++level) {
      const auto& level_rows = rows_[static_cast<std::size_t>(level)];
      double scale = 1.0;
      for (const ConstraintRow& row : level_rows) scale += std::abs(row.target);
      if (level_residual_[static_cast<std::size_t>(level)] > kConflictTolerance * scale) {
        NoteConflict(level, t, level_residual_[static_cast<std::size_t>(level)]);
      }
    }
  }
  const auto& list = constraints_.constraints();
  frame.constraints.resize(list.size());
  for (std::size_t k = 0; k < list.size(); ++k) {
    const CompiledConstraint& c = list[k];
    ConstraintFigures& f = figures_[k];
    ConstraintSample& sample = frame.constraints[k];
    sample.active = activity_.active[k] != 0;
    if (sample.active) ++f.frames_active;
    switch (c.kind) {
      case ConstraintKind::kEquality:
        sample.value = std::abs(EvalExpression(c, t, q, q_dot, -1).along.v);
        f.max_abs_phi = std::max(f.max_abs_phi, sample.value);
        break;
      case ConstraintKind::kInterval:
        sample.value = std::numeric_limits<double>::infinity();
        for (const int robot : c.robots) {
          sample.value =
              std::min(sample.value, c.Margin(EvalExpression(c, t, q, q_dot, robot).along.v));
        }
        f.min_margin = std::min(f.min_margin, sample.value);
        break;
      case ConstraintKind::kSeparation: {
        int first = -1, second = -1;
        const double d = MinPairDistance(c, q, first, second);
        sample.value = first >= 0 ? d - c.outer_lo : std::numeric_limits<double>::infinity();
        if (first >= 0) f.min_margin = std::min(f.min_margin, sample.value);
        break;
      }
    }
  }
}

std::optional<ConstraintSolver::Breach> ConstraintSolver::FindBreach(const Model& /*model*/,
                                                                     double t, const double* q,
                                                                     const double* q_dot) {
  const auto& list = constraints_.constraints();
  for (std::size_t k = 0; k < list.size(); ++k) {
    const CompiledConstraint& c = list[k];
    if (c.kind == ConstraintKind::kInterval) {
      for (const int robot : c.robots) {
        if (!c.StrictlyInsideOuter(EvalExpression(c, t, q, q_dot, robot).along.v)) {
          return Breach{static_cast<int>(k), robot};
        }
      }
    } else if (c.kind == ConstraintKind::kSeparation) {
      int first = -1, second = -1;
      const double d = MinPairDistance(c, q, first, second);
      if (first >= 0 && !(d > c.outer_lo)) return Breach{static_cast<int>(k), first};
    }
  }
  return std::nullopt;
}

std::vector<std::string> ConstraintSolver::ActiveNames() const {
  std::vector<std::string> names;
  const auto& list = constraints_.constraints();
  for (std::size_t k = 0; k < list.size(); ++k) {
    if (activity_.active[k]) names.push_back(list[k].name);
  }
  return names;
}

}  // namespace guk
