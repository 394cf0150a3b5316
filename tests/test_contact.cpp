// Contact law and two-sphere collisions against their analytic solutions.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "granwave/probe/layer_probes.hpp"
#include "test_support.hpp"

using namespace granwave;

namespace {

constexpr double kRadius = 1e-3, kDensity = 2000.0, kStiffness = 1e5;

struct Collision {
  double duration = 0.0;      // interpolated time with overlap > 0 [s]
  Vec3 va, vb, wa, wb;        // after the collision
};

double overlap_of(const System& s) {
  return s.particles.radius[0] + s.particles.radius[1] - norm(s.particles.position[0] - s.particles.position[1]);
}

// Runs until the spheres have touched and separated again; interpolates the contact times.
Collision collide(System& s, double dt) {
  prepare_forces(s, dt);
  Collision c;
  double t = 0.0, start = -1.0, previous = overlap_of(s);
  for (int step = 0; step < 10'000'000; ++step) {
    velocity_verlet_step(s, dt);
    t += dt;
    const double now = overlap_of(s);
    if (start < 0 && previous <= 0.0 && now > 0.0) start = t - dt + dt * (-previous) / (now - previous);
    if (start >= 0 && previous > 0.0 && now <= 0.0) {
      const double end = t - dt + dt * previous / (previous - now);
      c.duration = end - start;
      // a few more steps apart so that no force acts any more
      for (int k = 0; k < 10; ++k) velocity_verlet_step(s, dt);
      break;
    }
    previous = now;
  }
  c.va = s.particles.velocity[0];
  c.vb = s.particles.velocity[1];
  c.wa = s.particles.angular_velocity[0];
  c.wb = s.particles.angular_velocity[1];
  return c;
}

System head_on(const ContactLaw& law, double speed) {
  const double gap = 0.002 * kRadius;
  return test::two_spheres(law, kRadius, kDensity, {0, 0, 0}, {0, 0, 2 * kRadius + gap}, {0, 0, 0.5 * speed},
                           {0, 0, -0.5 * speed}, 0.2 * kRadius);
}

}  // namespace

TEST(TwoSpheres, HeadOnContactDurationIsPiSqrtReducedMassOverK) {
  ContactLaw law;
  law.normal = LinearSpring{kStiffness};
  const double m = test::sphere_mass(kRadius, kDensity);
  const double expected = std::numbers::pi * std::sqrt(0.5 * m / kStiffness);
  System s = head_on(law, 0.1);
  const Collision c = collide(s, expected / 2000.0);
  EXPECT_NEAR(c.duration / expected, 1.0, 1e-3);
}

TEST(TwoSpheres, UndampedHeadOnRestoresTheRelativeSpeed) {
  ContactLaw law;
  law.normal = LinearSpring{kStiffness};
  const double m = test::sphere_mass(kRadius, kDensity);
  const double tc = std::numbers::pi * std::sqrt(0.5 * m / kStiffness);
  const double speed = 0.1;
  System s = head_on(law, speed);
  const Collision c = collide(s, tc / 2000.0);
  const double after = c.vb.z - c.va.z;  // separating: b moves up relative to a
  EXPECT_NEAR(after / speed, 1.0, 1e-6);
  EXPECT_NEAR(c.va.z + c.vb.z, 0.0, 1e-15);  // momentum
}

TEST(TwoSpheres, DampedRestitutionMatchesLinearSpringDashpotFormula) {
  const double m = test::sphere_mass(kRadius, kDensity);
  const double m_red = 0.5 * m;
  for (double zeta : {0.05, 0.2, 0.5}) {
    ContactLaw law;
    law.normal = LinearSpring{kStiffness};
    law.damping = ConstantViscous{2.0 * zeta * std::sqrt(kStiffness * m_red)};
    const double omega0 = std::sqrt(kStiffness / m_red);
    const double expected_e = std::exp(-std::numbers::pi * zeta / std::sqrt(1 - zeta * zeta));
    const double expected_tc = std::numbers::pi / (omega0 * std::sqrt(1 - zeta * zeta));
    const double speed = 0.1;
    System s = head_on(law, speed);
    // The damping force sees the half-step velocity (as in LAMMPS), a first-order error in dt.
    const Collision c = collide(s, expected_tc / 20000.0);
    const double e = (c.vb.z - c.va.z) / speed;
    EXPECT_NEAR(e / expected_e, 1.0, 1e-3) << "zeta " << zeta;
    EXPECT_NEAR(c.duration / expected_tc, 1.0, 1e-3) << "zeta " << zeta;
  }
}

