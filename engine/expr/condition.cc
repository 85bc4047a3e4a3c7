#include "engine/expr/condition.h"

#include <cstddef>

#include "engine/expr/parser.h"

namespace guk {

namespace {

bool IsTruthOp(expr::OpCode op) {
  using expr::OpCode;
  switch (op) {
    case OpCode::kNot:
    case OpCode::kLess:
    case OpCode::kLessEqual:
    case OpCode::kGreater:
    case OpCode::kGreaterEqual:
    case OpCode::kEqual:
    case OpCode::kNotEqual:
    case OpCode::kAnd:
    case OpCode::kOr:
      return true;
    default:
      return false;
  }
}

// Whether the value the program has computed when it reaches `end` is a truth value: the
// instruction before `end` makes one, and every branch that jumps to `end` (the then branches
// of ternaries ending there, each ending at its kJump) ends in one too.
bool EndsInTruth(const expr::Program& program, std::size_t end) {
  if (end == 0 || !IsTruthOp(program.code[end - 1].op)) return false;
  for (std::size_t p = 0; p < end; ++p) {
    const expr::Instruction& instruction = program.code[p];
    if (instruction.op == expr::OpCode::kJump &&
        static_cast<std::size_t>(instruction.argument) == end && !EndsInTruth(program, p)) {
      return false;
    }
  }
  return true;
}

}  // namespace

void CheckCondition(std::string_view source, const std::string& path, const ExprLimits& limits) {
  const expr::CompiledExpression compiled = expr::Compile(source, path, expr::Scope{}, limits);
  if (!EndsInTruth(compiled.program, compiled.program.code.size())) {
    throw ExprError(path, 0,
                    "is not a condition: give a comparison or a logical expression of t, "
                    "such as \"t < 100 || t > 150\"");
  }
}

}  // namespace guk
