#pragma once
// The continuum (affine) stiffness tensor of a contact network and the plane-wave speeds it
// predicts (Christoffel equation).
//
//   C_abgf = (1/V) sum_c w_c k l_c^2 n_a n_b n_g n_f          [Pa]
//
// over the contacts c of the network (probe/contact_network.hpp): l_c the branch length [m],
// n = branch / l_c, k the normal contact stiffness [N/m], w_c = 1 for a contact between two mobile
// particles and 1/2 for one with a frozen boundary particle, V the volume of the mobile layers.
// This is (1/V) sum_p sum_{c in p} k (l^2/2) nnnn counted from every mobile particle p. Only the
// normal springs enter for a uniform linear law; where the network holds per-contact stiffnesses
// (any other law), each contact's tangent stiffness k_n = dF/ddelta and, with a tangential
// spring, its k_t:
//   C_abgf = (1/V) sum_c w_c l_c^2 [k_n nnnn + k_t (T_abgf - n_a n_b n_g n_f)],
//   T_abgf = (d_ag n_b n_f + d_af n_b n_g + d_bg n_a n_f + d_bf n_a n_g) / 4,
// the affine energy (k_t / 2) |(eps l n)_t|^2 of the tangential spring; along z of the lattice
// C_zzzz = (k_n + k_t) / d. The pre-stress (geometric) term, of relative order overlap/l (for
// Hertz: F/(l k_n) = (2/3) delta/l), is left out.
// C has the major (ab <-> gf) and both minor (a <-> b, g <-> f) symmetries by construction.
//
// Storage: the full tensor as 81 doubles, index ((a*3 + b)*3 + g)*3 + f, a..f in {0,1,2} = x,y,z;
// the Voigt matrix as 36 doubles, row-major 6x6, in the order xx, yy, zz, yz, xz, xy
// (C_IJ = C_abgf with I <-> ab, J <-> gf; no factors of 2: it is the stiffness, not the
// compliance). density rho = M / V with M the mobile mass [kg/m^3].
//
// Christoffel: for a unit propagation direction d, Gamma_ik = C_ijkl d_j d_l [Pa]; its eigenvalues
// are rho v^2. The largest gives the quasi-P speed, the two others the quasi-S speeds. Along z,
// v_P = sqrt(C_zzzz / rho). For the monodisperse FCC lattice of square layers (every contact at
// l = 2 a0 - delta, 8 of 12 contacts with n_z^2 = 1/2): C_zzzz = k / d, rho = m / (l^2 d), so
// v_P = l sqrt(k / m), the long-wave speed of the lattice.
#include <array>
#include <cstddef>

#include "granwave/probe/contact_network.hpp"

namespace granwave::analysis {

using Tensor4 = std::array<double, 81>;
using VoigtMatrix = std::array<double, 36>;

constexpr std::size_t index4(int a, int b, int g, int f) {
  return static_cast<std::size_t>(((a * 3 + b) * 3 + g) * 3 + f);
}
// Voigt index I -> the pair (a, b): xx, yy, zz, yz, xz, xy.
inline constexpr std::array<std::array<int, 2>, 6> kVoigtPairs{{{0, 0}, {1, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}}};

struct StiffnessTensor {
  Tensor4 c{};           // C_abgf [Pa]
  double volume = 0.0;   // V [m^3]
  double mass = 0.0;     // M, mobile mass [kg]
  double density = 0.0;  // rho = M / V [kg/m^3]
  std::size_t contacts = 0;

  double operator()(int a, int b, int g, int f) const { return c[index4(a, b, g, f)]; }
};

struct WaveSpeeds {
  std::array<double, 3> direction{};        // unit propagation direction
  double p = 0.0;                           // quasi-P speed (largest eigenvalue) [m/s]
  double s_fast = 0.0, s_slow = 0.0;        // quasi-S speeds, s_fast >= s_slow [m/s]
  std::array<double, 3> p_polarisation{};   // unit eigenvector of the P mode (sign arbitrary)
  std::array<double, 3> eigenvalues{};      // rho v^2, descending [Pa]; a negative one gives speed NaN
};

// Throws granwave::Error if the network has no volume, no mass, or branch/weight sizes differ.
StiffnessTensor stiffness_tensor(const ContactNetwork& network);

VoigtMatrix voigt_matrix(const Tensor4& c);

// Largest |C_abgf - C_gfab| and largest of |C_abgf - C_bagf|, |C_abgf - C_abfg|, both relative to
// max |C| (0 for a perfectly symmetric tensor).
double major_asymmetry(const Tensor4& c);
double minor_asymmetry(const Tensor4& c);

// Gamma_ik = C_ijkl d_j d_l for the direction d (normalised here), row-major 3x3 [Pa].
std::array<double, 9> christoffel_matrix(const Tensor4& c, std::array<double, 3> direction);

// Eigen-speeds of the Christoffel matrix. Throws granwave::Error for a zero direction or
// density <= 0.
WaveSpeeds christoffel_speeds(const StiffnessTensor& tensor, std::array<double, 3> direction);

// The speeds along x, y and z, in that order.
std::array<WaveSpeeds, 3> christoffel_speeds_xyz(const StiffnessTensor& tensor);

// sqrt(C_zzzz / rho) [m/s].
double p_wave_speed_z(const StiffnessTensor& tensor);

}  // namespace granwave::analysis
