#include "engine/user_constraints_dense.h"

#include <cmath>
#include <numbers>

#include "engine/constraint_stack.h"
#include "engine/constraint_stack_dense.h"

namespace guk {

namespace {

// The rows of one level as a dense J (K × dof) and its target.
struct DenseRows {
  Eigen::MatrixXd jacobian;
  Eigen::VectorXd target;
};

DenseRows RowsOf(const std::vector<ConstraintRow>& rows, int dof) {
  DenseRows out{Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows.size()), dof),
                Eigen::VectorXd::Zero(static_cast<Eigen::Index>(rows.size()))};
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto at = static_cast<Eigen::Index>(r);
    for (int e = 0; e < rows[r].count; ++e) {
      out.jacobian(at, rows[r].dof[e]) += rows[r].coefficient[e];
    }
    out.target(at) = rows[r].target;
  }
  return out;
}

DenseRows Stack(const DenseRows& a, const DenseRows& b) {
  DenseRows out{Eigen::MatrixXd(a.jacobian.rows() + b.jacobian.rows(), a.jacobian.cols()),
                Eigen::VectorXd(a.target.size() + b.target.size())};
  out.jacobian << a.jacobian, b.jacobian;
  out.target << a.target, b.target;
  return out;
}

// One level in the null space N left by those above: aₗ = N(JN)⁺(target − J q̈), then q̈ and N
// updated; returns aₗ and the residual ‖J q̈ − target‖ after it.
Eigen::VectorXd SolveLevel(const DenseRows& rows, double tol, Eigen::VectorXd& qddot,
                           Eigen::MatrixXd& null_space, double& residual) {
  const Eigen::Index dof = qddot.size();
  residual = 0;
  if (rows.jacobian.rows() == 0) return Eigen::VectorXd::Zero(dof);
  const Eigen::MatrixXd jn = rows.jacobian * null_space;
  const Eigen::MatrixXd pinv = PseudoInverse(jn, tol);
  const Eigen::VectorXd correction = null_space * pinv * (rows.target - rows.jacobian * qddot);
  qddot += correction;
  null_space = null_space * (Eigen::MatrixXd::Identity(dof, dof) - pinv * jn);
  residual = (rows.jacobian * qddot - rows.target).norm();
  return correction;
}

}  // namespace

DenseConstrainedStack CalcDenseConstrainedStack(const Model& model, const Controls& controls,
                                                bool region_active, const ConstraintSolver& solver,
                                                double t, const double* q_ptr,
                                                const double* q_dot_ptr, Workspace& ws,
                                                double tol) {
  const int dof = model.dof;
  const int nodes = model.nodes;
  EvalReferences(model, t, ws);
  DenseConstrainedStack out;
  out.free_accel.resize(dof);
  CalcFreeAcceleration(model, q_dot_ptr, out.free_accel.data());
  const Eigen::Map<const Eigen::VectorXd> q(q_ptr, dof);
  const Eigen::Map<const Eigen::VectorXd> q_dot(q_dot_ptr, dof);
  const Eigen::Map<const Eigen::VectorXd> h(ws.h.data(), dof);
  const Eigen::Map<const Eigen::VectorXd> h_dot(ws.h_dot.data(), dof);
  const Eigen::Map<const Eigen::VectorXd> h_ddot(ws.h_ddot.data(), dof);

  Eigen::VectorXd qddot = out.free_accel;
  Eigen::MatrixXd null_space = Eigen::MatrixXd::Identity(dof, dof);
  double unused = 0;

  // Safety: the constraints solved first, in the whole space.
  out.safety = SolveLevel(RowsOf(solver.rows(ConstraintLevel::kSafety), dof), tol, qddot,
                          null_space, out.safety_residual);

  // Level 1: A = L̄⊗I₃, b = Aḧ + ĀAζ (25)–(27), and the formation-level rows.
  DenseRows formation;
  const Eigen::MatrixXd laplacian_bar = LaplacianBar(model.graph);
  formation.jacobian = KroneckerI3(laplacian_bar);
  const Eigen::MatrixXd a_bar =
      KroneckerI3(laplacian_bar + Eigen::MatrixXd::Identity(nodes, nodes));
  const Eigen::VectorXd zeta =
      -controls.gains.alpha * (q_dot - h_dot) - controls.gains.beta * (q - h);
  formation.target = formation.jacobian * h_ddot + a_bar * formation.jacobian * zeta;
  formation = Stack(formation, RowsOf(solver.rows(ConstraintLevel::kFormation), dof));
  out.formation = SolveLevel(formation, tol, qddot, null_space, out.formation_residual);

  // Level 2: the built-in box (Theorem 2, ξ = tan(k(x − c)) per robot and axis) while it acts,
  // and the region-level rows.
  DenseRows region = RowsOf(solver.rows(ConstraintLevel::kRegion), dof);
  if (region_active && controls.region) {
    const Box& outer = controls.region->outer;
    DenseRows box{Eigen::MatrixXd::Zero(2 * nodes, dof), Eigen::VectorXd::Zero(2 * nodes)};
    for (int i = 0; i < nodes; ++i) {
      for (int axis = 0; axis < 2; ++axis) {
        const double lo = axis == 0 ? outer.x_lo : outer.y_lo;
        const double hi = axis == 0 ? outer.x_hi : outer.y_hi;
        const double k = std::numbers::pi / (hi - lo);
        const double u = k * (q(3 * i + axis) - 0.5 * (lo + hi));
        const double sec2 = 1.0 / (std::cos(u) * std::cos(u));
        const double v = q_dot(3 * i + axis);
        box.jacobian(2 * i + axis, 3 * i + axis) = k * sec2;
        box.target(2 * i + axis) = -controls.gains.gamma1 * k * sec2 * v -
                                   controls.gains.gamma2 * std::tan(u) -
                                   2.0 * k * k * sec2 * std::tan(u) * v * v;
      }
    }
    region = Stack(box, region);
  }
  out.region = SolveLevel(region, tol, qddot, null_space, unused);

  // Level 3: E₀q̈ = b₃ in what the levels above leave.
  out.leader = Eigen::VectorXd::Zero(dof);
  if (model.leader_mode == LeaderMode::kReference) {
    DenseRows leader{Eigen::MatrixXd::Zero(3, dof), Eigen::VectorXd(3)};
    leader.jacobian.leftCols(3).setIdentity();
    for (int k = 0; k < 3; ++k) {
      leader.target(k) = ws.leader_ref_ddot[k] -
                         controls.AlphaLeader() * (q_dot(k) - ws.leader_ref_dot[k]) -
                         controls.BetaLeader() * (q(k) - ws.leader_ref[k]);
    }
    out.leader = SolveLevel(leader, tol, qddot, null_space, unused);
  }
  return out;
}

