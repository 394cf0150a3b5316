#include "granwave/parallel/slab_domain.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numeric>

#include "granwave/core/error.hpp"
#include "granwave/engine/integrator.hpp"

namespace granwave {

namespace {

// A migrating particle: global id, position, velocity, force, radius, mass, 1/mass, layer, frozen
// (15 doubles), then with rotations its spin, torque and 1/inertia (7 more).
constexpr std::size_t kMigrant = 15, kMigrantSpin = 7;
// A ghost at a rebuild: global id, position, velocity, radius, mass, 1/mass, layer, frozen (12
// doubles), then with rotations its spin (3 more).
constexpr std::size_t kGhost = 12, kGhostSpin = 3;
// A pair's spring histories: global ids of the owner and its neighbour, tangential, rolling.
constexpr std::size_t kHistory = 8;

void put(std::vector<double>& out, const Vec3& v) { out.insert(out.end(), {v.x, v.y, v.z}); }
Vec3 take(const double* in) { return {in[0], in[1], in[2]}; }

// Rearranges the owned particles (no ghosts) to order[0], order[1], ... (a subset, or a
// permutation) and drops the ghosts.
void select(System& s, const std::vector<std::uint32_t>& order) {
  auto pick = [&](auto& v) {
    auto copy = v;
    v.resize(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) v[k] = copy[order[k]];
  };
  Particles& p = s.particles;
  pick(p.position), pick(p.velocity), pick(p.force), pick(p.radius), pick(p.mass);
  pick(p.inv_mass), pick(p.layer), pick(p.frozen), pick(s.global_id);
  if (!p.inv_inertia.empty()) pick(p.angular_velocity), pick(p.torque), pick(p.inv_inertia);
  s.ghosts = 0;
}

// What a record of a particle holds.
struct RecordLayout {
  bool migrant = false;    // force (and torque, 1/inertia), as a migrant: else a ghost's
  bool rotations = false;  // spin (and, as a migrant, torque and 1/inertia)
  std::size_t stride() const {
    return migrant ? kMigrant + (rotations ? kMigrantSpin : 0) : kGhost + (rotations ? kGhostSpin : 0);
  }
};

// Appends particles from records of that layout.
void append(System& s, const std::vector<double>& records, RecordLayout layout) {
  Particles& p = s.particles;
  const std::size_t stride = layout.stride();
  for (std::size_t r = 0; r + stride <= records.size(); r += stride) {
    const double* q = records.data() + r;
    s.global_id.push_back(static_cast<std::uint32_t>(q[0]));
    p.position.push_back(take(q + 1));
    p.velocity.push_back(take(q + 4));
    const double* rest = q + 7;
    if (layout.migrant) {
      p.force.push_back(take(q + 7));
      rest = q + 10;
    } else {
      p.force.push_back({});
    }
    p.radius.push_back(rest[0]);
    p.mass.push_back(rest[1]);
    p.inv_mass.push_back(rest[2]);
    p.layer.push_back(static_cast<std::int32_t>(rest[3]));
    p.frozen.push_back(static_cast<std::uint8_t>(rest[4]));
    if (!layout.rotations) continue;
    const double* spin = rest + 5;
    p.angular_velocity.push_back(take(spin));
    p.torque.push_back(layout.migrant ? take(spin + 3) : Vec3{});
    p.inv_inertia.push_back(layout.migrant ? spin[6] : 0.0);  // (a ghost is not integrated)
  }
}

void pack(const Particles& p, std::uint32_t global_id, std::size_t i, RecordLayout layout, std::vector<double>& out) {
  out.push_back(static_cast<double>(global_id));
  put(out, p.position[i]);
  put(out, p.velocity[i]);
  if (layout.migrant) put(out, p.force[i]);
  out.insert(out.end(), {p.radius[i], p.mass[i], p.inv_mass[i], static_cast<double>(p.layer[i]),
                         static_cast<double>(p.frozen[i])});
  if (!layout.rotations) return;
  put(out, p.angular_velocity[i]);
  if (layout.migrant) {
    put(out, p.torque[i]);
    out.push_back(p.inv_inertia[i]);
  }
}

void pack(const System& s, std::uint32_t i, RecordLayout layout, std::vector<double>& out) {
  pack(s.particles, s.global_id[i], i, layout, out);
}

// Reorders the owned particles (no ghosts) by global id.
void sort_by_global_id(System& s) {
  std::vector<std::uint32_t> order(s.particles.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return s.global_id[a] < s.global_id[b]; });
  select(s, order);
}

// The spring histories of the pairs `s` lists that are not exactly zero, as records (kHistory
// doubles each: global ids of the owner and its neighbour, then the tangential and rolling
// springs), each into the buffer `destination(row, neighbour)` names (nullptr: dropped). gid:
// the global ids (nullptr: the indices are).
template <class Destination>
void list_histories(const System& s, const std::uint32_t* gid, Destination&& destination) {
  const bool tangential = s.law.has_tangential(), rolling = s.law.has_rolling();
  const NeighbourList& nl = s.neighbours;
  const std::size_t entries = nl.entries();
  if ((tangential && s.tangential_history.size() != entries) || (rolling && s.rolling_history.size() != entries)) return;
  for (std::uint32_t a = 0; a < nl.rows(); ++a)
    for (std::uint32_t k = 0; k < nl.count(a); ++k) {
      const std::size_t e = k * nl.stride() + a;
      const std::uint32_t b = nl.indices()[e];
      std::vector<double>* out = destination(a, b);
      if (!out) continue;
      const Vec3 t = tangential ? s.tangential_history[e] : Vec3{}, r = rolling ? s.rolling_history[e] : Vec3{};
      if (is_positive_zero(t) && is_positive_zero(r)) continue;
      out->insert(out->end(), {static_cast<double>(gid ? gid[a] : a), static_cast<double>(gid ? gid[b] : b)});
      put(*out, t);
      put(*out, r);
    }
}

// Sorts history records by (owner, neighbour).
std::vector<std::uint32_t> sorted_records(const std::vector<double>& records) {
  std::vector<std::uint32_t> order(records.size() / kHistory);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) {
    const double* a = &records[kHistory * x];
    const double* b = &records[kHistory * y];
    return std::tie(a[0], a[1]) < std::tie(b[0], b[1]);
  });
  return order;
}

