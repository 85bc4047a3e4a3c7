// The pieces of an expression's piecewise functions (ExpressionSet::Pieces): they change exactly
// where the function picks its other piece, as its own definition reads (a ternary's condition,
// a comparison's 1 or 0, abs of a negative, the smaller or larger operand, atan2 across its cut),
// they do not change where every function is smooth, a branch that was not taken says nothing,
// and the lanes of ComputeLanes give what Compute gives.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/expr/expr.h"

namespace guk {
namespace {

double Before(double t) { return std::nextafter(t, -INFINITY); }
double After(double t) { return std::nextafter(t, INFINITY); }

class Pieces {
 public:
  explicit Pieces(const std::string& source) : set_({}, {}) { set_.Add(source, "/h"); }
  int words() const { return set_.piece_words(); }
  std::vector<std::uint64_t> At(double t) {
    std::vector<std::uint64_t> words(static_cast<std::size_t>(set_.piece_words()));
    set_.Compute(t, scratch_);
    set_.Pieces(scratch_, words.data());
    return words;
  }
  double Value(double t) {
    set_.Compute(t, scratch_);
    return set_.Output(0, scratch_).v;
  }
  const ExpressionSet& set() const { return set_; }

 private:
  ExpressionSet set_;
  ExpressionSet::Scratch scratch_;
};

// The pieces change between t_last and the next double, and nowhere else among `others`.
void ExpectSwitchAt(const std::string& source, double t_last, std::vector<double> others) {
  Pieces pieces(source);
  ASSERT_GT(pieces.words(), 0) << source;
  const std::vector<std::uint64_t> before = pieces.At(t_last);
  EXPECT_NE(pieces.At(After(t_last)), before) << source << " at " << t_last;
  for (const double t : others) {
    EXPECT_EQ(pieces.At(t), t < t_last ? before : pieces.At(After(t_last)))
        << source << " at " << t;
  }
}

TEST(Pieces, ChangeWhereTheFunctionPicksItsOtherPiece) {
  // t <= 300 holds at 300 itself: the last time on the first branch is 300.
  ExpectSwitchAt("t <= 300 ? 4 + 2*cos(2*pi*t/500) : 5", 300, {0, 150, Before(300), 301, 470});
  ExpectSwitchAt("t < 300 ? 1 : 2", Before(300), {0, 299, 300, 400});
  ExpectSwitchAt("2 * (t > 1)", 1, {0, 0.5, 1.5, 9});
  ExpectSwitchAt("!(t >= 2)", Before(2), {0, 1, 2, 3});
  ExpectSwitchAt("t > 1 && t > 2 ? 1 : 0", 2, {1.5, 2.5});  // and at 1, below
  // abs takes −u where u < 0: at u = 0 it is already on the other piece.
  ExpectSwitchAt("abs(t - 2)", Before(2), {0, 1, 2, 5});
  ExpectSwitchAt("min(t, 3)", 3, {0, 2, 4});
  ExpectSwitchAt("max(3, t)", 3, {0, 2, 4});
}

TEST(Pieces, Atan2ChangesAcrossItsCutWhereTheValueJumps) {
  // atan2(y, x) with x = −1 and y = t − 1 crossing 0: from −π to π.
  Pieces pieces("atan2(t - 1, -1)");
  ASSERT_GT(pieces.words(), 0);
  const double last = Before(1.0);  // y < 0 up to here; atan2(+0, −1) = π
  EXPECT_NE(pieces.At(last), pieces.At(1.0));
  EXPECT_EQ(pieces.At(0.5), pieces.At(last));
  EXPECT_EQ(pieces.At(1.0), pieces.At(1.5));
  EXPECT_NEAR(pieces.Value(1.0) - pieces.Value(last), 2 * std::numbers::pi, 1e-12);
}

TEST(Pieces, ASmoothExpressionHasNone) {
  EXPECT_EQ(Pieces("sin(t) * t + exp(-t) / (1 + t*t)").words(), 0);
  // A constant condition picks its branch once: the other one's abs never shows.
  Pieces folded("1 < 2 ? t : abs(t)");
  EXPECT_EQ(folded.At(-1), folded.At(1));
}

TEST(Pieces, ABranchNotTakenSaysNothing) {
  // At t = 0.5 the else branch's abs is not computed: its node still holds what the last time
  // that took the branch left there, 3 (u < 0) or 10 (u > 0), and that must not show.
  Pieces pieces("t < 1 ? 0 : abs(t - 5)");
  pieces.At(3);
  const std::vector<std::uint64_t> after_3 = pieces.At(0.5);
  pieces.At(10);
  EXPECT_EQ(pieces.At(0.5), after_3);
  EXPECT_NE(pieces.At(3), pieces.At(10));  // where it is taken, abs's piece shows
}

TEST(Pieces, ANodeABranchSharesWithTheRestCountsWhereverItIsUsed) {
  // abs(t - 5) is made in the first expression's then branch and used by the second one as
  // well: it is computed at every t, and its kink at 5 shows where the branch is not taken.
  ExpressionSet set({}, {});
  set.Add("t < 1 ? abs(t - 5) : 0", "/h/0");
  set.Add("abs(t - 5)", "/h/1");
  ExpressionSet::Scratch scratch;
  std::vector<std::uint64_t> at_3(static_cast<std::size_t>(set.piece_words())), at_7(at_3);
  set.Compute(3, scratch);
  set.Pieces(scratch, at_3.data());
  set.Compute(7, scratch);
  set.Pieces(scratch, at_7.data());
  EXPECT_NE(at_3, at_7);
}

TEST(Pieces, LanesGiveWhatOneTimeGives) {
  ExpressionSet set({}, {});
  set.Add("t <= 1 ? abs(t - 0.5) : min(t, 3) + (t > 5)", "/h/0");
  set.Add("max(t, 2) * atan2(t - 4, -1)", "/h/1");
  const double times[] = {0.2, 0.9, 1.5, 3.5, 4.5, 6};
  ExpressionSet::LaneScratch lanes;
  set.ComputeLanes(times, 6, lanes);
  ExpressionSet::Scratch one;
  for (int l = 0; l < 6; ++l) {
    // Lane l is on the pieces one time gives at t[l], and every other lane is off them.
    std::vector<std::uint64_t> alone(static_cast<std::size_t>(set.piece_words()));
    set.Compute(times[l], one);
    set.Pieces(one, alone.data());
    EXPECT_EQ(set.LanesOffPieces(lanes, 6, alone.data()), 0x3fu & ~(1u << l)) << "t = " << times[l];
  }
}

}  // namespace
}  // namespace guk
