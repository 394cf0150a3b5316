#pragma once
// What every law part is evaluated on: the scalar geometry of one touching pair. The force pass
// fills it once per pair (the effective radius and mass only where a part asks for them: see
// the parts' `needs_*` flags) and hands it to the parts; a part never reads particles itself.
namespace granwave {

struct ContactPair {
  double overlap = 0.0;           // delta = r_i + r_j - |x_i - x_j| > 0 [m]
  double effective_radius = 0.0;  // R* = r_i r_j / (r_i + r_j) [m]
  double effective_mass = 0.0;    // m* = m_i m_j / (m_i + m_j) [kg]
};

}  // namespace granwave
