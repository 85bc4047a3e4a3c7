#pragma once

// Constraints given as data (scenario key `constraints`, DESIGN §2 "Constraints as data"): the
// user writes φ(q, t) = 0 or g(qᵢ, t) within bounds, the stack makes the constraint force.
//
// Rows. Every active constraint contributes rows J q̈ = target with exact derivatives from the
// jets in several variables (engine/expr/state_jet.h):
//   equality φ = 0:           J = ∂φ/∂q, target = −α_c φ̇ − β_c φ − φ̈|_{q̈=0}  (the form of (27));
//   interval g within bounds:  ξ = m(g), J = m'(g) ∂g/∂q,
//                              target = −γ₁ξ̇ − γ₂ξ − (m''(g) ġ² + m'(g) g̈|_{q̈=0})  ((48));
//   separation:                an interval on the pair distance ‖pᵢ − pⱼ‖ with a lower bound.
// m is (45), ξ = tan(π(g − c)/(g_f − g_o)), for two-sided bounds, and for one-sided ones
// ξ = ln((g − g_o)/(g_b − g_o)) (lower) or −ln((g_f − g)/(g_f − g_c)) (upper): 0 at the inner
// bound, unbounded at the outer one, so (48) keeps ξ bounded and g inside.
//
// Levels, highest first: safety (solved in the whole space), formation (level 1 with the rows of
// A = L̄⊗I₃), region (level 2, with the built-in region's rows), then the leader path. Each
// level acts in the null space left by those above: aₗ = N(JN)⁺(target − J q̈_above),
// N ← N(I − (JN)⁺JN). With no safety or formation rows active, levels 1 and 2 keep their
// closed forms: (30) and, since N₁ = Q⊗I₃ is the common motion, a region correction s (the same
// 3-vector for every robot) that is the least-squares fit of J_c s = target − J q̈₁ with
// J_c = the column sums of J over robots: O(n + K) for K rows. Otherwise the stack is dense
// (engine/user_constraints_dense.h), O(dof³) per evaluation while such rows act.
//
// Activity is discrete state: sampled at control instants and held (DESIGN §2 "Switching"). An
// interval's robot acts while it is outside the inner band; constraints of one group act
// together, all their rows, while any of their robots is outside; a separation's pairs are those
// closer than `inner` at the instant (found on a grid, engine/closest_pair.h); an equality always
// acts.

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/closest_pair.h"
#include "engine/constraint_config.h"
#include "engine/expr/expr.h"
#include "engine/expr/state_expression.h"
#include "engine/frame.h"
#include "engine/model.h"
#include "engine/plant.h"
#include "engine/sim_warnings.h"
#include "engine/workspace.h"

namespace guk {

enum class IntervalMap { kTwoSided, kLower, kUpper };

struct CompiledConstraint {
  std::string name;
  ConstraintKind kind = ConstraintKind::kInterval;
  ConstraintLevel level = ConstraintLevel::kRegion;
  int group = -1;           // index into the groups, −1 for none
  std::vector<int> robots;  // interval: each robot a row; separation: the robots paired
  std::optional<StateExpression> expression;  // g or φ
  IntervalMap map = IntervalMap::kTwoSided;
  // Bounds, ±∞ where a side is unbounded: outer (g_o, g_f) open, inner [g_b, g_c] closed.
  double outer_lo = -std::numeric_limits<double>::infinity();
  double outer_hi = std::numeric_limits<double>::infinity();
  double inner_lo = -std::numeric_limits<double>::infinity();
  double inner_hi = std::numeric_limits<double>::infinity();
  double alpha = 0, beta = 0;     // equality
  double gamma1 = 1, gamma2 = 1;  // interval, separation

  bool StrictlyInsideOuter(double g) const { return outer_lo < g && g < outer_hi; }
  bool InsideInner(double g) const { return inner_lo <= g && g <= inner_hi; }
  // Distance to the outer bound, positive inside.
  double Margin(double g) const { return std::min(g - outer_lo, outer_hi - g); }
};

// ξ = m(g) and its first two derivatives in g.
struct MapJet {
  double xi = 0, d1 = 0, d2 = 0;
};
MapJet EvalIntervalMap(const CompiledConstraint& constraint, double g);

// The compiled constraints of a scenario (immutable during a run).
class UserConstraints {
 public:
  // Throws ExprError on a bad expression (the scenario reader reports those first).
  explicit UserConstraints(const Scenario& scenario);

  const std::vector<CompiledConstraint>& constraints() const { return constraints_; }
  int group_count() const { return group_count_; }
  // The formation lets' time jets at t into `values` (one per let, in the scenario's order).
  void EvalLets(double t, ExpressionSet::Scratch& scratch, std::vector<Jet>& values) const;
  std::size_t let_count() const { return let_count_; }
  int max_stack() const { return max_stack_; }

 private:
  std::vector<CompiledConstraint> constraints_;
  int group_count_ = 0;
  std::optional<ExpressionSet> lets_;
  std::size_t let_count_ = 0;
  int max_stack_ = 1;
};

// Which rows act: discrete state, changed only at control instants.
struct ConstraintActivity {
  std::vector<std::vector<std::uint8_t>> robot_outside;  // per constraint, per robot entry
  std::vector<std::uint8_t> group_active;                // per group
  std::vector<std::vector<std::pair<int, int>>> pairs;   // per separation: pairs within inner
  std::vector<std::uint8_t> active;                      // per constraint: some row acts

