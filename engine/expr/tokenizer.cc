#include "engine/expr/tokenizer.h"

#include <charconv>
#include <cstdio>
#include <system_error>

#include "engine/expr/expr.h"
#include "engine/expr/message.h"

namespace guk::expr {

namespace {

bool IsDigit(char c) { return c >= '0' && c <= '9'; }
bool IsNameStart(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool IsNameChar(char c) { return IsNameStart(c) || IsDigit(c); }
bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// Bytes of the UTF-8 sequence a lead byte starts, 0 when it cannot start one.
int Utf8SequenceLength(unsigned char lead) {
  if (lead < 0x80) return 1;
  if (lead >= 0xC2 && lead <= 0xDF) return 2;
  if (lead >= 0xE0 && lead <= 0xEF) return 3;
  if (lead >= 0xF0 && lead <= 0xF4) return 4;
  return 0;
}

bool IsContinuationByte(unsigned char byte) { return (byte & 0xC0) == 0x80; }

}  // namespace

std::size_t CountCharacters(std::string_view source) {
  std::size_t count = 0;
  for (const char c : source) {
    if (!IsContinuationByte(static_cast<unsigned char>(c))) ++count;
  }
  return count;
}

std::string Describe(const Token& token) {
  switch (token.kind) {
    case TokenKind::kNumber:
      return Cat("number '", token.text, "'");
    case TokenKind::kName:
      return Cat("name '", token.text, "'");
    case TokenKind::kSymbol:
      return Cat("'", token.text, "'");
    case TokenKind::kEnd:
      break;
  }
  return "end of the expression";
}

// Every character before a token is ASCII (anything else is an error as soon as it is met),
// so the byte offset of a token is its column minus one.
Token Tokenizer::Next() {
  while (position_ < source_.size() && IsSpace(source_[position_])) ++position_;
  if (position_ == source_.size()) {
    return {TokenKind::kEnd, {}, static_cast<int>(position_) + 1, 0.0};
  }
  const char c = source_[position_];
  if (IsDigit(c) || c == '.') return ScanNumber();
  if (IsNameStart(c)) {
    const std::size_t start = position_;
    while (position_ < source_.size() && IsNameChar(source_[position_])) ++position_;
    return {TokenKind::kName, source_.substr(start, position_ - start), static_cast<int>(start) + 1,
            0.0};
  }
  return ScanSymbol();
}

// A number is digits with an optional '.' and exponent. Letters, digits, '_' and '.' right
// after it are taken into the same token, so that "2pi" or "1.2.3" are reported whole as a
// malformed number rather than as a confusing "unexpected name 'pi'".
Token Tokenizer::ScanNumber() {
  const std::size_t start = position_;
  const auto at = [&](std::size_t i) { return i < source_.size() ? source_[i] : '\0'; };
  while (IsDigit(at(position_))) ++position_;
  if (at(position_) == '.') {
    ++position_;
    while (IsDigit(at(position_))) ++position_;
  }
  if (at(position_) == 'e' || at(position_) == 'E') {
    ++position_;
    if (at(position_) == '+' || at(position_) == '-') ++position_;
    while (IsDigit(at(position_))) ++position_;
  }
  while (IsNameChar(at(position_)) || at(position_) == '.') ++position_;

  const std::string_view text = source_.substr(start, position_ - start);
  const int column = static_cast<int>(start) + 1;
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error == std::errc::result_out_of_range) {
    throw ExprError(
        path_, column,
        Cat("number '", text, "' is out of the range of a double (about 2.2e-308 to 1.8e308)"));
  }
  if (error != std::errc() || end != text.data() + text.size()) {
    throw ExprError(path_, column,
                    Cat("malformed number '", text,
                        "', expected a decimal number such as 12, 0.5, .5, 2. or 1.5e-3"));
  }
  return {TokenKind::kNumber, text, column, value};
}

Token Tokenizer::ScanSymbol() {
  const std::size_t start = position_;
  const int column = static_cast<int>(start) + 1;
  const std::string_view rest = source_.substr(start);
  for (const std::string_view two : {"<=", ">=", "==", "!=", "&&", "||"}) {
    if (rest.starts_with(two)) {
      position_ += 2;
      return {TokenKind::kSymbol, rest.substr(0, 2), column, 0.0};
    }
  }
  switch (rest[0]) {
    case '+':
    case '-':
    case '*':
    case '/':
    case '^':
    case '(':
    case ')':
    case '[':
    case ']':
    case ',':
    case '?':
    case ':':
    case '<':
    case '>':
    case '!':
      ++position_;
      return {TokenKind::kSymbol, rest.substr(0, 1), column, 0.0};
    case '=':
      throw ExprError(path_, column, "unexpected character '=', expected '=='");
    case '&':
      throw ExprError(path_, column, "unexpected character '&', expected '&&'");
    case '|':
      throw ExprError(path_, column, "unexpected character '|', expected '||'");
    default:
      ThrowUnexpectedCharacter();
  }
}

void Tokenizer::ThrowUnexpectedCharacter() const {
  const int column = static_cast<int>(position_) + 1;
  const auto lead = static_cast<unsigned char>(source_[position_]);
  const int length = Utf8SequenceLength(lead);
  bool valid = length > 0 && position_ + static_cast<std::size_t>(length) <= source_.size();
  for (int i = 1; valid && i < length; ++i) {
    valid = IsContinuationByte(static_cast<unsigned char>(source_[position_ + i]));
  }
  char code[16];
  if (!valid) {
    std::snprintf(code, sizeof code, "0x%02X", lead);
    throw ExprError(path_, column, Cat("unexpected byte ", code, ", not UTF-8 text"));
  }
  if (lead < 0x20 || lead == 0x7F) {
    std::snprintf(code, sizeof code, "U+%04X", lead);
    throw ExprError(path_, column, Cat("unexpected control character ", code));
  }
  throw ExprError(path_, column,
                  Cat("unexpected character '", source_.substr(position_, length), "'"));
}

}  // namespace guk::expr
