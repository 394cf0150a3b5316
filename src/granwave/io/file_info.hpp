#pragma once
// `granwave info FILE`: what a granwave file holds (format, version, case, sizes, key numbers).
#include <filesystem>
#include <string>

namespace granwave {

// Throws Error for files that are not granwave's.
std::string describe_file(const std::filesystem::path& path);

}  // namespace granwave