  friend bool operator==(const ConstraintActivity&, const ConstraintActivity&) = default;
};

// One row J q̈ = target of an active constraint.
struct ConstraintRow {
  int constraint = 0;
  int robot = -1, other = -1;  // the robot (interval), the pair (separation), −1 (equality)
  int count = 0;               // entries of J
  std::array<int, kMaxStateVariables> dof = {};
  std::array<double, kMaxStateVariables> coefficient = {};
  double target = 0;
};

// A level whose rows could not all hold: the least-squares answer was taken.
struct ConstraintConflict {
  std::string level;               // "safety" or "formation"
  std::vector<std::string> names;  // the constraints of that level and above with rows acting
  double max_residual = 0;         // largest ‖J q̈ − target‖ seen
  double first_t = 0;
  long count = 0;  // evaluations (frames) where it was seen
};

// Per-constraint figures of a run (summary and CSV).
struct ConstraintFigures {
  double min_margin = std::numeric_limits<double>::infinity();  // to outer, positive inside
  long frames_active = 0;
  double max_abs_phi = 0;  // equality only
};

// The constraints of one run with their held activity and scratch: what Dynamics calls into.
class ConstraintSolver {
 public:
  ConstraintSolver(const Scenario& scenario, const Model& model);

  const UserConstraints& constraints() const { return constraints_; }
  const ConstraintActivity& activity() const { return activity_; }

  // The periodic event at a control instant: samples the activity from the state and holds it.
  // True when it changed (integration restarts there).
  bool SampleActivity(const Model& model, double t, const double* q, const double* q_dot);
  // Every row acting (each interval's robots, equalities, the pairs closer than inner at the
  // state): what the diagnostics count to see whether a level can act at all.
  void ActivateAll(const Model& model, double t, const double* q, const double* q_dot);

  // q̈ under the whole stack with the held activity (region_active the built-in region's flag).
  // A stage with an acting interval's g at or past its outer bound is recorded as a kTanWrap
  // warning (the map is not defined there) when warnings is given. With a plant
  // (engine/plant.h) the robots move by it under the stack's whole correction;
  // `held_wheel_modes` as for the paper's stack (engine/constraint_stack.h).
  void CalcAcceleration(const Model& model, const Controls& controls, bool region_active, double t,
                        const double* q, const double* q_dot, Workspace& ws, double* qddot,
                        SimWarnings* warnings, const WheelMode* held_wheel_modes = nullptr);

  // The rows of the held activity at (t, q, q̇), per level (ConstraintLevel order), with the
  // guard as in CalcAcceleration.
  void BuildRows(const Model& model, const Controls& controls, double t, const double* q,
                 const double* q_dot, SimWarnings* warnings);
  const std::vector<ConstraintRow>& rows(ConstraintLevel level) const {
    return rows_[static_cast<int>(level)];
  }

  // After CalcAcceleration at a frame: Uᶜᵉ (formation and leader levels) and Uᶜⁱ (safety and
  // region levels) per robot into the frame; the figures; conflicts seen at this frame.
  void RecordFrame(const Model& model, double t, const double* q, const double* q_dot,
                   Frame& frame);
  // The first constraint, robot and g at a frame with some g not strictly inside its outer
  // bound (a separation: the first robot of the pair), or nullopt.
  struct Breach {
    int constraint = 0;
    int robot = 0;
  };
  std::optional<Breach> FindBreach(const Model& model, double t, const double* q,
                                   const double* q_dot);

  const std::vector<ConstraintFigures>& figures() const { return figures_; }
  const std::vector<ConstraintConflict>& conflicts() const { return conflicts_; }
  // The constraint whose guard fired last (−1: none), for the breach message.
  int last_wrap_constraint() const { return last_wrap_constraint_; }
  // Names of the constraints with rows acting now, in scenario order.
  std::vector<std::string> ActiveNames() const;

 private:
  // q̈ by the plant (engine/plant.h) under equality_accel_ + inequality_accel_.
  void MovePlant(const Model& model, double t, const double* q, const double* q_dot,
                 const WheelMode* held_wheel_modes, Workspace& ws, double* qddot);

  StateJet EvalExpression(const CompiledConstraint& c, double t, const double* q,
                          const double* q_dot, int robot);
  void AddIntervalRow(int index, const CompiledConstraint& c, double t, const double* q,
                      const double* q_dot, int robot, SimWarnings* warnings);
  void AddSeparationRow(int index, const CompiledConstraint& c, double t, const double* q,
                        const double* q_dot, int first, int second, SimWarnings* warnings);
  void AddEqualityRow(int index, const CompiledConstraint& c, double t, const double* q,
                      const double* q_dot);
  void NoteConflict(int level, double t, double residual);
  double MinPairDistance(const CompiledConstraint& c, const double* q, int& first, int& second);

  UserConstraints constraints_;
  ConstraintActivity activity_;
  std::array<std::vector<ConstraintRow>, 3> rows_;
  ExpressionSet::Scratch let_scratch_;
  std::vector<Jet> let_values_;
  std::optional<double> lets_t_;
  std::vector<StateJet> stack_;
  ClosestPairFinder pair_finder_;
  std::vector<double> subset_q_;
  std::vector<int> subset_ids_;
  std::vector<std::pair<int, int>> pair_scratch_;
  // The corrections of the last evaluation split for the torques (dof each).
  std::vector<double> equality_accel_, inequality_accel_;
  std::vector<double> whole_accel_;            // their sum, what a plant is given
  std::array<double, 2> level_residual_ = {};  // safety, formation: ‖J q̈ − target‖
  bool dense_ = false;                         // the last evaluation took the dense stack
  std::vector<ConstraintFigures> figures_;
  std::vector<ConstraintConflict> conflicts_;
  int last_wrap_constraint_ = -1;
};

}  // namespace guk
