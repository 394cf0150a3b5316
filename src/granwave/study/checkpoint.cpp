#include "granwave/study/checkpoint.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <functional>
#include <tuple>

#include "granwave/core/error.hpp"
#include "granwave/core/version.hpp"
#include "granwave/io/atomic_file.hpp"
#include "granwave/io/hdf5_util.hpp"

namespace granwave {

namespace {

// Dataset `name` of shape [rows][3] (rows = n, or any number where n is npos) read straight into
// a vector of Vec3 (no intermediate copy).
constexpr std::size_t kAnyRows = static_cast<std::size_t>(-1);
std::vector<Vec3> read_vec3(const H5::Group& g, const std::string& name, std::size_t n, const std::string& what,
                            const std::string& file) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  std::vector<Vec3> out;
  h5::read_doubles_into(g, name, file, [&](const std::vector<hsize_t>& dims, hsize_t total) {
    const hsize_t rows = dims.empty() ? 0 : dims[0];
    if (total != 3 * rows || (n != kAnyRows && rows != n) || (total != 0 && dims.size() != 2))
      throw Error(fmt::format("{}: dataset '{}' has the wrong size; the file is corrupted", file, what));
    out.resize(static_cast<std::size_t>(rows));
    return out.empty() ? nullptr : &out.data()->x;
  });
  return out;
}

// Dataset `name` of n int32 (non-negative: particle indices) read straight into a vector of
// uint32 of the same bits.
std::vector<std::uint32_t> read_indices(const H5::Group& g, const std::string& name, const std::string& file) {
  static_assert(sizeof(std::uint32_t) == sizeof(std::int32_t));
  std::vector<std::uint32_t> out;
  h5::read_ints_into(g, name, file, [&](const std::vector<hsize_t>& dims, hsize_t total) {
    if (dims.size() != 1) throw Error(fmt::format("{}: dataset 'tangential/{}' has the wrong shape; the file is corrupted", file, name));
    out.resize(static_cast<std::size_t>(total));
    return reinterpret_cast<std::int32_t*>(out.data());
  });
  return out;
}

// One spring of a checkpoint: the pair (first, second) of the neighbour list and its histories.
struct SpringRow {
  std::uint32_t first = 0, second = 0;
  Vec3 history, rolling_history;
};

// The springs a checkpoint keeps, read off a system's neighbour list in (particle, slot) order,
// i.e. sorted by pair: the entries whose tangential or (with rolling resistance) rolling history
// is non-zero. Counted at construction; row(k) then gives them one by one, k = 0, 1, 2, ... (a
// row 0 starts again from the first), so that a file can be written from the list without
// holding a copy of them.
class ListSprings {
 public:
  explicit ListSprings(const System& system)
      : system_(system), tangential_(!system.tangential_history.empty()), rolling_(!system.rolling_history.empty()) {
    if (!tangential_ && !rolling_) return;
    const auto& nl = system.neighbours;
    for (std::uint32_t a = 0; a < nl.counts().size(); ++a)
      for (std::uint32_t s = 0; s < nl.count(a); ++s) size_ += kept(s * nl.stride() + a) ? 1 : 0;
  }
  std::size_t size() const { return size_; }
  bool rolling() const { return rolling_; }
  SpringRow row(std::size_t k) {
    const auto& nl = system_.neighbours;
    if (k == 0) a_ = 0, slot_ = 0, next_ = 0;
    if (k != next_ || k >= size_) throw Error(fmt::format("internal: spring {} read out of order (next: {})", k, next_));
    for (;; ++slot_) {
      while (slot_ >= nl.count(a_)) ++a_, slot_ = 0;
      const std::size_t e = slot_ * nl.stride() + a_;
      if (!kept(e)) continue;
      ++next_;
      SpringRow r{a_, nl.indices()[e], tangential_ ? system_.tangential_history[e] : Vec3{},
                  rolling_ ? system_.rolling_history[e] : Vec3{}};
      ++slot_;
      return r;
    }
  }

 private:
  bool kept(std::size_t e) const {
    return !is_positive_zero(tangential_ ? system_.tangential_history[e] : Vec3{}) ||
           !is_positive_zero(rolling_ ? system_.rolling_history[e] : Vec3{});
  }
  const System& system_;
  bool tangential_, rolling_;
  std::size_t size_ = 0;
  std::uint32_t a_ = 0, slot_ = 0;
  std::size_t next_ = 0;
};

}  // namespace

