#include "engine/switching_time.h"

namespace guk {

void SwitchingTimeFinder::Reset(const Dynamics& dynamics, double t) {
  const References& references = dynamics.model->references;
  const auto words = static_cast<std::size_t>(references.piece_words());
  t0_ = t;
  pieces_.resize(words);  // sized once per run: no allocation per step
  work_.resize(words);
  if (words > 0) references.PiecesAt(t, dynamics.ws->reference_scratch, pieces_.data());
}

bool SwitchingTimeFinder::OnPieces(const Dynamics& dynamics, double t) {
  dynamics.model->references.PiecesAt(t, dynamics.ws->reference_scratch, work_.data());
  return work_ == pieces_;
}

std::optional<double> SwitchingTimeFinder::Find(const Dynamics& dynamics, double t1) {
  if (!piecewise()) return std::nullopt;
  const References& references = dynamics.model->references;
  References::Scratch& scratch = dynamics.ws->reference_scratch;
  // The earliest stage off the pieces: the stages were computed in one pass, so reading their
  // pieces costs no evaluation.
  std::optional<double> off;
  if (scratch.lanes_computed) {
    const unsigned lanes_off = references.AnnouncedOffPieces(scratch, pieces_.data());
    for (int lane = 0; lane < scratch.expected_count; ++lane) {
      const double t = scratch.expected[lane];
      if ((lanes_off >> lane & 1) && t > t0_ && t <= t1 && !(off && t >= *off)) off = t;
    }
  } else if (!OnPieces(dynamics, t1)) {
    off = t1;
  }
  if (!off) return std::nullopt;
  // Bisection between a time on the pieces and one off them, down to two neighbouring doubles.
  double on = t0_;
  for (;;) {
    const double mid = on + 0.5 * (*off - on);
    if (!(mid > on && mid < *off)) return on;
    (OnPieces(dynamics, mid) ? on : *off) = mid;
  }
}

}  // namespace guk
