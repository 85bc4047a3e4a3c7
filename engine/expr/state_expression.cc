#include "engine/expr/state_expression.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <string_view>

#include "engine/expr/jet_math.h"
#include "engine/expr/message.h"
#include "engine/expr/parser.h"

namespace guk {

namespace {

constexpr std::string_view kCoordinates[] = {"x", "y", "theta"};
constexpr std::string_view kVelocities[] = {"vx", "vy", "omega"};

// Every `x[i]`, `y[i]`, `theta[i]` written in source (the parser resolves them against the
// scope, so only those present are bound): robot ids with their coordinate.
std::vector<StateExpression::Variable> IndexedNames(std::string_view source) {
  std::vector<StateExpression::Variable> found;
  for (std::size_t at = 0; at < source.size(); ++at) {
    if (source[at] != '[') continue;
    std::size_t end = at;
    while (end > 0 && (std::isalnum(static_cast<unsigned char>(source[end - 1])) != 0 ||
                       source[end - 1] == '_')) {
      --end;
    }
    const std::string_view name = source.substr(end, at - end);
    std::size_t digits = at + 1;
    while (digits < source.size() && std::isspace(static_cast<unsigned char>(source[digits]))) {
      ++digits;
    }
    long long id = 0;
    bool any = false;
    while (digits < source.size() && std::isdigit(static_cast<unsigned char>(source[digits])) &&
           id < 1000000000) {
      id = 10 * id + (source[digits++] - '0');
      any = true;
    }
    if (!any) continue;
    for (int c = 0; c < 3; ++c) {
      if (name == kCoordinates[c]) found.push_back({static_cast<int>(id), c});
    }
  }
  return found;
}

}  // namespace

StateExpression::StateExpression(std::string_view source, const std::string& path,
                                 const std::vector<NamedValue>& params,
                                 const std::vector<std::string>& let_names, bool per_robot,
                                 int nodes, const ExprLimits& limits) {
  expr::Scope scope;
  for (const NamedValue& param : params) {
    scope[param.name] = expr::Binding{expr::Binding::Kind::kParam, param.value, 0};
  }
  let_count_ = static_cast<int>(let_names.size());
  for (int i = 0; i < let_count_; ++i) {
    scope[let_names[static_cast<std::size_t>(i)]] =
        expr::Binding{expr::Binding::Kind::kLet, 0.0, i};
  }
  // Candidate variables, bound as lets past the formation's; the ones used are kept.
  std::vector<Variable> candidates;
  std::vector<std::string> candidate_names;
  const auto bind = [&](const std::string& name, Variable variable) {
    scope[name] = expr::Binding{expr::Binding::Kind::kLet, 0.0,
                                let_count_ + static_cast<int>(candidates.size())};
    candidates.push_back(variable);
    candidate_names.push_back(name);
  };
  if (per_robot) {
    for (int c = 0; c < 3; ++c) bind(std::string(kCoordinates[c]), {-1, c});
    for (int c = 0; c < 3; ++c) bind(std::string(kVelocities[c]), {-1, 3 + c});
  }
  for (const Variable& v : IndexedNames(source)) {
    const std::string name =
        expr::Cat(kCoordinates[v.coordinate], "[", std::to_string(v.robot), "]");
    if (scope.count(name) == 0) bind(name, v);
  }
  expr::CompiledExpression compiled = expr::Compile(source, path, scope, limits);
  std::map<int, int> compact;  // candidate → variable index
  for (const expr::LetReference& reference : compiled.let_references) {
    if (reference.let_index < let_count_) continue;
    const int candidate = reference.let_index - let_count_;
    const Variable& v = candidates[static_cast<std::size_t>(candidate)];
    const std::string& name = candidate_names[static_cast<std::size_t>(candidate)];
    if (v.coordinate >= 3) {
      throw ExprError(
          path, reference.column,
          expr::Cat("a constraint is a function of positions and t; '", name, "' is a velocity"));
    }
    if (v.robot >= nodes) {
      throw ExprError(
          path, reference.column,
          expr::Cat("robot id ", std::to_string(v.robot), " in '", name,
                    "' is out of range, the robots are 0 to ", std::to_string(nodes - 1)));
    }
    if (compact.count(candidate) != 0) continue;
    if (static_cast<int>(variables_.size()) == kMaxStateVariables) {
      throw ExprError(path, reference.column,
                      expr::Cat("more than ", std::to_string(kMaxStateVariables),
                                " robot coordinates in one constraint"));
    }
    compact[candidate] = static_cast<int>(variables_.size());
    variables_.push_back(v);
  }
  for (expr::Instruction& instruction : compiled.program.code) {
    if (instruction.op == expr::OpCode::kLet && instruction.argument >= let_count_) {
      instruction.argument = let_count_ + compact.at(instruction.argument - let_count_);
    }
  }
  program_ = std::move(compiled.program);
}

bool StateExpression::uses_own_robot() const {
  return std::any_of(variables_.begin(), variables_.end(),
                     [](const Variable& v) { return v.robot < 0; });
}

StateJet StateExpression::Evaluate(double t, const double* q, const double* q_dot, int own,
                                   const Jet* lets, StateJet* stack) const {
  using expr::OpCode;
  const int count = variable_count();
  const expr::Instruction* const code = program_.code.data();
  const int size = static_cast<int>(program_.code.size());
  int top = -1;
  for (int pc = 0; pc < size; ++pc) {
    const expr::Instruction& instruction = code[pc];
    switch (instruction.op) {
      case OpCode::kConstant:
        stack[++top] = StateJet{Jet::Constant(instruction.value), {}};
        break;
      case OpCode::kTime:
        stack[++top] = StateJet{Jet::Time(t), {}};
        break;
      case OpCode::kLet: {
        StateJet& out = stack[++top];
        out = StateJet{};
        if (instruction.argument < let_count_) {
          out.along = lets[instruction.argument];
        } else {
          // A coordinate along the motion: {q_k, q̇_k, 0} (q̈ = 0), ∂/∂q_k = 1.
          const int k = instruction.argument - let_count_;
          const int dof = DofOf(k, own);
          out.along = Jet{q[dof], q_dot[dof], 0.0};
          out.grad[static_cast<std::size_t>(k)] = 1.0;
        }
        break;
      }
      case OpCode::kJumpIfFalse: {
        const bool condition = stack[top--].along.v != 0.0;
        if (!condition) pc = instruction.argument - 1;
        break;
      }
      case OpCode::kJump:
        pc = instruction.argument - 1;
        break;
      default:
        if (instruction.op >= OpCode::kAdd) {
          const StateJet b = stack[top--];
          stack[top] = expr::ApplyBinaryState(instruction.op, stack[top], b, count);
        } else {
          stack[top] = expr::ApplyUnaryState(instruction.op, stack[top], count);
        }
        break;
    }
  }
  return stack[0];
}

}  // namespace guk
