#pragma once

// The integrator's error measure: the largest over robots of a step's local error relative to
// atol + rtol·|·|, where a robot's position (x, y) and velocity (ẋ, ẏ) are measured as vectors in
// the plane and its heading θ and rate θ̇ as numbers. Odeint's default measures each component
// alone, so a robot whose ẏ crosses zero on a rotating circle is held to atol on ẏ while its ẋ is
// allowed rtol·|ẋ|: the tolerance asked of a robot depended on how its path lay against the axes,
// and a ring whose radius grew tenfold took 1.46× the steps for the same relative accuracy. Here a
// rotation of the scene changes no step. The worst robot still sets the step (no average over
// robots: adding robots never loosens the tolerance of the one the user watches).
//
// State layout: (q, q̇), both as triples (x, y, θ) per node (engine/dynamics.h), so the state is a
// sequence of triples whose first two entries form a planar vector.

#include <cmath>
#include <cstddef>

namespace guk {

class PlanarErrorChecker {
 public:
  PlanarErrorChecker(double atol, double rtol) : atol_(atol), rtol_(rtol) {}

  // The relative error of one step from x_old with error estimate x_err: ≤ 1 accepts the step.
  // A NaN in x_err leaves the measure to the other robots; the integrator refuses non-finite
  // states itself.
  template <class Algebra, class State, class Deriv, class Err, class Time>
  double error(Algebra& /*algebra*/, const State& x_old, const Deriv& /*dxdt_old*/,
               const Err& x_err, Time /*dt*/) const {
    return Measure(x_old.data(), x_err.data(), x_old.size());
  }

  double Measure(const double* x_old, const double* x_err, std::size_t size) const {
    // The largest squared ratio, tested against each triple by multiplying out its scale: a
    // triple costs one square root (the length its scale is of) and a division only when it
    // is the worst so far.
    double worst = 0.0;
    for (std::size_t k = 0; k + 2 < size; k += 3) {
      const double planar_error = x_err[k] * x_err[k] + x_err[k + 1] * x_err[k + 1];
      const double planar_scale =
          Scale(std::sqrt(x_old[k] * x_old[k] + x_old[k + 1] * x_old[k + 1]));
      const double angular_error = x_err[k + 2] * x_err[k + 2];
      const double angular_scale = Scale(std::abs(x_old[k + 2]));
      if (planar_error > worst * (planar_scale * planar_scale)) {
        worst = planar_error / (planar_scale * planar_scale);
      }
      if (angular_error > worst * (angular_scale * angular_scale)) {
        worst = angular_error / (angular_scale * angular_scale);
      }
    }
    return std::sqrt(worst);
  }

 private:
  double Scale(double magnitude) const { return atol_ + rtol_ * magnitude; }

  double atol_;
  double rtol_;
};

}  // namespace guk