// Puts the histories of `records` back into the lists of s (built afresh, histories zero), by
// global ids: a pair listed before keeps its springs, as in one process (NeighbourList carries
// them by index there).
void restore_histories(System& s, const std::vector<double>& records) {
  const bool tangential = s.law.has_tangential(), rolling = s.law.has_rolling();
  if (!tangential && !rolling) return;
  const std::vector<std::uint32_t> order = sorted_records(records);
  const NeighbourList& nl = s.neighbours;
  std::size_t k = 0;
  // owned rows are in global-id order, and each row's neighbours too: one merge
  for (std::uint32_t a = 0; a < nl.rows(); ++a)
    for (std::uint32_t slot = 0; slot < nl.count(a); ++slot) {
      const std::size_t e = slot * nl.stride() + a;
      const double ga = s.global_id[a], gb = s.global_id[nl.indices()[e]];
      auto at = [&](std::size_t m) { return &records[kHistory * order[m]]; };
      while (k < order.size() && std::tie(at(k)[0], at(k)[1]) < std::tie(ga, gb)) ++k;
      if (k < order.size() && at(k)[0] == ga && at(k)[1] == gb) {
        if (tangential) s.tangential_history[e] = take(at(k) + 2);
        if (rolling) s.rolling_history[e] = take(at(k) + 5);
      }
    }
}

}  // namespace

