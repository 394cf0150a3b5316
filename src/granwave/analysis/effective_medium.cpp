#include "granwave/analysis/effective_medium.hpp"

#include <cmath>
#include <fmt/format.h>

#include "granwave/core/error.hpp"

namespace granwave::analysis {

EffectiveMedium effective_medium(const ContactLaw& law, const EffectiveMediumInput& in) {
  const std::pair<const char*, double> inputs[] = {{"pressure", in.pressure},         {"volume fraction", in.volume_fraction},
                                                   {"coordination", in.coordination}, {"radius", in.radius},
                                                   {"grain volume", in.grain_volume}, {"particle density", in.particle_density}};
  for (const auto& [name, value] : inputs) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      throw Error(fmt::format("effective medium: the {} is {}; it needs a positive value (a packing under pressure, with contacts)",
                              name, value));
    }
  }
  EffectiveMedium m;
  const double contacts_per_volume = in.coordination * in.volume_fraction / (2.0 * in.grain_volume);
  const double effective_radius = 0.5 * in.radius;
  // p = n_c F l / 3 with l = 2 R - delta(F): a fixed point, delta / R ~ 1e-3 (three rounds reach rounding)
  double branch = 2.0 * in.radius;
  for (int round = 0; round < 8; ++round) {
    m.contact_force = 3.0 * in.pressure / (contacts_per_volume * branch);
    m.overlap = law.normal_overlap_at_force(m.contact_force, effective_radius);
    branch = 2.0 * in.radius - m.overlap;
  }
  if (!(branch > 0.0)) {
    throw Error(fmt::format("effective medium: the mean contact force {:.4g} N needs an overlap {:.4g} m beyond the diameter {:.4g} m",
                            m.contact_force, m.overlap, 2.0 * in.radius));
  }
  const ContactPair pair{m.overlap, effective_radius, 0.0};
  m.k_n = law.normal_stiffness(pair);
  m.k_t = law.tangential_stiffness(pair);
  const double weight = contacts_per_volume * branch * branch;
  m.bulk = weight * m.k_n / 9.0;
  m.shear = weight * (2.0 * m.k_n + 3.0 * m.k_t) / 30.0;
  const double rho = in.volume_fraction * in.particle_density;
  m.p_speed = std::sqrt((m.bulk + 4.0 * m.shear / 3.0) / rho);
  m.s_speed = std::sqrt(m.shear / rho);
  return m;
}

IsotropicModuli voigt_average(const Tensor4& c) {
  double aabb = 0.0, abab = 0.0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      aabb += c[index4(a, a, b, b)];
      abab += c[index4(a, b, a, b)];
    }
  return {aabb / 9.0, (3.0 * abab - aabb) / 30.0};
}

}  // namespace granwave::analysis
