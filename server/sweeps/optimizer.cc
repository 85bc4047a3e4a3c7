// NLopt searches of an optimisation study, one thread per start, evaluated round by round.

#include "server/sweeps/optimizer.h"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <limits>
#include <mutex>
#include <nlopt.hpp>
#include <thread>
#include <utility>

namespace guk::sweeps {

namespace {

using nlohmann::json;

nlopt::algorithm AlgorithmOf(const std::string& name) {
  if (name == "bobyqa") return nlopt::LN_BOBYQA;
  if (name == "neldermead") return nlopt::LN_NELDERMEAD;
  if (name == "sbplx") return nlopt::LN_SBPLX;
  if (name == "isres") return nlopt::GN_ISRES;
  if (name == "crs2") return nlopt::GN_CRS2_LM;
  return nlopt::LN_COBYLA;
}

// The algorithms that take inequality constraints themselves.
bool TakesConstraints(const std::string& name) { return name == "cobyla" || name == "isres"; }

// Where the starts meet the caller: each start asks for one point and waits for its figures;
// a round is every live start's ask, answered together.
class Rounds {
 public:
  explicit Rounds(int starts) : asks_(starts), answers_(starts), live_(starts) {}

  // A start's thread: x evaluated, or nullopt when the study is ending.
  std::optional<OptimizeFigures> Ask(int s, std::vector<double> x) {
    std::unique_lock lock(mutex_);
    asks_[s] = std::move(x);
    ++asked_;
    changed_.notify_all();
    changed_.wait(lock, [&] { return answers_[s].has_value() || ending_; });
    if (!answers_[s]) return std::nullopt;
    OptimizeFigures figures = std::move(*answers_[s]);
    answers_[s].reset();
    return figures;
  }

  void Done() {
    std::lock_guard lock(mutex_);
    --live_;
    changed_.notify_all();
  }

  // The caller: the next round's asks in start order; empty once every start has ended.
  std::vector<std::pair<int, std::vector<double>>> NextRound() {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return asked_ == live_; });
    std::vector<std::pair<int, std::vector<double>>> round;
    for (std::size_t s = 0; s < asks_.size(); ++s) {
      if (asks_[s]) round.emplace_back(static_cast<int>(s), std::move(*asks_[s]));
      asks_[s].reset();
    }
    asked_ = 0;
    return round;
  }

  void Answer(const std::vector<std::pair<int, OptimizeFigures>>& answers) {
    std::lock_guard lock(mutex_);
    for (const auto& [s, figures] : answers) answers_[s] = figures;
    changed_.notify_all();
  }

  // Every waiting start is let go without an answer (the caller failed).
  void End() {
    std::lock_guard lock(mutex_);
    ending_ = true;
    changed_.notify_all();
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::optional<std::vector<double>>> asks_;
  std::vector<std::optional<OptimizeFigures>> answers_;
  int live_;
  int asked_ = 0;
  bool ending_ = false;
};

// One start's NLopt search in the unit box.
class Search {
 public:
  Search(const OptimizeSpec& spec, int start, std::size_t budget, Rounds& rounds)
      : spec_(spec), start_(start), budget_(budget), rounds_(rounds) {}

