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

// A migrating particle: global id, position, velocity, force, radius, mass, 1/mass, layer, frozen.
constexpr std::size_t kMigrant = 15;
// A ghost at a rebuild: global id, position, velocity, radius, mass, 1/mass, layer, frozen.
constexpr std::size_t kGhost = 12;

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
  s.ghosts = 0;
}

// Appends particles from records of `stride` doubles (see kMigrant, kGhost).
void append(System& s, const std::vector<double>& records, std::size_t stride) {
  Particles& p = s.particles;
  for (std::size_t r = 0; r + stride <= records.size(); r += stride) {
    const double* q = records.data() + r;
    s.global_id.push_back(static_cast<std::uint32_t>(q[0]));
    p.position.push_back(take(q + 1));
    p.velocity.push_back(take(q + 4));
    const double* rest = q + 7;
    if (stride == kMigrant) {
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
  }
}

void pack(const Particles& p, std::uint32_t global_id, std::size_t i, bool with_force, std::vector<double>& out) {
  out.push_back(static_cast<double>(global_id));
  put(out, p.position[i]);
  put(out, p.velocity[i]);
  if (with_force) put(out, p.force[i]);
  out.insert(out.end(), {p.radius[i], p.mass[i], p.inv_mass[i], static_cast<double>(p.layer[i]),
                         static_cast<double>(p.frozen[i])});
}

void pack(const System& s, std::uint32_t i, bool with_force, std::vector<double>& out) {
  pack(s.particles, s.global_id[i], i, with_force, out);
}

// Reorders the owned particles (no ghosts) by global id.
void sort_by_global_id(System& s) {
  std::vector<std::uint32_t> order(s.particles.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return s.global_id[a] < s.global_id[b]; });
  select(s, order);
}

}  // namespace

SlabDomain::SlabDomain(const Communicator& comm, const System& full) : comm_(comm) {
  const Particles& p = full.particles;
  const int ranks = comm.size();
  total_ = p.size();
  if (ranks > 1 && full.law.has_rolling()) {
    throw Error(fmt::format("mpirun -np {}: the rolling resistance (contact.rolling_stiffness > 0) keeps a spring history "
                            "per contact, which is not carried across ranks yet; run it on one rank (OpenMP threads "
                            "still work), or set contact.rolling_stiffness = 0", ranks));
  }
  if (ranks > 1 && full.law.has_tangential()) {
    throw Error(fmt::format("mpirun -np {}: the tangential contact law (contact.tangential = \"{}\") keeps a spring "
                            "history per contact, which is not carried across ranks yet; run it on one rank "
                            "(OpenMP threads still work), or set contact.tangential = \"none\"",
                            ranks, std::visit([](const auto& t) { return std::string(t.name); }, full.law.tangential)));
  }
  if (ranks > 1 && full.box.periodic[2]) {
    throw Error(fmt::format("mpirun -np {}: packing.boundary_z = \"periodic\" is not decomposed (slabs along z need "
                            "bounded ends); run it on one rank, or use boundary_z = \"frozen_layers\" or \"free\"",
                            ranks));
  }
  if (ranks > 1 && p.has_rotations()) {
    throw Error("slab decomposition: the particles carry a rotational state, which the contact law does not need");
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
  send_velocities_ = full.law.reads_velocities();  // (tangential and rolling parts are refused above)

  local_.box = full.box;
  local_.law = full.law;
  local_.neighbours = NeighbourList(skin);
  std::vector<double> record;
  for (std::size_t i = 0; i < total_; ++i) {
    const double z = p.position[i].z;
    if (z < z_lo_ || z >= z_hi_) continue;
    record.clear();
    pack(p, static_cast<std::uint32_t>(i), i, true, record);
    append(local_, record, kMigrant);
  }
  if (comm.sum(static_cast<long>(local_.particles.size())) != static_cast<long>(total_)) {
    throw Error("slab decomposition: the slabs do not hold every particle once (a particle with a non-finite z?)");
  }
  choose_ghosts();
  local_.rebuild_neighbours();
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
    if (z < z_lo_) pack(s, i, true, out_down_);
    else if (z >= z_hi_) pack(s, i, true, out_up_);
    else keep.push_back(i);
  }
  comm_.exchange(out_down_, out_up_, in_down_, in_up_);
  select(s, keep);
  const std::size_t arrived = (in_down_.size() + in_up_.size()) / kMigrant;
  migrations_ += arrived;
  if (arrived) {
    append(s, in_down_, kMigrant);
    append(s, in_up_, kMigrant);
    sort_by_global_id(s);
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
  for (std::uint32_t i : send_down_) pack(s, i, false, out_down_);
  for (std::uint32_t i : send_up_) pack(s, i, false, out_up_);
  comm_.exchange(out_down_, out_up_, in_down_, in_up_);
  from_down_ = in_down_.size() / kGhost;
  from_up_ = in_up_.size() / kGhost;
  append(s, in_down_, kGhost);
  append(s, in_up_, kGhost);
  s.ghosts = from_down_ + from_up_;
}

void SlabDomain::refresh_ghosts() {
  const Particles& p = local_.particles;
  const std::size_t per = send_velocities_ ? 6 : 3;
  out_down_.clear(), out_up_.clear();
  auto fill = [&](const std::vector<std::uint32_t>& list, std::vector<double>& out) {
    for (std::uint32_t i : list) {
      put(out, p.position[i]);
      if (send_velocities_) put(out, p.velocity[i]);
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
      q.position[first + k] = take(in.data() + per * k);
      if (send_velocities_) q.velocity[first + k] = take(in.data() + per * k + 3);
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
  out_down_.clear(), out_up_.clear();
  for (std::uint32_t i : send_down_) put(out_down_, p.velocity[i]);
  for (std::uint32_t i : send_up_) put(out_up_, p.velocity[i]);
  in_down_.resize(3 * from_down_);
  in_up_.resize(3 * from_up_);
  comm_.exchange_known(out_down_, out_up_, in_down_, in_up_);
  Particles& q = local_.particles;
  const std::size_t owned = local_.owned();
  for (std::size_t k = 0; k < from_down_; ++k) q.velocity[owned + k] = take(in_down_.data() + 3 * k);
  for (std::size_t k = 0; k < from_up_; ++k) q.velocity[owned + from_down_ + k] = take(in_up_.data() + 3 * k);
}

void SlabDomain::rebuild() {
  Particles& p = local_.particles;
  const std::size_t owned = local_.owned();
  for (std::size_t i = 0; i < owned; ++i) p.position[i] = local_.box.wrap(p.position[i]);  // as the 1-process build does
  migrate();
  choose_ghosts();
  local_.cache.block_start.clear();
  local_.rebuild_neighbours();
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
  std::vector<double> mine;
  mine.reserve(10 * local_.owned());
  for (std::size_t i = 0; i < local_.owned(); ++i) {
    mine.push_back(static_cast<double>(local_.global_id[i]));
    put(mine, p.position[i]);
    put(mine, p.velocity[i]);
    put(mine, p.force[i]);
  }
  const std::vector<double> all = comm_.gather(mine);
  State s;
  if (!comm_.root()) return s;
  s.position.resize(total_), s.velocity.resize(total_), s.force.resize(total_);
  for (std::size_t r = 0; r + 10 <= all.size(); r += 10) {
    const auto g = static_cast<std::size_t>(all[r]);
    s.position[g] = take(&all[r + 1]);
    s.velocity[g] = take(&all[r + 4]);
    s.force[g] = take(&all[r + 7]);
  }
  return s;
}

}  // namespace granwave
