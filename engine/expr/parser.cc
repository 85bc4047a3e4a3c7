#include "engine/expr/parser.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/expr/message.h"
#include "engine/expr/tokenizer.h"

namespace guk::expr {

namespace {

class Parser {
 public:
  Parser(std::string_view source, const std::string& path, const Scope& scope,
         const ExprLimits& limits)
      : tokenizer_(source, path), path_(path), scope_(scope), limits_(limits) {}

  CompiledExpression Parse() {
    Advance();
    if (current_.kind == TokenKind::kEnd) Fail(1, "empty expression");
    ParseTernary();
    if (current_.kind != TokenKind::kEnd) {
      FailUnexpected("expected an operator or the end of the expression");
    }
    result_.program.max_stack = max_stack_depth_;
    return std::move(result_);
  }

 private:
  // Counts one level of nesting while it lives: the recursion of the parser follows the nesting
  // of the input, so bounding it here is what keeps "((((…" from overflowing the C++ stack.
  class NestingLevel {
   public:
    NestingLevel(Parser& parser, const Token& opened_by) : parser_(parser) {
      if (++parser_.depth_ > parser_.limits_.max_depth) {
        parser_.Fail(opened_by.column, Cat("nesting deeper than the limit of ",
                                           std::to_string(parser_.limits_.max_depth), " levels"));
      }
    }
    ~NestingLevel() { --parser_.depth_; }
    NestingLevel(const NestingLevel&) = delete;
    NestingLevel& operator=(const NestingLevel&) = delete;

   private:
    Parser& parser_;
  };

  // ternary := or ('?' ternary ':' ternary)?
  void ParseTernary() {
    ParseOr();
    if (!IsSymbol("?")) return;
    const Token question = current_;
    const NestingLevel level(*this, question);
    Advance();
    const std::size_t jump_to_else = EmitJump(OpCode::kJumpIfFalse);
    const int depth_before_branches = stack_depth_;
    ParseTernary();
    Expect(":", Cat("expected ':' for the '?' at col ", std::to_string(question.column)));
    const std::size_t jump_to_end = EmitJump(OpCode::kJump);
    PatchJump(jump_to_else);
    stack_depth_ = depth_before_branches;  // only one branch runs
    ParseTernary();
    PatchJump(jump_to_end);
  }

  // or := and ('||' and)*
  void ParseOr() {
    ParseAnd();
    while (IsSymbol("||")) {
      Advance();
      ParseAnd();
      EmitBinary(OpCode::kOr);
    }
  }

  // and := cmp ('&&' cmp)*
  void ParseAnd() {
    ParseComparison();
    while (IsSymbol("&&")) {
      Advance();
      ParseComparison();
      EmitBinary(OpCode::kAnd);
    }
  }

  // cmp := add (('<'|'<='|'>'|'>='|'=='|'!=') add)*
  void ParseComparison() {
    ParseSum();
    while (true) {
      OpCode op;
      if (IsSymbol("<")) {
        op = OpCode::kLess;
      } else if (IsSymbol("<=")) {
        op = OpCode::kLessEqual;
      } else if (IsSymbol(">")) {
        op = OpCode::kGreater;
      } else if (IsSymbol(">=")) {
        op = OpCode::kGreaterEqual;
      } else if (IsSymbol("==")) {
        op = OpCode::kEqual;
      } else if (IsSymbol("!=")) {
        op = OpCode::kNotEqual;
      } else {
        return;
      }
      Advance();
      ParseSum();
      EmitBinary(op);
    }
  }

  // add := mul (('+'|'-') mul)*
  void ParseSum() {
    ParseProduct();
    while (IsSymbol("+") || IsSymbol("-")) {
      const OpCode op = IsSymbol("+") ? OpCode::kAdd : OpCode::kSubtract;
      Advance();
      ParseProduct();
      EmitBinary(op);
    }
  }

  // mul := unary (('*'|'/') unary)*
  void ParseProduct() {
    ParseUnary();
    while (IsSymbol("*") || IsSymbol("/")) {
      const OpCode op = IsSymbol("*") ? OpCode::kMultiply : OpCode::kDivide;
      Advance();
      ParseUnary();
      EmitBinary(op);
    }
  }

