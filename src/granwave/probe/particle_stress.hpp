#pragma once
// Per-particle numbers from a contact snapshot (collect_contacts), for pictures of the packing
// (VTK output, io/vtk_writer.hpp; the packing figure, python/packing_figure.py).
//
// The stress of one particle p is the Love-Weber sum of the layer stress (probe/layer_probes.hpp)
// restricted to p, compression positive:
//   sigma_ab(p) = (1 / V_p) sum_{c of p} arm_pc f_a n_b
// with arm_pc = r_p - overlap_c / 2 the lever arm from p's centre to the contact point, f the
// force on p (normal + tangential), n the unit normal pointing to p. Summed over the particles of
// a layer and divided by the layer volume instead of V_p, it is exactly the layer stress.
//
// V_p, the volume a particle stands for, is the caller's choice (volume_per_particle). For the
// layered packings of granwave the natural share is the layer volume over the particles of a
// layer, V_p = Lx Ly d / (nx ny) (particle_volume_share): then the mean of the particle stresses
// of a layer is the layer stress, and the monodisperse lattice gives sigma_zz = 2 sqrt(2) k delta
// / l^2 for every mobile particle. (The sphere volume would be the solid phase only and make the
// stress larger by 1 / packing fraction, 1.35 for FCC.)
//
// Frozen boundary particles get a stress too, from their contacts on one side only: it is not
// the stress of a layer and is for looking at, not for averaging.
#include <array>
#include <cstddef>
#include <vector>

#include "granwave/contact/contact_list.hpp"
#include "granwave/core/box.hpp"
#include "granwave/core/particles.hpp"

namespace granwave {

// Lx * Ly * layer_spacing / particles_per_layer [m^3]: each particle's share of a layer.
double particle_volume_share(const Box& box, double layer_spacing, std::size_t particles_per_layer);

// Per particle, row-major 3x3 [Pa], compression positive; pairs with overlap <= 0 contribute
// nothing. Throws Error when volume_per_particle is not > 0 or the snapshot names a particle
// outside `particles`.
std::vector<std::array<double, 9>> particle_stress(const Particles& particles, const ContactList& contacts,
                                                   double volume_per_particle);

// Per particle, the sum over its contacts (overlap > 0) of |f . n|, the magnitude of the normal
// force [N]; boundary neighbours included.
std::vector<double> contact_force_sum(const Particles& particles, const ContactList& contacts);

}  // namespace granwave
