#include "granwave/study/statistic.hpp"

#include <fmt/format.h>

namespace granwave {

Statistic statistic(const std::vector<double>& values) {
  Statistic s;
  s.count = static_cast<int>(values.size());
  if (values.empty()) {
    s.mean = s.std = NAN;
    return s;
  }
  for (double v : values) s.mean += v;
  s.mean /= s.count;
  if (s.count > 1) {
    double sum2 = 0.0;
    for (double v : values) sum2 += (v - s.mean) * (v - s.mean);
    s.std = std::sqrt(sum2 / (s.count - 1));
  }
  return s;
}

std::string cell(const Statistic& s, int digits) {
  if (s.count == 0 || !std::isfinite(s.mean)) return "n/a";
  if (s.count == 1) return fmt::format("{:.{}f}", s.mean, digits);
  return fmt::format("{:.{}f} ± {:.{}f}", s.mean, digits, s.std, digits);
}

std::vector<double> finite(std::vector<double> values) {
  std::erase_if(values, [](double x) { return !std::isfinite(x); });
  return values;
}

}  // namespace granwave