  // unary := ('-'|'+'|'!') unary | power
  void ParseUnary() {
    if (!IsSymbol("-") && !IsSymbol("+") && !IsSymbol("!")) {
      ParsePower();
      return;
    }
    const Token op = current_;
    const NestingLevel level(*this, op);
    Advance();
    ParseUnary();
    if (op.text == "-") Emit({OpCode::kNegate});
    if (op.text == "!") Emit({OpCode::kNot});
  }

  // power := primary ('^' unary)?  — the exponent is a unary, so 2^3^2 = 2^(3^2) and
  // -2^2 = -(2^2).
  void ParsePower() {
    ParsePrimary();
    if (!IsSymbol("^")) return;
    const NestingLevel level(*this, current_);
    Advance();
    ParseUnary();
    EmitBinary(OpCode::kPow);
  }

  // primary := number | name | name '(' args ')' | '(' ternary ')'
  void ParsePrimary() {
    const Token token = current_;
    if (token.kind == TokenKind::kNumber) {
      Advance();
      EmitPush({OpCode::kConstant, 0, token.number});
      return;
    }
    if (token.kind == TokenKind::kName) {
      Advance();
      if (IsSymbol("(")) {
        ParseCall(token);
      } else if (IsSymbol("[")) {
        ParseIndexedName(token);
      } else {
        EmitName(token);
      }
      return;
    }
    if (IsSymbol("(")) {
      const NestingLevel level(*this, token);
      Advance();
      ParseTernary();
      Expect(")", Cat("expected ')' to close the '(' at col ", std::to_string(token.column)));
      return;
    }
    FailUnexpected("expected a number, a name or '('");
  }

  void EmitName(const Token& name) {
    if (name.text == "t") return EmitPush({OpCode::kTime});
    if (name.text == "pi") return EmitPush({OpCode::kConstant, 0, std::numbers::pi});
    if (name.text == "e") return EmitPush({OpCode::kConstant, 0, std::numbers::e});
    if (const auto found = scope_.find(name.text); found != scope_.end()) {
      const Binding& binding = found->second;
      if (binding.kind == Binding::Kind::kParam) {
        return EmitPush({OpCode::kConstant, 0, binding.value});
      }
      result_.let_references.push_back({binding.let_index, name.column});
      return EmitPush({OpCode::kLet, binding.let_index});
    }
    if (FindFunction(name.text) != nullptr) {
      FailUnexpected(Cat("expected '(' after the function '", name.text, "'"));
    }
    Fail(name.column, Cat("unknown name '", name.text, "'"));
  }

  // name '[' integer ']', with current_ at '[': robot i's coordinate in a constraint (x[2]),
  // bound in the scope under the name "x[2]".
  void ParseIndexedName(const Token& name) {
    Advance();  // '['
    const Token index = current_;
    // The bound comes before the cast: a double past long long's range has no integer value.
    constexpr double kLargestRobotId = 1e9;
    if (index.kind != TokenKind::kNumber || !(index.number >= 0) ||
        index.number > kLargestRobotId || index.number != std::floor(index.number)) {
      FailUnexpected(Cat("expected a robot id (0, 1, 2, …) after '", name.text, "['"));
    }
    Advance();
    Expect("]", Cat("expected ']' to close the '[' at col ", std::to_string(name.column)));
    const std::string key =
        Cat(name.text, "[", std::to_string(static_cast<long long>(index.number)), "]");
    if (const auto found = scope_.find(key);
        found != scope_.end() && found->second.kind == Binding::Kind::kLet) {
      result_.let_references.push_back({found->second.let_index, name.column});
      return EmitPush({OpCode::kLet, found->second.let_index});
    }
    Fail(name.column, Cat("unknown name '", key,
                          "' (x[i], y[i] and theta[i] name robot i in a constraint only)"));
  }