  std::string Run(const std::vector<double>& from) {
    const unsigned n = static_cast<unsigned>(spec_.parameters.size());
    // NLopt's random numbers (isres, crs2) are the thread's own: seeded per start.
    nlopt::srand(spec_.seed + static_cast<unsigned long>(start_));
    const bool constrained = !spec_.constraints.empty() || TakesConstraints(spec_.algorithm);
    const bool wrapped = constrained && !TakesConstraints(spec_.algorithm);
    nlopt::opt opt(wrapped ? nlopt::AUGLAG : AlgorithmOf(spec_.algorithm), n);
    Configure(opt);
    if (wrapped) {
      nlopt::opt local(AlgorithmOf(spec_.algorithm), n);
      Configure(local);
      opt.set_local_optimizer(local);
    }
    // The start's budget: NLopt's own count for a plain algorithm; a search inside AUGLAG ends
    // when At() has used the budget up (AUGLAG's maxeval ended 3-evaluation starts after 2).
    if (!wrapped) opt.set_maxeval(static_cast<int>(budget_));
    opt.set_min_objective(&Search::Objective, this);
    if (constrained) {
      margins_.reserve(spec_.constraints.size() + 1);  // NLopt holds pointers to them
      for (std::size_t i = 0; i <= spec_.constraints.size(); ++i) {
        margins_.push_back({this, i});
        opt.add_inequality_constraint(&Search::Margin, &margins_.back(), 0.0);
      }
    }
    std::vector<double> u(n);
    for (unsigned i = 0; i < n; ++i) {
      const OptimizeParameter& p = spec_.parameters[i];
      u[i] = (from[i] - p.lower) / (p.upper - p.lower);
    }
    double value = 0;
    try {
      const nlopt::result result = opt.optimize(u, value);
      if (result == nlopt::MAXEVAL_REACHED) return "budget";
      return "tolerance";
    } catch (const nlopt::forced_stop&) {
      return evaluations_ >= budget_ ? "budget" : "ended";
    } catch (const nlopt::roundoff_limited&) {
      return "roundoff";
    } catch (const std::exception& e) {
      return evaluations_ >= budget_ ? "budget" : std::string("error: ") + e.what();
    }
  }

  std::size_t evaluations() const { return evaluations_; }

 private:
  struct MarginOf {
    Search* search;
    std::size_t index;  // < constraints: a user constraint; == constraints: the run completed
  };

  void Configure(nlopt::opt& opt) const {
    const unsigned n = static_cast<unsigned>(spec_.parameters.size());
    opt.set_lower_bounds(std::vector<double>(n, 0.0));
    opt.set_upper_bounds(std::vector<double>(n, 1.0));
    opt.set_xtol_abs(std::vector<double>(n, spec_.tolerance));
    opt.set_initial_step(std::vector<double>(n, 0.25));
  }

  // The figures at u, evaluated once: NLopt asks for the objective and then each constraint at
  // the same point.
  const OptimizeFigures& At(const std::vector<double>& u) {
    if (last_ && u == last_u_) return *last_;
    if (evaluations_ >= budget_) throw nlopt::forced_stop();
    std::vector<double> x(u.size());
    for (std::size_t i = 0; i < u.size(); ++i) {
      const OptimizeParameter& p = spec_.parameters[i];
      x[i] = std::clamp(p.lower + u[i] * (p.upper - p.lower), p.lower, p.upper);
    }
    auto figures = rounds_.Ask(start_, std::move(x));
    if (!figures) throw nlopt::forced_stop();
    ++evaluations_;
    last_u_ = u;
    last_ = std::move(*figures);
    if (std::isfinite(last_->objective) && last_->completed) {
      worst_ = worst_ ? std::max(*worst_, last_->objective) : last_->objective;
    }
    return *last_;
  }

  static double Objective(const std::vector<double>& u, std::vector<double>&, void* data) {
    auto* search = static_cast<Search*>(data);
    const OptimizeFigures& f = search->At(u);
    if (std::isfinite(f.objective) && (f.completed || !search->spec_.constraints.empty() ||
                                       TakesConstraints(search->spec_.algorithm))) {
      return f.objective;
    }
    // What NLopt minimises must be a number: the worst seen so far, and worse.
    return search->worst_ ? *search->worst_ + std::abs(*search->worst_) + 1.0 : 1e6;
  }

  static double Margin(const std::vector<double>& u, std::vector<double>&, void* data) {
    auto* margin = static_cast<MarginOf*>(data);
    const OptimizeFigures& f = margin->search->At(u);
    if (margin->index == f.margins.size()) return f.completed ? -1.0 : 1.0;
    const double m = f.margins[margin->index];
    return std::isnan(m) ? 1.0 : m;
  }

