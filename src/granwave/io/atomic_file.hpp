#pragma once
// Atomic output: write to a temporary name beside the target, flush, then rename over it.
// A kill at any moment leaves either the old file or the new one, never a half-written one.
#include <filesystem>

namespace granwave {

class AtomicOutput {
 public:
  explicit AtomicOutput(std::filesystem::path target);
  ~AtomicOutput();  // removes the temporary file unless committed
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  const std::filesystem::path& temporary() const { return temporary_; }
  const std::filesystem::path& target() const { return target_; }
  // fsyncs the temporary file and renames it over the target. Throws Error on failure.
  void commit();

 private:
  std::filesystem::path target_, temporary_;
  bool committed_ = false;
};

// Writes text atomically.
void write_text_atomically(const std::filesystem::path& target, const std::string& text);

}  // namespace granwave
