#pragma once

// Time expressions: parsed and compiled once, then evaluated with second-order jets.
//
// Grammar (lowest precedence first):
//   ternary  := or ('?' ternary ':' ternary)?
//   or       := and ('||' and)*
//   and      := cmp ('&&' cmp)*
//   cmp      := add (('<'|'<='|'>'|'>='|'=='|'!=') add)*
//   add      := mul (('+'|'-') mul)*
//   mul      := unary (('*'|'/') unary)*
//   unary    := ('-'|'+'|'!') unary | power
//   power    := primary ('^' unary)?          // right-associative, binds tighter than unary minus
//   primary  := number | name | name '(' args ')' | '(' ternary ')'
// Names: `t`, the constants `pi` and `e`, named params, `let` bindings. Functions: sin cos tan
// asin acos atan atan2 hypot sinh cosh tanh exp log sqrt abs min max pow (min and max take two or
// more arguments). Numbers are decimal: 12, 0.5, .5, 2., 1.5e-3.
// Comparisons and logic give 1 or 0 with zero derivatives, any non-zero value is true, and
// c ? a : b runs only the chosen branch, so the result is that branch's jet.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/expr/jet.h"

namespace guk {

struct ExprLimits {
  // Characters (UTF-8 code points) per expression; a longer one is an error at the column just
  // past the limit.
  std::size_t max_length = 4096;
  // Nesting of parentheses, calls and operators: every '(' (of a group or a call), unary
  // operator, '^' and '?' opens one level until its operand ends. Bounds the parser's recursion.
  int max_depth = 64;
};

// A user-facing error in an expression: the JSON pointer of the field, the 1-based column and
// what was wrong. what() reads "/formation/h/1/0 col 7: unknown name 'q'".
// Column 0 marks an error about a param's or let's name rather than a place in a source
// ("let 'pi' shadows the constant pi"); what() then reads "PATH: MESSAGE" and message() has no
// "col" part. With an empty path, what() equals message().
class ExprError : public std::runtime_error {
 public:
  ExprError(std::string path, int column, std::string message);
  const std::string& path() const { return path_; }
  int column() const { return column_; }
  // "col 7: unknown name 'q'" (no path), for errors reported as {path, message}.
  const std::string& message() const { return message_; }

 private:
  std::string path_;
  int column_;
  std::string message_;
};

struct NamedValue {
  std::string name;
  double value;
  std::string path = {};  // JSON pointer used in errors about the name
};

struct NamedSource {
  std::string name;
  std::string source;
  std::string path;  // JSON pointer used in error messages
};

// A set of expressions that share params and let bindings. Compile once (throws ExprError),
// then Evaluate as often as needed; evaluation never allocates once the scratch is sized.
class ExpressionSet {
 public:
  // params are constants; lets may refer to params and to each other in any order (a cycle is
  // an ExprError naming the let). Names may not shadow t, pi, e, functions or each other.
  ExpressionSet(std::vector<NamedValue> params, std::vector<NamedSource> lets,
                ExprLimits limits = {});
  ~ExpressionSet();
  ExpressionSet(ExpressionSet&&) noexcept;
  ExpressionSet& operator=(ExpressionSet&&) noexcept;

  // Compiles one expression; returns its index into the output of Evaluate.
  int Add(std::string_view source, const std::string& path);
  int size() const;
  // Whether expression i folded to a constant when compiled (its jet is Jet::Constant, the same
  // at every t): what an expression built on it folds too.
  bool IsConstant(int i) const;

  // Writes one jet per added expression into out[0..size()). t is the time.
  // The scratch is owned by the caller (the simulation workspace), so a const set can be
  // evaluated from several threads with separate scratches.
  struct Scratch {
    std::vector<Jet> stack;
    std::vector<Jet> lets;        // the graph's values: its constants, then its nodes
    std::size_t constants = 0;    // how many constants lets begins with
    const void* graph = nullptr;  // whose constants they are
  };
  void Evaluate(double t, Jet* out, Scratch& scratch) const;
  // Evaluate without the copy: computes every expression at t into the scratch, after which
  // Output(i, scratch) is expression i's jet, what Evaluate writes to out[i].
  void Compute(double t, Scratch& scratch) const;
  const Jet& Output(int i, const Scratch& scratch) const {
    const OutputSlot& slot = outputs_[static_cast<std::size_t>(i)];
    return slot.node >= 0 ? scratch.lets[scratch.constants + static_cast<std::size_t>(slot.node)]
                          : slot.constant;
  }

  // A part of a jet that is not finite after Compute: which let or expression (its JSON
  // pointer), which part (0: the value, 1: d/dt, 2: d²/dt²) and what it is (±inf or NaN).
  struct NonFinite {
    std::string path;     // the let or expression where the value first is not finite
    std::string used_by;  // the expression that uses that let ("" when path is one)
    int derivative = 0;   // the lowest part that is not finite
    double value = 0;
  };
  // After Compute: the first expression whose jet is not finite, traced back to the first let
  // it depends on (each let after the lets it refers to) that is not finite, which is where the
  // ∞ or NaN arises. nullopt when every expression is finite.
  std::optional<NonFinite> FirstNonFinite(const Scratch& scratch) const;

  // Which pieces of the piecewise functions (ternaries, comparisons and logic, abs, min, max,
  // atan2's branch cut) the last Compute picked, piece_words() words (0: none is piecewise):
  // the jumps and kinks these functions make lie where the pieces change.
  int piece_words() const;
  void Pieces(const Scratch& scratch, std::uint64_t* words) const;

  // Sizes a scratch for every expression added so far (Evaluate does it on first use); after
  // this, Evaluate does not allocate until another Add.
  void PrepareScratch(Scratch& scratch) const;

  // Several times at once, t[0 .. lanes) with lanes ≤ JetLanes::kCount (an integrator's stage
  // times): after ComputeLanes, Output(i, scratch, l) is the jet Compute(t[l]) gives expression
  // i, bit for bit, for a fraction of the cost of `lanes` calls.
  struct LaneScratch {
    std::vector<JetLanes> values;  // the graph's values: its constants, then its nodes
    std::size_t constants = 0;
    const void* graph = nullptr;
  };
  void PrepareScratch(LaneScratch& scratch) const;
  void ComputeLanes(const double* t, int lanes, LaneScratch& scratch) const;
  // After ComputeLanes: bit l (l < lanes) set when lane l is not on these pieces, i.e. when
  // Pieces after Compute(t[l]) would give other words.
  unsigned LanesOffPieces(const LaneScratch& scratch, int lanes, const std::uint64_t* words) const;
  Jet Output(int i, const LaneScratch& scratch, int lane) const {
    const OutputSlot& slot = outputs_[static_cast<std::size_t>(i)];
    return slot.node >= 0
               ? scratch.values[scratch.constants + static_cast<std::size_t>(slot.node)].Lane(lane)
               : slot.constant;
  }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  // Per expression: its node in the scratch's values, or (node −1) the constant it folded to.
  struct OutputSlot {
    int node = -1;
    Jet constant;
  };
  std::vector<OutputSlot> outputs_;
};

// Evaluates one standalone expression of t (no params, no lets); for tests and tools.
Jet EvaluateExpression(std::string_view source, double t);

}  // namespace guk
