// libFuzzer target: the case-file parser, granwave::parse_config (TOML -> schema -> validation).
//
// Expected outcomes for any input: a Config, or a granwave::Error (bad syntax, unknown key,
// wrong type, out of range, failed cross-key check). Anything else is a finding: another
// exception type, a crash, or a sanitizer report (ASan, UBSan, LeakSanitizer).
//
// With GRANWAVE_FUZZ_ROUNDTRIP=1 in the environment it also checks that a config that parses
// is written back by to_toml() as TOML that parses again to the same text (what the packing and
// results files rely on when they store the config and `granwave run --packing` reads it back).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "granwave/core/error.hpp"
#include "granwave/io/config.hpp"

namespace {
bool roundtrip = false;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* v = std::getenv("GRANWAVE_FUZZ_ROUNDTRIP");
  roundtrip = v != nullptr && std::string(v) == "1";
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string resolved;
  try {
    const granwave::Config config = granwave::parse_config(text, "fuzz.toml");
    if (!roundtrip) return 0;
    resolved = granwave::to_toml(config);
  } catch (const granwave::Error&) {
    return 0;  // refused with a message: the expected outcome for bad input
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_config: parse_config threw a non-granwave exception: %s\n", e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "fuzz_config: parse_config threw an exception of unknown type\n");
    std::abort();
  }
  try {
    const std::string again = granwave::to_toml(granwave::parse_config(resolved, "resolved.toml"));
    if (again != resolved) {
      std::fprintf(stderr, "fuzz_config: to_toml does not round-trip:\n--- first\n%s\n--- second\n%s\n", resolved.c_str(), again.c_str());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_config: to_toml wrote TOML that does not parse again (%s):\n%s\n", e.what(), resolved.c_str());
    std::abort();
  }
  return 0;
}
