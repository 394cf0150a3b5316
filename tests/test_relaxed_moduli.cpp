// The relaxed (non-affine) moduli: equal to the Born moduli in the monodisperse lattice (every
// particle a centre of symmetry), with the pre-stress term of its analytic size; and, on a 2 delta
// packing, the Hessian route against a finite strain relaxed by FIRE.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "granwave/analysis/relaxed_moduli.hpp"
#include "granwave/analysis/stiffness_tensor.hpp"
#include "granwave/core/lattice.hpp"
#include "granwave/core/progress.hpp"
#include "granwave/engine/force_pass.hpp"
#include "granwave/engine/relaxation.hpp"
#include "granwave/io/config.hpp"
#include "granwave/packing/fcc_lattice.hpp"
#include "granwave/probe/contact_network.hpp"
#include "granwave/study/case_setup.hpp"
#include "granwave/study/relax_case.hpp"

using namespace granwave;
using namespace granwave::analysis;

namespace {

double volume_of(const Packing& p) { return p.box.length(0) * p.box.length(1) * p.layers * p.layer_spacing; }

ContactNetwork network_at_rest(const Packing& packing, const Config& config) {
  System system = make_system(packing, config);
  prepare_forces(system, 1e-7);
  return extract_contact_network(system, volume_of(packing));
}

double largest(const Tensor4& c) {
  double m = 0.0;
  for (double v : c) m = std::max(m, std::abs(v));
  return m;
}

}  // namespace

TEST(RelaxedModuli, OfTheMonodisperseLatticeAreItsBornModuliWithAStressTermOfRelativeSizeOverlapOverL) {
  Config c;
  c.packing.nx = c.packing.ny = 4;
  c.packing.layers = 30;
  const Packing packing = build_packing(c);
  const ContactNetwork net = network_at_rest(packing, c);
  const RelaxedModuli m = relaxed_moduli(net);
  ASSERT_TRUE(m.computed) << m.why_not;
  EXPECT_EQ(m.rattlers, 0u);
  EXPECT_EQ(m.dofs, 3u * 16u * 30u);  // translations only: no tangential spring
  double worst = 0.0;
  for (std::size_t i = 0; i < m.relaxed.size(); ++i) worst = std::max(worst, std::abs(m.relaxed[i] - m.affine[i]));
  EXPECT_LT(worst / largest(m.affine), 1e-9);
  // above the solver's limit: not computed, and said why
  const RelaxedModuli too_large = relaxed_moduli(net, m.dofs - 1);
  EXPECT_FALSE(too_large.computed);
  EXPECT_NE(too_large.why_not.find("degrees of freedom"), std::string::npos) << too_large.why_not;
  // the stress term: C_zzzz = (k - F / l) / (4 ...) against k / (4 ...): share -(delta/l) / (1 - delta/l)
  const double delta = c.packing.overlap_ratio * c.packing.radius;
  const double l = lattice_branch_length(c.packing.radius, delta);
  const double share = m.stress_term[index4(2, 2, 2, 2)] / m.affine[index4(2, 2, 2, 2)];
  EXPECT_NEAR(share, -(delta / l) / (1.0 - delta / l), 1e-9 * delta / l);
  // without it, the affine formula of stiffness_tensor.hpp
  const StiffnessTensor affine = stiffness_tensor(net);
  for (std::size_t i = 0; i < affine.c.size(); ++i)
    EXPECT_NEAR(m.affine[i] - m.stress_term[i], affine.c[i], 1e-12 * largest(affine.c)) << "component " << i;
}

