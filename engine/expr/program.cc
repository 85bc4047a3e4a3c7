#include "engine/expr/program.h"

#include <array>
#include <climits>

#include "engine/expr/apply.h"
#include "engine/expr/jet_math.h"

namespace guk::expr {

namespace {

constexpr std::array<FunctionInfo, 18> kFunctions = {{
    {"sin", OpCode::kSin, 1, 1},
    {"cos", OpCode::kCos, 1, 1},
    {"tan", OpCode::kTan, 1, 1},
    {"asin", OpCode::kAsin, 1, 1},
    {"acos", OpCode::kAcos, 1, 1},
    {"atan", OpCode::kAtan, 1, 1},
    {"atan2", OpCode::kAtan2, 2, 2},
    {"hypot", OpCode::kHypot, 2, 2},
    {"sinh", OpCode::kSinh, 1, 1},
    {"cosh", OpCode::kCosh, 1, 1},
    {"tanh", OpCode::kTanh, 1, 1},
    {"exp", OpCode::kExp, 1, 1},
    {"log", OpCode::kLog, 1, 1},
    {"sqrt", OpCode::kSqrt, 1, 1},
    {"abs", OpCode::kAbs, 1, 1},
    {"min", OpCode::kMin, 2, INT_MAX},
    {"max", OpCode::kMax, 2, INT_MAX},
    {"pow", OpCode::kPow, 2, 2},
}};

}  // namespace

Jet Run(const Program& program, double t, const Jet* lets, Jet* stack) {
  const Instruction* const code = program.code.data();
  const int size = static_cast<int>(program.code.size());
  int top = -1;  // index of the top of the stack
  for (int pc = 0; pc < size; ++pc) {
    const Instruction& instruction = code[pc];
    switch (instruction.op) {
      case OpCode::kConstant:
        stack[++top] = Jet::Constant(instruction.value);
        break;
      case OpCode::kTime:
        stack[++top] = Jet::Time(t);
        break;
      case OpCode::kLet:
        stack[++top] = lets[instruction.argument];
        break;
      case OpCode::kNegate:
      case OpCode::kNot:
      case OpCode::kSin:
      case OpCode::kCos:
      case OpCode::kTan:
      case OpCode::kAsin:
      case OpCode::kAcos:
      case OpCode::kAtan:
      case OpCode::kSinh:
      case OpCode::kCosh:
      case OpCode::kTanh:
      case OpCode::kExp:
      case OpCode::kLog:
      case OpCode::kSqrt:
      case OpCode::kAbs:
        stack[top] = ApplyUnary(instruction.op, stack[top]);
        break;
      case OpCode::kJumpIfFalse:
        if (!IsTrue(stack[top--])) pc = instruction.argument - 1;
        break;
      case OpCode::kJump:
        pc = instruction.argument - 1;
        break;
      default:
        stack[top - 1] = ApplyBinary(instruction.op, stack[top - 1], stack[top]);
        --top;
        break;
    }
  }
  return stack[0];
}

const FunctionInfo* FindFunction(std::string_view name) {
  for (const FunctionInfo& function : kFunctions) {
    if (function.name == name) return &function;
  }
  return nullptr;
}

std::string_view FunctionNames() {
  return "sin cos tan asin acos atan atan2 hypot sinh cosh tanh exp log sqrt abs min max pow";
}

}  // namespace guk::expr
