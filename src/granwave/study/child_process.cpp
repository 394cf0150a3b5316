#include "granwave/study/child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <fmt/format.h>

#include "granwave/core/error.hpp"
#include "granwave/core/stop.hpp"

namespace granwave {

namespace {

// Appends what the pipe holds now to `out` (non-blocking); false once the writer has closed it.
bool drain(int fd, std::string& out) {
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n > 0) {
      out.append(buffer, static_cast<std::size_t>(n));
      continue;
    }
    if (n == 0) return false;
    return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
  }
}

}  // namespace

int run_child(const std::vector<std::string>& args, std::string* captured_stdout) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int pipe_fds[2] = {-1, -1};
  if (captured_stdout && ::pipe2(pipe_fds, O_CLOEXEC) != 0) {
    throw Error(fmt::format("cannot start {}: no pipe for its output: {}", args.front(), std::strerror(errno)));
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int error = errno;
    if (captured_stdout) ::close(pipe_fds[0]), ::close(pipe_fds[1]);
    throw Error(fmt::format("cannot start {}: {}", args.front(), std::strerror(error)));
  }
  if (pid == 0) {
    if (captured_stdout) ::dup2(pipe_fds[1], STDOUT_FILENO);  // (dup2 clears O_CLOEXEC on the copy)
    ::execvp(argv[0], argv.data());
    ::_exit(127);
  }
  bool open = captured_stdout != nullptr;
  if (open) {
    ::close(pipe_fds[1]);
    ::fcntl(pipe_fds[0], F_SETFL, ::fcntl(pipe_fds[0], F_GETFL) | O_NONBLOCK);
  }
  bool passed_on = false;
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) {
      if (captured_stdout) ::close(pipe_fds[0]);
      throw Error(fmt::format("waiting for {} failed: {}", args.front(), std::strerror(errno)));
    }
    if (stop_requested() && !passed_on) {
      ::kill(pid, SIGTERM);
      passed_on = true;
    }
    if (open) {  // read as it comes (a full pipe would block the child), at most 20 ms apart
      pollfd p{pipe_fds[0], POLLIN, 0};
      ::poll(&p, 1, 20);
      open = drain(pipe_fds[0], *captured_stdout);
    } else {
      ::usleep(20000);
    }
  }
  if (captured_stdout) {
    if (open) drain(pipe_fds[0], *captured_stdout);  // what it wrote last (a process it left may hold the pipe: no wait)
    ::close(pipe_fds[0]);
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1;
}

void show_captured_output(const std::string& what, const std::string& captured_stdout) {
  if (captured_stdout.empty()) return;
  fmt::print(stderr, "[granwave] {} printed:\n{}{}", what, captured_stdout, captured_stdout.back() == '\n' ? "" : "\n");
}

std::string shell_words(const std::vector<std::string>& args) {
  std::string out;
  for (const auto& a : args) {
    if (!out.empty()) out += ' ';
    out += fmt::format("\"{}\"", a);
  }
  return out;
}


int run_figure_script(const std::vector<std::string>& command, Progress& progress) {
  progress.note("figures: " + shell_words(command));
  std::string output;
  const int status = run_child(command, progress.quiet() ? &output : nullptr);
  if (status != 0) show_captured_output("the figure script", output);
  return status;
}

}  // namespace granwave