void restore_checkpoint(Checkpoint&& c, System& system, const std::string& origin) {
  auto& p = system.particles;
  if (c.position.size() != p.size()) {
    throw Error(fmt::format("{}: holds {} particles but the packing has {}; it belongs to another run", origin,
                            c.position.size(), p.size()));
  }
  if (p.has_rotations() && (c.angular_velocity.size() != p.size() || c.torque.size() != p.size())) {
    throw Error(fmt::format("{}: holds no rotational state but this run's contact law needs it; it belongs to "
                            "another run", origin));
  }
  p.position = std::move(c.position);
  p.velocity = std::move(c.velocity);
  if (p.has_rotations()) p.angular_velocity = std::move(c.angular_velocity);
  const bool tangential = system.law.has_tangential(), rolling = system.law.has_rolling();
  if (rolling && c.rolling_history.size() != c.first.size()) {
    throw Error(fmt::format("{}: holds no rolling spring histories but this run's contact law has rolling resistance; it "
                            "belongs to another run", origin));
  }
  system.neighbours.build(p, system.box);
  if (tangential) system.tangential_history.assign(system.neighbours.entries(), Vec3{});
  if (rolling) system.rolling_history.assign(system.neighbours.entries(), Vec3{});
  if (tangential || rolling) {
    const auto& nl = system.neighbours;
    // c.first/c.second are in (a, slot) order, i.e. sorted by (a, b)
    std::size_t k = 0;
    for (std::uint32_t a = 0; a < nl.counts().size(); ++a)
      for (std::uint32_t s = 0; s < nl.count(a); ++s) {
        const std::uint32_t b = nl.indices()[s * nl.stride() + a];
        while (k < c.first.size() && std::tie(c.first[k], c.second[k]) < std::tie(a, b)) ++k;
        if (k < c.first.size() && c.first[k] == a && c.second[k] == b) {
          if (tangential) system.tangential_history[s * nl.stride() + a] = c.history[k];
          if (rolling) system.rolling_history[s * nl.stride() + a] = c.rolling_history[k];
        }
      }
  }
  // The forces of the last step as they were (recomputing them would advance the histories).
  p.force = std::move(c.force);
  if (p.has_rotations()) p.torque = std::move(c.torque);
}

namespace {

// The common writer: particle arrays given as pointers to n Vec3 each (3 contiguous doubles).
struct StateView {
  std::size_t n;
  const Vec3 *position, *velocity, *angular_velocity, *force, *torque;
};

void write_vec3(H5::Group& g, const std::string& name, const Vec3* data, hsize_t n) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  h5::write(g, name, n ? &data->x : nullptr, static_cast<std::size_t>(3 * n), {n, 3});
}

// The springs of a checkpoint as rows k = 0 .. count - 1 (sorted by pair), given one by one in
// order by row(k) (k = 0 starts again): read off the neighbour list (ListSprings) or from a
// Checkpoint's arrays.
struct SpringRows {
  std::size_t count = 0;
  bool rolling = false;
  std::function<SpringRow(std::size_t)> row;
};

void write_springs(H5::Group& t, const SpringRows& springs) {
  const hsize_t m = springs.count;
  auto ends = [&](bool second) {
    return [&springs, second](hsize_t first, hsize_t count, std::int32_t* out) {
      for (hsize_t k = 0; k < count; ++k) {
        const SpringRow r = springs.row(static_cast<std::size_t>(first + k));
        out[k] = static_cast<std::int32_t>(second ? r.second : r.first);
      }
    };
  };
  auto histories = [&](bool rolling) {
    return [&springs, rolling](hsize_t first, hsize_t count, double* out) {
      for (hsize_t k = 0; k < count; ++k) {
        const SpringRow r = springs.row(static_cast<std::size_t>(first + k));
        const Vec3& h = rolling ? r.rolling_history : r.history;
        out[3 * k] = h.x, out[3 * k + 1] = h.y, out[3 * k + 2] = h.z;
      }
    };
  };
  h5::write_rows(t, "first", {m}, std::function<void(hsize_t, hsize_t, std::int32_t*)>(ends(false)));
  h5::write_rows(t, "second", {m}, std::function<void(hsize_t, hsize_t, std::int32_t*)>(ends(true)));
  h5::write_rows(t, "history", {m, 3}, std::function<void(hsize_t, hsize_t, double*)>(histories(false)));
  if (springs.rolling)
    h5::write_rows(t, "rolling_history", {m, 3}, std::function<void(hsize_t, hsize_t, double*)>(histories(true)));
}

// The common writer (h5::write_file_atomically: written to disk as it is made); the springs go into
// it chunk by chunk, never gathered whole.
void write_checkpoint_file(const std::filesystem::path& path, const StateView& s, const SpringRows& springs,
                           const Recording& rec, std::int64_t step, const std::string& config_toml,
                           const std::string& packing_file) {
  h5::write_file_atomically(path, "granwave-checkpoint", [&](H5::H5File& file) {
    h5::attribute(file, "config", config_toml);
    h5::attribute(file, "packing_file", packing_file);
    h5::attribute(file, "step", step);
    write_vec3(file, "position", s.position, s.n);
    write_vec3(file, "velocity", s.velocity, s.n);
    // rotational state: n rows, or 0 rows for a run without rotations
    write_vec3(file, "angular_velocity", s.angular_velocity, s.angular_velocity ? s.n : 0);
    write_vec3(file, "force", s.force, s.n);
    write_vec3(file, "torque", s.torque, s.torque ? s.n : 0);
    {
      H5::Group t = file.createGroup("tangential");
      write_springs(t, springs);
    }
    H5::Group r = file.createGroup("recording");
    const hsize_t nt = rec.samples(), nl = static_cast<hsize_t>(rec.layers);
    h5::attribute(r, "layers", static_cast<std::int64_t>(rec.layers));
    h5::write(r, "time", rec.time, {nt});
    h5::write(r, "stress", rec.stress, {nt, nl, 9});
    h5::write(r, "layer_velocity", rec.layer_velocity, {nt, nl, 3});
    h5::write(r, "kinetic", rec.kinetic, {nt});
    h5::write(r, "elastic", rec.elastic, {nt});
    h5::write(r, "contacts", rec.contacts, {nt, nl});
    if (!rec.layer_spin.empty()) h5::write(r, "layer_spin", rec.layer_spin, {nt, nl, 3});
  });
}

}  // namespace

