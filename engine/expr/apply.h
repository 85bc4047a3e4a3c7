#pragma once

// One operation on jets by opcode, inline: the graph evaluator and the postfix interpreter run
// these in their inner loops, where a call through another translation unit per node cost more
// than the arithmetic (the profile of `guk run paper-fig3`).

#include "engine/expr/jet_math.h"
#include "engine/expr/program.h"

namespace guk::expr {

[[gnu::always_inline]] inline Jet ApplyUnary(OpCode op, const Jet& u) {
  switch (op) {
    case OpCode::kNegate:
      return -u;
    case OpCode::kNot:
      return Not(u);
    case OpCode::kSin:
      return Sin(u);
    case OpCode::kCos:
      return Cos(u);
    case OpCode::kTan:
      return Tan(u);
    case OpCode::kAsin:
      return Asin(u);
    case OpCode::kAcos:
      return Acos(u);
    case OpCode::kAtan:
      return Atan(u);
    case OpCode::kSinh:
      return Sinh(u);
    case OpCode::kCosh:
      return Cosh(u);
    case OpCode::kTanh:
      return Tanh(u);
    case OpCode::kExp:
      return Exp(u);
    case OpCode::kLog:
      return Log(u);
    case OpCode::kSqrt:
      return Sqrt(u);
    case OpCode::kAbs:
      return Abs(u);
    default:
      return u;  // unreachable: Run only passes unary opcodes
  }
}

[[gnu::always_inline]] inline Jet ApplyBinary(OpCode op, const Jet& a, const Jet& b) {
  switch (op) {
    case OpCode::kAdd:
      return a + b;
    case OpCode::kSubtract:
      return a - b;
    case OpCode::kMultiply:
      return a * b;
    case OpCode::kDivide:
      return a / b;
    case OpCode::kPow:
      return Pow(a, b);
    case OpCode::kAtan2:
      return Atan2(a, b);
    case OpCode::kHypot:
      return Hypot(a, b);
    case OpCode::kMin:
      return Min(a, b);
    case OpCode::kMax:
      return Max(a, b);
    case OpCode::kLess:
      return Less(a, b);
    case OpCode::kLessEqual:
      return LessEqual(a, b);
    case OpCode::kGreater:
      return Greater(a, b);
    case OpCode::kGreaterEqual:
      return GreaterEqual(a, b);
    case OpCode::kEqual:
      return Equal(a, b);
    case OpCode::kNotEqual:
      return NotEqual(a, b);
    case OpCode::kAnd:
      return And(a, b);
    case OpCode::kOr:
      return Or(a, b);
    default:
      return a;  // unreachable: Run only passes binary opcodes
  }
}

}  // namespace guk::expr
