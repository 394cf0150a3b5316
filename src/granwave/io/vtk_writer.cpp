#include "granwave/io/vtk_writer.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <iterator>

#include "granwave/core/error.hpp"
#include "granwave/engine/force_pass.hpp"
#include "granwave/engine/system.hpp"
#include "granwave/io/atomic_file.hpp"
#include "granwave/probe/particle_stress.hpp"

namespace granwave {

namespace fs = std::filesystem;

namespace {

using Buffer = fmt::memory_buffer;

// Writes one double with enough digits to read back the same double.
void put(Buffer& out, double v) { fmt::format_to(std::back_inserter(out), "{:.17g}", v); }

void put_vec(Buffer& out, const Vec3& v) {
  put(out, v.x);
  out.push_back(' ');
  put(out, v.y);
  out.push_back(' ');
  put(out, v.z);
  out.push_back('\n');
}

void header(Buffer& out) {
  fmt::format_to(std::back_inserter(out),
                 "<?xml version=\"1.0\"?>\n"
                 "<!-- written by granwave (src/granwave/io/vtk_writer.hpp) -->\n"
                 "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
                 "header_type=\"UInt64\">\n"
                 "<UnstructuredGrid>\n");
}

void field_data(Buffer& out, double time, const Box* box) {
  fmt::format_to(std::back_inserter(out),
                 "<FieldData>\n<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">\n");
  put(out, time);
  fmt::format_to(std::back_inserter(out), "\n</DataArray>\n");
  if (box) {
    for (const auto& [name, v] : {std::pair{"box_lo", box->lo}, std::pair{"box_hi", box->hi}}) {
      fmt::format_to(std::back_inserter(out),
                     "<DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"3\" NumberOfTuples=\"1\" "
                     "format=\"ascii\">\n",
                     name);
      put_vec(out, v);
      fmt::format_to(std::back_inserter(out), "</DataArray>\n");
    }
  }
  fmt::format_to(std::back_inserter(out), "</FieldData>\n");
}

void open_array(Buffer& out, const char* type, const char* name, int components) {
  fmt::format_to(std::back_inserter(out), "<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">\n",
                 type, name, components);
}
void close_array(Buffer& out) { fmt::format_to(std::back_inserter(out), "</DataArray>\n"); }

void points(Buffer& out, const std::vector<Vec3>& xs) {
  fmt::format_to(std::back_inserter(out), "<Points>\n");
  open_array(out, "Float64", "Points", 3);
  for (const Vec3& x : xs) put_vec(out, x);
  close_array(out);
  fmt::format_to(std::back_inserter(out), "</Points>\n");
}

// cells: each cell's point indices; all of one VTK type.
void cells(Buffer& out, const std::vector<std::int64_t>& connectivity, std::size_t per_cell, int vtk_type) {
  const std::size_t n = per_cell ? connectivity.size() / per_cell : 0;
  fmt::format_to(std::back_inserter(out), "<Cells>\n");
  open_array(out, "Int64", "connectivity", 1);
  for (std::size_t c = 0; c < n; ++c) {
    for (std::size_t k = 0; k < per_cell; ++k)
      fmt::format_to(std::back_inserter(out), "{}{}", k ? " " : "", connectivity[c * per_cell + k]);
    out.push_back('\n');
  }
  close_array(out);
  open_array(out, "Int64", "offsets", 1);
  for (std::size_t c = 0; c < n; ++c) fmt::format_to(std::back_inserter(out), "{}\n", (c + 1) * per_cell);
  close_array(out);
  open_array(out, "UInt8", "types", 1);
  for (std::size_t c = 0; c < n; ++c) fmt::format_to(std::back_inserter(out), "{}\n", vtk_type);
  close_array(out);
  fmt::format_to(std::back_inserter(out), "</Cells>\n");
}

void footer(Buffer& out) { fmt::format_to(std::back_inserter(out), "</Piece>\n</UnstructuredGrid>\n</VTKFile>\n"); }

void commit(const fs::path& path, const Buffer& out) {
  if (path.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(path.parent_path(), ec);
    if (ec) throw Error(fmt::format("{}: cannot create the folder for VTK output: {}", path.parent_path().string(), ec.message()));
  }
  write_text_atomically(path, std::string(out.data(), out.size()));
}

std::string xml_escape(const std::string& s) {
  std::string r;
  for (char c : s) {
    switch (c) {
      case '&': r += "&amp;"; break;
      case '<': r += "&lt;"; break;
      case '>': r += "&gt;"; break;
      case '"': r += "&quot;"; break;
      case '\'': r += "&apos;"; break;
      default: r += c;
    }
  }
  return r;
}

}  // namespace

void write_particles_vtu(const fs::path& path, const Particles& particles, const std::vector<std::array<double, 9>>& stress,
                         double time) {
  const std::size_t n = particles.size();
  if (!stress.empty() && stress.size() != n) {
    throw Error(fmt::format("{}: {} stress tensors for {} particles; give one per particle (particle_stress) or none",
                            path.string(), stress.size(), n));
  }
  Buffer out;
  header(out);
  field_data(out, time, nullptr);
  fmt::format_to(std::back_inserter(out), "<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", n, n);
  fmt::format_to(std::back_inserter(out), "<PointData Scalars=\"radius\" Vectors=\"velocity\"{}>\n",
                 stress.empty() ? "" : " Tensors=\"stress\"");
  open_array(out, "Float64", "radius", 1);
  for (double r : particles.radius) {
    put(out, r);
    out.push_back('\n');
  }
  close_array(out);
  open_array(out, "Float64", "velocity", 3);
  for (const Vec3& v : particles.velocity) put_vec(out, v);
  close_array(out);
  if (!stress.empty()) {
    open_array(out, "Float64", "stress", 9);
    for (const auto& s : stress) {
      for (int c = 0; c < 9; ++c) {
        if (c) out.push_back(' ');
        put(out, s[c]);
      }
      out.push_back('\n');
    }
    close_array(out);
  }
  open_array(out, "Int32", "layer", 1);
  for (std::int32_t l : particles.layer) fmt::format_to(std::back_inserter(out), "{}\n", l);
  close_array(out);
  open_array(out, "UInt8", "frozen", 1);
  for (std::uint8_t f : particles.frozen) fmt::format_to(std::back_inserter(out), "{}\n", static_cast<int>(f));
  close_array(out);
  fmt::format_to(std::back_inserter(out), "</PointData>\n");
  points(out, particles.position);
  std::vector<std::int64_t> connectivity(n);
  for (std::size_t p = 0; p < n; ++p) connectivity[p] = static_cast<std::int64_t>(p);
  cells(out, connectivity, 1, 1);  // VTK_VERTEX
  footer(out);
  commit(path, out);
}

void write_contacts_vtu(const fs::path& path, const Particles& particles, const ContactList& contacts, const Box& box,
                        double time) {
  const std::size_t n = particles.size();
  std::vector<Vec3> xs(particles.position.begin(), particles.position.end());
  std::vector<std::int64_t> owner(n);
  for (std::size_t p = 0; p < n; ++p) owner[p] = static_cast<std::int64_t>(p);
  std::vector<std::int64_t> connectivity;
  std::vector<std::size_t> pairs;  // contact index of each line
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    if (contacts.overlap[k] <= 0.0) continue;
    const std::uint32_t i = contacts.i[k], j = contacts.j[k];
    if (i >= n || j >= n) {
      throw Error(fmt::format("{}: contact {} joins particles {} and {}, but there are only {} particles; the snapshot "
                              "is of another packing (collect_contacts again)",
                              path.string(), k, i, j, n));
    }
    std::int64_t end = j;
    if (norm2(contacts.image[k]) > 0.0) {
      end = static_cast<std::int64_t>(xs.size());
      xs.push_back(particles.position[j] + contacts.image[k]);
      owner.push_back(j);
    }
    connectivity.push_back(i);
    connectivity.push_back(end);
    pairs.push_back(k);
  }

