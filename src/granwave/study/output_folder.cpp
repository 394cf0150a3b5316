#include "granwave/study/output_folder.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <cmath>
#include <fmt/format.h>

#include "granwave/core/error.hpp"

namespace granwave {

namespace {

// The nearest ancestor of `folder` that exists (the folder itself if it does), spelt as the user
// gave it ("." for a relative path none of whose parts exists).
std::filesystem::path existing_ancestor(std::filesystem::path folder) {
  std::error_code ec;
  while (!folder.empty() && !std::filesystem::exists(folder, ec)) {
    if (folder == folder.parent_path()) break;
    folder = folder.parent_path();
  }
  return folder.empty() ? std::filesystem::path(".") : folder;
}

// Whether a file can really be created in `folder` (access(W_OK) is true for root everywhere,
// even in /proc): creates and removes a probe file. "" on success, else the reason.
std::string write_probe(const std::filesystem::path& folder) {
  const std::filesystem::path probe = folder / fmt::format(".granwave-write-test-{}", ::getpid());
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) return std::strerror(errno);
  ::close(fd);
  std::error_code ec;
  std::filesystem::remove(probe, ec);
  return "";
}

}  // namespace

void prepare_output_folder(const std::filesystem::path& folder, const std::vector<std::string>& outputs, bool force) {
  std::error_code ec;
  const std::string name = folder.string();
  if (std::filesystem::exists(folder, ec) && !std::filesystem::is_directory(folder, ec)) {
    throw Error(fmt::format("--out {}: exists and is not a folder; give a folder (a new one is created) with --out", name));
  }
  // Refuse before anything is created: an existing output is never replaced without --force.
  if (!force && std::filesystem::is_directory(folder, ec)) {
    for (const auto& output : outputs) {
      if (std::filesystem::exists(folder / output, ec)) {
        throw Error(fmt::format("--out {}: already holds {}; refusing to overwrite results. Use another --out, or --force to replace them",
                                name, output));
      }
    }
  }
  if (!std::filesystem::is_directory(folder, ec)) {
    const std::filesystem::path ancestor = existing_ancestor(folder);
    if (!ancestor.empty() && std::filesystem::exists(ancestor, ec) && !std::filesystem::is_directory(ancestor, ec)) {
      throw Error(fmt::format("--out {}: cannot create the folder: {} is a file, not a folder; choose another location with --out",
                              name, ancestor.string()));
    }
    std::filesystem::create_directories(folder, ec);
    if (ec || !std::filesystem::is_directory(folder)) {
      throw Error(fmt::format("--out {}: cannot create the folder in {} ({}): that location is not writable; choose a writable "
                              "location with --out, or fix its permissions", name, ancestor.string(),
                              ec ? ec.message() : std::string("not created")));
    }
  }
  if (const std::string why = write_probe(folder); !why.empty()) {
    throw Error(fmt::format("--out {}: the folder is not writable (creating a file there fails: {}); choose another with --out, "
                            "or fix its permissions", name, why));
  }
}

void check_packing_matches(const PackingInfo& info, const Config& config, const std::string& packing_file) {
  if (!info.relaxed) {
    throw Error(fmt::format("--packing {}: this packing was not relaxed; run `granwave relax` first", packing_file));
  }
  if (std::abs(info.stiffness - config.contact.stiffness) > 1e-12 * config.contact.stiffness) {
    throw Error(fmt::format("--packing {}: relaxed with contact.stiffness = {:.6g} N/m but the case has {:.6g} N/m; "
                            "the packing would not be in equilibrium. Relax again with this case",
                            packing_file, info.stiffness, config.contact.stiffness));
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
