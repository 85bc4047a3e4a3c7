#pragma once

// Splits a time expression into tokens. Internal to the expr module.

#include <string>
#include <string_view>

namespace guk::expr {

enum class TokenKind { kNumber, kName, kSymbol, kEnd };

struct Token {
  TokenKind kind = TokenKind::kEnd;
  std::string_view text;  // as written; empty for kEnd
  int column = 1;         // 1-based; one past the last character for kEnd
  double number = 0.0;    // kNumber only
};

class Tokenizer {
 public:
  // path is the JSON pointer reported in errors; both must outlive the tokenizer.
  Tokenizer(std::string_view source, const std::string& path) : source_(source), path_(path) {}

  // The next token, kEnd at the end (and ever after). Throws ExprError on a character that no
  // token starts with and on a malformed number.
  Token Next();

 private:
  Token ScanNumber();
  Token ScanSymbol();
  [[noreturn]] void ThrowUnexpectedCharacter() const;

  std::string_view source_;
  const std::string& path_;
  std::size_t position_ = 0;  // byte offset of the next character
};

// The token as a message names it: "number '2'", "name 'x'", "'+'", "end of the expression".
std::string Describe(const Token& token);

// The number of characters (UTF-8 code points) of source, as columns count them.
std::size_t CountCharacters(std::string_view source);

}  // namespace guk::expr