SlabDomain::SlabDomain(const Communicator& comm, const System& full) : comm_(comm) {
  const Particles& p = full.particles;
  const int ranks = comm.size();
  total_ = p.size();
  if (ranks > 1 && full.box.periodic[2]) {
    throw Error(fmt::format("mpirun -np {}: packing.boundary_z = \"periodic\" is not decomposed (slabs along z need "
                            "bounded ends); run it on one rank, or use boundary_z = \"frozen_layers\" or \"free\"",
                            ranks));
  }
  // Layers: mean z of each lattice layer label, shared out in contiguous runs.
  const auto [lmin_it, lmax_it] = std::minmax_element(p.layer.begin(), p.layer.end());
  const int lmin = total_ ? *lmin_it : 0, lmax = total_ ? *lmax_it : 0;
  const int labels = lmax - lmin + 1;
  std::vector<double> zsum(static_cast<std::size_t>(labels), 0.0);
  std::vector<long> count(static_cast<std::size_t>(labels), 0);
  std::vector<double> zmin(static_cast<std::size_t>(labels), HUGE_VAL), zmax(static_cast<std::size_t>(labels), -HUGE_VAL);
  for (std::size_t i = 0; i < total_; ++i) {
    const std::size_t label = static_cast<std::size_t>(p.layer[i] - lmin);
    zsum[label] += p.position[i].z, ++count[label];
    zmin[label] = std::min(zmin[label], p.position[i].z), zmax[label] = std::max(zmax[label], p.position[i].z);
  }
  if (labels < 2 * ranks) {
    throw Error(fmt::format("mpirun -np {}: the packing has {} layers (boundary layers included) and each rank needs at "
                            "least 2; use at most {} ranks",
                            ranks, labels, std::max(1, labels / 2)));
  }
  std::vector<double> bounds(static_cast<std::size_t>(ranks) + 1);
  bounds.front() = -std::numeric_limits<double>::infinity();
  bounds.back() = std::numeric_limits<double>::infinity();
  auto mean_z = [&](int label) {
    if (count[label] == 0) throw Error(fmt::format("slab decomposition: layer {} holds no particle", label + lmin));
    return zsum[label] / count[label];
  };
  for (int r = 1; r < ranks; ++r) {
    const int first = static_cast<int>(static_cast<long>(r) * labels / ranks);
    // midway between the two layers' centres where that parts them (each layer on one rank, so
    // the per-layer sums stay those of one process: the slabs of a random packing, whose centres
    // spread over the slab); else midway between their mean heights
    const double below = zmax[first - 1], above = zmin[first];
    bounds[r] = below < above ? 0.5 * (below + above) : 0.5 * (mean_z(first - 1) + mean_z(first));
  }
  const double max_radius = total_ ? *std::max_element(p.radius.begin(), p.radius.end()) : 0.0;
  const double skin = full.neighbours.skin();
  uniform_radius_ = full.neighbours.uniform_radius();
  reach_ = 2.0 * max_radius + skin;
  for (int r = 1; r + 1 < ranks; ++r) {
    if (bounds[r + 1] - bounds[r] <= reach_ + skin) {
      throw Error(fmt::format("mpirun -np {}: the slab of rank {} is {:.4g} m thick, not more than the contact reach "
                              "{:.4g} m (2 x largest radius + 2 x skin); use fewer ranks",
                              ranks, r, bounds[r + 1] - bounds[r], reach_ + skin));
    }
  }
  z_lo_ = bounds[comm.rank()];
  z_hi_ = bounds[comm.rank() + 1];
  send_velocities_ = full.law.reads_velocities();
  rotations_ = p.has_rotations() && total_ > 0;
  send_spins_ = rotations_ && full.law.makes_torques();

  local_.box = full.box;
  local_.law = full.law;
  local_.neighbours = NeighbourList(skin);
  std::vector<double> record;
  auto mine = [&](std::size_t i) { return p.position[i].z >= z_lo_ && p.position[i].z < z_hi_; };
  for (std::size_t i = 0; i < total_; ++i) {
    if (!mine(i)) continue;
    record.clear();
    pack(p, static_cast<std::uint32_t>(i), i, RecordLayout{true, rotations_}, record);
    append(local_, record, RecordLayout{true, rotations_});
  }
  if (comm.sum(static_cast<long>(local_.particles.size())) != static_cast<long>(total_)) {
    throw Error("slab decomposition: the slabs do not hold every particle once (a particle with a non-finite z?)");
  }
  // the springs of the whole system's pairs (a resumed run's), for this slab's rows
  histories_.clear();
  list_histories(full, nullptr, [&](std::uint32_t i, std::uint32_t) { return mine(i) ? &histories_ : nullptr; });
  choose_ghosts();
  rebuild_lists();
}

