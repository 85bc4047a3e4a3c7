#pragma once

// Conditions: expressions whose value is a truth value (1 or 0) at every t, as the `active` of
// a switching edge is. Syntactically: a comparison (< <= > >= == !=), a logical operation
// (&& || !), or a ternary whose two branches are conditions.

#include <string>
#include <string_view>

#include "engine/expr/expr.h"

namespace guk {

// Compiles `source` as an expression of t alone (no params or lets) and checks that it is a
// condition. Throws ExprError at `path`: the compiler's error, or (column 0) "is not a
// condition: ...".
void CheckCondition(std::string_view source, const std::string& path,
                    const ExprLimits& limits = {});

}  // namespace guk
