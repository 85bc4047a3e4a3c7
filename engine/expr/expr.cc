#include "engine/expr/expr.h"

#include <algorithm>
#include <cmath>

#include "engine/expr/graph.h"
#include "engine/expr/message.h"
#include "engine/expr/parser.h"
#include "engine/expr/program.h"

namespace guk {

namespace {

std::string FormatMessage(int column, const std::string& message) {
  return column > 0 ? expr::Cat("col ", std::to_string(column), ": ", message) : message;
}

std::string FormatWhat(const std::string& path, int column, const std::string& message) {
  if (path.empty()) return FormatMessage(column, message);
  return expr::Cat(path, column > 0 ? " " : ": ", FormatMessage(column, message));
}

bool IsValidName(const std::string& name) {
  const auto is_start = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
  };
  const auto is_char = [&](char c) { return is_start(c) || (c >= '0' && c <= '9'); };
  return !name.empty() && is_start(name[0]) && std::all_of(name.begin(), name.end(), is_char);
}

// A param or let name must be usable in an expression and mean one thing only. The error is
// about the name, not a place in a source, so it has no column.
void CheckName(const std::string& name, const std::string& path, const char* kind,
               const expr::Scope& scope) {
  const std::string what = expr::Cat(kind, " '", name, "'");
  if (!IsValidName(name)) {
    throw ExprError(path, 0,
                    expr::Cat(what, " is not a valid name, expected a letter or '_' followed by ",
                              "letters, digits or '_'"));
  }
  if (name == "t") throw ExprError(path, 0, expr::Cat(what, " shadows the time t"));
  if (name == "pi" || name == "e")
    throw ExprError(path, 0, expr::Cat(what, " shadows the constant ", name));
  if (expr::FindFunction(name) != nullptr) {
    throw ExprError(path, 0, expr::Cat(what, " shadows the function ", name));
  }
  if (const auto found = scope.find(name); found != scope.end()) {
    const bool is_param = found->second.kind == expr::Binding::Kind::kParam;
    throw ExprError(
        path, 0, expr::Cat(what, " has the same name as ", is_param ? "a param" : "another let"));
  }
}

}  // namespace

ExprError::ExprError(std::string path, int column, std::string message)
    : std::runtime_error(FormatWhat(path, column, message)),
      path_(std::move(path)),
      column_(column),
      message_(FormatMessage(column, message)) {}

struct ExpressionSet::Impl {
  ExprLimits limits;
  expr::Scope scope;                // params and lets by name
  std::vector<expr::Program> lets;  // in the order given to the constructor
  std::vector<int> let_order;       // every let after the lets it refers to
  std::vector<expr::Program> expressions;
  int max_stack = 1;  // over all programs
  // What Evaluate runs: every let and expression merged into one graph (engine/expr/graph.h).
  expr::ExpressionGraph graph;
  std::vector<expr::ExpressionGraph::Operand> let_operands;         // per let
  std::vector<expr::ExpressionGraph::Operand> expression_operands;  // per expression
  // For FirstNonFinite: the JSON pointers, and the lets each let and expression refers to.
  std::vector<std::string> let_paths, expression_paths;
  std::vector<std::vector<int>> let_references, expression_references;
};

namespace {

std::vector<int> LetIndices(const std::vector<expr::LetReference>& references) {
  std::vector<int> lets;
  for (const expr::LetReference& reference : references) lets.push_back(reference.let_index);
  return lets;
}

// The lowest part of a jet that is not finite (0 value, 1 d/dt, 2 d²/dt²), or −1.
int NonFinitePart(const Jet& jet) {
  if (!std::isfinite(jet.v)) return 0;
  if (!std::isfinite(jet.d)) return 1;
  if (!std::isfinite(jet.dd)) return 2;
  return -1;
}

double Part(const Jet& jet, int part) { return part == 0 ? jet.v : part == 1 ? jet.d : jet.dd; }

}  // namespace

