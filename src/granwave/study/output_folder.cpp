#include "granwave/study/output_folder.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <H5Cpp.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <fstream>

#include "granwave/core/error.hpp"
#include "granwave/io/hdf5_util.hpp"

namespace granwave {

namespace fs = std::filesystem;

namespace {

// The nearest ancestor of `folder` that exists (the folder itself if it does), spelt as the user
// gave it ("." for a relative path none of whose parts exists).
fs::path existing_ancestor(fs::path folder) {
  std::error_code ec;
  while (!folder.empty() && !fs::exists(folder, ec)) {
    if (folder == folder.parent_path()) break;
    folder = folder.parent_path();
  }
  return folder.empty() ? fs::path(".") : folder;
}

// Whether a file can really be created in `folder` (access(W_OK) is true for root everywhere,
// even in /proc): creates and removes a probe file. "" on success, else the reason.
std::string write_probe(const fs::path& folder) {
  const fs::path probe = folder / fmt::format(".granwave-write-test-{}", ::getpid());
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) return std::strerror(errno);
  ::close(fd);
  std::error_code ec;
  fs::remove(probe, ec);
  return "";
}

std::string first_bytes(const fs::path& path, std::size_t n) {
  std::ifstream in(path, std::ios::binary);
  std::string head(n, '\0');
  in.read(head.data(), static_cast<std::streamsize>(n));
  head.resize(static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  return head;
}

// The PID of a temporary's writer (`NAME.tmp-PID`, `.granwave-write-test-PID`), or 0.
pid_t temporary_owner(const std::string& name) {
  std::size_t digits = name.size();
  while (digits > 0 && std::isdigit(static_cast<unsigned char>(name[digits - 1]))) --digits;
  if (digits == name.size()) return 0;
  const std::string head = name.substr(0, digits);
  if (!head.ends_with(".tmp-") && head != ".granwave-write-test-") return 0;
  const std::string pid = name.substr(digits);
  if (pid.size() > 9) return 0;
  return static_cast<pid_t>(std::stol(pid));
}

// Whether `pid` is a running process. A zombie (dead, not yet reaped: an MPI rank killed while
// it wrote, whose launcher is gone, under an init that does not reap) is not one.
bool process_alive(pid_t pid) {
  if (pid == ::getpid()) return true;
  if (::kill(pid, 0) != 0 && errno != EPERM) return false;
  const std::string stat = first_bytes(fmt::format("/proc/{}/stat", pid), 1024);  // "PID (COMM) STATE ..."
  const std::size_t close = stat.rfind(')');
  if (close != std::string::npos && close + 2 < stat.size() && (stat[close + 2] == 'Z' || stat[close + 2] == 'X')) return false;
  return true;
}

// This process's command line, for the lock file ("granwave run case.toml --out out").
std::string command_line() {
  std::string text = first_bytes("/proc/self/cmdline", 4096);
  std::replace(text.begin(), text.end(), '\0', ' ');
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text.empty() ? "granwave" : text;
}

bool under(const std::string& name, const std::string& prefix) {
  return prefix.ends_with('/') ? name.rfind(prefix, 0) == 0 : name == prefix;
}

void remove_if_empty(const fs::path& dir) {
  std::error_code ec;
  if (fs::is_directory(dir, ec) && fs::is_empty(dir, ec)) fs::remove(dir, ec);
}

}  // namespace

std::string resolved_case_text(const Config& config) {
  return fmt::format("{} (granwave run; every key, defaults filled in)\n{}", kResolvedCaseHeader, to_toml(config));
}

OutputFile hdf5_output(const std::string& name, const std::string& format) { return {name, OutputKind::Hdf5, format}; }
OutputFile text_output(const std::string& name, const std::string& signature) { return {name, OutputKind::Text, signature}; }
OutputFile png_output(const std::string& name) { return {name, OutputKind::Png, "\x89PNG\r\n\x1a\n"}; }
OutputFile vtk_output(const std::string& name) { return {name, OutputKind::Vtk, "<!-- written by granwave"}; }

bool is_own_file(const fs::path& path, const OutputFile& output) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec) || fs::is_symlink(path, ec)) return false;
  switch (output.kind) {
    case OutputKind::Text:
    case OutputKind::Png: return first_bytes(path, output.signature.size()) == output.signature;
    case OutputKind::Vtk: return first_bytes(path, 256).find(output.signature) != std::string::npos;
    case OutputKind::Hdf5: {
      H5::Exception::dontPrint();
      try {
        if (H5::H5File::isHdf5(path.string()) <= 0) return false;
        H5::H5File file(path.string(), H5F_ACC_RDONLY);
        return h5::read_string_attribute(file, "format", path.string()) == output.signature;
      } catch (...) {
        return false;  // not HDF5, damaged, or without granwave's format: not ours
      }
    }
  }
  return false;
}

