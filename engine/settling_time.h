#pragma once

// The settling time of a run, folded frame by frame: the time of the frame after the last one
// whose ‖e‖ is at least 1e-3 of the run's peak. The peak is known only at the end, so the
// frames that could still be that last one are kept, and no others: a frame below 1e-3 of the
// peak so far never is (the peak only grows), and one is dropped once a later frame has an ‖e‖
// at least as large (that one is later, and qualifies whenever it does). What is kept is the
// frames of the decay from the peak down to 1e-3 of it, not every frame of the run.

#include <optional>
#include <vector>

namespace guk {

class SettlingTime {
 public:
  void Add(double t, double e_norm_total);

  // nullopt when no frame was added, or when the last frame is still at or above 1e-3 of the
  // peak; the first frame's t when ‖e‖ was 0 throughout.
  std::optional<double> Value() const;
  std::size_t kept() const { return kept_.size(); }  // frames held: a bound test's figure

  static constexpr double kFraction = 1e-3;

 private:
  struct Kept {
    double e_norm_total;
    std::optional<double> t_after;  // the next frame's t, once it came (none: the newest frame)
  };
  std::vector<Kept> kept_;  // ‖e‖ strictly decreasing, oldest first; all ≥ kFraction·peak_
  std::optional<double> first_t_;
  double peak_ = 0;
};

}  // namespace guk
