#include "granwave/study/output_folder.hpp"

#include <unistd.h>

#include <cmath>
#include <fmt/format.h>

#include "granwave/core/error.hpp"

namespace granwave {

void prepare_output_folder(const std::filesystem::path& folder, const std::vector<std::string>& outputs, bool force) {
  std::error_code ec;
  if (std::filesystem::exists(folder, ec) && !std::filesystem::is_directory(folder, ec)) {
    throw Error(fmt::format("--out {}: exists and is not a folder; give a folder", folder.string()));
  }
  std::filesystem::create_directories(folder, ec);
  if (ec) throw Error(fmt::format("--out {}: cannot create the folder ({}); choose a writable location", folder.string(), ec.message()));
  if (::access(folder.c_str(), W_OK) != 0) {
    throw Error(fmt::format("--out {}: the folder is not writable; choose another with --out or fix its permissions", folder.string()));
  }
  if (!force) {
    for (const auto& name : outputs) {
      if (std::filesystem::exists(folder / name, ec)) {
        throw Error(fmt::format("--out {}: already holds {}; refusing to overwrite results. Use another --out, or --force to replace them",
                                folder.string(), name));
      }
    }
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
