#pragma once
// Lattice dynamics of a crystal of equal layers for plane waves along z: the branches of its
// dispersion relation, translational (P, S) and rotational (the spins' optical branches with
// their gap), with tangential and rolling springs.
//
// Along z with no lateral wavevector every sphere of a layer moves and spins alike, so one sphere
// per layer carries the wave: 6 degrees of freedom x = (u, theta), translation and rotation. A
// contact c of the sphere a with a partner b s_c layers away (s_c = -1, 0, 1), unit normal n from a
// to b, arms r_a, r_b from the centres to the contact point, stiffnesses k_n, k_t, k_r and
// effective radius R* stores the energy (linearised about the static state)
//   (1/2) D.K D + (1/2) k_r |Z|^2,   K = k_n n n + k_t (1 - n n),
//   D = u_b - u_a - (r_a theta_a + r_b theta_b) x n   (the contact point's relative displacement),
//   Z = R* (theta_a - theta_b) x n                    (the rolling displacement, contact/rolling_sds.hpp).
// For the Bloch wave x_L = X exp(i q z_L), z_{L+s} - z_L = s d:
//   M omega^2 X = D(q) X,  M = diag(m, m, m, I, I, I),
//   D(q) = sum_c G_a^T K (G_a + G_b e^{i q s_c d}) + k_r R*^2 P^T (1 - n n) P (1 - e^{i q s_c d}),
//   G_a = [-1, r_a [n]x],  G_b = [1, r_b [n]x],  P = [0, 1]   ([n]x v = n x v).
// The pre-stress (geometric) terms, of relative order overlap / l, are left out, as in the
// stiffness tensor (stiffness_tensor.hpp).
//
// On the monodisperse square-layer FCC lattice the blocks decouple: P (u_z), S (u_x with theta_y,
// u_y with theta_x) and the torsion (theta_z). At q = 0 the rotations feel the tangential springs
// only (equal spins roll nothing): I omega^2 = 2 k_t r^2 sum_c (1 - n n) = 16 k_t r^2, the gap of
// every rotational branch; at the zone edge q d = pi, where the spins of neighbouring layers are
// opposite, the inclined contacts roll: I omega^2 = 8 k_t r^2 + 8 k_r R*^2 (theta_z) and
// 4 k_t r^2 + 12 k_r R*^2 (theta_x, theta_y).
#include <array>
#include <string_view>
#include <vector>

namespace granwave::analysis {

struct ChainContact {
  std::array<double, 3> normal{};  // unit, from the sphere to its partner
  int layer_offset = 0;            // the partner's layer minus the sphere's: -1, 0, 1
  double arm = 0.0;                // the sphere's centre to the contact point [m]
  double partner_arm = 0.0;        // the partner's [m]
  double effective_radius = 0.0;   // R* [m] (rolling)
  double normal_stiffness = 0.0;   // k_n [N/m]
  double tangential_stiffness = 0.0;  // k_t [N/m]
  double rolling_stiffness = 0.0;  // k_r [N/m]
};

struct LayeredLattice {
  std::vector<ChainContact> contacts;  // of one sphere
  double mass = 0.0;           // [kg]
  double inertia = 0.0;        // [kg m^2]
  double layer_spacing = 0.0;  // d [m]
};

// The monodisperse square-layer FCC lattice (radius a, overlap delta: l = 2 a - delta, arms
// a - delta / 2, R* = a / 2; 4 contacts in the layer, 4 in each neighbouring one).
LayeredLattice square_layer_fcc(double radius, double overlap, double density, double normal_stiffness,
                                double tangential_stiffness, double rolling_stiffness);

// What a branch's mode mostly is, by the share of its kinetic energy (M^(1/2) X):
enum class BranchKind : int { p = 0, s = 1, rotation = 2, torsion = 3 };
//   p: u_z;  s: u_x, u_y;  rotation: theta_x, theta_y;  torsion: theta_z.
std::string_view branch_kind_name(BranchKind kind);

struct BranchesAt {
  std::array<double, 6> frequency{};  // omega / 2 pi [Hz], ascending (a negative omega^2: -sqrt(-omega^2) / 2 pi)
  std::array<BranchKind, 6> kind{};
  std::array<std::array<double, 6>, 6> energy_share{};  // [branch][u_x, u_y, u_z, theta_x, theta_y, theta_z]
};

// The six branches at the wavenumber q [1/m]. Throws granwave::Error when D(q) is not Hermitian
// (a contact without its centro-symmetric partner) or the lattice has no mass or inertia.
BranchesAt lattice_branches(const LayeredLattice& lattice, double q);

// The lowest frequency of the rotation and torsion branches at q = 0: the spins' gap [Hz].
double rotational_gap_frequency(const LayeredLattice& lattice);

}  // namespace granwave::analysis
