#include "granwave/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fmt/format.h>
#include <fstream>

#include "granwave/core/error.hpp"

namespace granwave {

AtomicOutput::AtomicOutput(std::filesystem::path target) : target_(std::move(target)) {
  temporary_ = target_;
  temporary_ += fmt::format(".tmp-{}", ::getpid());
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove(temporary_, ec);
  }
}

void AtomicOutput::commit() {
  const int fd = ::open(temporary_.c_str(), O_RDONLY);
  if (fd < 0) throw Error(fmt::format("{}: cannot reopen the temporary file to flush it: {}", temporary_.string(), std::strerror(errno)));
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw Error(fmt::format("{}: flushing to disk failed ({}); is the disk full?", temporary_.string(), std::strerror(errno)));
  std::error_code ec;
  std::filesystem::rename(temporary_, target_, ec);
  if (ec) throw Error(fmt::format("{}: cannot rename the finished file into place: {}", target_.string(), ec.message()));
  committed_ = true;
}

void write_text_atomically(const std::filesystem::path& target, const std::string& text) {
  AtomicOutput out(target);
  {
    std::ofstream f(out.temporary(), std::ios::binary);
    if (!f) throw Error(fmt::format("{}: cannot write (is the folder writable?)", target.string()));
    f << text;
    f.flush();
    if (!f) throw Error(fmt::format("{}: writing failed; is the disk full?", target.string()));
  }
  out.commit();
}

}  // namespace granwave
