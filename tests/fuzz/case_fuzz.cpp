// libFuzzer target of the case parser (lbm/case/): arbitrary bytes as a case file's text, then as
// one --set, must give a Case or a CaseError, never a crash, a hang, a leak or another exception.
// Built and run by `make fuzz` (tests/fuzz/CMakeLists.txt, clang with -fsanitize=fuzzer,address,
// undefined); the seed corpus is tests/fuzz/corpus.
#include <cstddef>
#include <cstdint>
#include <string>

#include "lbm/case/case.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const lbm::Case c = lbm::Case::from_text(text, "fuzz.toml");
    (void)c.resolved_toml();
  } catch (const lbm::CaseError&) {
  }
  try {
    (void)lbm::Case::load(std::nullopt, {text});
  } catch (const lbm::CaseError&) {
  }
  return 0;
}
