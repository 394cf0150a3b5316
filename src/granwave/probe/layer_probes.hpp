#pragma once
// Probes: read the state, write samples; they change nothing.
//
// Layer stress (Love-Weber, compression positive): each particle p of layer L adds, for each of
// its contacts c, arm_pc * f_a n_b, where f is the contact force on the pair's first particle,
// n the pair normal and arm_pc the lever arm from p's centre to the contact point; the sum over
// the layer is divided by the layer's volume Lx * Ly * d. Summed over both particles of a
// contact this is -f_c (x) l_c, the usual sum f (x) branch. Only mobile layers are sampled.
#include <array>
#include <span>
#include <vector>

#include "granwave/contact/contact_law.hpp"
#include "granwave/contact/contact_list.hpp"
#include "granwave/core/particles.hpp"

namespace granwave {

using Tensor3 = std::array<double, 9>;  // row-major 3x3

struct LayerGeometry {
  int layers = 0;         // mobile layers 0 .. layers-1
  double volume = 0.0;    // volume of one layer, Lx * Ly * d [m^3]
};

// out: layers x 9 (row-major tensor per layer) [Pa].
void layer_stress(const Particles& particles, const ContactList& contacts, const LayerGeometry& geometry,
                  std::span<double> out);

// Stress of all mobile layers together (their sum divided by layers * volume) [Pa].
Tensor3 mean_stress(const Particles& particles, const ContactList& contacts, const LayerGeometry& geometry);

// out: layers x 3, mean velocity of each layer's particles [m/s].
void layer_velocity(const Particles& particles, const LayerGeometry& geometry, std::span<double> out);

struct Energies {
  double kinetic = 0.0;  // translational + rotational, mobile particles [J]
  double elastic = 0.0;  // normal + tangential springs of all pairs in contact [J]
  double total() const { return kinetic + elastic; }
};
Energies energies(const Particles& particles, const ContactList& contacts, const ContactLaw& law);

// Contacts (overlap > 0) of each particle, boundary neighbours included.
std::vector<int> contacts_per_particle(const Particles& particles, const ContactList& contacts);

// Mean number of contacts per mobile particle, over all mobile particles (rattlers included).
double coordination_number(const Particles& particles, const ContactList& contacts);

// Mean magnitude of the normal force over the contacts that touch a mobile particle [N].
double mean_contact_force(const Particles& particles, const ContactList& contacts);

// Largest net force on a mobile particle [N].
double max_residual_force(const Particles& particles);

}  // namespace granwave
