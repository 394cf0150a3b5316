#include "granwave/probe/packing_state.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "granwave/core/error.hpp"

namespace granwave {

PackingState packing_state(const ContactNetwork& network, double density, bool frictional) {
  const std::size_t n = network.frozen.size(), nc = network.branch.size();
  if (network.first.size() != nc || network.second.size() != nc || network.force.size() != nc || network.weight.size() != nc)
    throw Error("packing state: the contact network has no connectivity (a file of an earlier release); relax the case again");
  if (!(network.volume > 0.0) || !(density > 0.0))
    throw Error(fmt::format("packing state: volume {} m^3 and density {} kg/m^3 must be > 0", network.volume, density));
  PackingState s;
  s.rattler_threshold = frictional ? 2 : 4;
  std::vector<int> count(n, 0);
  for (std::size_t c = 0; c < nc; ++c) ++count[network.first[c]], ++count[network.second[c]];
  long ends = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!network.frozen[i]) ++s.mobile, ends += count[i];
  s.coordination = s.mobile ? static_cast<double>(ends) / static_cast<double>(s.mobile) : 0.0;

  // rattlers: rounds of removal until every mobile particle left has enough contacts
  std::vector<std::uint8_t> removed(n, 0);
  for (;;) {
    std::vector<std::size_t> round;
    for (std::size_t i = 0; i < n; ++i)
      if (!network.frozen[i] && !removed[i] && count[i] < s.rattler_threshold) round.push_back(i);
    if (round.empty()) break;
    for (std::size_t i : round) removed[i] = 1, ++s.rattlers;
    std::fill(count.begin(), count.end(), 0);
    for (std::size_t c = 0; c < nc; ++c) {
      const auto a = network.first[c], b = network.second[c];
      if (!removed[a] && !removed[b]) ++count[a], ++count[b];
    }
  }
  long kept_ends = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!network.frozen[i] && !removed[i]) kept_ends += count[i];
  const std::size_t kept = s.mobile - s.rattlers;
  s.coordination_nonrattlers = kept ? static_cast<double>(kept_ends) / static_cast<double>(kept) : 0.0;
  s.rattler_fraction = s.mobile ? static_cast<double>(s.rattlers) / static_cast<double>(s.mobile) : 0.0;

  s.volume_fraction = network.mass / density / network.volume;
  double weights = 0.0;
  for (std::size_t c = 0; c < nc; ++c) {
    const Vec3& l = network.branch[c];
    const double length = norm(l), w = network.weight[c];
    const double nv[3] = {l.x / length, l.y / length, l.z / length};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        s.stress[static_cast<std::size_t>(3 * a + b)] += w * network.force[c] * length * nv[a] * nv[b];
        s.fabric[static_cast<std::size_t>(3 * a + b)] += w * nv[a] * nv[b];
      }
    weights += w;
  }
  for (double& v : s.stress) v /= network.volume;
  if (weights > 0.0)
    for (double& v : s.fabric) v /= weights;
  s.pressure = (s.stress[0] + s.stress[4] + s.stress[8]) / 3.0;
  return s;
}

}  // namespace granwave
