#pragma once

// The compiled form of one time expression: a flat postfix program run on a stack of jets.
// Internal to the expr module (engine/expr/expr.h is the public interface).

#include <cstdint>
#include <string_view>
#include <vector>

#include "engine/expr/jet.h"

namespace guk::expr {

enum class OpCode : std::uint8_t {
  // Operands: push one jet.
  kConstant,  // push Constant(value)
  kTime,      // push Time(t)
  kLet,       // push the let with index `argument`
  // Unary operators and functions of one argument: replace the top.
  kNegate,
  kNot,
  kSin,
  kCos,
  kTan,
  kAsin,
  kAcos,
  kAtan,
  kSinh,
  kCosh,
  kTanh,
  kExp,
  kLog,
  kSqrt,
  kAbs,
  // Binary operators and functions of two arguments: pop b, replace a by f(a, b).
  kAdd,
  kSubtract,
  kMultiply,
  kDivide,
  kPow,
  kAtan2,
  kHypot,
  kMin,
  kMax,
  kLess,
  kLessEqual,
  kGreater,
  kGreaterEqual,
  kEqual,
  kNotEqual,
  kAnd,
  kOr,
  // Control flow for the ternary operator: only the chosen branch runs.
  kJumpIfFalse,  // pop the condition; if it is false, continue at `argument`
  kJump,         // continue at `argument`
};

struct Instruction {
  OpCode op;
  std::int32_t argument = 0;  // let index or jump target
  double value = 0.0;         // kConstant only
};

struct Program {
  std::vector<Instruction> code;
  int max_stack = 0;  // jets the stack must hold to run this program
};

// One operation on jets, ApplyUnary (kNegate .. kAbs) and ApplyBinary (kAdd .. kOr): inline in
// engine/expr/apply.h.

// Runs a program at time t. lets holds the values of the let bindings it refers to; stack has
// room for program.max_stack jets. Never allocates.
Jet Run(const Program& program, double t, const Jet* lets, Jet* stack);

// The functions an expression may call, with their opcodes and argument counts.
struct FunctionInfo {
  std::string_view name;
  OpCode op;
  int min_arguments;
  int max_arguments;  // min and max take two or more, folded left: min(a, b, c) = min(min(a, b), c)
};

// nullptr when name is not a function.
const FunctionInfo* FindFunction(std::string_view name);

// "sin cos tan ... pow", for messages that list what would have been valid.
std::string_view FunctionNames();

}  // namespace guk::expr