  Buffer out;
  header(out);
  field_data(out, time, &box);
  fmt::format_to(std::back_inserter(out), "<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", xs.size(), pairs.size());
  fmt::format_to(std::back_inserter(out), "<PointData Scalars=\"radius\">\n");
  open_array(out, "Float64", "radius", 1);
  for (std::int64_t p : owner) {
    put(out, particles.radius[p]);
    out.push_back('\n');
  }
  close_array(out);
  open_array(out, "Int64", "particle", 1);
  for (std::int64_t p : owner) fmt::format_to(std::back_inserter(out), "{}\n", p);
  close_array(out);
  open_array(out, "UInt8", "image", 1);
  for (std::size_t q = 0; q < xs.size(); ++q) fmt::format_to(std::back_inserter(out), "{}\n", q < n ? 0 : 1);
  close_array(out);
  fmt::format_to(std::back_inserter(out), "</PointData>\n");
  fmt::format_to(std::back_inserter(out), "<CellData Scalars=\"normal_force\" Vectors=\"force\">\n");
  open_array(out, "Float64", "normal_force", 1);
  for (std::size_t k : pairs) {
    put(out, std::abs(dot(contacts.force[k], contacts.normal[k])));
    out.push_back('\n');
  }
  close_array(out);
  open_array(out, "Float64", "force", 3);
  for (std::size_t k : pairs) put_vec(out, contacts.force[k]);
  close_array(out);
  open_array(out, "Float64", "overlap", 1);
  for (std::size_t k : pairs) {
    put(out, contacts.overlap[k]);
    out.push_back('\n');
  }
  close_array(out);
  open_array(out, "UInt8", "periodic", 1);
  for (std::size_t k : pairs) fmt::format_to(std::back_inserter(out), "{}\n", norm2(contacts.image[k]) > 0.0 ? 1 : 0);
  close_array(out);
  fmt::format_to(std::back_inserter(out), "</CellData>\n");
  points(out, xs);
  cells(out, connectivity, 2, 3);  // VTK_LINE
  footer(out);
  commit(path, out);
}

void write_pvd(const fs::path& path, const std::vector<std::pair<double, std::string>>& frames) {
  Buffer out;
  fmt::format_to(std::back_inserter(out),
                 "<?xml version=\"1.0\"?>\n"
                 "<!-- written by granwave (src/granwave/io/vtk_writer.hpp) -->\n"
                 "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                 "<Collection>\n");
  for (const auto& [t, file] : frames) {
    fmt::format_to(std::back_inserter(out), "<DataSet timestep=\"{:.17g}\" group=\"\" part=\"0\" file=\"{}\"/>\n", t,
                   xml_escape(file));
  }
  fmt::format_to(std::back_inserter(out), "</Collection>\n</VTKFile>\n");
  commit(path, out);
}

// ---------------------------------------------------------------------------------------------

std::vector<double> vtk_frame_times(std::vector<double> times, double every, double duration) {
  if (every != 0.0) {
    if (!(every > 0.0) || !std::isfinite(every)) {
      throw Error(fmt::format("--vtk-every: {} s; give the simulated time between VTK frames (> 0), e.g. --vtk-every {:.3g}",
                              every, duration / 10));
    }
    const double frames = std::floor(duration / every * (1.0 + 1e-12)) + 1.0;
    if (frames > 100000) {
      throw Error(fmt::format("--vtk-every {} s: {:.0f} frames in a run of {:.6g} s; give a larger interval, e.g. "
                              "--vtk-every {:.3g}",
                              every, frames, duration, duration / 100));
    }
    for (std::int64_t k = 0; k < static_cast<std::int64_t>(frames); ++k) times.push_back(std::min(k * every, duration));
  }
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  return times;
}

void check_vtk_options(const VtkOptions& options, double duration) {
  for (double t : options.times) {
    if (!std::isfinite(t) || t < 0.0 || t > duration * (1.0 + 1e-12)) {
      throw Error(fmt::format("--vtk-times: {} s is outside the run; give times from 0 to the duration {:.6g} s "
                              "(wave.duration), e.g. --vtk-times 0,{:.3g}",
                              t, duration, duration / 2));
    }
  }
  const double c = options.contacts_time;
  if (!std::isfinite(c) || (c >= 0.0 && c > duration * (1.0 + 1e-12))) {
    throw Error(fmt::format("--vtk-contacts: {} s is outside the run; give a time from 0 to the duration {:.6g} s "
                            "(wave.duration), e.g. --vtk-contacts 0",
                            c, duration));
  }
}

VtkRecorder::VtkRecorder(VtkOptions options, double dt, double volume_per_particle)
    : options_(std::move(options)), dt_(dt), volume_per_particle_(volume_per_particle) {
  if (!options_.enabled()) return;
  if (!(dt_ > 0.0)) throw Error(fmt::format("VTK output: time step {} s; it must be > 0", dt_));
  for (double t : options_.times) steps_.push_back(std::llround(t / dt_));
  std::sort(steps_.begin(), steps_.end());
  steps_.erase(std::unique(steps_.begin(), steps_.end()), steps_.end());
  if (options_.contacts_time >= 0.0) contacts_step_ = std::llround(options_.contacts_time / dt_);
}

bool VtkRecorder::due(std::int64_t step) const {
  if (!options_.enabled()) return false;
  const bool contacts_due = !contacts_done_ && contacts_step_ >= 0 && contacts_step_ <= step;
  const bool frame_due = next_ < steps_.size() && steps_[next_] <= step;
  return contacts_due || frame_due;
}

void VtkRecorder::at_step(System& system, std::int64_t step) {
  if (!due(step)) return;
  const bool contacts_due = !contacts_done_ && contacts_step_ >= 0 && contacts_step_ <= step;

  bool frames_changed = false;
  bool snapshot = false;
  ContactList previous;  // the caller's snapshot, if any, is given back unchanged
  auto take_snapshot = [&] {
    if (snapshot) return;
    previous = std::move(system.contacts);
    collect_contacts(system);
    snapshot = true;
  };
  while (next_ < steps_.size() && steps_[next_] <= step) {
    const std::string name = fmt::format("particles_{:04d}.vtu", next_);
    const double t = steps_[next_] * dt_;
    if (steps_[next_] == step) {
      take_snapshot();
      write_particles_vtu(options_.dir / name, system.particles,
                          particle_stress(system.particles, system.contacts, volume_per_particle_), t);
      ++written_;
      frames_.emplace_back(t, name);
      frames_changed = true;
    } else if (fs::exists(options_.dir / name)) {  // written before a resume
      frames_.emplace_back(t, name);
      frames_changed = true;
    }
    ++next_;
  }
  if (contacts_due) {
    if (contacts_step_ == step) {
      take_snapshot();
      write_contacts_vtu(options_.dir / "contacts.vtu", system.particles, system.contacts, system.box, step * dt_);
    }
    contacts_done_ = true;
  }
  if (frames_changed) write_pvd(options_.dir / "particles.pvd", frames_);
  if (snapshot) system.contacts = std::move(previous);
}

}  // namespace granwave
