#pragma once

// All expressions of an ExpressionSet as one program: the postfix programs
// are merged into a DAG in which identical subexpressions are one node (hash-consing: `w*t`
// and `R` are evaluated once per call, not once per robot), subtrees of constants are folded
// at build time, and sin and cos of the same argument share one sin/cos pair. The values are
// the very same doubles the postfix interpreter computes: the same jet functions run on the
// same operands, only fewer times. Internal to the expr module.
//
// A ternary c ? a : b is a select node over the nodes of c, a and b: the value is the chosen
// branch's jet, bit for bit what running only that branch gives (jets are pure functions of
// their operands), without an interpreter. The nodes a branch made that nothing outside it
// uses are skipped when the condition picks the other one (`R` of Fig. 3 computes its cos or
// its sin, not both); a node that something else came to share is computed whatever the
// condition says.
// A constant condition picks its branch when the graph is built.
//
// sin(u + c) and cos(u + c) with c a constant (u − c too) are computed from the sin/cos pair of
// u by angle addition (ShiftedSin): the four phases of Fig. 3's `w*t + pi/2`, … and a circle's n
// robots share one pair. This is the one place where the graph does not compute the
// interpreter's bits: its value is sin of the exact sum, the interpreter's sin of the rounded one
// (they differ by up to half an ulp of u).

#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

#include "engine/expr/jet.h"
#include "engine/expr/program.h"

namespace guk::expr {

class ExpressionGraph {
 public:
  // An operand: a node (≥ 0, its value in the caller's values array) or a folded constant
  // (< 0: constants()[-operand - 1]).
  using Operand = std::int32_t;

  // Adds one program whose kLet arguments are let indices; let_operands[i] is the operand of
  // let i (added before). Returns the program's operand.
  Operand Add(const Program& program, const std::vector<Operand>& let_operands);

  int node_count() const { return static_cast<int>(nodes_.size()); }
  int constant_count() const { return static_cast<int>(constants_.size()); }

  // The values array holds the constants, then the nodes: value_count() jets, node k at
  // values[constant_count() + k]. So every operand is one index from the nodes' start, the
  // constants' (negative) ones included, and the evaluator never asks which kind it reads.
  int value_count() const { return constant_count() + node_count(); }
  // Writes the constants into values[0 .. constant_count()); again after anything is added.
  void PrepareValues(Jet* values) const;

  // Computes every node at time t into a prepared values array. Never allocates.
  void Evaluate(double t, Jet* values) const;

  // The same at several times t[0 .. lanes), lanes ≤ JetLanes::kCount, in one pass: lane l of
  // every node gets the bits Evaluate(t[l]) gives it (the same jet functions on the same
  // operands). A branch is skipped when no lane picks it and nothing else needs its nodes.
  void PrepareValues(JetLanes* values) const;
  void Evaluate(const double* t, int lanes, JetLanes* values) const;

  // The pieces a computed values array is on. A piecewise function (a ternary's condition, a
  // comparison or logic operator, abs, min, max, atan2's branch cut at y = 0, x < 0) is a probe,
  // and bit k of the pieces says which piece probe k picked, as the jet function itself chose
  // it. A probe inside a branch that was not taken in that lane, and that nothing outside the
  // branch shares, reads 0: its nodes hold nothing of this time. The jumps and kinks of these
  // functions lie where the pieces change (over an interval on one set of pieces, none).
  // piece_words() words of 64 bits (0: nothing piecewise).
  int piece_words() const { return static_cast<int>((probes_.size() + 63) / 64); }
  void Pieces(const Jet* values, std::uint64_t* words) const;
  // Bit l (l < lanes) set: lane l is not on these pieces. The integrator's check of a step's
  // stages, in one pass.
  unsigned LanesOffPieces(const JetLanes* values, int lanes, const std::uint64_t* words) const;

  // An operand's jet; values may be nullptr for a constant.
  const Jet& Value(Operand operand, const Jet* values) const {
    return operand >= 0 ? values[constant_count() + operand] : constants_[-operand - 1];
  }
  Jet Value(Operand operand, const JetLanes* values, int lane) const {
    return operand >= 0 ? values[constant_count() + operand].Lane(lane) : constants_[-operand - 1];
  }