TEST(TangentialSpring, SticksBelowAndSlidesAtTheCoulombLimit) {
  const LinearTangential spring{2e4, 0.3};
  const ContactPair pair{1e-6, 5e-4, 1e-5};
  const Vec3 n{0, 0, 1};
  const double fn = 1.0;  // N
  const double limit = spring.friction * fn;
  const double stick_slip = limit / spring.spring;  // slip at which the limit is reached
  Vec3 history{};
  const Vec3 step{stick_slip / 20.0, 0, 0};
  // loading below the limit: the spring holds, f = -k_t * slip
  for (int k = 1; k < 20; ++k) {
    const auto [f, after] = spring.update(history, n, step, fn, pair);
    history = after;
    EXPECT_NEAR(f.x, -spring.spring * k * step.x, 1e-12);
    EXPECT_LT(std::abs(f.x), limit);
  }
  // beyond it: sliding at |f| = mu f_n, the history stays at the limit
  for (int k = 0; k < 30; ++k) {
    const auto [f, after] = spring.update(history, n, step, fn, pair);
    history = after;
    EXPECT_NEAR(norm(f), limit, 1e-12);
    EXPECT_NEAR(norm(history), stick_slip, 1e-15);
  }
  // reversing: the contact sticks again at once and unloads elastically
  const Vec3 f = spring.update(history, n, -1.0 * step, fn, pair).force;
  EXPECT_NEAR(f.x, -limit + spring.spring * step.x, 1e-12);
  // a history out of the tangent plane is projected back, keeping its length
  const Vec3 tilted = spring.update(Vec3{1e-6, 0, 1e-6}, n, {}, 1e9, pair).history;
  EXPECT_NEAR(tilted.z, 0.0, 1e-20);
  EXPECT_NEAR(norm(tilted), std::sqrt(2.0) * 1e-6, 1e-18);
}

namespace {

struct Oblique {
  Collision c;
  double m, inertia, energy_before, energy_after;
  Vec3 angular_momentum_before, angular_momentum_after;
};

Vec3 angular_momentum(const System& s) {
  Vec3 L{};
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    L += s.particles.mass[i] * cross(s.particles.position[i], s.particles.velocity[i]);
    L += s.particles.inertia(i) * s.particles.angular_velocity[i];
  }
  return L;
}

double kinetic(const System& s) {
  const Energies e = energies(s.particles, s.contacts, s.law);
  return e.kinetic;
}

Oblique oblique_impact(double friction, double tangential_speed, double normal_speed) {
  ContactLaw law;
  law.normal = LinearSpring{kStiffness};
  law.tangential = LinearTangential{kStiffness, friction};
  const double gap = 0.02 * kRadius;
  const double m = test::sphere_mass(kRadius, kDensity);
  const double tc = std::numbers::pi * std::sqrt(0.5 * m / kStiffness);
  // Start A behind in x so that the spheres are aligned along z at mid-contact: the normal then
  // stays within +-(vt tc / 4R) of z and the impulses are along z and x.
  const double x0 = -tangential_speed * (gap / normal_speed + 0.5 * tc);
  System s = test::two_spheres(law, kRadius, kDensity, {x0, 0, 0}, {0, 0, 2 * kRadius + gap},
                               {tangential_speed, 0, normal_speed}, {0, 0, 0}, 0.2 * kRadius);
  Oblique o;
  o.m = s.particles.mass[0];
  o.inertia = s.particles.inertia(0);
  o.energy_before = kinetic(s);
  o.angular_momentum_before = angular_momentum(s);
  o.c = collide(s, tc / 4000.0);
  o.energy_after = kinetic(s);
  o.angular_momentum_after = angular_momentum(s);
  return o;
}

}  // namespace

TEST(TangentialSpring, ObliqueImpactSlidingGivesTangentialImpulseMuTimesNormal) {
  const double mu = 0.1, vn = 0.1, vt = 0.1;
  const Oblique o = oblique_impact(mu, vt, vn);
  // Normal impulse of an elastic collision of equal spheres: m * vn on each.
  const double normal_impulse = o.m * (o.c.vb.z - 0.0);
  EXPECT_NEAR(normal_impulse / (o.m * vn), 1.0, 1e-4);
  // Sliding throughout: tangential impulse = mu * normal impulse, against the slip.
  const double tangential_impulse = o.m * (vt - o.c.va.x);
  EXPECT_NEAR(tangential_impulse / (mu * normal_impulse), 1.0, 1e-2);
  EXPECT_NEAR(o.m * o.c.vb.x / (mu * normal_impulse), 1.0, 1e-2);
  // Friction dissipates while sliding.
  EXPECT_LT(o.energy_after, o.energy_before * (1.0 - 5e-3));
  // The torques spin both spheres the same way (rolling gears); angular momentum is conserved.
  EXPECT_GT(o.c.wa.y * o.c.wb.y, 0.0);
  const Vec3 dL = o.angular_momentum_after - o.angular_momentum_before;
  EXPECT_LT(norm(dL), 1e-10 * o.m * vt * kRadius);
}

TEST(TangentialSpring, ObliqueImpactSticksBelowTheLimitAndLosesLittleEnergy) {
  const double mu = 10.0, vn = 0.1, vt = 0.01;
  const Oblique o = oblique_impact(mu, vt, vn);
  const double normal_impulse = o.m * o.c.vb.z;
  const double tangential_impulse = o.m * (vt - o.c.va.x);
  EXPECT_GT(std::abs(tangential_impulse), 1e-3 * o.m * vt);           // the spring did act
  EXPECT_LT(std::abs(tangential_impulse), 0.1 * mu * normal_impulse);  // far below Coulomb
  // Sticking stores energy in the tangential spring and gives it back; only the last instants,
  // when the normal force (and with it the Coulomb limit) goes to zero, slide. The loss is far
  // below that of the sliding impact (about 1 %, see above).
  EXPECT_LT(1.0 - o.energy_after / o.energy_before, 1e-3);
  EXPECT_GE(1.0 - o.energy_after / o.energy_before, -1e-9);
  const Vec3 dL = o.angular_momentum_after - o.angular_momentum_before;
  EXPECT_LT(norm(dL), 1e-10 * o.m * vt * kRadius);
}
