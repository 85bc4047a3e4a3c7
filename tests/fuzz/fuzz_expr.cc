// libFuzzer: the expression compiler. Any text is compiled with the server's limits (4096
// characters, nesting 64) against one param and one let, and what compiles is evaluated at a
// few times: an ExprError is the only way to refuse, and no input may crash, hang, leak or hit
// undefined behaviour (a NaN or an infinity is a value, not an error).

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "engine/expr/expr.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    guk::ExpressionSet set({{"w", 0.6, "/formation/params/w"}},
                           {{"R", "4 + 2*cos(w*t)", "/formation/let/R"}});
    set.Add(text, "/formation/h/0/0");
    guk::ExpressionSet::Scratch scratch;
    guk::Jet out[1];
    for (const double t : {0.0, 0.5, -3.0, 1e300, -1e-300}) set.Evaluate(t, out, scratch);
  } catch (const guk::ExprError&) {
  }
  return 0;
}
