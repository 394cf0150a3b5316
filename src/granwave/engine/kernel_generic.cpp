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
#include <vector>

#include "granwave/contact/spring_slider.hpp"
#include "granwave/core/sphere.hpp"
#include "granwave/engine/force_blocks.hpp"
#include "granwave/engine/kernels.hpp"

namespace granwave::force_detail {

namespace {

// Component-wise copies (the vectoriser takes three scalar accesses where it refuses one
// aggregate copy).
inline Vec3 load(const Vec3& v) { return Vec3{v.x, v.y, v.z}; }
inline void store(Vec3& to, const Vec3& v) { to.x = v.x, to.y = v.y, to.z = v.z; }

// The parts of one pair, as plain functions of values (no lambdas in the vector loop: a
// closure of references to its lanes' variables stops the vectoriser). A part that is off gives
// nothing and reads nothing.
template <class Normal, class Damping>
inline double normal_force(const Normal& normal, const Damping& damping, const ContactPair& c, double separation_rate) {
  if constexpr (Damping::active) {
    const double k_n = Damping::needs_effective_mass ? normal.tangent_stiffness(c) : 0.0;
    return normal.force(c) + dashpot_force(damping.coefficient(c.effective_mass, k_n), separation_rate);
  } else {
    return normal.force(c);
  }
}

// The spin part of the contact-point slip, arm_a w_a + arm_j w_j, rounded alike from both ends of
// the pair, so that the two ends' slips, springs and tangential forces are exact opposites. Where
// the compiler fuses a product into an FMA it fuses each end's own one (the ends would then round
// differently); so on such targets the mean of the two fused forms is taken, which both ends
// compute from the same two numbers. Elsewhere nothing is fused and the plain sum is the same from
// both ends.
inline Vec3 spin_slip(double arm_a, const Vec3& wa, double arm_j, const Vec3& wj) {
#if defined(FP_FAST_FMA)
  auto mean = [](double p, double u, double q, double v) { return 0.5 * (std::fma(p, u, q * v) + std::fma(q, v, p * u)); };
  return {mean(arm_a, wa.x, arm_j, wj.x), mean(arm_a, wa.y, arm_j, wj.y), mean(arm_a, wa.z, arm_j, wj.z)};
#else
  return arm_a * wa + arm_j * wj;
#endif
}

// f_t on a and the new history, from the contact-point slip dt v_t (arms to the contact point).
template <class Tangential>
inline SliderStep tangential_step(const Tangential& tangential, const ContactPair& c, const Vec3& vrel, const Vec3& n,
                                  const Vec3* omega, std::uint32_t a, std::uint32_t j, double arm_a, double arm_j,
                                  const Vec3* history, std::size_t e, double mask, double dt, double fn) {
  if constexpr (Tangential::active) {
    const Vec3 vc = vrel - cross(spin_slip(arm_a, load(omega[a]), arm_j, load(omega[j])), n);
    const Vec3 vt = vc - dot(vc, n) * n;
    return tangential.update(mask * load(history[e]), n, dt * vt, fn, c);
  } else {
    return SliderStep{};
  }
}

// f_r and the new rolling displacement, from R* (w_a - w_j) x n.
template <class Rolling>
inline SliderStep rolling_step(const Rolling& rolling, const ContactPair& c, const Vec3& n, const Vec3* omega,
                               std::uint32_t a, std::uint32_t j, const Vec3* history, std::size_t e, double mask,
                               double dt, double fn) {
  if constexpr (Rolling::active) {
    const Vec3 vr = Rolling::rolling_velocity(load(omega[a]), load(omega[j]), n, c.effective_radius);
    return rolling.update(mask * load(history[e]), n, vr, dt, fn);
  } else {
    return SliderStep{};
  }
}

// The per-pair energies of a sampling pass, kept per slot and particle of a work block so
// that the block's elastic energy is summed in particle order, slot by slot, after the
// vectorised slot loops (the order of the particle-major loop this kernel replaced: the same
// bits). Per thread, grown only when a list with more slots comes.
std::vector<double>& pair_energy_scratch(std::size_t size) {
  thread_local std::vector<double> scratch;
  if (scratch.size() < size) scratch.resize(size);
  return scratch;
}

// Vectorised across the particles of a work block (slot-major: for each neighbour slot, one
// `omp simd` loop over the block's particles, whose entries of that slot are consecutive in the
// list), every lane a particle a and its neighbour j of that slot. Open pairs, padding entries
// and the lanes beyond a particle's count are computed too, on zeroed inputs, and contribute
// zero. Each particle's force, torque and stress
// are summed over its neighbours in slot order, and the arithmetic of a pair is that of the
// evaluators: the same numbers as the scalar loop, for any number of threads.
template <bool Sampling, class Normal, class Damping, class Tangential, class Rolling>
void generic_kernel(System& s, double dt, double half_kick, ForceSample* sample, const Normal& normal,
                    const Damping& damping, const Tangential& tangential, const Rolling& rolling) {
  constexpr bool kTangential = Tangential::active, kRolling = Rolling::active, kDamped = Damping::active;
  constexpr bool kSpin = kTangential || kRolling;  // the law makes torques
  constexpr bool kRadius = Normal::needs_effective_radius || Tangential::needs_effective_radius || kRolling;
  constexpr bool kMass = Damping::needs_effective_mass;
  auto& p = s.particles;
  const Vec3* __restrict x = p.position.data();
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
  const std::uint32_t slots = static_cast<std::uint32_t>(s.neighbours.slots());
  Vec3* __restrict history = kTangential ? s.tangential_history.data() : nullptr;
  Vec3* __restrict roll_history = kRolling ? s.rolling_history.data() : nullptr;
  // minimum image without branches: length 0 along bounded axes (d - 0 round(0) = d exactly);
  // round_to_integer is nearbyint for |d / L| < 2^51
  const ImageLengths image = image_lengths(s.box);
  const double lx = image.lx, ilx = image.ilx, ly = image.ly, ily = image.ily, lz = image.lz, ilz = image.ilz;
  const std::uint32_t* block_start = s.cache.block_start.data();
  const std::uint32_t* groups = s.cache.layer_block_groups.data();
  const std::size_t work = s.cache.layer_block_groups.size() - 1;  // groups of whole layer blocks
  double* block_values = Sampling ? sample->block_values.data() : nullptr;
  constexpr int kEnergies = 1 + (kTangential ? 1 : 0) + (kRolling ? 1 : 0);  // per pair: normal, tangential, rolling

#pragma omp parallel for schedule(static) if (work > 1 && p.size() > 1024)
  for (std::size_t g = 0; g < work; ++g) {
    const std::uint32_t a0 = block_start[groups[g]];
    const std::uint32_t m = block_start[groups[g + 1]] - a0;
    alignas(64) double fx[kMaxBlock], fy[kMaxBlock], fz[kMaxBlock];
    alignas(64) double tx[kSpin ? kMaxBlock : 1], ty[kSpin ? kMaxBlock : 1], tz[kSpin ? kMaxBlock : 1];
    alignas(64) double st[Sampling ? 9 : 1][Sampling ? kMaxBlock : 1];
    alignas(64) double zc[Sampling ? kMaxBlock : 1];  // touching neighbours
    double* energy = Sampling ? pair_energy_scratch(std::size_t{kEnergies} * slots * kMaxBlock).data() : nullptr;
    for (std::uint32_t t = 0; t < m; ++t) {
      fx[t] = fy[t] = fz[t] = 0.0;
      if constexpr (kSpin) tx[t] = ty[t] = tz[t] = 0.0;
      if constexpr (Sampling) {
        for (int c = 0; c < 9; ++c) st[c][t] = 0.0;
        zc[t] = 0.0;
      }
    }
    for (std::uint32_t slot = 0; slot < slots; ++slot) {
      const std::size_t e0 = slot * stride + a0;
      const std::uint32_t* __restrict js = nbr + e0;
      [[maybe_unused]] double* __restrict en = Sampling ? energy + std::size_t{kEnergies} * slot * kMaxBlock : nullptr;
#pragma omp simd
      for (std::uint32_t t = 0; t < m; ++t) {
        const std::uint32_t a = a0 + t;
        const std::uint32_t j = js[t];
        const bool listed = slot < counts[a];
        // (Every Vec3 and ContactPair here is const: the vectoriser refuses a loop that changes
        // one in place. The lanes of open pairs and padding are masked by multiplying with 0 or
        // 1, not by selects: their overlap, 1/r and histories are 0, and their forces and
        // energies are multiplied by 0; a value that only one arm of a select uses would be
        // computed in a branch, which GCC does not if-convert when it holds a square root or a
        // division. The touching lanes get the same numbers as with branches.)
        const Vec3 raw = load(x[a]) - load(x[j]);
        const Vec3 d{raw.x - lx * round_to_integer(raw.x * ilx), raw.y - ly * round_to_integer(raw.y * ily),
                     raw.z - lz * round_to_integer(raw.z * ilz)};
        const double r2 = norm2(d);
        const double ra = radius[a];
        const double reach = ra + radius[j];
        const bool touching = listed & (r2 < reach * reach);
        // 1 for a touching pair, else 0 (multiplied in, not selected: a select's unused arm
        // is moved into a branch). A padding entry is the particle itself, r = 0: r^2 + 1 there.
        const double mask = touching ? 1.0 : 0.0;
        const double r = std::sqrt(r2 + (listed ? 0.0 : 1.0));
        const double inv_r = mask * (1.0 / r);
        const ContactPair c{mask * (reach - r), kRadius ? reduced(ra, radius[j]) : 0.0,
                            kMass ? reduced(mass[a], mass[j]) : 0.0};
        const Vec3 n = inv_r * d;
        const Vec3 vrel = (kDamped || kTangential) ? load(vel[a]) - load(vel[j]) : Vec3{};
        // (times the mask: a law that is not zero at zero overlap still gives nothing there; and
        // the Coulomb limits of open pairs are zero)
        const double fn = mask * normal_force(normal, damping, c, dot(vrel, n));
        // the tangential and rolling parts: force and the history they leave (zero where the
        // pair is open; padding entries keep theirs)
        const double arm_a = ra - 0.5 * c.overlap;
        const SliderStep slide = tangential_step(tangential, c, vrel, n, omega, a, j, arm_a, radius[j] - 0.5 * c.overlap,
                                                 history, e0 + t, mask, dt, fn);
        const SliderStep roll = rolling_step(rolling, c, n, omega, a, j, roll_history, e0 + t, mask, dt, fn);
        if constexpr (kTangential) {
          const Vec3 h = mask * slide.history;
          store(history[e0 + t], blend(listed, h, load(history[e0 + t])));
          if constexpr (Sampling) en[kMaxBlock + t] = 0.5 * tangential.energy(h, c);
        }
        if constexpr (kRolling) {
          const Vec3 h = mask * roll.history;
          store(roll_history[e0 + t], blend(listed, h, load(roll_history[e0 + t])));
          if constexpr (Sampling) en[(kTangential ? 2 : 1) * kMaxBlock + t] = 0.5 * rolling.energy(h);
        }
        const Vec3 fp = kTangential ? fn * n + slide.force : fn * n;
        fx[t] += fp.x;
        fy[t] += fp.y;
        fz[t] += fp.z;
        // torque on a: -arm_a n x f_t (tangential), then R* n x f_r (rolling), each added to the
        // sum on its own (t - arm c, one rounding where the compiler fuses it)
        if constexpr (kTangential) {
          const Vec3 ct = cross(n, slide.force);
          tx[t] -= arm_a * ct.x;
          ty[t] -= arm_a * ct.y;
          tz[t] -= arm_a * ct.z;
        }
        if constexpr (kRolling) {
          const Vec3 cr = cross(n, roll.force);
          tx[t] += c.effective_radius * cr.x;
          ty[t] += c.effective_radius * cr.y;
          tz[t] += c.effective_radius * cr.z;
        }
        if constexpr (Sampling) {
          st[0][t] += arm_a * fp.x * n.x;
          st[1][t] += arm_a * fp.x * n.y;
          st[2][t] += arm_a * fp.x * n.z;
          st[3][t] += arm_a * fp.y * n.x;
          st[4][t] += arm_a * fp.y * n.y;
          st[5][t] += arm_a * fp.y * n.z;
          st[6][t] += arm_a * fp.z * n.x;
          st[7][t] += arm_a * fp.z * n.y;
          st[8][t] += arm_a * fp.z * n.z;
          en[t] = mask * (0.5 * normal.energy(c));  // each pair is visited from both sides
          zc[t] += mask;
        }
      }
    }
    for (std::uint32_t t = 0; t < m; ++t) {
      const std::uint32_t a = a0 + t;
      const Vec3 f{fx[t], fy[t], fz[t]};
      force[a] = f;
      if constexpr (kSpin) torque[a] = Vec3{tx[t], ty[t], tz[t]};
      if (half_kick > 0.0) {
        vel[a] += (half_kick * inv_m[a]) * f;
        if constexpr (kSpin) omega[a] += (half_kick * inv_i[a]) * torque[a];
      }
    }
    if constexpr (Sampling) {
      // per layer block: the stress of its mobile particles of recorded layers, and the
      // elastic energy of its pairs, particle by particle and slot by slot
      for (std::uint32_t lb = groups[g]; lb < groups[g + 1]; ++lb) {
        double* out = block_values + kBlockValues * lb;
        double elastic = 0.0;
        for (std::uint32_t a = block_start[lb]; a < block_start[lb + 1]; ++a) {
          const std::uint32_t t = a - a0;
          tally_stress(p, a, sample->geometry, st, t, zc[t], out);
          for (std::uint32_t slot = 0; slot < counts[a]; ++slot) {
            const double* en = energy + std::size_t{kEnergies} * slot * kMaxBlock;
            if constexpr (kTangential) elastic += en[kMaxBlock + t];
            if constexpr (kRolling) elastic += en[(kTangential ? 2 : 1) * kMaxBlock + t];
            elastic += en[t];
          }
        }
        out[kTallyElastic] = elastic;
      }
    }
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