void SlabDomain::rebuild_lists() {
  local_.rebuild_neighbours();
  // a kernel may take a shortcut for equal radii (the effective radius r / 2): only where the
  // whole packing has them, as in one process, not where this slab and its ghosts happen to
  if (!uniform_radius_) local_.neighbours.forget_uniform_radius();
  restore_histories(local_, histories_);
  std::vector<double>().swap(histories_);  // (64 B a spring: not kept between rebuilds)
}

void SlabDomain::migrate() {
  System& s = local_;
  Particles& p = s.particles;
  const std::size_t owned = s.owned();
  std::vector<std::uint32_t> keep;
  keep.reserve(owned);
  out_down_.clear(), out_up_.clear();
  for (std::uint32_t i = 0; i < owned; ++i) {
    const double z = p.position[i].z;
    if (z < z_lo_) pack(s, i, RecordLayout{true, rotations_}, out_down_);
    else if (z >= z_hi_) pack(s, i, RecordLayout{true, rotations_}, out_up_);
    else keep.push_back(i);
  }
  // the spring histories of the owned rows: kept, or sent along with their particle
  histories_.clear();
  std::vector<double> histories_down, histories_up;
  list_histories(s, s.global_id.data(), [&](std::uint32_t i, std::uint32_t) {
    const double z = p.position[i].z;
    return z < z_lo_ ? &histories_down : z >= z_hi_ ? &histories_up : &histories_;
  });
  comm_.exchange(out_down_, out_up_, in_down_, in_up_);
  select(s, keep);
  const std::size_t arrived = (in_down_.size() + in_up_.size()) / RecordLayout{true, rotations_}.stride();
  migrations_ += arrived;
  if (arrived) {
    append(s, in_down_, RecordLayout{true, rotations_});
    append(s, in_up_, RecordLayout{true, rotations_});
    sort_by_global_id(s);
  }
  if (local_.law.has_tangential() || local_.law.has_rolling()) {
    comm_.exchange(histories_down, histories_up, in_down_, in_up_);
    spring_migrations_ += (in_down_.size() + in_up_.size()) / kHistory;
    histories_.insert(histories_.end(), in_down_.begin(), in_down_.end());
    histories_.insert(histories_.end(), in_up_.begin(), in_up_.end());
  }
}

void SlabDomain::choose_ghosts() {
  System& s = local_;
  const Particles& p = s.particles;
  const std::size_t owned = s.owned();
  send_down_.clear(), send_up_.clear();
  const bool below = comm_.rank() > 0, above = comm_.rank() + 1 < comm_.size();
  for (std::uint32_t i = 0; i < owned; ++i) {
    const double z = p.position[i].z;
    if (below && z < z_lo_ + reach_) send_down_.push_back(i);
    if (above && z >= z_hi_ - reach_) send_up_.push_back(i);
  }
  out_down_.clear(), out_up_.clear();
  for (std::uint32_t i : send_down_) pack(s, i, RecordLayout{false, rotations_}, out_down_);
  for (std::uint32_t i : send_up_) pack(s, i, RecordLayout{false, rotations_}, out_up_);
  comm_.exchange(out_down_, out_up_, in_down_, in_up_);
  from_down_ = in_down_.size() / RecordLayout{false, rotations_}.stride();
  from_up_ = in_up_.size() / RecordLayout{false, rotations_}.stride();
  append(s, in_down_, RecordLayout{false, rotations_});
  append(s, in_up_, RecordLayout{false, rotations_});
  s.ghosts = from_down_ + from_up_;
}

