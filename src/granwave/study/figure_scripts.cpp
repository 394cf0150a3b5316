#include "granwave/study/figure_scripts.hpp"

#include <fmt/format.h>

#include <system_error>

#include "granwave/core/error.hpp"

#ifndef GRANWAVE_SOURCE_DIR
#error "GRANWAVE_SOURCE_DIR (where python/ lies) must be defined by the build (CMakeLists.txt)"
#endif
#ifndef GRANWAVE_INSTALLED_SCRIPTS
#error "GRANWAVE_INSTALLED_SCRIPTS (the scripts' folder relative to the installed binary) must be defined by the build"
#endif

namespace granwave {

namespace fs = std::filesystem;

std::filesystem::path figure_script_path(const std::string& name) {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path installed = ec ? fs::path() : (exe.parent_path() / GRANWAVE_INSTALLED_SCRIPTS / name).lexically_normal();
  if (!installed.empty() && fs::is_regular_file(installed, ec)) return installed;
  const fs::path source = fs::path(GRANWAVE_SOURCE_DIR) / "python" / name;
  if (fs::is_regular_file(source, ec)) return source;
  throw Error(fmt::format("the figure script {} is neither at {} (installed) nor at {} (source tree); reinstall granwave "
                          "(cmake --install), or skip the figures with --no-figures",
                          name, installed.empty() ? std::string("<no /proc/self/exe>") : installed.string(), source.string()));
}

}  // namespace granwave
