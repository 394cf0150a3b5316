// Linked into every test executable (tests/CMakeLists.txt): when the test program passes, the
// temporary folders and files it made are removed, those named granwave-...-PID... in the
// temporary directory with this process's PID as a whole token (the suites name their work
// folders so). A failing program keeps them for inspection. Without this, a ctest run left about
// a thousand entries and 1.3 GB in /tmp, and CI runs the suite three times.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace {

namespace fs = std::filesystem;

// Whether `name` is granwave-... with `pid` as one of its '-'-separated tokens (a token may end
// in '.' or '_' and an extension: granwave-shares-123.h5).
bool made_by(const std::string& name, const std::string& pid) {
  if (name.rfind("granwave-", 0) != 0) return false;
  for (std::size_t at = name.find(pid); at != std::string::npos; at = name.find(pid, at + 1)) {
    const std::size_t end = at + pid.size();
    const bool starts = at > 0 && name[at - 1] == '-';
    const bool ends = end == name.size() || name[end] == '-' || name[end] == '.' || name[end] == '_';
    if (starts && ends) return true;
  }
  return false;
}

class RemoveTemporariesOnSuccess : public ::testing::Environment {
 public:
  void TearDown() override {
    const ::testing::UnitTest* run = ::testing::UnitTest::GetInstance();
    if (!run->Passed() || run->test_to_run_count() == 0) return;
    const std::string pid = std::to_string(::getpid());
    std::error_code ec;
    const fs::path tmp = fs::temp_directory_path(ec);
    if (ec) return;
    std::vector<fs::path> mine;
    for (auto it = fs::directory_iterator(tmp, ec); !ec && it != fs::directory_iterator(); it.increment(ec))
      if (made_by(it->path().filename().string(), pid)) mine.push_back(it->path());
    for (const auto& path : mine) fs::remove_all(path, ec);
  }
};

[[maybe_unused]] const ::testing::Environment* const kRegistered = ::testing::AddGlobalTestEnvironment(new RemoveTemporariesOnSuccess);

}  // namespace