OutputFolder::OutputFolder(fs::path folder, std::vector<OutputFile> outputs, Settings settings)
    : folder_(std::move(folder)), outputs_(std::move(outputs)), settings_(std::move(settings)) {
  std::error_code ec;
  const std::string name = folder_.string();
  if (fs::exists(folder_, ec) && !fs::is_directory(folder_, ec)) {
    throw Error(fmt::format("{} {}: exists and is not a folder; give a folder (a new one is created) with --out", settings_.option, name));
  }
  if (!fs::is_directory(folder_, ec)) {
    if (!settings_.create) throw Error(fmt::format("{}: no such folder", name));
    const fs::path ancestor = existing_ancestor(folder_);
    if (!ancestor.empty() && fs::exists(ancestor, ec) && !fs::is_directory(ancestor, ec)) {
      throw Error(fmt::format("{} {}: cannot create the folder: {} is a file, not a folder; choose another location with --out",
                              settings_.option, name, ancestor.string()));
    }
    fs::create_directories(folder_, ec);
    if (ec || !fs::is_directory(folder_)) {
      throw Error(fmt::format("{} {}: cannot create the folder in {} ({}): that location is not writable; choose a writable "
                              "location with --out, or fix its permissions", settings_.option, name, ancestor.string(),
                              ec ? ec.message() : std::string("not created")));
    }
    created_ = true;
  }
  try {
    if (const std::string why = write_probe(folder_); !why.empty()) {
      throw Error(fmt::format("{}: the folder is not writable (creating a file there fails: {}); choose another with --out, "
                              "or fix its permissions", label(), why));
    }
    lock();
    remove_dead_temporaries();
    check_outputs();
    remove_leftovers();
  } catch (...) {
    unlock();
    if (created_) remove_if_empty(folder_);
    throw;
  }
}

std::string OutputFolder::label() const {
  return settings_.option.empty() ? folder_.string() : settings_.option + " " + folder_.string();
}

void OutputFolder::lock() {
  const fs::path path = folder_ / kLockFile;
  for (int attempt = 0; attempt < 8; ++attempt) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
      throw Error(fmt::format("{}: cannot create the lock file {} ({}); fix the folder's permissions, or use another --out",
                              label(), path.string(), std::strerror(errno)));
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int why = errno;
      std::string holder = first_bytes(path, 4096);
      ::close(fd);
      if (why != EWOULDBLOCK) {
        throw Error(fmt::format("{}: cannot lock {} ({}); use a folder on a local disk with --out", label(), path.string(),
                                std::strerror(why)));
      }
      const std::size_t eol = holder.find('\n');
      const std::string pid = holder.substr(0, eol);
      const std::string command = eol == std::string::npos ? "" : holder.substr(eol + 1);
      throw Error(fmt::format("{}: another granwave command is writing this folder (PID {}{}); wait for it to end, or "
                              "use another --out", label(), pid.empty() ? "?" : pid,
                              command.empty() ? "" : fmt::format(": {}", command.substr(0, command.find('\n')))));
    }
    // The holder before us may have removed the file after we opened it: the lock must be on
    // the file that the path names now, or two commands would both think they hold it.
    struct stat held {}, named {};
    if (::fstat(fd, &held) != 0 || ::stat(path.c_str(), &named) != 0 || held.st_ino != named.st_ino ||
        held.st_dev != named.st_dev) {
      ::close(fd);
      continue;
    }
    const std::string text = fmt::format("{}\n{}\n", ::getpid(), command_line());
    if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size())) {
      // the lock holds all the same; only the message of a second command lacks the PID
    }
    lock_fd_ = fd;
    return;
  }
  throw Error(fmt::format("{}: the lock file {} keeps changing; another program is removing it", label(), path.string()));
}

