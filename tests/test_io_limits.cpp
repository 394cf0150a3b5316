// The io room's limits: the stability limit with tangential springs (they stiffen the fastest
// mode as much as normal ones do), and the smallest packing a case may ask for.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "granwave/core/error.hpp"
#include "granwave/io/config.hpp"

using namespace granwave;

TEST(IoConfig, TangentialSpringsLowerTheStabilityLimitAsIfTheyAddedToTheNormalStiffness) {
  // Gershgorin: omega_max^2 <= 24 (k + k_t) / m_min, dt < 2 / omega_max; with k_t = k the limit
  // is 1/sqrt(2) of the frictionless one.
  Config c;
  const double frictionless = stability_limit(c);
  c.contact.tangential = "linear";  // (parse_config sets it from tangential_stiffness; the struct does not)
  c.contact.tangential_stiffness = c.contact.stiffness;
  c.contact.friction = 0.5;
  const double m = smallest_mass(c), k = c.contact.stiffness;
  EXPECT_NEAR(stability_limit(c), 2.0 / std::sqrt(24.0 * 2.0 * k / m), 1e-15 * frictionless);
  EXPECT_NEAR(stability_limit(c) / frictionless, 1.0 / std::sqrt(2.0), 1e-12);
}

TEST(IoConfig, ASingleMobileLayerIsRefusedNamingTheKeyAndTwoAreAccepted) {
  try {
    parse_config("[packing]\nlayers = 1\n", "case.toml");
    FAIL() << "packing.layers = 1 was accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("packing.layers"), std::string::npos) << m;
    EXPECT_NE(m.find(">= 2"), std::string::npos) << m;
  }
  EXPECT_EQ(parse_config("[packing]\nlayers = 2\n", "case.toml").packing.layers, 2);
}