TEST(RelaxedModuli, OfA2DeltaPackingAgreeWithAFiniteStrainRelaxedByFire) {
  Config c;
  c.packing.nx = c.packing.ny = 4;
  c.packing.layers = 30;
  c.packing.polydispersity = 2.0;
  c.packing.seed = 3;
  c.relaxation.force_tolerance = 1e-10;
  Progress quiet(true);
  const RelaxedCase rest = relax_case(c, quiet);
  const ContactNetwork net0 = network_at_rest(rest.packing, c);
  const RelaxedModuli m = relaxed_moduli(net0);
  ASSERT_TRUE(m.computed) << m.why_not;
  const double c_hessian = m.relaxed[index4(2, 2, 2, 2)], c_affine = m.affine[index4(2, 2, 2, 2)];
  ASSERT_LT(c_hessian, 0.99 * c_affine);  // the particles' relaxation softens the packing by several %

  // T_zz(eps) = (1/V) sum_c w_c dU_c/deps_zz at the relaxed positions: -(1/V) sum w F n_z L_z, with
  // L the contact's branch at rest; its slope is C_zzzz,relaxed
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> at_rest;
  for (std::size_t k = 0; k < net0.first.size(); ++k) at_rest[{net0.first[k], net0.second[k]}] = k;
  const double V = net0.volume, strain = 1e-7;
  auto stress_at = [&](double eps) {
    Packing strained = rest.packing;
    for (auto& x : strained.particles.position) x.z *= 1.0 + eps;  // every particle, the frozen ones too
    System system = make_system(strained, c);
    RelaxationSettings settings;
    settings.force_tolerance = 1e-10;
    settings.time_step = 0.03 * std::sqrt(strained.particles.mass[0] / 1e5);
    const RelaxationReport report = relax_fire(system, settings);
    EXPECT_TRUE(report.converged);
    const ContactNetwork net = extract_contact_network(system, V);
    EXPECT_EQ(net.first.size(), net0.first.size());  // no contact opens or closes
    double t = 0.0;
    for (std::size_t k = 0; k < net.first.size(); ++k) {
      const auto found = at_rest.find({net.first[k], net.second[k]});
      if (found == at_rest.end()) {
        ADD_FAILURE() << "a contact that was not there at rest";
        continue;
      }
      const double nz = net.branch[k].z / norm(net.branch[k]);
      t -= net.weight[k] * net.force[k] * nz * net0.branch[found->second].z / V;
    }
    return t;
  };
  const double c_finite = (stress_at(strain) - stress_at(-strain)) / (2.0 * strain);
  // they agree to ~1e-8 (the issue asks for 1e-3); 1e-6 still sees the stress term (5e-4) in H
  EXPECT_NEAR(c_finite / c_hessian, 1.0, 1e-6) << "finite strain " << c_finite << " Pa, Hessian " << c_hessian
                                               << " Pa, affine " << c_affine << " Pa";
}

TEST(RelaxedModuli, WithATangentialSpringTheLatticeTurnsNoParticleAndStaysAtItsBornModuli) {
  // Every sphere of the square-layer lattice sits at a centre of symmetry and its contact normals
  // have an isotropic second moment (sum n n = 4 I): a homogeneous strain neither pushes nor
  // turns it, so the rotations that the tangential spring brings in stay at zero.
  Config c;
  c.packing.nx = c.packing.ny = 4;
  c.packing.layers = 20;
  c.contact.tangential = "linear";
  c.contact.tangential_stiffness = 5e4;
  c.contact.friction = 0.5;
  const Packing packing = build_packing(c);
  const ContactNetwork net = network_at_rest(packing, c);
  const RelaxedModuli m = relaxed_moduli(net);
  ASSERT_TRUE(m.computed) << m.why_not;
  EXPECT_EQ(m.dofs, 6u * 16u * 20u);  // translations and rotations
  double worst = 0.0;
  for (std::size_t i = 0; i < m.relaxed.size(); ++i) worst = std::max(worst, std::abs(m.relaxed[i] - m.affine[i]));
  EXPECT_LT(worst / largest(m.affine), 1e-9);
  const StiffnessTensor affine = stiffness_tensor(net);  // k_n and k_t, no stress term
  for (std::size_t i = 0; i < affine.c.size(); ++i)
    EXPECT_NEAR(m.affine[i] - m.stress_term[i], affine.c[i], 1e-12 * largest(affine.c)) << "component " << i;
  // the tangential spring stiffens C_zzzz: (k_n + k_t) against k_n
  Config frictionless = c;
  frictionless.contact.tangential = "none";
  frictionless.contact.tangential_stiffness = 0.0;
  const RelaxedModuli n = relaxed_moduli(network_at_rest(build_packing(frictionless), frictionless));
  const double ratio = (m.relaxed[index4(2, 2, 2, 2)] - m.stress_term[index4(2, 2, 2, 2)]) /
                       (n.relaxed[index4(2, 2, 2, 2)] - n.stress_term[index4(2, 2, 2, 2)]);
  EXPECT_NEAR(ratio, 1.5, 1e-9);
}
