#include "granwave/io/vtk_writer.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fmt/format.h>
#include <iterator>
#include <numeric>

#include "granwave/contact/damping_viscous.hpp"
#include "granwave/core/error.hpp"
#include "granwave/core/sphere.hpp"
#include "granwave/engine/force_pass.hpp"
#include "granwave/engine/system.hpp"
#include "granwave/io/atomic_file.hpp"
#include "granwave/parallel/communicator.hpp"
#include "granwave/probe/particle_stress.hpp"

namespace granwave {

namespace fs = std::filesystem;

// The appended data are the host's bytes, declared little endian in every header.
static_assert(std::endian::native == std::endian::little,
              "the VTK writer copies the host's bytes as LittleEndian raw data: on a big-endian host it needs a byte swap");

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

constexpr const char* kComment = "<!-- written by granwave (src/granwave/io/vtk_writer.hpp) -->\n";

// An array of a file: where it lies (PointData, CellData, Points, Cells), its VTK type, name and
// number of components; what a .pvtu declares of its pieces.
struct ArrayInfo {
  std::string section, type, name;
  int components = 1;
};

// One .vtu being built: the XML header in `xml`, the arrays' bytes in `data` (each behind its
// UInt64 byte count), and the arrays in order in `layout`.
class Vtu {
 public:
  Buffer xml;
  std::string data;
  std::vector<ArrayInfo> layout;
  std::vector<std::pair<std::string, std::string>> attributes;  // of each section opened (Scalars=...)

  // Opens a section (<PointData ...>); arrays go into the innermost one.
  void open(const std::string& section, const std::string& attributes = "") {
    fmt::format_to(std::back_inserter(xml), "<{}{}>\n", section, attributes);
    sections_.push_back(section);
    this->attributes.emplace_back(section, attributes);
  }
  void close() {
    fmt::format_to(std::back_inserter(xml), "</{}>\n", sections_.back());
    sections_.pop_back();
  }

  // An array of `count` tuples of `components` values, value(t, c) for each.
  template <class T, class Value>
  void array(const char* type, const char* name, int components, std::size_t count, Value&& value) {
    const std::uint64_t bytes = sizeof(T) * components * count;
    fmt::format_to(std::back_inserter(xml),
                   "<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"appended\" offset=\"{}\"/>\n",
                   type, name, components, data.size());
    layout.push_back({sections_.back(), type, name, components});
    const std::size_t at = data.size();
    data.resize(at + sizeof bytes + bytes);
    char* out = data.data() + at;
    std::memcpy(out, &bytes, sizeof bytes);
    out += sizeof bytes;
    for (std::size_t t = 0; t < count; ++t) {
      for (int c = 0; c < components; ++c) {
        const T v = static_cast<T>(value(t, c));
        std::memcpy(out, &v, sizeof v);
        out += sizeof v;
      }
    }
  }
  void vectors(const char* name, const std::vector<Vec3>& v, std::size_t count) {
    array<double>("Float64", name, 3, count, [&](std::size_t t, int c) { return v[t][c]; });
  }

  // The whole file: header, appended data, end.
  std::string text() const {
    std::string r(xml.data(), xml.size());
    r += "<AppendedData encoding=\"raw\">\n_";
    r += data;
    r += "\n</AppendedData>\n</VTKFile>\n";
    return r;
  }