  // args := ternary (',' ternary)*, after the name and with current_ at '('.
  void ParseCall(const Token& name) {
    const FunctionInfo* function = FindFunction(name.text);
    if (function == nullptr) {
      const bool is_value = name.text == "t" || name.text == "pi" || name.text == "e" ||
                            scope_.find(name.text) != scope_.end();
      if (is_value) {
        Fail(name.column, Cat("'", name.text,
                              "' is not a function, expected an operator such as '*' before '('"));
      }
      Fail(name.column,
           Cat("unknown function '", name.text, "', expected one of: ", FunctionNames()));
    }
    const Token open = current_;
    const NestingLevel level(*this, open);
    Advance();
    const bool folds = function->max_arguments > 2;  // min, max: fold left as they come
    int arguments = 0;
    if (!IsSymbol(")")) {
      while (true) {
        ParseTernary();
        ++arguments;
        if (folds && arguments >= 2) EmitBinary(function->op);
        if (IsSymbol(")")) break;
        Expect(",", Cat("expected ',' or ')' in the call of ", function->name, " at col ",
                        std::to_string(name.column)));
      }
    }
    Advance();  // ')'
    if (arguments < function->min_arguments || arguments > function->max_arguments) {
      FailArgumentCount(name, *function, arguments);
    }
    if (folds) return;
    if (function->min_arguments == 2) {
      EmitBinary(function->op);
    } else {
      Emit({function->op});
    }
  }

  [[noreturn]] void FailArgumentCount(const Token& name, const FunctionInfo& function,
                                      int arguments) {
    const int wanted = function.min_arguments;
    const std::string count = function.max_arguments > function.min_arguments
                                  ? Cat("at least ", std::to_string(wanted))
                                  : std::to_string(wanted);
    Fail(name.column, Cat(function.name, " takes ", count, wanted == 1 ? " argument" : " arguments",
                          ", got ", std::to_string(arguments)));
  }

  // Emission, tracking how deep the stack gets.

  void Emit(const Instruction& instruction) { result_.program.code.push_back(instruction); }

  void EmitPush(const Instruction& instruction) {
    Emit(instruction);
    max_stack_depth_ = std::max(max_stack_depth_, ++stack_depth_);
  }

  void EmitBinary(OpCode op) {
    Emit({op});
    --stack_depth_;
  }

  std::size_t EmitJump(OpCode op) {
    Emit({op});
    if (op == OpCode::kJumpIfFalse) --stack_depth_;  // pops the condition
    return result_.program.code.size() - 1;
  }

  void PatchJump(std::size_t jump) {
    result_.program.code[jump].argument = static_cast<std::int32_t>(result_.program.code.size());
  }

  // Tokens.

  void Advance() { current_ = tokenizer_.Next(); }

  bool IsSymbol(std::string_view symbol) const {
    return current_.kind == TokenKind::kSymbol && current_.text == symbol;
  }

  void Expect(std::string_view symbol, const std::string& expected) {
    if (!IsSymbol(symbol)) FailUnexpected(expected);
    Advance();
  }

  [[noreturn]] void FailUnexpected(const std::string& expected) const {
    Fail(current_.column, Cat("unexpected ", Describe(current_), ", ", expected));
  }

  [[noreturn]] void Fail(int column, const std::string& message) const {
    throw ExprError(path_, column, message);
  }

  Tokenizer tokenizer_;
  const std::string& path_;
  const Scope& scope_;
  const ExprLimits& limits_;
  Token current_;
  int depth_ = 0;
  int stack_depth_ = 0;
  int max_stack_depth_ = 0;
  CompiledExpression result_;
};

}  // namespace

CompiledExpression Compile(std::string_view source, const std::string& path, const Scope& scope,
                           const ExprLimits& limits) {
  const std::size_t characters = CountCharacters(source);
  if (characters > limits.max_length) {
    throw ExprError(path, static_cast<int>(limits.max_length) + 1,
                    Cat("expression is ", std::to_string(characters), " characters, the limit is ",
                        std::to_string(limits.max_length)));
  }
  return Parser(source, path, scope, limits).Parse();
}

}  // namespace guk::expr
