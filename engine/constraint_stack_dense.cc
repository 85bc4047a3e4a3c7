#include "engine/constraint_stack_dense.h"

#include <cmath>
#include <numbers>

#include "engine/constraint_stack.h"

namespace guk {

Eigen::MatrixXd KroneckerI3(const Eigen::MatrixXd& m) {
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(3 * m.rows(), 3 * m.cols());
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      out.block<3, 3>(3 * i, 3 * j) = m(i, j) * Eigen::Matrix3d::Identity();
    }
  }
  return out;
}

Eigen::MatrixXd PseudoInverse(const Eigen::MatrixXd& matrix, double relative_tolerance) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(matrix, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  const double cutoff = sigma.size() > 0 ? relative_tolerance * sigma(0) : 0.0;
  Eigen::VectorXd inverse_sigma = Eigen::VectorXd::Zero(sigma.size());
  for (Eigen::Index k = 0; k < sigma.size(); ++k) {
    if (sigma(k) > cutoff) inverse_sigma(k) = 1.0 / sigma(k);
  }
  return svd.matrixV() * inverse_sigma.asDiagonal() * svd.matrixU().transpose();
}

Eigen::VectorXd ConstraintCorrection(const Eigen::MatrixXd& jacobian, const Eigen::VectorXd& b,
                                     const Eigen::VectorXd& base, double relative_tolerance) {
  return PseudoInverse(jacobian, relative_tolerance) * (b - jacobian * base);
}

DenseStack CalcDenseStack(const Model& model, const Controls& controls, bool region_active,
                          double t, const double* q_ptr, const double* q_dot_ptr, Workspace& ws,
                          double tol) {
  const int dof = model.dof;
  const int nodes = model.nodes;
  EvalReferences(model, t, ws);
  Eigen::VectorXd a(dof);
  CalcFreeAcceleration(model, q_dot_ptr, a.data());

  const Eigen::Map<const Eigen::VectorXd> q(q_ptr, dof);
  const Eigen::Map<const Eigen::VectorXd> q_dot(q_dot_ptr, dof);
  const Eigen::Map<const Eigen::VectorXd> h(ws.h.data(), dof);
  const Eigen::Map<const Eigen::VectorXd> h_dot(ws.h_dot.data(), dof);
  const Eigen::Map<const Eigen::VectorXd> h_ddot(ws.h_ddot.data(), dof);
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(dof, dof);

  DenseStack out;
  // Level 1: A = L̄⊗I₃, Ā = (L̄+I)⊗I₃, b = Aḧ + ĀAζ (26).
  const Eigen::MatrixXd laplacian_bar = LaplacianBar(model.graph);
  out.jacobian = KroneckerI3(laplacian_bar);
  const Eigen::MatrixXd a_bar =
      KroneckerI3(laplacian_bar + Eigen::MatrixXd::Identity(nodes, nodes));
  const double alpha = controls.gains.alpha;
  const double beta = controls.gains.beta;
  const Eigen::VectorXd zeta = -alpha * (q_dot - h_dot) - beta * (q - h);
  out.b = out.jacobian * h_ddot + a_bar * out.jacobian * zeta;
  const Eigen::MatrixXd a_pinv = PseudoInverse(out.jacobian, tol);
  out.formation = a_pinv * (out.b - out.jacobian * a);
  const Eigen::MatrixXd null_1 = identity - a_pinv * out.jacobian;

  // Level 2: ξ = tan(k(x − c)) per robot and axis, J = ∂ξ/∂q, p₁ = J̇q̇ + J(a + aᶜᵉ), p₂ = JN₁.
  out.region = Eigen::VectorXd::Zero(dof);
  Eigen::MatrixXd null_12 = null_1;
  if (region_active && controls.region) {
    const Box& outer = controls.region->outer;
    Eigen::MatrixXd xi_jacobian = Eigen::MatrixXd::Zero(2 * nodes, dof);
    Eigen::VectorXd xi(2 * nodes), xi_dot(2 * nodes), jdot_qdot(2 * nodes);
    for (int i = 0; i < nodes; ++i) {
      for (int axis = 0; axis < 2; ++axis) {
        const double lo = axis == 0 ? outer.x_lo : outer.y_lo;
        const double hi = axis == 0 ? outer.x_hi : outer.y_hi;
        const double k = std::numbers::pi / (hi - lo);
        const double u = k * (q(3 * i + axis) - 0.5 * (lo + hi));
        const double sec2 = 1.0 / (std::cos(u) * std::cos(u));
        const double v = q_dot(3 * i + axis);
        xi(2 * i + axis) = std::tan(u);
        xi_jacobian(2 * i + axis, 3 * i + axis) = k * sec2;
        xi_dot(2 * i + axis) = k * sec2 * v;
        jdot_qdot(2 * i + axis) = 2.0 * k * k * sec2 * std::tan(u) * v * v;
      }
    }
    const Eigen::VectorXd p1 = jdot_qdot + xi_jacobian * (a + out.formation);
    out.p2 = xi_jacobian * null_1;
    const Eigen::MatrixXd p2_pinv = PseudoInverse(out.p2, tol);
    const Eigen::VectorXd r_star =
        -p2_pinv * (p1 + controls.gains.gamma1 * xi_dot + controls.gains.gamma2 * xi);
    out.region = null_1 * r_star;
    null_12 = null_1 * (identity - p2_pinv * out.p2);
  }

  // Level 3: E₀q̈ = b₃ in the null space left by levels 1–2.
  out.leader = Eigen::VectorXd::Zero(dof);
  if (model.leader_mode == LeaderMode::kReference) {
    Eigen::MatrixXd select_leader = Eigen::MatrixXd::Zero(3, dof);
    select_leader.leftCols(3).setIdentity();
    Eigen::Vector3d b3;
    for (int k = 0; k < 3; ++k) {
      b3(k) = ws.leader_ref_ddot[k] - controls.AlphaLeader() * (q_dot(k) - ws.leader_ref_dot[k]) -
              controls.BetaLeader() * (q(k) - ws.leader_ref[k]);
    }
    const Eigen::VectorXd q_ddot_12 = a + out.formation + out.region;
    out.leader =
        null_12 * PseudoInverse(select_leader * null_12, tol) * (b3 - select_leader * q_ddot_12);
  }
  return out;
}

}  // namespace guk