 private:
  std::vector<std::string> sections_;
};

void header(Buffer& out, const char* type) {
  fmt::format_to(std::back_inserter(out),
                 "<?xml version=\"1.0\"?>\n{}"
                 "<VTKFile type=\"{}\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n",
                 kComment, type);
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

void begin_piece(Vtu& vtu, double time, const Box* box, std::size_t points, std::size_t cells) {
  header(vtu.xml, "UnstructuredGrid");
  fmt::format_to(std::back_inserter(vtu.xml), "<UnstructuredGrid>\n");
  field_data(vtu.xml, time, box);
  fmt::format_to(std::back_inserter(vtu.xml), "<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", points, cells);
}

void end_piece(Vtu& vtu) { fmt::format_to(std::back_inserter(vtu.xml), "</Piece>\n</UnstructuredGrid>\n"); }

// cells: `cells` cells of `per_cell` points each, point(c, k); all of one VTK type.
template <class Point>
void cells(Vtu& vtu, std::size_t n, std::size_t per_cell, int vtk_type, Point&& point) {
  vtu.open("Cells");
  vtu.array<std::int64_t>("Int64", "connectivity", 1, n * per_cell,
                          [&](std::size_t q, int) { return point(q / per_cell, q % per_cell); });
  vtu.array<std::int64_t>("Int64", "offsets", 1, n, [&](std::size_t c, int) { return (c + 1) * per_cell; });
  vtu.array<std::uint8_t>("UInt8", "types", 1, n, [&](std::size_t, int) { return vtk_type; });
  vtu.close();
}

void commit(const fs::path& path, const std::string& text) {
  if (path.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(path.parent_path(), ec);
    if (ec) throw Error(fmt::format("{}: cannot create the folder for VTK output: {}", path.parent_path().string(), ec.message()));
  }
  write_text_atomically(path, text);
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

std::size_t piece_size(const VtkPiece& piece, std::size_t n) { return std::min(piece.count, n); }

std::int64_t id_of(const VtkPiece& piece, std::size_t p) {
  return piece.ids.empty() ? static_cast<std::int64_t>(p) : static_cast<std::int64_t>(piece.ids[p]);
}

void check_ids(const fs::path& path, const VtkPiece& piece, std::size_t n) {
  if (!piece.ids.empty() && piece.ids.size() != n) {
    throw Error(fmt::format("{}: {} particle ids for {} particles; give one per particle (System::global_id) or none",
                            path.string(), piece.ids.size(), n));
  }
}

// stress: null to leave the array out.
Vtu particles_vtu(const fs::path& path, const Particles& particles, const std::vector<std::array<double, 9>>* stress,
                  double time, const VtkPiece& piece) {
  const std::size_t n = particles.size();
  if (stress && stress->size() != n) {
    throw Error(fmt::format("{}: {} stress tensors for {} particles; give one per particle (particle_stress) or none",
                            path.string(), stress->size(), n));
  }
  check_ids(path, piece, n);
  const std::size_t m = piece_size(piece, n);
  Vtu vtu;
  begin_piece(vtu, time, nullptr, m, m);
  vtu.open("PointData", fmt::format(" Scalars=\"radius\" Vectors=\"velocity\"{}", stress ? " Tensors=\"stress\"" : ""));
  vtu.array<std::int64_t>("Int64", "id", 1, m, [&](std::size_t p, int) { return id_of(piece, p); });
  vtu.array<double>("Float64", "radius", 1, m, [&](std::size_t p, int) { return particles.radius[p]; });
  vtu.vectors("velocity", particles.velocity, m);
  if (stress) vtu.array<double>("Float64", "stress", 9, m, [&](std::size_t p, int c) { return (*stress)[p][c]; });
  vtu.array<std::int32_t>("Int32", "layer", 1, m, [&](std::size_t p, int) { return particles.layer[p]; });
  vtu.array<std::uint8_t>("UInt8", "frozen", 1, m, [&](std::size_t p, int) { return particles.frozen[p]; });
  vtu.close();
  vtu.open("Points");
  vtu.vectors("Points", particles.position, m);
  vtu.close();
  cells(vtu, m, 1, 1, [](std::size_t c, std::size_t) { return c; });  // VTK_VERTEX
  end_piece(vtu);
  return vtu;
}

Vtu contacts_vtu(const fs::path& path, const Particles& particles, const ContactList& contacts, const Box& box,
                 double time, const VtkPiece& piece) {
  const std::size_t n = particles.size();
  check_ids(path, piece, n);
  const std::size_t m = piece_size(piece, n);
  std::vector<Vec3> xs(particles.position.begin(), particles.position.begin() + static_cast<std::ptrdiff_t>(m));
  std::vector<std::size_t> owner(m);  // the particle (index into `particles`) of each point
  std::iota(owner.begin(), owner.end(), std::size_t{0});
  std::vector<std::uint8_t> image(m, 0);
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
    if (i >= m) continue;  // another piece's pair
    std::int64_t end = j;
    const bool periodic = norm2(contacts.image[k]) > 0.0;
    if (periodic || j >= m) {
      end = static_cast<std::int64_t>(xs.size());
      xs.push_back(particles.position[j] + contacts.image[k]);
      owner.push_back(j);
      image.push_back(periodic ? 1 : 0);
    }
    connectivity.push_back(i);
    connectivity.push_back(end);
    pairs.push_back(k);
  }

  Vtu vtu;
  begin_piece(vtu, time, &box, xs.size(), pairs.size());
  vtu.open("PointData", " Scalars=\"radius\"");
  vtu.array<double>("Float64", "radius", 1, xs.size(), [&](std::size_t q, int) { return particles.radius[owner[q]]; });
  vtu.array<std::int64_t>("Int64", "particle", 1, xs.size(), [&](std::size_t q, int) { return id_of(piece, owner[q]); });
  vtu.array<std::uint8_t>("UInt8", "image", 1, xs.size(), [&](std::size_t q, int) { return image[q]; });
  vtu.close();
  vtu.open("CellData", " Scalars=\"normal_force\" Vectors=\"force\"");
  const std::size_t lines = pairs.size();
  vtu.array<double>("Float64", "normal_force", 1, lines,
                    [&](std::size_t c, int) { return std::abs(dot(contacts.force[pairs[c]], contacts.normal[pairs[c]])); });
  vtu.array<double>("Float64", "force", 3, lines, [&](std::size_t c, int a) { return contacts.force[pairs[c]][a]; });
  vtu.array<double>("Float64", "overlap", 1, lines, [&](std::size_t c, int) { return contacts.overlap[pairs[c]]; });
  vtu.array<std::uint8_t>("UInt8", "periodic", 1, lines,
                          [&](std::size_t c, int) { return norm2(contacts.image[pairs[c]]) > 0.0 ? 1 : 0; });
  vtu.close();
  vtu.open("Points");
  vtu.vectors("Points", xs, xs.size());
  vtu.close();
  cells(vtu, lines, 2, 3, [&](std::size_t c, std::size_t k) { return connectivity[2 * c + k]; });  // VTK_LINE
  end_piece(vtu);
  return vtu;
}

// The .pvtu of pieces laid out as `piece` (an empty one of them).
void write_pvtu(const fs::path& path, const Vtu& piece, const std::vector<std::string>& pieces) {
  const std::vector<ArrayInfo>& layout = piece.layout;
  Buffer out;
  header(out, "PUnstructuredGrid");
  fmt::format_to(std::back_inserter(out), "<PUnstructuredGrid GhostLevel=\"0\">\n");
  for (const char* section : {"PointData", "CellData", "Points"}) {
    bool any = false;
    for (const auto& a : layout) {
      if (a.section != section) continue;
      if (!any) {
        std::string attributes;  // the active scalars, vectors, tensors of the pieces
        for (const auto& [name, text] : piece.attributes)
          if (name == section) attributes = text;
        fmt::format_to(std::back_inserter(out), "<P{}{}>\n", section, attributes);
      }
      any = true;
      fmt::format_to(std::back_inserter(out), "<PDataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\"/>\n", a.type,
                     a.name, a.components);
    }
    if (any) fmt::format_to(std::back_inserter(out), "</P{}>\n", section);
  }
  for (const auto& piece : pieces) fmt::format_to(std::back_inserter(out), "<Piece Source=\"{}\"/>\n", xml_escape(piece));
  fmt::format_to(std::back_inserter(out), "</PUnstructuredGrid>\n</VTKFile>\n");
  commit(path, std::string(out.data(), out.size()));
}

}  // namespace

void write_particles_vtu(const fs::path& path, const Particles& particles, const std::vector<std::array<double, 9>>& stress,
                         double time, const VtkPiece& piece) {
  commit(path, particles_vtu(path, particles, stress.empty() ? nullptr : &stress, time, piece).text());
}

void write_contacts_vtu(const fs::path& path, const Particles& particles, const ContactList& contacts, const Box& box,
                        double time, const VtkPiece& piece) {
  commit(path, contacts_vtu(path, particles, contacts, box, time, piece).text());
}

void write_particles_pvtu(const fs::path& path, const std::vector<std::string>& pieces, bool with_stress) {
  // the arrays of an empty piece: the same as every piece's
  const std::vector<std::array<double, 9>> no_particles;
  write_pvtu(path, particles_vtu(path, Particles{}, with_stress ? &no_particles : nullptr, 0.0, {}), pieces);
}

void write_contacts_pvtu(const fs::path& path, const std::vector<std::string>& pieces) {
  write_pvtu(path, contacts_vtu(path, Particles{}, ContactList{}, Box{}, 0.0, {}), pieces);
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
  commit(path, std::string(out.data(), out.size()));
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

VtkRecorder::VtkRecorder(VtkOptions options, double dt, double volume_per_particle, const Communicator* comm)
    : options_(std::move(options)), comm_(comm && comm->distributed() ? comm : nullptr), dt_(dt),
      volume_per_particle_(volume_per_particle) {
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

namespace {

std::string piece_name(const std::string& base, int rank) { return fmt::format("{}_r{}.vtu", base, rank); }

}  // namespace

template <class Name>
void VtkRecorder::check_pieces(const std::string& failure, Name&& name_of) const {
  // every rank's outcome, on every rank (a rank that failed alone must not leave the others
  // waiting in the next step's exchange)
  const double mine[1] = {failure.empty() ? 0.0 : 1.0};
  const std::vector<double> failed = comm_->all_gather(mine);
  if (!failure.empty()) {
    // only the root prints errors (apps/granwave/main.cpp): another rank says its own here
    if (!comm_->root()) fmt::print(stderr, "granwave: error on rank {}: {}\n", comm_->rank(), failure);
    throw Error(failure);
  }
  for (std::size_t r = 0; r < failed.size(); ++r) {
    if (failed[r] != 0.0) {
      throw Error(fmt::format("{}: rank {} could not write this VTK piece (its message above); check that every rank "
                              "can write --out (a folder all machines share) and that the disk has room",
                              (options_.dir / name_of(static_cast<int>(r))).string(), r));
    }
  }
  on_root(*comm_, [&] {  // a folder that is not shared shows here: the root cannot see the others' pieces
    for (int r = 0; r < comm_->size(); ++r) {
      const fs::path piece = options_.dir / name_of(r);
      std::error_code ec;
      if (!fs::exists(piece, ec)) {
        throw Error(fmt::format("{}: rank {} wrote this VTK piece, but rank 0 does not see it; under mpirun, VTK "
                                "frames need an --out folder that every rank's machine shares",
                                piece.string(), r));
      }
    }
  });
}

void VtkRecorder::write_frame(System& system, const std::string& base, double t) {
  const auto stress = particle_stress(system.particles, system.contacts, volume_per_particle_);
  if (!comm_) {
    write_particles_vtu(options_.dir / (base + ".vtu"), system.particles, stress, t);
    frames_.emplace_back(t, base + ".vtu");
    return;
  }
  const VtkPiece piece{system.owned(), system.global_id};
  std::string failure;
  try {
    const fs::path path = options_.dir / piece_name(base, comm_->rank());
    commit(path, particles_vtu(path, system.particles, &stress, t, piece).text());
  } catch (const Error& e) {
    failure = e.what();
  }
  check_pieces(failure, [&](int r) { return piece_name(base, r); });
  std::vector<std::string> pieces;
  for (int r = 0; r < comm_->size(); ++r) pieces.push_back(piece_name(base, r));
  on_root(*comm_, [&] { write_particles_pvtu(options_.dir / (base + ".pvtu"), pieces, true); });
  frames_.emplace_back(t, base + ".pvtu");
}

void VtkRecorder::write_contacts(System& system, double t) {
  if (!comm_) {
    write_contacts_vtu(options_.dir / "contacts.vtu", system.particles, system.contacts, system.box, t);
    return;
  }
  const VtkPiece piece{system.owned(), system.global_id};
  std::string failure;
  try {
    write_contacts_vtu(options_.dir / piece_name("contacts", comm_->rank()), system.particles, system.contacts, system.box,
                       t, piece);
  } catch (const Error& e) {
    failure = e.what();
  }
  check_pieces(failure, [&](int r) { return piece_name("contacts", r); });
  std::vector<std::string> pieces;
  for (int r = 0; r < comm_->size(); ++r) pieces.push_back(piece_name("contacts", r));
  on_root(*comm_, [&] { write_contacts_pvtu(options_.dir / "contacts.pvtu", pieces); });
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
    collect_contacts_by_global_id(system);
    snapshot = true;
  };
  while (next_ < steps_.size() && steps_[next_] <= step) {
    const std::string base = fmt::format("particles_{:04d}", next_);
    const double t = steps_[next_] * dt_;
    if (steps_[next_] == step) {
      take_snapshot();
      write_frame(system, base, t);
      ++written_;
      frames_changed = true;
    } else {  // written before a resume: by one process (.vtu) or by several ranks (.pvtu)
      std::error_code ec;
      for (const char* ext : {".vtu", ".pvtu"}) {
        if (fs::exists(options_.dir / (base + ext), ec)) {
          frames_.emplace_back(t, base + ext);
          frames_changed = true;
          break;
        }
      }
    }
    ++next_;
  }
  if (contacts_due) {
    if (contacts_step_ == step) {
      take_snapshot();
      write_contacts(system, step * dt_);
    }
    contacts_done_ = true;
  }
  if (frames_changed) {
    if (comm_) on_root(*comm_, [&] { write_pvd(options_.dir / "particles.pvd", frames_); });
    else write_pvd(options_.dir / "particles.pvd", frames_);
  }
  if (snapshot) system.contacts = std::move(previous);
}

}  // namespace granwave
