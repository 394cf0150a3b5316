// The force pass: chooses the kernel for the law (kernels.hpp), prepares the work blocks and
// histories, adds a sampling pass's tallies up per layer, and keeps the velocity-Verlet kicks
// that a kernel cannot fuse.
#include "granwave/engine/force_pass.hpp"

#include <algorithm>
#include <numeric>
#include <cmath>
#include <type_traits>
#include <variant>

#include "granwave/core/error.hpp"
#include "granwave/core/sphere.hpp"
#include "granwave/engine/force_blocks.hpp"
#include "granwave/engine/kernels.hpp"

namespace granwave {

namespace {

using namespace force_detail;

// The normal parts with a hand-vectorised kernel of their own (kernel_linear_spring.cpp).
template <class Normal>
constexpr bool kHandVectorised = std::is_same_v<Normal, LinearSpring> || std::is_same_v<Normal, HertzSpring>;

// A law that the normal-spring kernel runs: such a normal part alone (the reference law,
// frictionless undamped Hertz). Every other law, a new normal part alone included, runs on the
// generic kernel (compiled for its combination of parts).
bool has_spring_kernel(const ContactLaw& law) {
  return law.is_normal_spring_only() &&
         std::visit([](const auto& normal) { return kHandVectorised<std::decay_t<decltype(normal)>>; }, law.normal);
}

template <bool Sampling, bool KickTwice>
void spring_pass(System& s, double half_kick, ForceSample* sample) {
  std::visit(
      [&](const auto& normal) {
        using Normal = std::decay_t<decltype(normal)>;
        if constexpr (kHandVectorised<Normal>) normal_spring_pass<Normal, Sampling, KickTwice>(s, normal, half_kick, sample);
      },
      s.law.normal);
}

// Hertz + Mindlin with friction alone (no damping, no rolling part), where the build has its
// vector kernel (kernel_hertz_mindlin.cpp); every other frictional law runs on the generic one.
bool has_hertz_mindlin_kernel(const ContactLaw& law) {
  return kHertzMindlinKernel && std::holds_alternative<HertzSpring>(law.normal) &&
         std::holds_alternative<NoDamping>(law.damping) && std::holds_alternative<MindlinTangential>(law.tangential) &&
         std::holds_alternative<NoRolling>(law.rolling);
}

template <bool Sampling>
void dispatch(System& s, double dt, double half_kick, ForceSample* sample) {
  if (has_spring_kernel(s.law)) {
    spring_pass<Sampling, false>(s, half_kick, sample);
    return;
  }
  if constexpr (kHertzMindlinKernel) {
    if (has_hertz_mindlin_kernel(s.law)) {
      hertz_mindlin_pass<Sampling>(s, std::get<HertzSpring>(s.law.normal), std::get<MindlinTangential>(s.law.tangential),
                                   dt, sample);  // (half_kick is 0: the law reads velocities)
      return;
    }
  }
  generic_pass<Sampling>(s, dt, half_kick, sample);
}

// The closing half kick as a pass of its own (for laws that read velocities in the force pass).
void kick(Particles& p, std::size_t n, double h, bool rotations) {
#pragma omp parallel for schedule(static) if (n > 1024)
  for (std::size_t a = 0; a < n; ++a) {
    add_scaled(p.velocity[a], h * p.inv_mass[a], p.force[a]);
    if (rotations) add_scaled(p.angular_velocity[a], h * p.inv_inertia[a], p.torque[a]);
  }
}

// Layer sums of a sampling pass, from its per-block values (in block order: thread-independent).
void finish_sample(const System& s, ForceSample& sample) {
  const std::size_t blocks = s.cache.block_start.size() - 1;
  const int layers = sample.geometry.layers;
  sample.layer_stress.assign(9 * static_cast<std::size_t>(layers), 0.0);
  sample.layer_elastic.assign(static_cast<std::size_t>(layers) + 2, 0.0);
  sample.layer_motion.assign(sample.has_motion ? motion_values(layers) : 0, 0.0);
  sample.layer_contacts.assign(static_cast<std::size_t>(layers), 0.0);
  const bool shared = sample.geometry.slab_thickness > 0.0;
  sample.layer_stress_shares.assign(shared ? std::size_t{9} * kShareSlots * static_cast<std::size_t>(layers) : 0, 0.0);
  const double inv_volume = 1.0 / sample.geometry.volume;
  for (std::size_t b = 0; b < blocks; ++b) {
    const int l = s.particles.layer[s.cache.block_start[b]];
    const double* values = sample.block_values.data() + kBlockValues * b;
    sample.layer_elastic[static_cast<std::size_t>(std::clamp(l + 1, 0, layers + 1))] += values[kTallyElastic];
    if (sample.has_motion) add_block_motion(values + kTallyMotion, l, layers, sample.layer_motion);
    if (l < 0 || l >= layers) continue;
    if (shared) {
      double* to = sample.layer_stress_shares.data() + std::size_t{9} * kShareSlots * static_cast<std::size_t>(l);
      for (int j = 0; j < kShareSlots; ++j)
        for (int c = 0; c < 9; ++c) to[9 * j + c] += share_tally(values, j)[c];
    } else {
      for (int c = 0; c < 9; ++c) sample.layer_stress[9 * l + c] += values[c];
    }
    sample.layer_contacts[static_cast<std::size_t>(l)] += values[kTallyContacts];
  }
  if (shared) {
    fold_slab_shares(sample.layer_stress_shares, layers, inv_volume, sample.layer_stress);
  } else {
    for (double& c : sample.layer_stress) c *= inv_volume;
  }
  sample.elastic_energy = 0.0;  // in layer order: the same sum however the layers are shared out
  for (double e : sample.layer_elastic) sample.elastic_energy += e;
}

void prepare_pass(System& s, ForceSample* sample) {
  ensure_blocks(s);
  if (s.law.has_tangential() && s.tangential_history.size() != s.neighbours.entries()) {
    s.tangential_history.assign(s.neighbours.entries(), Vec3{});
  }
  if (s.law.has_rolling() && s.rolling_history.size() != s.neighbours.entries()) {
    s.rolling_history.assign(s.neighbours.entries(), Vec3{});
  }
  if (sample) {
    sample->block_values.assign(kBlockValues * (s.cache.block_start.size() - 1), 0.0);
    sample->has_motion = false;  // unless the pass closes the step
  }
}

}  // namespace

void fold_slab_shares(std::span<const double> shares, int layers, double inv_volume, std::span<double> stress) {
  const std::size_t L = static_cast<std::size_t>(layers);
  if (shares.size() != std::size_t{9} * kShareSlots * L || stress.size() < 9 * L)
    throw Error("internal: fold_slab_shares: the shares are not [layers][kShareSlots][9]");
  for (int s = 0; s < layers; ++s) {
    double sum[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    for (int from = std::max(0, s - kShareReach); from <= std::min(layers - 1, s + kShareReach); ++from) {
      const double* given = shares.data() + std::size_t{9} * (kShareSlots * static_cast<std::size_t>(from) + (s - from + kShareReach));
      for (int c = 0; c < 9; ++c) sum[c] += given[c];
    }
    for (int c = 0; c < 9; ++c) stress[9 * static_cast<std::size_t>(s) + c] = sum[c] * inv_volume;
  }
}

void compute_forces(System& s, double dt, double half_kick, ForceSample* sample) {
  // The kick is fused into the pass only when forces do not depend on velocities: otherwise
  // a particle would see a neighbour's velocity already kicked.
  if (half_kick > 0.0 && s.law.reads_velocities()) {
    compute_forces(s, dt, 0.0, sample);
    kick(s.particles, s.owned(), half_kick, s.law.makes_torques());
    return;
  }
  prepare_pass(s, sample);
  if (!sample) {
    dispatch<false>(s, dt, half_kick, nullptr);
    return;
  }
  dispatch<true>(s, dt, half_kick, sample);
  finish_sample(s, *sample);
}

bool compute_forces_kicking_twice(System& s, double half_kick, ForceSample* sample) {
  if (!has_spring_kernel(s.law)) return false;
  prepare_pass(s, sample);
  if (!sample) {
    spring_pass<false, true>(s, half_kick, nullptr);
    return true;
  }
  spring_pass<true, true>(s, half_kick, sample);
  finish_sample(s, *sample);
  return true;
}

void motion_sums(const System& s, int layers, std::span<double> out) {
  std::fill(out.begin(), out.end(), 0.0);
  const std::uint32_t n = static_cast<std::uint32_t>(s.owned());
  std::vector<std::uint32_t> own;
  const bool current = !s.cache.block_start.empty() && s.cache.block_start.back() == n;
  if (!current) layer_blocks(s.particles.layer, n, own);
  const auto& starts = current ? s.cache.block_start : own;
  const Particles& p = s.particles;
  const bool rotations = p.has_rotations();
  for (std::size_t b = 0; b + 1 < starts.size(); ++b) {
    const int l = p.layer[starts[b]];
    BlockMotion motion;
    for (std::uint32_t a = starts[b]; a < starts[b + 1]; ++a) motion.add(p, a, p.velocity[a], l, layers, rotations);
    double values[5];
    motion.store(values);
    add_block_motion(values, l, layers, out);
  }
}

namespace {

// The contact of a and b seen from a (d = x_a - (x_b + image)), and its normal force (spring and
// dashpot): the one formula of the contact snapshot, whichever end a pair is taken from.
struct PairState {
  Vec3 image, normal, force;
  double distance = 0.0, overlap = 0.0;
  ContactPair pair;  // overlap, effective radius and mass (when touching)
};

PairState pair_state(const System& s, std::uint32_t a, std::uint32_t b) {
  const Particles& p = s.particles;
  PairState out;
  out.image = s.box.image_offset(p.position[a], p.position[b]);
  const Vec3 d = p.position[a] - (p.position[b] + out.image);
  out.distance = norm(d);
  out.overlap = p.radius[a] + p.radius[b] - out.distance;
  out.normal = (1.0 / out.distance) * d;
  if (out.overlap > 0.0) {
    ContactPair& pair = out.pair;
    pair.overlap = out.overlap;
    pair.effective_radius = reduced(p.radius[a], p.radius[b]);
    pair.effective_mass = reduced(p.mass[a], p.mass[b]);
    double fn = s.law.normal_force(pair);
    if (s.law.damped()) fn += dashpot_force(s.law.damping_coefficient(pair), dot(p.velocity[a] - p.velocity[b], out.normal));
    out.force = fn * out.normal;
  }
  return out;
}

}  // namespace

void collect_contacts(System& s) {
  auto& c = s.contacts;
  c = ContactList{};
  const auto& nbr = s.neighbours.indices();
  const std::size_t stride = s.neighbours.stride();
  const bool tangential = s.law.has_tangential() && s.tangential_history.size() == s.neighbours.entries();
  const bool rolling = s.law.has_rolling() && s.rolling_history.size() == s.neighbours.entries();
  for (std::uint32_t a = 0; a < s.neighbours.counts().size(); ++a) {
    for (std::uint32_t slot = 0; slot < s.neighbours.count(a); ++slot) {
      const std::size_t e = slot * stride + a;
      const std::uint32_t b = nbr[e];
      if (b < a) continue;
      const PairState q = pair_state(s, a, b);
      Vec3 f = q.force;
      if (tangential && q.overlap > 0.0) f += -s.law.tangential_stiffness(q.pair) * s.tangential_history[e];
      c.i.push_back(a);
      c.j.push_back(b);
      c.image.push_back(q.image);
      c.overlap.push_back(q.overlap);
      c.distance.push_back(q.distance);
      c.normal.push_back(q.normal);
      c.force.push_back(f);
      if (tangential) c.history.push_back(s.tangential_history[e]);
      if (rolling) c.rolling_history.push_back(s.rolling_history[e]);
    }
  }
}

void collect_contacts_by_global_id(System& system) {
  collect_contacts(system);
  const bool slab = !system.global_id.empty();
  auto gid = [&](std::uint32_t q) { return slab ? system.global_id[q] : q; };
  ContactList& c = system.contacts;
  const bool tangential = !c.history.empty(), rolling = !c.rolling_history.empty();
  // the springs of a pair seen from its ghost's end, as that end's owner holds them (zero when
  // it lists none, as in one process)
  auto ghost_spring = [&](std::uint32_t owner, std::uint32_t neighbour) {
    const auto& g = system.ghost_springs;
    const auto it = std::lower_bound(g.begin(), g.end(), std::pair(owner, neighbour), [](const System::GhostSpring& x, const auto& key) {
      return std::pair(x.owner, x.neighbour) < key;
    });
    return it != g.end() && it->owner == owner && it->neighbour == neighbour ? *it : System::GhostSpring{};
  };
  // One process sees a pair from its lower index, which is the lower global id: turn the pairs
  // seen from the other end (an owned particle with a ghost of a lower id) round.
  for (std::size_t k = 0; slab && k < c.size(); ++k) {
    if (gid(c.i[k]) < gid(c.j[k])) continue;
    const std::uint32_t a = c.j[k], b = c.i[k];
    c.i[k] = a, c.j[k] = b;
    // from this end, as collect_contacts does: negating the other end's numbers is not the same
    // (x_b - x_a is +0 where x_a - x_b is; x_a - (x_b + image) rounds otherwise than
    // x_b - (x_a - image))
    const PairState q = pair_state(system, a, b);
    c.image[k] = q.image, c.overlap[k] = q.overlap, c.distance[k] = q.distance, c.normal[k] = q.normal, c.force[k] = q.force;
    if (!tangential && !rolling) continue;
    const System::GhostSpring spring = ghost_spring(gid(a), gid(b));
    if (tangential) {
      c.history[k] = spring.tangential;
      if (q.overlap > 0.0) c.force[k] += -system.law.tangential_stiffness(q.pair) * spring.tangential;
    }
    if (rolling) c.rolling_history[k] = spring.rolling;
  }
  // by i, then j (one process's order whatever the neighbour lists' order): the stress of a
  // particle adds its pairs up in this order
  std::vector<std::size_t> order(c.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return std::pair(gid(c.i[x]), gid(c.j[x])) < std::pair(gid(c.i[y]), gid(c.j[y]));
  });
  ContactList sorted;
  for (std::size_t k : order) {
    sorted.i.push_back(c.i[k]), sorted.j.push_back(c.j[k]), sorted.image.push_back(c.image[k]);
    sorted.overlap.push_back(c.overlap[k]), sorted.distance.push_back(c.distance[k]);
    sorted.normal.push_back(c.normal[k]), sorted.force.push_back(c.force[k]);
    if (!c.history.empty()) sorted.history.push_back(c.history[k]);
    if (!c.rolling_history.empty()) sorted.rolling_history.push_back(c.rolling_history[k]);
  }
  c = std::move(sorted);
}

}  // namespace granwave
