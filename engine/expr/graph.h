#pragma once

// All expressions of an ExpressionSet as one program (issue 11, item 10): the postfix programs
// are merged into a DAG in which identical subexpressions are one node (hash-consing: `w*t`
// and `R` are evaluated once per call, not once per robot), subtrees of constants are folded
// at build time, and sin and cos of the same argument share one sin/cos pair. The values are
// the very same doubles the postfix interpreter computes: the same jet functions run on the
// same operands, only fewer times. Internal to the expr module.
//
// A ternary c ? a : b is a select node over the nodes of c, a and b. Both branches are computed
// and the condition picks one: the value is the chosen branch's jet, bit for bit what running
// only that branch gives (jets are pure functions of their operands), without an interpreter.
// A constant condition picks its branch when the graph is built.

#include <cstdint>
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

  // Nodes the values array must hold.
  int node_count() const { return static_cast<int>(nodes_.size()); }

  // Computes every node at time t into values[0 .. node_count()). Never allocates.
  void Evaluate(double t, Jet* values) const;

  const Jet& Value(Operand operand, const Jet* values) const {
    return operand >= 0 ? values[operand] : constants_[-operand - 1];
  }

 private:
  enum class Kind : std::uint8_t { kTime, kUnary, kBinary, kSinCos, kSelect };
  struct Node {
    Kind kind;
    OpCode op = OpCode::kConstant;
    // Arguments. kSinCos: a = u, op = which of sin/cos this node is, b = the other's node.
    // kSelect: a ? b : c.
    Operand a = 0, b = 0, c = 0;
  };
  struct Key {
    std::uint8_t kind;
    std::uint8_t op;
    Operand a, b, c;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const;
  };

  Operand Constant(double value);
  Operand Intern(Kind kind, OpCode op, Operand a, Operand b, Operand c = 0);
  // Adds code[begin, end) onto the operand stack (a ternary's branches recursively).
  void AddRange(const std::vector<Instruction>& code, std::size_t begin, std::size_t end,
                const std::vector<Operand>& let_operands, std::vector<Operand>& stack);

  std::vector<Node> nodes_;
  std::vector<Jet> constants_;
  std::unordered_map<std::uint64_t, Operand> constant_index_;  // by the bits of the value
  std::unordered_map<Key, Operand, KeyHash> node_index_;
  std::vector<std::int32_t> order_;  // the nodes to compute, in order (the later of a sin/cos
                                     // pair is left out: the earlier computes both)
};

}  // namespace guk::expr