void OutputFolder::unlock() {
  if (lock_fd_ < 0) return;
  ::unlink((folder_ / kLockFile).c_str());  // while held: whoever opened it before re-checks
  ::close(lock_fd_);
  lock_fd_ = -1;
}

void OutputFolder::remove_dead_temporaries() const {
  std::error_code ec;
  std::vector<fs::path> dirs = {folder_, folder_ / "vtk", folder_ / "figures"};
  if (fs::is_directory(folder_ / kPartialFolder, ec)) {
    dirs.push_back(folder_ / kPartialFolder);
    for (auto it = fs::recursive_directory_iterator(folder_ / kPartialFolder, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
      if (it->is_directory(ec)) dirs.push_back(it->path());
  }
  for (const auto& dir : dirs) {
    if (!fs::is_directory(dir, ec)) continue;
    for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
      const pid_t owner = temporary_owner(it->path().filename().string());
      if (owner > 0 && !process_alive(owner) && it->is_regular_file(ec)) fs::remove(it->path(), ec);
    }
  }
}

void OutputFolder::check_outputs() const {
  std::error_code ec;
  const bool replace = settings_.force || settings_.resume;
  auto refuse_existing = [&](const std::string& name) {
    if (settings_.option.empty()) {
      throw Error(fmt::format("{}: already exists; refusing to overwrite it. Use --force to replace it",
                              (folder_ / name).string()));
    }
    throw Error(fmt::format("{}: already holds {}; refusing to overwrite results. Use another --out, or --force to replace them",
                            label(), name));
  };
  auto refuse_foreign = [&](const std::string& name) {
    throw Error(fmt::format("{}: {} is not a file granwave wrote, and --force replaces only granwave's own files; move it "
                            "away, or use another --out", label(), (folder_ / name).string()));
  };
  auto check = [&](const OutputFile& output) {
    const fs::path path = folder_ / output.name;
    if (!fs::exists(fs::symlink_status(path, ec))) return;
    if (!replace) refuse_existing(output.name);
    if (!is_own_file(path, output)) refuse_foreign(output.name);
  };
  for (const auto& output : outputs_) check(output);
  for (const auto& output : settings_.stale) {
    const fs::path path = folder_ / output.name;
    if (!fs::exists(fs::symlink_status(path, ec))) continue;
    if (!replace) refuse_existing(output.name);
  }

  // The partial folder: an interrupted run's checkpoint, or leftovers of a command that died.
  if (!settings_.checkpoint.empty()) {
    const fs::path checkpoint = partial() / settings_.checkpoint;
    const bool interrupted = fs::exists(checkpoint, ec);
    if (settings_.resume && !interrupted) {
      throw Error(fmt::format("--resume: no {} of an interrupted run in {} (it would be in {}); run without --resume to "
                              "start the run", settings_.checkpoint, folder_.string(), partial().string()));
    }
    if (interrupted && !settings_.resume) {
      if (!settings_.force) {
        throw Error(fmt::format("{}: holds an interrupted run ({}); continue it with the same command and --resume, or "
                                "use --force to discard it and start afresh", label(), checkpoint.string()));
      }
      if (!is_own_file(checkpoint, hdf5_output(settings_.checkpoint, "granwave-checkpoint"))) {
        refuse_foreign(fs::relative(checkpoint, folder_, ec).string());
      }
    }
  }
}

void OutputFolder::remove_leftovers() const {
  if (settings_.resume) return;  // the interrupted run's state is what we continue
  std::error_code ec;
  for (const auto& output : outputs_) {
    const fs::path path = partial() / output.name;
    if (is_own_file(path, output)) fs::remove(path, ec);
  }
  if (!settings_.checkpoint.empty()) {  // checked by check_outputs: ours, and --force given
    const fs::path path = partial() / settings_.checkpoint;
    if (is_own_file(path, hdf5_output(settings_.checkpoint, "granwave-checkpoint"))) fs::remove(path, ec);
  }
}

fs::path OutputFolder::stage(const std::string& name) {
  const fs::path path = partial() / name;
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  if (ec) {
    throw Error(fmt::format("{}: cannot create {} ({}); is the disk full?", label(), path.parent_path().string(), ec.message()));
  }
  if (std::find(staged_.begin(), staged_.end(), name) == staged_.end()) staged_.push_back(name);
  return path;
}

fs::path OutputFolder::staged_if_present(const std::string& name) const {
  std::error_code ec;
  const fs::path path = partial() / name;
  return fs::exists(path, ec) ? path : fs::path();
}

void OutputFolder::commit() {
  std::error_code ec;
  for (const auto& output : settings_.stale) {
    const fs::path path = folder_ / output.name;
    if (is_own_file(path, output)) fs::remove(path, ec);
  }
  std::vector<std::string> moved;
  for (const auto& output : outputs_) {
    const fs::path from = partial() / output.name;
    if (!fs::exists(fs::symlink_status(from, ec))) continue;
    const fs::path to = folder_ / output.name;
    fs::create_directories(to.parent_path(), ec);
    fs::rename(from, to, ec);
    if (ec) {
      throw Error(fmt::format("{}: moving the finished {} into place failed ({}){}; the rest is in {}", label(), output.name,
                              ec.message(), moved.empty() ? "" : fmt::format(" after {} of its outputs", moved.size()),
                              partial().string()));
    }
    moved.push_back(output.name);
  }
  if (!settings_.checkpoint.empty()) fs::remove(partial() / settings_.checkpoint, ec);  // the results are complete
  committed_ = true;
  // temporaries of a resumed run's interrupted writers that were still dying when it started
  remove_dead_temporaries();
  for (const auto& dir : {partial() / "vtk", partial() / "figures", partial(), folder_ / kPartialFolder}) remove_if_empty(dir);
}

OutputFolder::~OutputFolder() {
  std::error_code ec;
  if (!committed_) {
    // An interrupted (or failed) run keeps its checkpoint and what resuming it needs.
    const bool resumable = !settings_.checkpoint.empty() && fs::exists(partial() / settings_.checkpoint, ec);
    for (const auto& output : outputs_) {
      const bool keep = resumable && std::any_of(settings_.resumable.begin(), settings_.resumable.end(),
                                                 [&](const std::string& prefix) { return under(output.name, prefix); });
      if (!keep) fs::remove(partial() / output.name, ec);
    }
    for (const auto& name : staged_) {
      const bool keep = resumable && (name == settings_.checkpoint ||
                                      std::any_of(settings_.resumable.begin(), settings_.resumable.end(),
                                                  [&](const std::string& prefix) { return under(name, prefix); }));
      if (!keep) fs::remove(partial() / name, ec);
    }
    for (const auto& dir : {partial() / "vtk", partial() / "figures", partial(), folder_ / kPartialFolder}) remove_if_empty(dir);
  }
  unlock();
  if (created_) remove_if_empty(folder_);
}

void check_packing_matches(const PackingInfo& info, const Config& config, const std::string& packing_file) {
  if (!info.relaxed) {
    throw Error(fmt::format("--packing {}: this packing was not relaxed; run `granwave relax` first", packing_file));
  }
  const double stiffness = lattice_normal_stiffness(config);
  if (std::abs(info.stiffness - stiffness) > 1e-12 * stiffness) {
    const std::string name = config.contact.model == "linear" ? "contact.stiffness = " : "a normal contact stiffness of ";
    throw Error(fmt::format("--packing {}: relaxed with {}{:.6g} N/m but the case has {:.6g} N/m ({}); the packing would "
                            "not be in equilibrium. Relax again with this case",
                            packing_file, name, info.stiffness, stiffness, stiffness_summary(config)));
  }
  Config relaxed = parse_config(info.config_toml, packing_file + " (config attribute)");
  const auto& a = relaxed.packing;
  const auto& b = config.packing;
  if (a.nx != b.nx || a.ny != b.ny || a.layers != b.layers || a.radius != b.radius || a.overlap_ratio != b.overlap_ratio ||
      a.polydispersity != b.polydispersity || a.seed != b.seed || a.boundary_z != b.boundary_z || a.density != b.density) {
    throw Error(fmt::format("--packing {}: was built from a different [packing] section than the case's; "
                            "relax this case first, or give the case the packing was made from", packing_file));
  }
}

}  // namespace granwave