void SlabDomain::refresh_ghosts() {
  const Particles& p = local_.particles;
  const std::size_t per = 3 + (send_velocities_ ? 3 : 0) + (send_spins_ ? 3 : 0);
  out_down_.clear(), out_up_.clear();
  auto fill = [&](const std::vector<std::uint32_t>& list, std::vector<double>& out) {
    for (std::uint32_t i : list) {
      put(out, p.position[i]);
      if (send_velocities_) put(out, p.velocity[i]);
      if (send_spins_) put(out, p.angular_velocity[i]);
    }
  };
  fill(send_down_, out_down_);
  fill(send_up_, out_up_);
  in_down_.resize(per * from_down_);  // the sizes are fixed between rebuilds (capacity kept: no allocation)
  in_up_.resize(per * from_up_);
  comm_.exchange_known(out_down_, out_up_, in_down_, in_up_);
  Particles& q = local_.particles;
  auto store = [&](const std::vector<double>& in, std::size_t first) {
    for (std::size_t k = 0; k * per < in.size(); ++k) {
      const double* r = in.data() + per * k;
      q.position[first + k] = take(r);
      if (send_velocities_) q.velocity[first + k] = take(r + 3);
      if (send_spins_) q.angular_velocity[first + k] = take(r + (send_velocities_ ? 6 : 3));
    }
  };
  const std::size_t owned = local_.owned();
  store(in_down_, owned);
  store(in_up_, owned + from_down_);
  // the drift wrote the owned part of the lane copy (if there is one)
  if (local_.cache.lanes.fits(q.size())) {
    local_.cache.lanes.copy(q.position, owned, q.size());
    local_.cache.lanes.current = true;
  }
}

void SlabDomain::share_ghost_velocities() {
  const Particles& p = local_.particles;
  const std::size_t per = send_spins_ ? 6 : 3;
  out_down_.clear(), out_up_.clear();
  auto fill = [&](const std::vector<std::uint32_t>& list, std::vector<double>& out) {
    for (std::uint32_t i : list) {
      put(out, p.velocity[i]);
      if (send_spins_) put(out, p.angular_velocity[i]);
    }
  };
  fill(send_down_, out_down_);
  fill(send_up_, out_up_);
  in_down_.resize(per * from_down_);
  in_up_.resize(per * from_up_);
  comm_.exchange_known(out_down_, out_up_, in_down_, in_up_);
  Particles& q = local_.particles;
  auto store = [&](const std::vector<double>& in, std::size_t first) {
    for (std::size_t k = 0; k * per < in.size(); ++k) {
      q.velocity[first + k] = take(in.data() + per * k);
      if (send_spins_) q.angular_velocity[first + k] = take(in.data() + per * k + 3);
    }
  };
  const std::size_t owned = local_.owned();
  store(in_down_, owned);
  store(in_up_, owned + from_down_);
  share_ghost_springs();
}

void SlabDomain::share_ghost_springs() {
  System& s = local_;
  s.ghost_springs.clear();
  if (!s.law.has_tangential() && !s.law.has_rolling()) return;
  // the non-zero springs of the owned rows' pairs with a ghost of a higher id (the contact
  // snapshot of the ghost's rank sees them from the ghost's end), to the rank the ghost came from
  const std::size_t owned = s.owned();
  out_down_.clear(), out_up_.clear();
  list_histories(s, s.global_id.data(), [&](std::uint32_t a, std::uint32_t b) -> std::vector<double>* {
    if (b < owned || s.global_id[b] < s.global_id[a]) return nullptr;
    return b < owned + from_down_ ? &out_down_ : &out_up_;
  });
  comm_.exchange(out_down_, out_up_, in_down_, in_up_);
  for (const std::vector<double>* in : {&in_down_, &in_up_})
    for (std::size_t k = 0; k + kHistory <= in->size(); k += kHistory) {
      const double* q = in->data() + k;
      s.ghost_springs.push_back({static_cast<std::uint32_t>(q[0]), static_cast<std::uint32_t>(q[1]), take(q + 2), take(q + 5)});
    }
  std::sort(s.ghost_springs.begin(), s.ghost_springs.end(), [](const System::GhostSpring& x, const System::GhostSpring& y) {
    return std::pair(x.owner, x.neighbour) < std::pair(y.owner, y.neighbour);
  });
}