  const OptimizeSpec& spec_;
  int start_;
  std::size_t budget_;
  Rounds& rounds_;
  std::size_t evaluations_ = 0;
  std::vector<double> last_u_;
  std::optional<OptimizeFigures> last_;
  std::optional<double> worst_;
  std::vector<MarginOf> margins_;
};

bool Better(const OptimizeEvaluation& a, const OptimizeEvaluation& b) {
  return a.figures.objective < b.figures.objective;
}

}  // namespace

OptimizeOutcome RunOptimization(const OptimizeSpec& spec, const RunRound& run_round) {
  OptimizeOutcome out;
  const std::vector<std::vector<double>> from = StartPoints(spec);
  const int starts = static_cast<int>(from.size());
  Rounds rounds(starts);
  std::vector<Search> searches;
  searches.reserve(from.size());
  for (int s = 0; s < starts; ++s) {
    // The budget shared out: the first budget % starts starts get one evaluation more.
    const std::size_t share = spec.budget / static_cast<std::size_t>(starts) +
                              (static_cast<std::size_t>(s) < spec.budget % starts ? 1 : 0);
    searches.emplace_back(spec, s, share, rounds);
    out.starts.push_back({from[static_cast<std::size_t>(s)], 0, ""});
  }
  std::vector<std::thread> threads;
  for (int s = 0; s < starts; ++s) {
    threads.emplace_back([&, s] {
      out.starts[s].stop = searches[s].Run(from[s]);
      rounds.Done();
    });
  }
  std::exception_ptr failure;
  for (;;) {
    std::vector<std::pair<int, std::vector<double>>> round = rounds.NextRound();
    if (round.empty()) break;
    std::vector<json> params;
    for (const auto& [s, x] : round) params.push_back(OptimizePointParameters(spec, x));
    std::vector<json> summaries;
    try {
      summaries = run_round(out.evaluations.size(), params);
    } catch (...) {
      failure = std::current_exception();
      rounds.End();
      break;
    }
    std::vector<std::pair<int, OptimizeFigures>> answers;
    for (std::size_t i = 0; i < round.size(); ++i) {
      OptimizeEvaluation e;
      e.point = out.evaluations.size();
      e.start = round[i].first;
      e.x = round[i].second;
      e.params = params[i];
      e.summary = i < summaries.size() ? summaries[i] : json(nullptr);
      e.figures = EvaluateFigures(spec, e.summary);
      if (e.figures.feasible && (!out.best || Better(e, out.evaluations[*out.best]))) {
        out.best = e.point;
      }
      e.incumbent = out.best;
      answers.emplace_back(e.start, e.figures);
      out.evaluations.push_back(std::move(e));
    }
    rounds.Answer(answers);
  }
  for (std::thread& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
  for (int s = 0; s < starts; ++s) out.starts[s].evaluations = searches[s].evaluations();
  if (!out.best) {
    out.stop = "no_feasible_point";
  } else if (out.evaluations.size() >= spec.budget) {
    out.stop = "budget";
  } else {
    out.stop = "tolerance";
  }
  return out;
}

json OptimizeOutcomeJson(const OptimizeSpec& spec, const OptimizeOutcome& outcome) {
  json starts = json::array();
  for (const OptimizeStart& s : outcome.starts) {
    starts.push_back({{"from", OptimizePointParameters(spec, s.from)},
                      {"evaluations", s.evaluations},
                      {"stop", s.stop}});
  }
  json best = nullptr;
  if (outcome.best) {
    const OptimizeEvaluation& e = outcome.evaluations[*outcome.best];
    best = {{"point", e.point}, {"params", e.params}, {"objective", e.figures.objective}};
  }
  return {{"algorithm", spec.algorithm}, {"evaluations", outcome.evaluations.size()},
          {"budget", spec.budget},       {"stop", outcome.stop},
          {"best", std::move(best)},     {"starts", std::move(starts)}};
}

}  // namespace guk::sweeps
