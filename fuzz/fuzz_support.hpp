#pragma once
// What every fuzz target asserts of a reader: it either succeeds or refuses with a granwave::Error
// (a message for a person). Anything else that escapes (another exception, an H5::Exception) is a
// bug: the target aborts, naming itself and the call, so that libFuzzer keeps the input.
#include <H5Cpp.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "granwave/core/error.hpp"

namespace granwave::fuzz {

// A new empty scratch file in $TMPDIR (or /tmp) named after `name`; aborts, naming `target`, if
// none can be made.
inline std::string temporary(const char* target, const char* name) {
  const char* dir = std::getenv("TMPDIR");
  std::string pattern = std::string(dir && *dir ? dir : "/tmp") + "/" + name + "-XXXXXX";
  const int fd = ::mkstemp(pattern.data());
  if (fd < 0) {
    std::fprintf(stderr, "%s: mkstemp failed for %s\n", target, pattern.c_str());
    std::abort();
  }
  ::close(fd);
  return pattern;
}

template <class Call>
void expect_success_or_error(const char* target, const char* what, Call&& call) {
  try {
    call();
  } catch (const granwave::Error&) {
    // refused with a message: the expected outcome for a bad file
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s threw a non-granwave exception: %s\n", target, what, e.what());
    std::abort();
  } catch (const H5::Exception& e) {
    std::fprintf(stderr, "%s: %s let an H5::Exception escape: %s: %s\n", target, what, e.getFuncName().c_str(),
                 e.getDetailMsg().c_str());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "%s: %s threw an exception of unknown type\n", target, what);
    std::abort();
  }
}

}  // namespace granwave::fuzz
