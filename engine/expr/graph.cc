#include "engine/expr/graph.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <type_traits>

#include "engine/expr/apply.h"
#include "engine/expr/jet_math.h"

namespace guk::expr {

namespace {

bool IsUnary(OpCode op) { return op >= OpCode::kNegate && op <= OpCode::kAbs; }

// A jet that a constant can stand for: its derivatives are exactly zero (a NaN value keeps
// NaN derivatives at run time, so it is not folded).
bool IsConstantJet(const Jet& jet) { return jet.d == 0.0 && jet.dd == 0.0; }

}  // namespace

std::size_t ExpressionGraph::KeyHash::operator()(const Key& k) const {
  std::uint64_t h = (static_cast<std::uint64_t>(k.kind) << 8) | k.op;
  h = h * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint32_t>(k.a);
  h = h * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint32_t>(k.b);
  h = h * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint32_t>(k.c);
  return static_cast<std::size_t>(h ^ (h >> 29));
}

ExpressionGraph::Operand ExpressionGraph::Constant(double value) {
  const auto bits = std::bit_cast<std::uint64_t>(value);
  const auto [it, added] =
      constant_index_.try_emplace(bits, -static_cast<Operand>(constants_.size()) - 1);
  if (added) constants_.push_back(Jet::Constant(value));
  return it->second;
}

ExpressionGraph::Operand ExpressionGraph::Intern(Kind kind, OpCode op, Operand a, Operand b,
                                                 Operand c) {
  // Fold: an operation on constants is computed now, by the function that would run later.
  if (kind == Kind::kUnary && a < 0) {
    const Jet folded = ApplyUnary(op, constants_[-a - 1]);
    if (IsConstantJet(folded)) return Constant(folded.v);
  }
  if (kind == Kind::kBinary && a < 0 && b < 0) {
    const Jet folded = ApplyBinary(op, constants_[-a - 1], constants_[-b - 1]);
    if (IsConstantJet(folded)) return Constant(folded.v);
  }
  // A constant condition: the branch it picks, as running the program would.
  if (kind == Kind::kSelect && a < 0) {
    const Operand picked = IsTrue(constants_[-a - 1]) ? b : c;
    MarkShared(picked);
    return picked;
  }
  if (kind == Kind::kUnary && (op == OpCode::kSin || op == OpCode::kCos)) {
    if (const Operand shifted = InternShifted(op, a); shifted >= 0) return shifted;
  }
  const Key key{static_cast<std::uint8_t>(kind), static_cast<std::uint8_t>(op), a, b, c};
  const auto [it, added] = node_index_.try_emplace(key, static_cast<Operand>(nodes_.size()));
  if (!added) {
    MarkShared(it->second);
    return it->second;
  }
  const Operand index = NewNode(Node{kind, op, a, b, c});
  // sin(u) and cos(u) of one u: the earlier node computes both (one sin/cos pair of u.v) and
  // the later one is never run. Whatever uses either comes after both.
  if (kind == Kind::kUnary && (op == OpCode::kSin || op == OpCode::kCos)) {
    const OpCode other = op == OpCode::kSin ? OpCode::kCos : OpCode::kSin;
    const auto pair = node_index_.find(Key{key.kind, static_cast<std::uint8_t>(other), a, 0, 0});
    if (pair != node_index_.end()) {
      nodes_[pair->second] = Node{Kind::kSinCos, other, a, index, 0};
      steps_[static_cast<std::size_t>(place_of_[pair->second])] = StepOf(pair->second);
      computed_by_[index] = pair->second;
      MarkShared(pair->second);
      return index;  // not a step of its own
    }
  }
  PushStep(StepOf(index));
  AddProbe(index);
  return index;
}

void ExpressionGraph::AddProbe(Operand k) {
  // A comparison or logic node: its value, 1 or 0, is a piece of its own.
  const auto is_logic = [this](Operand a) {
    if (a < 0) return false;
    const Node& node = nodes_[static_cast<std::size_t>(a)];
    return (node.kind == Kind::kUnary && node.op == OpCode::kNot) ||
           (node.kind == Kind::kBinary && node.op >= OpCode::kLess && node.op <= OpCode::kOr);
  };
  const Node& node = nodes_[static_cast<std::size_t>(k)];
  const bool piecewise =
      is_logic(k) || (node.kind == Kind::kUnary && node.op == OpCode::kAbs) ||
      (node.kind == Kind::kBinary &&
       (node.op == OpCode::kMin || node.op == OpCode::kMax || node.op == OpCode::kAtan2)) ||
      (node.kind == Kind::kSelect && !is_logic(node.a));  // else the condition's probe says it
  if (piecewise) probes_.push_back(Probe{node.kind, node.op, k, node.a, node.b, node_branch_[k]});
}

std::optional<ExpressionGraph::Shift> ExpressionGraph::ShiftOf(Operand sum) const {
  if (sum < 0 || nodes_[sum].kind != Kind::kBinary) return std::nullopt;
  const Node& node = nodes_[sum];
  if (node.op == OpCode::kAdd && node.a >= 0 && node.b < 0) {
    return Shift{node.a, constants_[-node.b - 1].v};
  }
  if (node.op == OpCode::kAdd && node.a < 0 && node.b >= 0) {
    return Shift{node.b, constants_[-node.a - 1].v};
  }
  if (node.op == OpCode::kSubtract && node.a >= 0 && node.b < 0) {
    return Shift{node.a, -constants_[-node.b - 1].v};
  }
  return std::nullopt;
}

namespace {

std::uint64_t ShiftedKey(OpCode op, ExpressionGraph::Operand sum) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(sum)) << 8) |
         static_cast<std::uint8_t>(op);
}

}  // namespace

