#pragma once
// Input and file errors. They carry a message for a person: what is wrong (the key, file or
// value), what is allowed, and how to fix it. The command line prints it and exits non-zero.
// They are raised while reading input and writing output, never inside the time-stepping loop.
#include <stdexcept>
#include <string>

namespace granwave {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// A run that became unphysical (NaN, runaway energy); raised between steps, not inside them.
class InstabilityError : public Error {
 public:
  using Error::Error;
};

// A run stopped on request (SIGINT/SIGTERM) after writing a checkpoint.
class Interrupted : public Error {
 public:
  using Error::Error;
};

}  // namespace granwave