void save_checkpoint(const std::filesystem::path& path, const Checkpoint& c) {
  write_checkpoint_file(path,
                        {c.position.size(), c.position.data(), c.velocity.data(),
                         c.angular_velocity.empty() ? nullptr : c.angular_velocity.data(), c.force.data(),
                         c.torque.empty() ? nullptr : c.torque.data()},
                        SpringRows{c.history.size(), !c.rolling_history.empty(),
                                   [&c](std::size_t k) {
                                     return SpringRow{c.first[k], c.second[k], c.history[k],
                                                      c.rolling_history.empty() ? Vec3{} : c.rolling_history[k]};
                                   }},
                        c.recording, c.step, c.config_toml, c.packing_file);
}

void save_checkpoint(const std::filesystem::path& path, const System& system, const Recording& recording,
                     std::int64_t step, const std::string& config_toml, const std::string& packing_file) {
  // Straight from the system: the particle arrays as they are, the springs off the neighbour list.
  ListSprings springs(system);
  const auto& p = system.particles;
  write_checkpoint_file(path,
                        {p.size(), p.position.data(), p.velocity.data(),
                         p.has_rotations() ? p.angular_velocity.data() : nullptr, p.force.data(),
                         p.has_rotations() ? p.torque.data() : nullptr},
                        SpringRows{springs.size(), springs.rolling(), [&springs](std::size_t k) { return springs.row(k); }},
                        recording, step, config_toml, packing_file);
}

Checkpoint load_checkpoint(const std::filesystem::path& path) {
  const std::string name = path.string();
  H5::H5File file = h5::open_checked(name, "granwave-checkpoint");
  Checkpoint c;
  try {
    c.config_toml = h5::read_string_attribute(file, "config", name);
    c.packing_file = h5::read_string_attribute(file, "packing_file", name);
    c.step = h5::read_int_attribute(file, "step", name);
    c.position = read_vec3(file, "position", kAnyRows, "position", name);
    const std::size_t n = c.position.size();
    c.velocity = read_vec3(file, "velocity", n, "velocity", name);
    // rotational state: n rows, or 0 rows for a run without rotations
    auto rotational = [&](const char* what) {
      std::vector<Vec3> v = read_vec3(file, what, kAnyRows, what, name);
      if (!v.empty() && v.size() != n) throw Error(fmt::format("{}: dataset '{}' has the wrong size; the file is corrupted", name, what));
      return v;
    };
    c.angular_velocity = rotational("angular_velocity");
    c.force = read_vec3(file, "force", n, "force", name);
    c.torque = rotational("torque");
    H5::Group t = file.openGroup("tangential");
    c.first = read_indices(t, "first", name);
    c.second = read_indices(t, "second", name);
    c.history = read_vec3(t, "history", c.first.size(), "tangential/history", name);
    if (t.nameExists("rolling_history"))
      c.rolling_history = read_vec3(t, "rolling_history", c.first.size(), "tangential/rolling_history", name);
    H5::Group r = file.openGroup("recording");
    auto& rec = c.recording;
    rec.layers = static_cast<int>(h5::read_int_attribute(r, "layers", name));
    rec.time = h5::read_doubles(r, "time", name).data;
    rec.stress = h5::read_doubles(r, "stress", name).data;
    rec.layer_velocity = h5::read_doubles(r, "layer_velocity", name).data;
    rec.kinetic = h5::read_doubles(r, "kinetic", name).data;
    rec.elastic = h5::read_doubles(r, "elastic", name).data;
    rec.contacts = h5::read_doubles(r, "contacts", name).data;
    if (r.nameExists("layer_spin")) rec.layer_spin = h5::read_doubles(r, "layer_spin", name).data;
    const std::size_t nt = rec.time.size(), nl = static_cast<std::size_t>(rec.layers);
    if (rec.stress.size() != nt * nl * 9 || rec.layer_velocity.size() != nt * nl * 3 || rec.kinetic.size() != nt ||
        rec.elastic.size() != nt || rec.contacts.size() != nt * nl || c.second.size() != c.first.size() ||
        (!rec.layer_spin.empty() && rec.layer_spin.size() != nt * nl * 3)) {
      throw Error(fmt::format("{}: the recorded arrays disagree in size; the file is corrupted", name));
    }
  } catch (const H5::Exception& e) {
    throw Error(fmt::format("{}: reading the checkpoint failed ({}); the file is truncated or corrupted", name, e.getDetailMsg()));
  }
  return c;
}

}  // namespace granwave
