#include "granwave/engine/pair_walk.hpp"

#include <cmath>

namespace granwave {

double mean_contact_force(const System& system) {
  const auto& p = system.particles;
  const bool tangential = tangential_history_current(system);
  double sum = 0.0;
  long n = 0;
  for_each_listed_pair(system, [&](const ListedPair& pair) {
    if (pair.overlap <= 0.0 || (p.frozen[pair.a] && p.frozen[pair.b])) return;
    sum += std::abs(dot(contact_force(system, pair, tangential), pair.normal));
    ++n;
  });
  return n ? sum / n : 0.0;
}

}  // namespace granwave
