#pragma once
// A small reader of the VTK XML files granwave writes (io/vtk_writer.hpp), for the tests: the
// header's elements, and the arrays of an UnstructuredGrid with raw appended data (a UInt64 byte
// count before each array, little endian), read back as the bytes that were written. Written
// against the VTK file-format description, not against the writer: it finds the appended block
// by its `_` marker and each array by its offset from there.
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace granwave::test {

struct VtkArray {
  std::string section;  // PointData, CellData, Points, Cells, FieldData
  std::string type;     // Float64, Int64, Int32, UInt8
  int components = 1;
  std::string format;   // appended or ascii
  std::vector<unsigned char> bytes;  // the values, as stored (appended arrays only)

  std::size_t size_of_type() const {
    if (type == "Float64" || type == "Int64" || type == "UInt64") return 8;
    if (type == "Int32" || type == "UInt32" || type == "Float32") return 4;
    if (type == "UInt8" || type == "Int8") return 1;
    throw std::runtime_error("unknown VTK type " + type);
  }
  std::size_t values() const { return bytes.size() / size_of_type(); }
  std::vector<double> doubles() const {
    if (type != "Float64") throw std::runtime_error("not Float64 but " + type);
    std::vector<double> v(values());
    std::memcpy(v.data(), bytes.data(), bytes.size());
    return v;
  }
  std::vector<std::int64_t> integers() const {
    std::vector<std::int64_t> v(values());
    for (std::size_t k = 0; k < v.size(); ++k) {
      const unsigned char* b = bytes.data() + k * size_of_type();
      if (type == "Int64") { std::int64_t x; std::memcpy(&x, b, 8); v[k] = x; }
      else if (type == "Int32") { std::int32_t x; std::memcpy(&x, b, 4); v[k] = x; }
      else if (type == "UInt8") v[k] = *b;
      else throw std::runtime_error("not an integer type: " + type);
    }
    return v;
  }
};

struct VtkFile {
  std::string header;                       // the XML before the appended data
  std::map<std::string, std::string> root;  // the VTKFile element's attributes
  long points = -1, cells = -1;             // of the (one) Piece
  std::map<std::string, VtkArray> arrays;   // by section + "/" + Name, e.g. "PointData/id"
  std::vector<std::string> sources;         // the Piece Source attributes of a .pvtu
  std::map<std::string, VtkArray> declared; // a .pvtu's PDataArrays, by P-section + "/" + Name
  std::string encoding;                     // of AppendedData

  const VtkArray& at(const std::string& key) const {
    auto it = arrays.find(key);
    if (it == arrays.end()) throw std::runtime_error("no array " + key);
    return it->second;
  }
};

inline std::map<std::string, std::string> attributes_of(const std::string& tag) {
  std::map<std::string, std::string> a;
  static const std::regex attr(R"re(([A-Za-z_]+)="([^"]*)")re");
  for (auto it = std::sregex_iterator(tag.begin(), tag.end(), attr); it != std::sregex_iterator(); ++it)
    a[(*it)[1]] = (*it)[2];
  return a;
}

// Throws std::runtime_error on anything that does not fit the format.
inline VtkFile read_vtk(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::stringstream s;
  s << in.rdbuf();
  const std::string text = s.str();
  VtkFile f;
  const std::size_t appended = text.find("<AppendedData");
  f.header = text.substr(0, appended);
  std::size_t data = std::string::npos;
  if (appended != std::string::npos) {
    const std::size_t end_of_tag = text.find('>', appended);
    f.encoding = attributes_of(text.substr(appended, end_of_tag - appended))["encoding"];
    data = text.find('_', end_of_tag);
    if (data == std::string::npos) throw std::runtime_error(path + ": no _ marker after <AppendedData>");
    ++data;
  }
  std::vector<std::string> stack;
  static const std::regex tag(R"re(<(/?)([A-Za-z]+)([^>]*?)(/?)>)re");
  for (auto it = std::sregex_iterator(f.header.begin(), f.header.end(), tag); it != std::sregex_iterator(); ++it) {
    const std::string closing = (*it)[1], name = (*it)[2], attrs = (*it)[3], empty = (*it)[4];
    if (!closing.empty()) {
      if (stack.empty() || stack.back() != name) throw std::runtime_error(path + ": </" + name + "> closes nothing open");
      stack.pop_back();
      continue;
    }
    const auto a = attributes_of(attrs);
    if (name == "VTKFile") f.root = a;
    if (name == "Piece" && a.count("NumberOfPoints")) {
      f.points = std::stol(a.at("NumberOfPoints"));
      f.cells = std::stol(a.at("NumberOfCells"));
    }
    if (name == "Piece" && a.count("Source")) f.sources.push_back(a.at("Source"));
    if (name == "DataArray" || name == "PDataArray") {
      VtkArray arr;
      arr.section = stack.empty() ? "" : stack.back();
      arr.type = a.count("type") ? a.at("type") : "";
      arr.components = a.count("NumberOfComponents") ? std::stoi(a.at("NumberOfComponents")) : 1;
      arr.format = a.count("format") ? a.at("format") : "";
      const std::string key = arr.section + "/" + (a.count("Name") ? a.at("Name") : "");
      if (name == "PDataArray") {
        f.declared[key] = arr;
      } else {
        if (arr.format == "appended") {
          if (data == std::string::npos) throw std::runtime_error(path + ": appended array " + key + " without AppendedData");
          const std::size_t at = data + std::stoull(a.at("offset"));
          std::uint64_t bytes = 0;
          if (at + 8 > text.size()) throw std::runtime_error(path + ": " + key + " lies past the end");
          std::memcpy(&bytes, text.data() + at, 8);
          if (at + 8 + bytes > text.size()) throw std::runtime_error(path + ": " + key + " runs past the end");
          arr.bytes.assign(text.begin() + static_cast<std::ptrdiff_t>(at + 8),
                           text.begin() + static_cast<std::ptrdiff_t>(at + 8 + bytes));
        }
        f.arrays[key] = arr;
      }
    }
    if (empty.empty()) stack.push_back(name);
  }
  return f;
}

}  // namespace granwave::test
