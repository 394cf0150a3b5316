#pragma once
// Where the studies (paper, sweep) find their figure scripts: the installed copies beside the
// binary (PREFIX/share/granwave/python/, `cmake --install`), else python/ of the source tree
// the binary was built from.
#include <filesystem>
#include <string>

namespace granwave {

// The script `name` (e.g. "figures.py"). Throws Error naming both places when it is in neither.
std::filesystem::path figure_script_path(const std::string& name);

}  // namespace granwave