ExpressionGraph::Operand ExpressionGraph::InternShifted(OpCode op, Operand sum) {
  const std::optional<Shift> top = ShiftOf(sum);
  if (!top) return -1;
  if (const auto made = shifted_index_.find(ShiftedKey(op, sum)); made != shifted_index_.end()) {
    MarkShared(made->second);
    return made->second;
  }
  // Down the chain to a u whose sin and cos are there or plain (not a shift): interning the
  // pair of each level first, as a recursion would, took two calls per level, 2ⁿ for a chain
  // of n (a fuzzed `pi*(t-300)+---2--2-4…` hung the parser).
  std::vector<std::pair<Operand, double>> levels;  // (sum, c) below the top, the top's u first
  Operand u = top->u;
  for (std::optional<Shift> shift = ShiftOf(u);
       shift && !(shifted_index_.contains(ShiftedKey(OpCode::kSin, u)) &&
                  shifted_index_.contains(ShiftedKey(OpCode::kCos, u)));
       shift = ShiftOf(u)) {
    levels.emplace_back(u, shift->c);
    u = shift->u;
  }
  Operand sin_u = Intern(Kind::kUnary, OpCode::kSin, u, 0);  // a plain pair, or made already
  Operand cos_u = Intern(Kind::kUnary, OpCode::kCos, u, 0);
  for (auto level = levels.rbegin(); level != levels.rend(); ++level) {
    const auto [level_sum, c] = *level;
    const Operand sin_sum = MakeShifted(OpCode::kSin, level_sum, c, sin_u, cos_u);
    cos_u = MakeShifted(OpCode::kCos, level_sum, c, sin_u, cos_u);
    sin_u = sin_sum;
  }
  return MakeShifted(op, sum, top->c, sin_u, cos_u);
}

ExpressionGraph::Operand ExpressionGraph::MakeShifted(OpCode op, Operand sum, double c,
                                                      Operand sin_u, Operand cos_u) {
  const auto [it, added] =
      shifted_index_.try_emplace(ShiftedKey(op, sum), static_cast<Operand>(nodes_.size()));
  if (!added) {
    MarkShared(it->second);
    return it->second;
  }
  const auto rotation = static_cast<Operand>(rotations_.size());
  rotations_.push_back(Rotation{cos_u, std::cos(c), std::sin(c)});
  const Operand index = NewNode(Node{Kind::kShifted, op, sum, sin_u, rotation});
  PushStep(StepOf(index));
  return index;
}

ExpressionGraph::Operand ExpressionGraph::NewNode(const Node& node) {
  const auto index = static_cast<Operand>(nodes_.size());
  nodes_.push_back(node);
  node_branch_.push_back(open_branches_.empty() ? -1 : open_branches_.back());
  computed_by_.push_back(index);
  place_of_.push_back(-1);
  return index;
}