namespace {

// Orders lets so that each comes after the lets it refers to (depth-first, post-order), and
// throws at the first cycle, naming it. Iterative, so a long chain of lets cannot overflow the
// C++ stack.
std::vector<int> OrderLets(const std::vector<NamedSource>& lets,
                           const std::vector<expr::CompiledExpression>& compiled) {
  enum class Mark { kUnvisited, kInProgress, kDone };
  std::vector<Mark> marks(lets.size(), Mark::kUnvisited);
  std::vector<int> order;
  order.reserve(lets.size());
  struct Frame {
    int let;
    std::size_t next_reference;
  };
  std::vector<Frame> path;  // the chain of lets being followed
  for (int root = 0; root < static_cast<int>(lets.size()); ++root) {
    if (marks[root] != Mark::kUnvisited) continue;
    path.push_back({root, 0});
    marks[root] = Mark::kInProgress;
    while (!path.empty()) {
      Frame& frame = path.back();
      const std::vector<expr::LetReference>& references = compiled[frame.let].let_references;
      if (frame.next_reference == references.size()) {
        marks[frame.let] = Mark::kDone;
        order.push_back(frame.let);
        path.pop_back();
        continue;
      }
      const expr::LetReference reference = references[frame.next_reference++];
      if (marks[reference.let_index] == Mark::kDone) continue;
      if (marks[reference.let_index] == Mark::kUnvisited) {
        marks[reference.let_index] = Mark::kInProgress;
        path.push_back({reference.let_index, 0});
        continue;
      }
      // A let in progress was reached again: path from it to here, back to it, is a cycle.
      const auto start = std::find_if(path.begin(), path.end(),
                                      [&](const Frame& f) { return f.let == reference.let_index; });
      std::string cycle;
      for (auto it = start; it != path.end(); ++it) cycle += expr::Cat(lets[it->let].name, " -> ");
      cycle += lets[reference.let_index].name;
      const int column = compiled[start->let].let_references[start->next_reference - 1].column;
      throw ExprError(lets[start->let].path, column,
                      expr::Cat("let '", lets[start->let].name, "' is part of a cycle: ", cycle));
    }
  }
  return order;
}

}  // namespace

ExpressionSet::ExpressionSet(std::vector<NamedValue> params, std::vector<NamedSource> lets,
                             ExprLimits limits)
    : impl_(std::make_unique<Impl>()) {
  impl_->limits = limits;
  for (const NamedValue& param : params) {
    CheckName(param.name, param.path, "param", impl_->scope);
    impl_->scope.emplace(param.name, expr::Binding{expr::Binding::Kind::kParam, param.value, 0});
  }
  for (int i = 0; i < static_cast<int>(lets.size()); ++i) {
    CheckName(lets[i].name, lets[i].path, "let", impl_->scope);
    impl_->scope.emplace(lets[i].name, expr::Binding{expr::Binding::Kind::kLet, 0.0, i});
  }
  // Every name is known before any let is compiled, so lets may refer to each other in any order.
  std::vector<expr::CompiledExpression> compiled;
  compiled.reserve(lets.size());
  for (const NamedSource& let : lets) {
    compiled.push_back(expr::Compile(let.source, let.path, impl_->scope, limits));
  }
  impl_->let_order = OrderLets(lets, compiled);
  for (int i = 0; i < static_cast<int>(lets.size()); ++i) {
    impl_->let_paths.push_back(lets[i].path);
    impl_->let_references.push_back(LetIndices(compiled[i].let_references));
  }
  for (expr::CompiledExpression& let : compiled) {
    impl_->max_stack = std::max(impl_->max_stack, let.program.max_stack);
    impl_->lets.push_back(std::move(let.program));
  }
  impl_->let_operands.assign(impl_->lets.size(), 0);
  for (const int let : impl_->let_order) {
    impl_->let_operands[let] = impl_->graph.Add(impl_->lets[let], impl_->let_operands);
  }
}

ExpressionSet::~ExpressionSet() = default;
ExpressionSet::ExpressionSet(ExpressionSet&&) noexcept = default;
ExpressionSet& ExpressionSet::operator=(ExpressionSet&&) noexcept = default;

int ExpressionSet::Add(std::string_view source, const std::string& path) {
  expr::CompiledExpression compiled = expr::Compile(source, path, impl_->scope, impl_->limits);
  impl_->max_stack = std::max(impl_->max_stack, compiled.program.max_stack);
  const expr::ExpressionGraph::Operand operand =
      impl_->graph.Add(compiled.program, impl_->let_operands);
  impl_->expression_operands.push_back(operand);
  outputs_.push_back(operand >= 0 ? OutputSlot{operand, Jet{}}
                                  : OutputSlot{-1, impl_->graph.Value(operand, nullptr)});
  impl_->expression_paths.push_back(path);
  impl_->expression_references.push_back(LetIndices(compiled.let_references));
  impl_->expressions.push_back(std::move(compiled.program));
  return static_cast<int>(impl_->expressions.size()) - 1;
}

