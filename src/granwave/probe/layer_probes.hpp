#pragma once
// Probes: read the state, write numbers; they change nothing.
//
// The layer stress itself is summed by the force pass (engine/force_pass.hpp, ForceSample) from
// the same pair evaluations that move the particles: sigma_ab = (1/V_layer) sum_{p in layer}
// sum_c arm_pc f_a n_b, compression positive, with arm_pc the lever arm from p's centre to the
// contact point, f the force on p, n the normal pointing to p, V_layer = Lx * Ly * d. Summed
// over both particles of a contact this is -f_c (x) l_c, the usual Love-Weber sum. In a random
// packing's slabs (LayerGeometry::slab_thickness > 0) each p counts with its share of the slab,
// the fraction of its volume inside it (core/layers.hpp).
#include <array>
#include <span>
#include <vector>

#include "granwave/contact/contact_law.hpp"
#include "granwave/contact/contact_list.hpp"
#include "granwave/core/layers.hpp"
#include "granwave/core/particles.hpp"

namespace granwave {

struct ForceSample;
using Tensor3 = std::array<double, 9>;  // row-major 3x3

// Mean of the layer stresses of a force-pass sample [Pa].
Tensor3 mean_layer_stress(const ForceSample& sample);

// out: layers x 3, mean velocity of each layer's mobile particles [m/s].
void layer_velocity(const Particles& particles, const LayerGeometry& geometry, std::span<double> out);

// Translational + rotational kinetic energy of the mobile particles [J] (fixed order).
double kinetic_energy(const Particles& particles);

struct Energies {
  double kinetic = 0.0;  // translational + rotational, mobile particles [J]
  double elastic = 0.0;  // normal + tangential springs of all pairs in contact [J]
  double total() const { return kinetic + elastic; }
};
// From a contact snapshot (collect_contacts).
Energies energies(const Particles& particles, const ContactList& contacts, const ContactLaw& law);

// Contacts (overlap > 0) of each particle in a snapshot, boundary neighbours included.
std::vector<int> contacts_per_particle(const Particles& particles, const ContactList& contacts);

// Mean number of contacts per mobile particle, over all mobile particles (rattlers included).
double coordination_number(const Particles& particles, const ContactList& contacts);

// Mean magnitude of the normal force over the contacts that touch a mobile particle [N].
double mean_contact_force(const Particles& particles, const ContactList& contacts);

}  // namespace granwave
