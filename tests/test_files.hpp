#pragma once
// Files in tests: whole files in and out, and a folder's content to compare before and after.
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

namespace granwave::test {

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Creates the parent folders as needed.
inline void write_file(const std::filesystem::path& p, const std::string& text) {
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// Every file and folder under `dir`: relative path -> bytes ("<folder>" for a folder).
inline std::map<std::string, std::string> snapshot(const std::filesystem::path& dir) {
  std::map<std::string, std::string> files;
  std::error_code ec;
  for (auto it = std::filesystem::recursive_directory_iterator(dir, ec); !ec && it != std::filesystem::recursive_directory_iterator();
       it.increment(ec))
    files[std::filesystem::relative(it->path(), dir).string()] = it->is_directory() ? "<folder>" : read_file(it->path());
  return files;
}

}  // namespace granwave::test