void ExpressionGraph::MarkShared(Operand k) {
  if (k < 0) return;
  for (const Operand node : {k, computed_by_[k]}) {
    for (std::int32_t branch = node_branch_[node]; branch >= 0;
         branch = branches_[branch / 2].parent) {
      Branches& ternary = branches_[branch / 2];
      if (!ternary.closed[branch % 2]) break;  // the user is inside it too, and so are its parents
      ternary.skippable[branch % 2] = false;
    }
  }
}

void ExpressionGraph::AddRange(const std::vector<Instruction>& code, std::size_t begin,
                               std::size_t end, const std::vector<Operand>& let_operands,
                               std::vector<Operand>& stack) {
  for (std::size_t pc = begin; pc < end; ++pc) {
    const Instruction& instruction = code[pc];
    switch (instruction.op) {
      case OpCode::kConstant:
        stack.push_back(Constant(instruction.value));
        break;
      case OpCode::kTime:
        stack.push_back(Intern(Kind::kTime, OpCode::kTime, 0, 0));
        break;
      case OpCode::kLet:
        stack.push_back(let_operands[instruction.argument]);
        break;
      case OpCode::kJumpIfFalse: {
        // cond JumpIfFalse(else) [then] Jump(end) [else] end: each branch adds one operand.
        const Operand condition = stack.back();
        stack.pop_back();
        const auto else_begin = static_cast<std::size_t>(instruction.argument);
        const auto branch_end = static_cast<std::size_t>(code[else_begin - 1].argument);
        const auto b = static_cast<std::int32_t>(branches_.size());
        branches_.push_back(Branches{condition});
        branches_[b].parent = open_branches_.empty() ? -1 : open_branches_.back();
        PushStep(Step{Code::kBranch, OpCode::kConstant, 0, 2 * b, 0, 0});
        open_branches_.push_back(2 * b);
        AddRange(code, pc + 1, else_begin - 1, let_operands, stack);
        open_branches_.pop_back();
        branches_[b].closed[0] = true;
        branches_[b].else_marker = static_cast<std::int32_t>(steps_.size());
        PushStep(Step{Code::kBranch, OpCode::kConstant, 0, 2 * b + 1, 0, 0});
        const Operand then_operand = stack.back();
        stack.pop_back();
        open_branches_.push_back(2 * b + 1);
        AddRange(code, else_begin, branch_end, let_operands, stack);
        open_branches_.pop_back();
        branches_[b].closed[1] = true;
        branches_[b].end = static_cast<std::int32_t>(steps_.size());
        const Operand else_operand = stack.back();
        stack.back() =
            Intern(Kind::kSelect, OpCode::kConstant, condition, then_operand, else_operand);
        pc = branch_end - 1;
        break;
      }
      case OpCode::kJump:
        break;  // unreachable: a branch's range ends before its jump
      default:
        if (IsUnary(instruction.op)) {
          stack.back() = Intern(Kind::kUnary, instruction.op, stack.back(), 0);
        } else {
          const Operand b = stack.back();
          stack.pop_back();
          stack.back() = Intern(Kind::kBinary, instruction.op, stack.back(), b);
        }
        break;
    }
  }
}

ExpressionGraph::Operand ExpressionGraph::Add(const Program& program,
                                              const std::vector<Operand>& let_operands) {
  std::vector<Operand> stack;
  stack.reserve(static_cast<std::size_t>(program.max_stack));
  AddRange(program.code, 0, program.code.size(), let_operands, stack);
  return stack.back();
}

ExpressionGraph::Step ExpressionGraph::StepOf(Operand k) const {
  const Node& node = nodes_[static_cast<std::size_t>(k)];
  switch (node.kind) {
    case Kind::kTime:
      return {Code::kTime, node.op, k, 0, 0, 0};
    case Kind::kUnary:
      return {Code::kUnary, node.op, k, node.a, 0, 0};
    case Kind::kBinary: {
      Code code = Code::kBinary;
      if (node.op == OpCode::kAdd) code = Code::kAdd;
      if (node.op == OpCode::kSubtract) code = Code::kSubtract;
      if (node.op == OpCode::kMultiply) code = Code::kMultiply;
      if (node.op == OpCode::kDivide) code = Code::kDivide;
      return {code, node.op, k, node.a, node.b, 0};
    }
    case Kind::kSinCos:
      return {Code::kSinCos, node.op, k, node.a, node.b, 0};
    case Kind::kSelect:
      return {Code::kSelect, node.op, k, node.a, node.b, node.c};
    case Kind::kShifted:
      return {Code::kShifted, node.op, k, node.a, node.b, node.c};
  }
  return {Code::kTime, node.op, k, 0, 0, 0};  // unreachable: every kind is above
}