 private:
  enum class Kind : std::uint8_t { kTime, kUnary, kBinary, kSinCos, kSelect, kShifted };
  struct Node {
    Kind kind;
    OpCode op = OpCode::kConstant;
    // Arguments. kSinCos: a = u, op = which of sin/cos this node is, b = the other's node.
    // kSelect: a ? b : c. kShifted: op = sin or cos of a = u + c, b = sin u, c = its rotation.
    Operand a = 0, b = 0, c = 0;
  };
  // What a kShifted node needs besides sin u: cos u and the constants cos c, sin c.
  struct Rotation {
    Operand cos_u;
    double cos_c, sin_c;
  };
  // One step of the evaluator: a node as the loop runs it, with the opcodes it runs most
  // written out (one switch, not one on the kind and another on the operation), or a branch
  // marker (kBranch, a = 2b + side: where branch `side` of ternary b begins).
  enum class Code : std::uint8_t {
    kBranch,
    kTime,
    kAdd,
    kSubtract,
    kMultiply,
    kDivide,
    kUnary,
    kBinary,
    kSinCos,
    kSelect,
    kShifted,
  };
  struct Step {
    Code code;
    OpCode op;
    Operand out, a, b, c;
  };
  Step StepOf(Operand k) const;
  // A piecewise node: which piece it picks is what Side reads (its kind and operation say how).
  struct Probe {
    Kind kind;
    OpCode op;
    Operand node, a, b;
    std::int32_t branch;  // the branch (2b + side) the node was made in, or −1
  };
  template <class Values>
  bool Side(const Probe& probe, const Values* values, int lane) const;
  // Records node k as a probe when it is piecewise.
  void AddProbe(Operand k);
  // The evaluator, for one time (Values = Jet) or several (JetLanes).
  template <class Values>
  void Run(const double* t, int lanes, Values* values) const;
  void PushStep(const Step& step);
  struct Key {
    std::uint8_t kind;
    std::uint8_t op;
    Operand a, b, c;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const;
  };
  // The two branches of one ternary: where their markers are in steps_, and whether each may
  // be skipped (only the select uses its nodes). A branch is closed once its nodes are made.
  struct Branches {
    Operand condition;
    std::int32_t else_marker = -1;  // place in steps_ of the else branch's marker
    std::int32_t end = -1;          // place in steps_ just past the else branch
    bool skippable[2] = {true, true};
    bool closed[2] = {false, false};
    std::int32_t parent = -1;  // the branch (2·index + side) it was made inside, −1: none
  };

  Operand Constant(double value);
  // Appends a node made inside the branches open now, computed by its own step (not yet placed).
  Operand NewNode(const Node& node);
  Operand Intern(Kind kind, OpCode op, Operand a, Operand b, Operand c = 0);
  // sin or cos of node `sum` when it is u + c or u − c with c a constant: a kShifted node on the
  // pair of u. −1 (no node) when it is not such a sum. A chain of such sums (u + 1 − 2 + 3 …)
  // is built from its bottom up, each level's pair once: linear in its length, no recursion.
  Operand InternShifted(OpCode op, Operand sum);
  struct Shift {
    Operand u;
    double c;
  };
  // sum as u + c (u − c is u + (−c)), or nothing.
  std::optional<Shift> ShiftOf(Operand sum) const;
  // The kShifted node of sin or cos of `sum` from the pair (sin_u, cos_u) of its u.
  Operand MakeShifted(OpCode op, Operand sum, double c, Operand sin_u, Operand cos_u);
  // Adds code[begin, end) onto the operand stack (a ternary's branches recursively).
  void AddRange(const std::vector<Instruction>& code, std::size_t begin, std::size_t end,
                const std::vector<Operand>& let_operands, std::vector<Operand>& stack);
  // Node k is used outside the branches it was made in: they are computed whatever their
  // conditions say (every closed branch around it; an open one contains the user too).
  void MarkShared(Operand k);

  std::vector<Node> nodes_;
  std::vector<Jet> constants_;
  std::vector<Rotation> rotations_;
  std::unordered_map<std::uint64_t, Operand> shifted_index_;   // by (op, sum): its kShifted node
  std::unordered_map<std::uint64_t, Operand> constant_index_;  // by the bits of the value
  std::unordered_map<Key, Operand, KeyHash> node_index_;
  // The nodes to compute, in order (the later of a sin/cos pair is left out: the earlier
  // computes both), with the markers where branches begin.
  std::vector<Step> steps_;
  std::vector<Probe> probes_;           // the piecewise nodes, in the order they were made
  std::vector<std::int32_t> place_of_;  // per node: its place in steps_, −1 when it has none
  std::vector<Branches> branches_;
  std::vector<std::int32_t> node_branch_;    // per node: the branch (2b + side) made in, or −1
  std::vector<Operand> computed_by_;         // per node: the node whose step computes it
  std::vector<std::int32_t> open_branches_;  // while adding: the branches being made, inner last
};

}  // namespace guk::expr
