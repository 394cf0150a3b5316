#pragma once
// The force pass: per pair, the contact force from the contact law (written into the contact
// list); then per particle, the sum over its incident pairs in a fixed order (deterministic,
// no atomics, parallel over pairs and over particles alike).
#include "granwave/contact/contact_law.hpp"
#include "granwave/contact/contact_list.hpp"
#include "granwave/core/particles.hpp"

namespace granwave {

// dt is the step over which the tangential history advances (unused without a tangential law).
void compute_forces(Particles& particles, const ContactLaw& law, ContactList& contacts, double dt);

}  // namespace granwave