void ExpressionGraph::PushStep(const Step& step) {
  if (step.code != Code::kBranch) {
    place_of_[static_cast<std::size_t>(step.out)] = static_cast<std::int32_t>(steps_.size());
  }
  steps_.push_back(step);
}

void ExpressionGraph::PrepareValues(Jet* values) const {
  const std::size_t count = constants_.size();
  for (std::size_t j = 0; j < count; ++j) values[count - j - 1] = constants_[j];
}

void ExpressionGraph::PrepareValues(JetLanes* values) const {
  const std::size_t count = constants_.size();
  for (std::size_t j = 0; j < count; ++j) {
    for (int l = 0; l < JetLanes::kCount; ++l) values[count - j - 1].Set(l, constants_[j]);
  }
}

namespace {

// Lane l of a value: a Jet is one lane, a JetLanes has several.
inline Jet LaneOf(const Jet& value, int) { return value; }
inline void SetLane(Jet& value, int, const Jet& jet) { value = jet; }
inline Jet LaneOf(const JetLanes& value, int l) { return value.Lane(l); }
inline void SetLane(JetLanes& value, int l, const Jet& jet) { value.Set(l, jet); }

}  // namespace

template <class Values>
void ExpressionGraph::Run(const double* t, int lanes, Values* values) const {
  // One time: every lane loop below is a single pass, folded away.
  constexpr bool kOneTime = std::is_same_v<Values, Jet>;
  const int n = kOneTime ? 1 : lanes;
  Values* const v = values + constants_.size();  // node k at v[k], constant j at v[−j − 1]
  // out = f(a, b) in every lane, the unused ones too (their values mean nothing): a loop of
  // fixed length over distinct nodes, which runs as vector instructions.
  const auto lanewise = [](Values& __restrict out, const Values& a, const Values& b, auto f) {
    for (int l = 0; l < (kOneTime ? 1 : JetLanes::kCount); ++l) {
      SetLane(out, l, f(LaneOf(a, l), LaneOf(b, l)));
    }
  };
  const std::size_t count = steps_.size();
  for (std::size_t place = 0; place < count; ++place) {
    const Step& step = steps_[place];
    switch (step.code) {
      case Code::kBranch: {
        // A branch begins: skip it when no lane's condition picks it and nothing else needs
        // its nodes (the then branch ends at the else branch's marker).
        const Branches& ternary = branches_[static_cast<std::size_t>(step.a / 2)];
        bool then_picked = false;
        bool else_picked = false;
        for (int l = 0; l < n; ++l) {
          (IsTrue(LaneOf(v[ternary.condition], l)) ? then_picked : else_picked) = true;
        }
        if (step.a % 2 == 0) {
          if (!then_picked && ternary.skippable[0]) place = ternary.else_marker;
        } else if (!else_picked && ternary.skippable[1]) {
          place = ternary.end - 1;
        }
        break;
      }
      case Code::kTime:
        for (int l = 0; l < n; ++l) SetLane(v[step.out], l, Jet::Time(t[l]));
        break;
      case Code::kAdd:
        lanewise(v[step.out], v[step.a], v[step.b],
                 [](const Jet& a, const Jet& b) { return a + b; });
        break;
      case Code::kSubtract:
        lanewise(v[step.out], v[step.a], v[step.b],
                 [](const Jet& a, const Jet& b) { return a - b; });
        break;
      case Code::kMultiply:
        lanewise(v[step.out], v[step.a], v[step.b],
                 [](const Jet& a, const Jet& b) { return a * b; });
        break;
      case Code::kDivide:
        lanewise(v[step.out], v[step.a], v[step.b],
                 [](const Jet& a, const Jet& b) { return a / b; });
        break;
      case Code::kUnary:
        for (int l = 0; l < n; ++l)
          SetLane(v[step.out], l, ApplyUnary(step.op, LaneOf(v[step.a], l)));
        break;
      case Code::kBinary:
        for (int l = 0; l < n; ++l) {
          SetLane(v[step.out], l, ApplyBinary(step.op, LaneOf(v[step.a], l), LaneOf(v[step.b], l)));
        }
        break;
      case Code::kSinCos: {
        const Operand sin_k = step.op == OpCode::kSin ? step.out : step.b;
        const Operand cos_k = step.op == OpCode::kSin ? step.b : step.out;
        for (int l = 0; l < n; ++l) {
          const Jet u = LaneOf(v[step.a], l);
          double s, c;
          SinCos(u.v, s, c);
          SetLane(v[sin_k], l, ChainRule(u, s, c, -s));   // exactly Sin(u)
          SetLane(v[cos_k], l, ChainRule(u, c, -s, -c));  // exactly Cos(u)
        }
        break;
      }
      case Code::kSelect:
        for (int l = 0; l < (kOneTime ? 1 : JetLanes::kCount); ++l) {
          SetLane(v[step.out], l,
                  IsTrue(LaneOf(v[step.a], l)) ? LaneOf(v[step.b], l) : LaneOf(v[step.c], l));
        }
        break;
      case Code::kShifted: {
        const Rotation& r = rotations_[static_cast<std::size_t>(step.c)];
        for (int l = 0; l < n; ++l) {
          const Jet sum = LaneOf(v[step.a], l);
          const double sin_u = LaneOf(v[step.b], l).v;
          const double cos_u = LaneOf(v[r.cos_u], l).v;
          SetLane(v[step.out], l,
                  step.op == OpCode::kSin ? ShiftedSin(sum, sin_u, cos_u, r.cos_c, r.sin_c)
                                          : ShiftedCos(sum, sin_u, cos_u, r.cos_c, r.sin_c));
        }
        break;
      }
    }
  }
}

