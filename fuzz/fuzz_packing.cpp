// libFuzzer target: the packing-file reader, granwave::load_packing (HDF5, "granwave-packing").
//
// Each input is written to a scratch file (one per process, in $TMPDIR or /tmp) and loaded.
// Expected outcomes: a Packing, or a granwave::Error (not HDF5, another program's file, another
// version, missing or malformed attributes/datasets, arrays that disagree, radius <= 0).
// Anything else is a finding: another exception type (an H5::Exception or std::bad_alloc that
// escaped), a crash, or a sanitizer report.
//
// The HDF5 library itself comes from Debian, not instrumented: libFuzzer sees coverage of
// granwave's reader only, and ASan sees HDF5's memory errors only where they pass through an
// intercepted libc call (memcpy, strlen, ...). A crash inside libhdf5 on a corrupted file is
// still a finding for granwave (it should refuse the file with an Error), but its fix may be
// upstream.
#include <H5Cpp.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "fuzz_support.hpp"
#include "granwave/core/error.hpp"
#include "granwave/packing/packing_file.hpp"

namespace {
std::string scratch;

void remove_scratch() {
  if (!scratch.empty()) ::unlink(scratch.c_str());
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* dir = std::getenv("TMPDIR");
  std::string pattern = std::string(dir && *dir ? dir : "/tmp") + "/granwave-fuzz-packing-XXXXXX";
  const int fd = ::mkstemp(pattern.data());
  if (fd < 0) {
    std::perror("fuzz_packing: mkstemp");
    std::abort();
  }
  ::close(fd);
  scratch = pattern;
  std::atexit(remove_scratch);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(scratch.c_str(), "wb");
  if (!f || (size && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
    std::perror("fuzz_packing: writing the scratch file");
    std::abort();
  }
  granwave::fuzz::expect_success_or_error("fuzz_packing", "load_packing", [] {
    granwave::PackingInfo info;
    (void)granwave::load_packing(scratch, &info);
  });
  return 0;
}
