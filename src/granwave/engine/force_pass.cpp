#include "granwave/engine/force_pass.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "granwave/core/error.hpp"

namespace granwave {

namespace {

constexpr std::uint32_t kMaxBlock = 512;

// Runs of particles of equal layer, cut into blocks of at most kMaxBlock.
void ensure_blocks(System& s) {
  const auto& layer = s.particles.layer;
  const std::uint32_t n = static_cast<std::uint32_t>(layer.size());
  if (!s.block_start.empty() && s.block_start.back() == n) return;
  s.block_start.clear();
  std::uint32_t start = 0;
  while (start < n) {
    std::uint32_t end = start + 1;
    while (end < n && layer[end] == layer[start] && end - start < kMaxBlock) ++end;
    if (end < n && layer[end] < layer[start]) {
      throw Error(fmt::format("particles must be ordered by layer (particle {} of layer {} follows layer {}); "
                              "packings built or saved by granwave are", end, layer[end], layer[start]));
    }
    s.block_start.push_back(start);
    start = end;
  }
  s.block_start.push_back(n);
}

// Minimum-image separation along the periodic axes (exactly antisymmetric in i, j).
struct Periodicity {
  bool px, py, pz;
  double lx, ly, lz, ilx, ily, ilz;
  explicit Periodicity(const Box& b)
      : px(b.periodic[0]), py(b.periodic[1]), pz(b.periodic[2]), lx(b.length(0)), ly(b.length(1)), lz(b.length(2)),
        ilx(1.0 / lx), ily(1.0 / ly), ilz(1.0 / lz) {}
  void apply(Vec3& d) const {
    if (px) d.x -= lx * std::nearbyint(d.x * ilx);
    if (py) d.y -= ly * std::nearbyint(d.y * ily);
    if (pz) d.z -= lz * std::nearbyint(d.z * ilz);
  }
};

template <bool Damped, bool Tangential, bool Sampling>
void force_kernel(System& s, double dt, double half_kick, ForceSample* sample) {
  auto& p = s.particles;
  const Vec3* __restrict x = p.position.data();
  const Vec3* __restrict v = p.velocity.data();
  const Vec3* __restrict w = p.angular_velocity.data();
  const double* __restrict radius = p.radius.data();
  Vec3* __restrict force = p.force.data();
  Vec3* __restrict torque = p.torque.data();
  Vec3* __restrict vel = p.velocity.data();
  Vec3* __restrict omega = p.angular_velocity.data();
  const double* __restrict inv_m = p.inv_mass.data();
  const double* __restrict inv_i = p.inv_inertia.data();
  const std::uint32_t* __restrict offsets = s.neighbours.offsets().data();
  const std::uint32_t* __restrict nbr = s.neighbours.indices().data();
  Vec3* __restrict history = Tangential ? s.tangential_history.data() : nullptr;
  const double k = s.law.normal.stiffness;
  const ContactLaw law = s.law;
  const Periodicity period(s.box);
  const std::size_t blocks = s.block_start.size() - 1;
  const std::uint32_t* block_start = s.block_start.data();
  double* block_values = Sampling ? sample->block_values.data() : nullptr;

#pragma omp parallel for schedule(static) if (blocks > 1 && p.size() > 1024)
  for (std::size_t b = 0; b < blocks; ++b) {
    double stress[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    double elastic = 0.0;
    for (std::uint32_t a = block_start[b]; a < block_start[b + 1]; ++a) {
      const Vec3 xa = x[a];
      const double ra = radius[a];
      Vec3 f{}, t{};
      for (std::uint32_t e = offsets[a]; e < offsets[a + 1]; ++e) {
        const std::uint32_t j = nbr[e];
        Vec3 d = xa - x[j];
        period.apply(d);
        const double r2 = norm2(d);
        const double reach = ra + radius[j];
        if (r2 >= reach * reach) {
          if constexpr (Tangential) history[e] = Vec3{};
          continue;
        }
        const double r = std::sqrt(r2);
        const double overlap = reach - r;
        const Vec3 n = (1.0 / r) * d;
        double fn = k * overlap;
        Vec3 vrel{};
        if constexpr (Damped || Tangential) vrel = v[a] - v[j];
        if constexpr (Damped) fn += law.damping.force(dot(vrel, n));
        Vec3 fp = fn * n;
        if constexpr (Tangential) {
          const double arm_a = ra - 0.5 * overlap, arm_b = radius[j] - 0.5 * overlap;
          const Vec3 vc = vrel - cross(arm_a * w[a] + arm_b * w[j], n);
          const Vec3 vt = vc - dot(vc, n) * n;
          const Vec3 ft = law.tangential.update(history[e], n, dt * vt, fn);
          fp += ft;
          t -= arm_a * cross(n, ft);
          if constexpr (Sampling) elastic += 0.5 * law.tangential.energy(history[e]);
        }
        f += fp;
        if constexpr (Sampling) {
          const double arm = ra - 0.5 * overlap;
          for (int r_ = 0; r_ < 3; ++r_)
            for (int c_ = 0; c_ < 3; ++c_) stress[3 * r_ + c_] += arm * fp[r_] * n[c_];
          elastic += 0.5 * law.normal.energy(overlap);  // each pair is visited from both sides
        }
      }
      force[a] = f;
      if constexpr (Tangential) torque[a] = t;
      if (half_kick > 0.0) {
        vel[a] += (half_kick * inv_m[a]) * f;
        if constexpr (Tangential) omega[a] += (half_kick * inv_i[a]) * t;
      }
      if constexpr (Sampling) {
        // only mobile particles of recorded layers count towards the layer stress
        const int l = p.layer[a];
        if (p.frozen[a] || l < 0 || l >= sample->geometry.layers)
          for (double& c : stress) c = 0.0;
        for (int c = 0; c < 9; ++c) block_values[10 * b + c] += stress[c];
        for (double& c : stress) c = 0.0;
      }
    }
    if constexpr (Sampling) block_values[10 * b + 9] = elastic;
  }
}

template <bool Sampling>
void dispatch(System& s, double dt, double half_kick, ForceSample* sample) {
  const bool damped = s.law.damped(), tangential = s.law.has_tangential();
  if (damped) {
    if (tangential) force_kernel<true, true, Sampling>(s, dt, half_kick, sample);
    else force_kernel<true, false, Sampling>(s, dt, half_kick, sample);
  } else {
    if (tangential) force_kernel<false, true, Sampling>(s, dt, half_kick, sample);
    else force_kernel<false, false, Sampling>(s, dt, half_kick, sample);
  }
}

// The closing half kick as a pass of its own (for laws that read velocities in the force pass).
void kick(Particles& p, double h, bool rotations) {
  const std::size_t n = p.size();
#pragma omp parallel for schedule(static) if (n > 1024)
  for (std::size_t a = 0; a < n; ++a) {
    p.velocity[a] += (h * p.inv_mass[a]) * p.force[a];
    if (rotations) p.angular_velocity[a] += (h * p.inv_inertia[a]) * p.torque[a];
  }
}

}  // namespace

void compute_forces(System& s, double dt, double half_kick, ForceSample* sample) {
  // The kick is fused into the pass only when forces do not depend on velocities: otherwise
  // a particle would see a neighbour's velocity already kicked.
  if (half_kick > 0.0 && (s.law.damped() || s.law.has_tangential())) {
    compute_forces(s, dt, 0.0, sample);
    kick(s.particles, half_kick, s.law.has_tangential());
    return;
  }
  ensure_blocks(s);
  if (s.law.has_tangential() && s.tangential_history.size() != s.neighbours.entries()) {
    s.tangential_history.assign(s.neighbours.entries(), Vec3{});
  }
  if (!sample) {
    dispatch<false>(s, dt, half_kick, nullptr);
    return;
  }
  const std::size_t blocks = s.block_start.size() - 1;
  sample->block_values.assign(10 * blocks, 0.0);
  dispatch<true>(s, dt, half_kick, sample);
  const int layers = sample->geometry.layers;
  sample->layer_stress.assign(9 * static_cast<std::size_t>(layers), 0.0);
  sample->elastic_energy = 0.0;
  const double inv_volume = 1.0 / sample->geometry.volume;
  for (std::size_t b = 0; b < blocks; ++b) {
    sample->elastic_energy += sample->block_values[10 * b + 9];
    const int l = s.particles.layer[s.block_start[b]];
    if (l < 0 || l >= layers) continue;
    for (int c = 0; c < 9; ++c) sample->layer_stress[9 * l + c] += sample->block_values[10 * b + c];
  }
  for (double& c : sample->layer_stress) c *= inv_volume;
}

void collect_contacts(System& s) {
  auto& c = s.contacts;
  const auto& p = s.particles;
  c = ContactList{};
  const auto& offsets = s.neighbours.offsets();
  const auto& nbr = s.neighbours.indices();
  const bool tangential = s.law.has_tangential() && s.tangential_history.size() == nbr.size();
  const ContactLaw& law = s.law;
  for (std::uint32_t a = 0; a + 1 < offsets.size(); ++a) {
    for (std::uint32_t e = offsets[a]; e < offsets[a + 1]; ++e) {
      const std::uint32_t b = nbr[e];
      if (b < a) continue;
      const Vec3 image = s.box.image_offset(p.position[a], p.position[b]);
      const Vec3 d = p.position[a] - (p.position[b] + image);
      const double r = norm(d);
      const double overlap = p.radius[a] + p.radius[b] - r;
      const Vec3 n = (1.0 / r) * d;
      Vec3 f{};
      if (overlap > 0.0) {
        double fn = law.normal.force(overlap);
        if (law.damped()) fn += law.damping.force(dot(p.velocity[a] - p.velocity[b], n));
        f = fn * n;
        if (tangential) f += -law.tangential.stiffness * s.tangential_history[e];
      }
      c.i.push_back(a);
      c.j.push_back(b);
      c.image.push_back(image);
      c.overlap.push_back(overlap);
      c.distance.push_back(r);
      c.normal.push_back(n);
      c.force.push_back(f);
      if (tangential) c.history.push_back(s.tangential_history[e]);
    }
  }
}

}  // namespace granwave