namespace {

// The value (not the derivatives) of lane l.
inline double ValueOf(const Jet& value, int) { return value.v; }
inline double ValueOf(const JetLanes& value, int l) { return value.v[l]; }

}  // namespace

template <class Values>
bool ExpressionGraph::Side(const Probe& probe, const Values* values, int lane) const {
  const Values* const v = values + constants_.size();
  const auto value = [&](Operand k) { return ValueOf(v[k], lane); };
  // A node made in a branch that may be skipped holds nothing of this time unless its branch
  // (and each around it) was taken; it then reads 0. One that is shared is always computed.
  for (std::int32_t branch = probe.branch; branch >= 0;
       branch = branches_[static_cast<std::size_t>(branch / 2)].parent) {
    const Branches& ternary = branches_[static_cast<std::size_t>(branch / 2)];
    const bool taken = (value(ternary.condition) != 0) == (branch % 2 == 0);
    if (!taken && ternary.skippable[branch % 2]) return false;
  }
  // The piece each jet function picks (engine/expr/jet_math.h), read from its operands.
  switch (probe.op) {
    case OpCode::kAbs:
      return value(probe.a) < 0;
    case OpCode::kMin:
      return value(probe.b) < value(probe.a);
    case OpCode::kMax:
      return value(probe.b) > value(probe.a);
    case OpCode::kAtan2:
      return value(probe.b) < 0 && std::signbit(value(probe.a));  // atan2(y, x): −π or π
    default:
      // A select: its condition's truth; a comparison or logic operator: its 1 or 0.
      return value(probe.kind == Kind::kSelect ? probe.a : probe.node) != 0;
  }
}

void ExpressionGraph::Pieces(const Jet* values, std::uint64_t* words) const {
  std::fill(words, words + piece_words(), 0);
  for (std::size_t k = 0; k < probes_.size(); ++k) {
    if (Side(probes_[k], values, 0)) words[k / 64] |= std::uint64_t{1} << (k % 64);
  }
}

unsigned ExpressionGraph::LanesOffPieces(const JetLanes* values, int lanes,
                                         const std::uint64_t* words) const {
  unsigned off = 0;
  for (std::size_t k = 0; k < probes_.size(); ++k) {
    const bool side = (words[k / 64] >> (k % 64)) & 1;
    for (int l = 0; l < lanes; ++l) {
      if (Side(probes_[k], values, l) != side) off |= 1u << l;
    }
  }
  return off;
}

void ExpressionGraph::Evaluate(double t, Jet* values) const { Run(&t, 1, values); }

void ExpressionGraph::Evaluate(const double* t, int lanes, JetLanes* values) const {
  Run(t, std::clamp(lanes, 0, JetLanes::kCount), values);
}

}  // namespace guk::expr
