#include "engine/settling_time.h"

#include <algorithm>

namespace guk {

void SettlingTime::Add(double t, double e_norm_total) {
  if (!first_t_) first_t_ = t;
  if (!kept_.empty() && !kept_.back().t_after) kept_.back().t_after = t;  // the newest frame
  peak_ = std::max(peak_, e_norm_total);
  // A frame below 1e-3 of the peak so far is not kept; a new peak drops every frame before it,
  // so what is kept stays at or above the threshold as the peak grows.
  while (!kept_.empty() && kept_.back().e_norm_total <= e_norm_total) kept_.pop_back();
  if (e_norm_total >= kFraction * peak_ && peak_ > 0) kept_.push_back({e_norm_total, std::nullopt});
}

std::optional<double> SettlingTime::Value() const {
  if (!first_t_) return std::nullopt;
  if (peak_ == 0) return first_t_;
  // The newest frame kept is the last one at or above the threshold: every later frame was
  // below the threshold, at the latest at the end.
  return kept_.back().t_after;
}

}  // namespace guk
