#pragma once
// The vertex of the parabola through three points: sub-sample refinement of a sampled extremum
// (arrival picks, spectral ridges). Pure and header-only.
#include <cmath>

namespace granwave::analysis {

struct Vertex {
  double x = 0.0;  // abscissa of the vertex (same unit as the inputs)
  double y = 0.0;  // value of the parabola there
};

// Vertex of the parabola through (x0, y0), (x1, y1), (x2, y2), x0 < x1 < x2 (spacing need not be
// uniform). Meant for a sampled extremum (y1 >= y0, y2 or y1 <= y0, y2), where the vertex lies in
// [x0, x2]; it is clamped there. For three collinear points it returns (x1, y1).
inline Vertex parabola_vertex(double x0, double y0, double x1, double y1, double x2, double y2) {
  // Divided differences: p(x) = y1 + b (x - x1) + c (x - x1)^2.
  const double h0 = x1 - x0, h1 = x2 - x1;
  const double s0 = (y1 - y0) / h0, s1 = (y2 - y1) / h1;
  const double c = (s1 - s0) / (h0 + h1);
  const double b = s0 + c * h0;  // slope at x1
  if (!(std::abs(c) > 0.0) || !std::isfinite(c)) return {x1, y1};
  double dx = -b / (2.0 * c);
  if (dx < -h0) dx = -h0;
  if (dx > h1) dx = h1;
  return {x1 + dx, y1 + b * dx + c * dx * dx};
}

}  // namespace granwave::analysis
