#pragma once
// Running granwave (or mpirun) as a child process from a test: no shell, one OpenMP thread,
// output to a log file or /dev/null; the exit status as a shell reports it (128 + signal).
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace granwave::test {

// The log is opened (and emptied) before the fork: whatever a caller reads from it after spawn
// returns was written by this child, never left over from an earlier one.
inline pid_t spawn(const std::vector<std::string>& args, const std::filesystem::path& log = "/dev/null") {
  const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::setenv("OMP_NUM_THREADS", "1", 1);
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);  // mpirun in CI containers
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    if (args[0].ends_with("mpirun") || args[0].ends_with("mpiexec")) {
      // sanitizer builds: OpenMPI's own allocations outlive MPI_Finalize (scripts/sanitize.sh)
      const char* asan = std::getenv("ASAN_OPTIONS");
      ::setenv("ASAN_OPTIONS", (std::string(asan ? asan : "") + ":detect_leaks=0").c_str(), 1);
    }
    ::dup2(out, 1);
    ::dup2(out, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  if (out >= 0) ::close(out);
  return pid;
}

inline int wait_for(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

// `granwave ARGS` through the shell (ARGS may quote or redirect), stdout and stderr together into
// `log`: its exit code and everything it printed.
struct CliOutcome {
  int code;
  std::string output;
};
inline CliOutcome run_granwave_shell(const std::string& args, const std::filesystem::path& log) {
  const std::string command = std::string(GRANWAVE_BINARY) + " " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text.str()};
}

}  // namespace granwave::test
