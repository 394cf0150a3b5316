// The generic force kernel: any contact law, as the composition of its four parts
// (contact/contact_law.hpp). Each part's formula lives in its evaluator; this loop owns the
// neighbours, images, histories, sums and threads. One compiled loop per combination of parts
// (visit_law): a part that is off costs nothing per contact.
//
// Per particle a, over its neighbours j in list order (the same sums for any thread count):
//   d = x_a - x_j (minimum image), overlap = r_a + r_j - |d|, n = d / |d|;
//   F_n = normal(overlap) + dashpot(eta, (v_a - v_j) . n);
//   f_t from the tangential part on the contact-point slip dt v_t, torque -arm_a n x f_t;
//   f_r from the rolling part on R* (w_a - w_j) x n, torque R* n x f_r;
//   force F_n n + f_t; with Sampling the Love-Weber sums arm_a f n and half the pair's
//   elastic energy (normal, tangential and rolling springs).
#include <cmath>

#include "granwave/core/sphere.hpp"
#include "granwave/engine/force_blocks.hpp"
#include "granwave/engine/kernels.hpp"

namespace granwave::force_detail {

namespace {

template <bool Sampling, class Normal, class Damping, class Tangential, class Rolling>
void generic_kernel(System& s, double dt, double half_kick, ForceSample* sample, const Normal& normal,
                    const Damping& damping, const Tangential& tangential, const Rolling& rolling) {
  constexpr bool kTangential = Tangential::active, kRolling = Rolling::active, kDamped = Damping::active;
  constexpr bool kSpin = kTangential || kRolling;  // the law makes torques
  constexpr bool kRadius = Normal::needs_effective_radius || Tangential::needs_effective_radius || kRolling;
  constexpr bool kMass = Damping::needs_effective_mass;
  auto& p = s.particles;
  const Vec3* __restrict x = p.position.data();
  const Vec3* __restrict v = p.velocity.data();
  const Vec3* __restrict w = p.angular_velocity.data();
  const double* __restrict radius = p.radius.data();
  const double* __restrict mass = p.mass.data();
  Vec3* __restrict force = p.force.data();
  Vec3* __restrict torque = p.torque.data();
  Vec3* __restrict vel = p.velocity.data();
  Vec3* __restrict omega = p.angular_velocity.data();
  const double* __restrict inv_m = p.inv_mass.data();
  const double* __restrict inv_i = p.inv_inertia.data();
  const std::uint32_t* __restrict counts = s.neighbours.counts().data();
  const std::uint32_t* __restrict nbr = s.neighbours.indices().data();
  const std::size_t stride = s.neighbours.stride();
  Vec3* __restrict history = kTangential ? s.tangential_history.data() : nullptr;
  Vec3* __restrict roll_history = kRolling ? s.rolling_history.data() : nullptr;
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
      for (std::uint32_t slot = 0; slot < counts[a]; ++slot) {
        const std::size_t e = slot * stride + a;
        const std::uint32_t j = nbr[e];
        Vec3 d = xa - x[j];
        period.apply(d);
        const double r2 = norm2(d);
        const double reach = ra + radius[j];
        if (r2 >= reach * reach) {
          if constexpr (kTangential) history[e] = Vec3{};
          if constexpr (kRolling) roll_history[e] = Vec3{};
          continue;
        }
        const double r = std::sqrt(r2);
        ContactPair c;
        c.overlap = reach - r;
        if constexpr (kRadius) c.effective_radius = reduced(ra, radius[j]);
        if constexpr (kMass) c.effective_mass = reduced(mass[a], mass[j]);
        const Vec3 n = (1.0 / r) * d;
        double fn = normal.force(c);
        Vec3 vrel{};
        if constexpr (kDamped || kTangential) vrel = v[a] - v[j];
        if constexpr (kDamped) {
          const double k_n = kMass ? normal.tangent_stiffness(c) : 0.0;
          fn += dashpot_force(damping.coefficient(c.effective_mass, k_n), dot(vrel, n));
        }
        Vec3 fp = fn * n;
        if constexpr (kTangential) {
          const double arm_a = ra - 0.5 * c.overlap, arm_b = radius[j] - 0.5 * c.overlap;
          const Vec3 vc = vrel - cross(arm_a * w[a] + arm_b * w[j], n);
          const Vec3 vt = vc - dot(vc, n) * n;
          const Vec3 ft = tangential.update(history[e], n, dt * vt, fn, c);
          fp += ft;
          t -= arm_a * cross(n, ft);
          if constexpr (Sampling) elastic += 0.5 * tangential.energy(history[e], c);
        }
        if constexpr (kRolling) {
          const Vec3 vr = Rolling::rolling_velocity(w[a], w[j], n, c.effective_radius);
          const Vec3 fr = rolling.update(roll_history[e], n, vr, dt, fn);
          t += c.effective_radius * cross(n, fr);
          if constexpr (Sampling) elastic += 0.5 * rolling.energy(roll_history[e]);
        }
        f += fp;
        if constexpr (Sampling) {
          const double arm = ra - 0.5 * c.overlap;
          for (int r_ = 0; r_ < 3; ++r_)
            for (int c_ = 0; c_ < 3; ++c_) stress[3 * r_ + c_] += arm * fp[r_] * n[c_];
          elastic += 0.5 * normal.energy(c);  // each pair is visited from both sides
        }
      }
      force[a] = f;
      if constexpr (kSpin) torque[a] = t;
      if (half_kick > 0.0) {
        vel[a] += (half_kick * inv_m[a]) * f;
        if constexpr (kSpin) omega[a] += (half_kick * inv_i[a]) * t;
      }
      if constexpr (Sampling) {
        // only mobile particles of recorded layers count towards the layer stress
        const int l = p.layer[a];
        if (p.frozen[a] || l < 0 || l >= sample->geometry.layers)
          for (double& c : stress) c = 0.0;
        for (int c = 0; c < 9; ++c) block_values[kBlockValues * b + kTallyStress + c] += stress[c];
        for (double& c : stress) c = 0.0;
      }
    }
    if constexpr (Sampling) block_values[kBlockValues * b + kTallyElastic] = elastic;
  }
}

}  // namespace

template <bool Sampling>
void generic_pass(System& s, double dt, double half_kick, ForceSample* sample) {
  visit_law(s.law, [&](const auto& normal, const auto& damping, const auto& tangential, const auto& rolling) {
    generic_kernel<Sampling>(s, dt, half_kick, sample, normal, damping, tangential, rolling);
  });
}

template void generic_pass<false>(System&, double, double, ForceSample*);
template void generic_pass<true>(System&, double, double, ForceSample*);

}  // namespace granwave::force_detail
