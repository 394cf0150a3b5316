#include "granwave/packing/polydispersity.hpp"

#include <fmt/format.h>
#include <random>

#include "granwave/core/error.hpp"
#include "granwave/core/sphere.hpp"

namespace granwave {

void assign_uniform_radii(Packing& packing, double mean_radius, double half_width, std::uint64_t seed) {
  if (half_width < 0.0 || half_width >= mean_radius) {
    throw Error(fmt::format("polydispersity: the half width da = {:.6g} m must lie in [0, a0 = {:.6g} m) "
                            "so that every radius stays positive", half_width, mean_radius));
  }
  if (half_width == 0.0) return;
  std::mt19937_64 generator(seed);
  auto& p = packing.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double u = static_cast<double>(generator() >> 11) * 0x1.0p-53;  // [0, 1)
    const double r = mean_radius + half_width * (2.0 * u - 1.0);
    const double m = sphere_mass(r, packing.density);
    p.radius[i] = r;
    p.mass[i] = m;
    p.inv_mass[i] = p.frozen[i] ? 0.0 : 1.0 / m;
    if (p.has_rotations()) p.inv_inertia[i] = p.frozen[i] ? 0.0 : 1.0 / sphere_inertia(m, r);
  }
}

}  // namespace granwave
