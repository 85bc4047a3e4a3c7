#pragma once

// Recursive-descent parser for the grammar of engine/expr/expr.h, compiling straight to a postfix
// program. Internal to the expr module.

#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "engine/expr/expr.h"
#include "engine/expr/program.h"

namespace guk::expr {

// What a name other than t, pi and e stands for: a param (folded into the program as a
// constant) or a let (read from the let values at run time).
struct Binding {
  enum class Kind { kParam, kLet };
  Kind kind = Kind::kParam;
  double value = 0.0;  // kParam
  int let_index = 0;   // kLet
};

using Scope = std::map<std::string, Binding, std::less<>>;

// Where an expression refers to a let, for ordering lets and naming a cycle.
struct LetReference {
  int let_index;
  int column;
};

struct CompiledExpression {
  Program program;
  std::vector<LetReference> let_references;  // in the order they appear
};

// Compiles one expression; throws ExprError (with path) on any error, including a source longer
// than limits.max_length and nesting deeper than limits.max_depth.
CompiledExpression Compile(std::string_view source, const std::string& path, const Scope& scope,
                           const ExprLimits& limits);

}  // namespace guk::expr
