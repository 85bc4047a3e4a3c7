#pragma once

// The references of DESIGN §2 at a time t: the formation h_1..h_n with ḣ and ḧ, and in
// reference mode the leader's path q₀ʳ with its rates, all exact from second-order jets.
//
// An explicit formation compiles its 3n expressions into one program (engine/expr/expr.h). A
// generated one (circle, line, grid: FormationGenerator) compiles only the generator's few
// expressions, evaluates them once per call, and computes each robot's h_i in closed form: the
// same jet operations on the same doubles as the expanded text FormationGeneratorText would
// run, so both give the same bits, in O(n) with no parsing of 3n strings. A circle takes one sin
// and cos per call (of ω t + phase), not one per robot: the graph's angle addition.

#include <array>
#include <optional>
#include <string_view>
#include <vector>

#include "engine/expr/expr.h"
#include "engine/expr/jet.h"
#include "engine/scenario_config.h"

namespace guk {

// Where generated robot i (1-based) sits, shared by the closed form here and the text and
// initial positions of engine/scenario/generators.cc, so that all three agree.
//
// Grid: rows of `columns` behind the reference point, each row centred on it:
// (−(row+1), col − (columns−1)/2) in units of the spacing.
std::array<double, 2> FormationGridSlot(int i, long long columns);
// Circle: 2π(i−1)/n as the reduced fraction p/q of π ({0, 1} for i = 1).
std::array<long long, 2> CircleOffsetFraction(int i, int followers);
// Its value as the text "p*pi/q" evaluates it: (p·π)/q.
double CircleOffsetValue(int i, int followers);
// A source that is a plain decimal number ("2", "0.5", digits and '.'): its value. The text
// expansion multiplies such a spacing out instead of writing "c*(s)".
std::optional<double> PlainNumber(std::string_view source);

class References {
 public:
  References();
  // Compiles the scenario's h (or its generator's expressions) and q₀ʳ against the formation's
  // params and lets; throws ExprError at the field's JSON pointer.
  explicit References(const Scenario& scenario);
  ~References();
  References(References&&) noexcept;
  References& operator=(References&&) noexcept;

  int followers() const { return followers_; }
  bool has_leader_path() const { return leader_at_ >= 0; }

  struct Scratch {
    ExpressionSet::Scratch expr;  // the values of the compiled expressions' graph at one t
    // The times Expect announced, and their values once the first of them was asked for.
    ExpressionSet::LaneScratch lanes;
    double expected[JetLanes::kCount] = {};
    int expected_count = 0;
    bool lanes_computed = false;
    // How the evaluations were served: a time alone, or a lane of an announced one.
    long computed_alone = 0;
    long read_from_lanes = 0;
  };
  // Sizes a scratch; after this, Evaluate does not allocate.
  void PrepareScratch(Scratch& scratch) const;

  // The next evaluations will be at t[0 .. count), count ≤ JetLanes::kCount (an integrator's
  // stage times): the first of them computes the graph at all of them in one pass, and each
  // then reads its lane. Evaluate gives the bits it gives without this; a time not announced
  // is computed alone.
  void Expect(const double* t, int count, Scratch& scratch) const;

  // h, ḣ, ḧ of followers 1..n into h[0 .. 3n) (robot-major (x, y, θ)) and the same for the
  // rates; q₀ʳ into leader[0..3) when has_leader_path() (leader may be nullptr otherwise).
  void Evaluate(double t, Scratch& scratch, double* h, double* h_dot, double* h_ddot,
                Jet* leader) const;

  // The first reference expression not finite at t (ExpressionSet::FirstNonFinite), computed
  // alone like PiecesAt; nullopt when h, ḣ, ḧ and q₀ʳ are all finite there.
  std::optional<ExpressionSet::NonFinite> FirstNonFiniteAt(double t, Scratch& scratch) const;

  // Which pieces of their piecewise functions (ternaries, comparisons, abs, min, max, atan2's
  // cut: ExpressionSet::Pieces) the references are on, in piece_words() words (0: h and q₀ʳ
  // are smooth at every t). Where the pieces change, h, ḣ or ḧ may jump: Fig. 3's R(t) has a
  // kink at t = 300 s.
  int piece_words() const { return expressions_.piece_words(); }
  // At t, computed alone (the scratch's single-time values; what Evaluate wrote is untouched).
  void PiecesAt(double t, Scratch& scratch, std::uint64_t* words) const;
  // Once the announced times are computed (scratch.lanes_computed): bit l set when announced
  // time l is not on these pieces.
  unsigned AnnouncedOffPieces(const Scratch& scratch, const std::uint64_t* words) const {
    return expressions_.LanesOffPieces(scratch.lanes, scratch.expected_count, words);
  }

 private:
  // h, ḣ, ḧ (and q₀ʳ) at t from the expressions' values there: output(i) is expression i's jet.
  template <class Output>
  void Write(double t, const Output& output, double* h, double* h_dot, double* h_ddot,
             Jet* leader) const;
  template <class Output>
  void WriteGenerated(double t, const Output& output, double* h, double* h_dot,
                      double* h_ddot) const;

  ExpressionSet expressions_;  // explicit: the 3n h entries; generated: the generator's; then q₀ʳ
  int followers_ = 0;
  int leader_at_ = -1;  // index of q₀ʳ's x in the expressions, −1 without a leader path

  // A generated formation: which expression is which (−1: not used by the shape).
  std::optional<FormationShape> shape_;
  int radius_ = -1, angular_velocity_ = -1, phase_ = -1, spacing_ = -1, theta_ = -1;
  int sin_base_ = -1, cos_base_ = -1;     // circle: sin and cos of ω t + phase
  std::optional<double> spacing_number_;  // spacing as a plain number, multiplied out
  // Per follower: circle, cos and sin of the angle offset (unused for follower 1); line and
  // grid, the coefficients of the spacing along x and y.
  std::vector<std::array<double, 2>> coefficients_;
  std::vector<double> offsets_;  // circle: the angle offset (p·π)/q of each follower
};

}  // namespace guk