std::vector<std::string> ConstraintNullSpaceWarnings(const Scenario& scenario) {
  std::vector<std::string> warnings;
  if (scenario.constraints.empty() || 3 * scenario.nodes() > kMaxDiagnosedDof) return warnings;
  const Model model = BuildModel(scenario);
  const Controls controls = InitialControls(scenario);
  const int dof = model.dof;
  std::vector<double> q(static_cast<std::size_t>(dof)), q_dot(static_cast<std::size_t>(dof));
  for (int i = 0; i < model.nodes; ++i) {
    const RobotInitial& r = scenario.robots[static_cast<std::size_t>(i)];
    const double state[6] = {r.x, r.y, r.theta, r.vx, r.vy, r.omega};
    for (int k = 0; k < 3; ++k) {
      q[3 * i + k] = state[k];
      q_dot[3 * i + k] = state[3 + k];
    }
  }
  ConstraintSolver solver(scenario, model);
  solver.ActivateAll(model, 0.0, q.data(), q_dot.data());
  solver.BuildRows(model, controls, 0.0, q.data(), q_dot.data(), nullptr);
  const auto names_of = [&](ConstraintLevel level) {
    std::string names;
    for (const ConstraintRow& row : solver.rows(level)) {
      const std::string& name =
          solver.constraints().constraints()[static_cast<std::size_t>(row.constraint)].name;
      if (names.find("'" + name + "'") != std::string::npos) continue;
      names += (names.empty() ? "'" : ", '") + name + "'";
    }
    return names;
  };
  const auto rank = [](const Eigen::MatrixXd& m) {
    if (m.rows() == 0) return 0L;
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(m);
    qr.setThreshold(1e-10);
    return static_cast<long>(qr.rank());
  };
  DenseRows above = RowsOf(solver.rows(ConstraintLevel::kSafety), dof);
  std::string above_names = names_of(ConstraintLevel::kSafety);
  // The formation (A = L̄⊗I₃ and its rows) always wants to act.
  if (above.jacobian.rows() > 0 && rank(above.jacobian) >= dof) {
    warnings.push_back(
        "the null space left for the formation at t = 0 is empty: the safety rows "
        "of " +
        above_names + " take all " + std::to_string(dof) + " degrees of freedom");
  }
  DenseRows formation{KroneckerI3(LaplacianBar(model.graph)), Eigen::VectorXd::Zero(dof)};
  above = Stack(Stack(above, formation), RowsOf(solver.rows(ConstraintLevel::kFormation), dof));
  const bool region_rows =
      !solver.rows(ConstraintLevel::kRegion).empty() || controls.region_enforced();
  if (region_rows && rank(above.jacobian) >= dof) {
    std::string names = names_of(ConstraintLevel::kRegion);
    if (controls.region_enforced()) names += names.empty() ? "the region" : " and the region";
    warnings.push_back("the null space left for the region level at t = 0 is empty: " + names +
                       " cannot act without breaking the levels above");
  }
  return warnings;
}

}  // namespace guk