int ExpressionSet::size() const { return impl_ ? static_cast<int>(impl_->expressions.size()) : 0; }

bool ExpressionSet::IsConstant(int i) const {
  return impl_->expression_operands[static_cast<std::size_t>(i)] < 0;
}

namespace {

// Sizes a scratch's values for the graph and writes its constants into them, unless they already
// hold this graph's (one time: Jet; several: JetLanes).
template <class Value>
void PrepareGraphValues(const expr::ExpressionGraph& graph, std::vector<Value>& values,
                        std::size_t& constants, const void*& owner) {
  const auto count = static_cast<std::size_t>(graph.value_count());
  const auto constant_count = static_cast<std::size_t>(graph.constant_count());
  if (owner == &graph && constants == constant_count && values.size() >= count) return;
  if (values.size() < count) values.resize(count);
  graph.PrepareValues(values.data());
  constants = constant_count;
  owner = &graph;
}

}  // namespace

void ExpressionSet::PrepareScratch(Scratch& scratch) const {
  // `lets` holds the graph's values: its constants, then every node (the lets among them).
  const auto stack_size = static_cast<std::size_t>(impl_->max_stack);
  if (scratch.stack.size() < stack_size) scratch.stack.resize(stack_size);
  PrepareGraphValues(impl_->graph, scratch.lets, scratch.constants, scratch.graph);
}

void ExpressionSet::Compute(double t, Scratch& scratch) const {
  PrepareScratch(scratch);  // allocates on first use only
  impl_->graph.Evaluate(t, scratch.lets.data());
}

void ExpressionSet::PrepareScratch(LaneScratch& scratch) const {
  PrepareGraphValues(impl_->graph, scratch.values, scratch.constants, scratch.graph);
}

void ExpressionSet::ComputeLanes(const double* t, int lanes, LaneScratch& scratch) const {
  PrepareScratch(scratch);  // allocates on first use only
  impl_->graph.Evaluate(t, lanes, scratch.values.data());
}

int ExpressionSet::piece_words() const { return impl_->graph.piece_words(); }

void ExpressionSet::Pieces(const Scratch& scratch, std::uint64_t* words) const {
  impl_->graph.Pieces(scratch.lets.data(), words);
}

unsigned ExpressionSet::LanesOffPieces(const LaneScratch& scratch, int lanes,
                                       const std::uint64_t* words) const {
  return impl_->graph.LanesOffPieces(scratch.values.data(), lanes, words);
}

std::optional<ExpressionSet::NonFinite> ExpressionSet::FirstNonFinite(
    const Scratch& scratch) const {
  const Impl& impl = *impl_;
  for (int i = 0; i < size(); ++i) {
    const Jet& jet = Output(i, scratch);
    const int part = NonFinitePart(jet);
    if (part < 0) continue;
    NonFinite found{impl.expression_paths[i], "", part, Part(jet, part)};
    // The lets expression i depends on, directly or through other lets.
    std::vector<char> used(impl.lets.size(), 0);
    std::vector<int> pending = impl.expression_references[i];
    while (!pending.empty()) {
      const int let = pending.back();
      pending.pop_back();
      if (used[let]) continue;
      used[let] = 1;
      pending.insert(pending.end(), impl.let_references[let].begin(),
                     impl.let_references[let].end());
    }
    for (const int let : impl.let_order) {
      if (!used[let]) continue;
      const Jet& value = impl.graph.Value(impl.let_operands[let], scratch.lets.data());
      const int let_part = NonFinitePart(value);
      if (let_part < 0) continue;
      found = {impl.let_paths[let], impl.expression_paths[i], let_part, Part(value, let_part)};
      break;
    }
    return found;
  }
  return std::nullopt;
}

void ExpressionSet::Evaluate(double t, Jet* out, Scratch& scratch) const {
  Compute(t, scratch);
  const int count = size();
  for (int i = 0; i < count; ++i) out[i] = Output(i, scratch);
}

Jet EvaluateExpression(std::string_view source, double t) {
  ExpressionSet set({}, {});
  set.Add(source, "");
  ExpressionSet::Scratch scratch;
  Jet value;
  set.Evaluate(t, &value, scratch);
  return value;
}

}  // namespace guk