void SlabDomain::rebuild() {
  Particles& p = local_.particles;
  const std::size_t owned = local_.owned();
  for (std::size_t i = 0; i < owned; ++i) p.position[i] = local_.box.wrap(p.position[i]);  // as the 1-process build does
  migrate();
  choose_ghosts();
  local_.cache.block_start.clear();
  rebuild_lists();
}

bool SlabDomain::step(double dt, ForceSample* sample, bool stop, bool next_step_follows) {
  DriftReport drift = open_step(local_, dt);
  // the maxima over all ranks: the same rebuild decisions as one process
  double flags[3] = {drift.max_speed2, (drift.outside || drift.unlisted) ? 1.0 : 0.0, stop ? 1.0 : 0.0};
  comm_.max(flags);
  drift.max_speed2 = flags[0];
  drift.outside = flags[1] > 0.0;
  drift.unlisted = false;
  if (needs_rebuild(local_, drift, dt)) rebuild();
  else refresh_ghosts();
  const bool stopping = flags[2] > 0.0;
  close_step(local_, dt, sample, next_step_follows && !stopping);
  return stopping;
}

void SlabDomain::layer_sums(const ForceSample& forces, int layers, LayerSums& out) const {
  out.fill(local_, forces, layers);
  comm_.sum(out.values);
}

SlabDomain::State SlabDomain::gather() const {
  const Particles& p = local_.particles;
  const std::size_t per = 10 + (rotations_ ? 6 : 0);
  std::vector<double> mine;
  mine.reserve(per * local_.owned());
  for (std::size_t i = 0; i < local_.owned(); ++i) {
    mine.push_back(static_cast<double>(local_.global_id[i]));
    put(mine, p.position[i]);
    put(mine, p.velocity[i]);
    put(mine, p.force[i]);
    if (rotations_) {
      put(mine, p.angular_velocity[i]);
      put(mine, p.torque[i]);
    }
  }
  const std::vector<double> all = comm_.gather(mine);
  std::vector<double> springs;
  list_histories(local_, local_.global_id.data(), [&](std::uint32_t, std::uint32_t) { return &springs; });
  const std::vector<double> all_springs = comm_.gather(springs);
  State s;
  if (!comm_.root()) return s;
  s.position.resize(total_), s.velocity.resize(total_), s.force.resize(total_);
  if (rotations_) s.angular_velocity.resize(total_), s.torque.resize(total_);
  for (std::size_t r = 0; r + per <= all.size(); r += per) {
    const auto g = static_cast<std::size_t>(all[r]);
    s.position[g] = take(&all[r + 1]);
    s.velocity[g] = take(&all[r + 4]);
    s.force[g] = take(&all[r + 7]);
    if (rotations_) {
      s.angular_velocity[g] = take(&all[r + 10]);
      s.torque[g] = take(&all[r + 13]);
    }
  }
  // the springs in (owner, neighbour) order, as one process lists them
  const bool rolling = local_.law.has_rolling();
  for (const std::uint32_t k : sorted_records(all_springs)) {
    const double* q = &all_springs[kHistory * k];
    s.first.push_back(static_cast<std::uint32_t>(q[0]));
    s.second.push_back(static_cast<std::uint32_t>(q[1]));
    s.history.push_back(take(q + 2));
    if (rolling) s.rolling_history.push_back(take(q + 5));
  }
  return s;
}

}  // namespace granwave
