#include "granwave/analysis/window.hpp"

#include <cmath>
#include <numbers>

namespace granwave::analysis {

std::vector<double> hann_window(std::size_t n) {
  std::vector<double> w(n, 1.0);
  if (n < 2) return w;
  const double scale = 2.0 * std::numbers::pi / static_cast<double>(n - 1);
  for (std::size_t i = 0; i < n; ++i) w[i] = 0.5 * (1.0 - std::cos(scale * static_cast<double>(i)));
  return w;
}

}  // namespace granwave::analysis
