// Random dense packings (packing/random_packing.hpp, engine/compression.hpp): the size
// distributions against their formulas, the compression to a target pressure (linear and Hertz)
// with balanced forces, isostaticity approached as the pressure falls, the slabs and frozen ends
// of the cut packing, determinism by seed, a target volume fraction, and the refusals.
#include <gtest/gtest.h>

#include <map>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "granwave/core/error.hpp"
#include "granwave/core/progress.hpp"
#include "granwave/core/size_distribution.hpp"
#include "granwave/engine/force_pass.hpp"
#include "granwave/engine/pair_walk.hpp"
#include "granwave/engine/relaxation.hpp"
#include "granwave/core/layers.hpp"
#include "granwave/packing/packing_file.hpp"
#include "granwave/probe/layer_probes.hpp"
#include "granwave/probe/particle_stress.hpp"
#include "granwave/io/config.hpp"
#include "granwave/study/case_setup.hpp"
#include "granwave/study/relax_case.hpp"

using namespace granwave;
namespace fs = std::filesystem;

namespace {

// 5 x 5 mean diameters, 6 slabs, radii a0 (1 -/+ 0.2), linear k = 1e5 N/m.
std::string random_case(const std::string& extra = "", double pressure = 1e4) {
  return "name = \"random\"\n[packing]\nkind = \"random\"\nnx = 5\nny = 5\nlayers = 6\nradius_spread = 0.2\nseed = 3\n"
         "target_pressure = " + std::to_string(pressure) + "\n" + extra;
}

Config parse(const std::string& text) { return parse_config(text, "test"); }

std::vector<double> sample(const SizeDistribution& d, std::size_t n) {
  std::mt19937_64 generator(7);
  std::vector<double> r(n);
  for (auto& x : r) x = d.radius_at(unit_interval(generator()));
  return r;
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (const double x : v) s += x;
  return s / static_cast<double>(v.size());
}

}  // namespace

TEST(SizeDistribution, UniformRadiiFillTheirIntervalWithTheMeanAndThirdMomentOfTheFormula) {
  SizeDistribution d;
  d.radius = 1e-3;
  d.spread = 0.3;
  const auto r = sample(d, 200'000);
  EXPECT_GE(*std::min_element(r.begin(), r.end()), 0.7e-3);
  EXPECT_LE(*std::max_element(r.begin(), r.end()), 1.3e-3);
  EXPECT_NEAR(mean(r) / d.mean_radius(), 1.0, 2e-3);
  std::vector<double> r3(r.size());
  std::transform(r.begin(), r.end(), r3.begin(), [](double x) { return x * x * x; });
  EXPECT_NEAR(mean(r3) / d.mean_radius_cubed(), 1.0, 5e-3);
  EXPECT_NEAR(d.mean_radius_cubed(), 1e-9 * (1.0 + 0.09), 1e-21);  // a0^3 (1 + s^2)
}

TEST(SizeDistribution, LognormalRadiiHaveTheirMedianTheSigmaOfTheTruncatedLnRAndTheQuadratureMeans) {
  SizeDistribution d;
  d.kind = SizeDistribution::Kind::Lognormal;
  d.radius = 1e-3;
  d.spread = 0.25;
  auto r = sample(d, 200'000);
  std::vector<double> ln(r.size());
  std::transform(r.begin(), r.end(), ln.begin(), [](double x) { return std::log(x / 1e-3); });
  double var = 0.0;
  for (const double x : ln) var += x * x;
  var /= static_cast<double>(ln.size());
  // a normal truncated at +/- 2.5 sigma: variance sigma^2 (1 - 2 T phi(T) / (2 Phi(T) - 1)), T = 2.5
  const double T = 2.5, phi = std::exp(-0.5 * T * T) / std::sqrt(2.0 * std::numbers::pi), Phi = 0.5 * std::erfc(-T / std::numbers::sqrt2);
  EXPECT_NEAR(std::sqrt(var) / (0.25 * std::sqrt(1.0 - 2.0 * T * phi / (2.0 * Phi - 1.0))), 1.0, 5e-3);
  std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
  EXPECT_NEAR(r[r.size() / 2] / 1e-3, 1.0, 3e-3);
  EXPECT_NEAR(mean(r) / d.mean_radius(), 1.0, 2e-3);
  EXPECT_GE(*std::min_element(r.begin(), r.end()), d.smallest());
  EXPECT_LE(*std::max_element(r.begin(), r.end()), d.largest());
}

TEST(SizeDistribution, ASievingCurveGivesBackItsMassFractionsAndAnEvenMassDensityWithinEachSieve) {
  // three sieves: 30 % of the mass between 0.5 and 1 mm, 50 % up to 1.5 mm, 20 % up to 2 mm
  const Config c = parse_config("[packing]\nkind = \"random\"\nnx = 8\nny = 8\nlayers = 6\ntarget_pressure = 1e4\n"
                                "distribution = \"table\"\nsieve_curve = \"0.5e-3 0, 1e-3 0.3, 1.5e-3 0.8, 2e-3 1\"\n", "test");
  const SizeDistribution d = size_distribution(c);
  EXPECT_DOUBLE_EQ(d.smallest(), 0.25e-3);
  EXPECT_DOUBLE_EQ(d.largest(), 1e-3);
  EXPECT_NEAR(c.packing.radius / d.mean_radius(), 1.0, 1e-15);  // the radius is the curve's mean
  const auto r = sample(d, 400'000);
  // the mass (r^3) below each sieve, and in the lower half of the first sieve: half its 30 %
  double total = 0.0, below[4] = {0, 0, 0, 0};
  for (const double x : r) {
    const double m = x * x * x, diameter = 2.0 * x;
    total += m;
    if (diameter < 0.75e-3) below[0] += m;
    if (diameter < 1e-3) below[1] += m;
    if (diameter < 1.5e-3) below[2] += m;
    if (diameter < 1.75e-3) below[3] += m;
  }
  EXPECT_NEAR(below[0] / total, 0.15, 0.01);
  EXPECT_NEAR(below[1] / total, 0.30, 0.01);
  EXPECT_NEAR(below[2] / total, 0.80, 0.01);
  EXPECT_NEAR(below[3] / total, 0.90, 0.01);
  EXPECT_NEAR(mean(r) / d.mean_radius(), 1.0, 2e-3);
}

TEST(SizeDistribution, ASievingCurveThatIsNotOneIsRefusedWithTheEntryAndTheFix) {
  auto refusal = [](const std::string& curve, const std::string& extra = "") {
    try {
      parse_config("[packing]\nkind = \"random\"\nnx = 8\nny = 8\nlayers = 6\ntarget_pressure = 1e4\ndistribution = \"table\"\n"
                   "sieve_curve = \"" + curve + "\"\n" + extra, "case.toml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refusal("1e-3 0, 0.5e-3 1").find("entry 2"), std::string::npos);
  EXPECT_NE(refusal("1e-3 0, 2e-3 0.9").find("ending at 1"), std::string::npos);
  EXPECT_NE(refusal("1e-3 0, 2e-3").find("not two numbers"), std::string::npos);
  EXPECT_NE(refusal("1e-3 0, 2e-3 1", "radius = 2e-3\n").find("remove packing.radius"), std::string::npos);
  EXPECT_EQ(refusal("1e-3 0, 2e-3 1"), "accepted");
}

TEST(RandomPacking, ALinearPackingIsCompressedToItsTargetPressureWithItsForcesBalancedAndStaysSoOnceCut) {
  const Config c = parse(random_case());
  CompressionReport report;
  const Packing packing = build_packing(c, nullptr, &report);
  EXPECT_NEAR(report.pressure / 1e4, 1.0, 1e-3);
  EXPECT_LE(report.final_relaxation.residual_ratio, c.relaxation.force_tolerance);
  EXPECT_GT(report.volume_fraction, 0.62);
  EXPECT_LT(report.volume_fraction, 0.67);
  // cut into slabs: no mobile sphere touches anything across the cut, so the mobile ones are still
  // balanced to the compression's tolerance (a few times it: the mean force is now the slabs')
  System system = make_system(packing, c);
  prepare_forces(system, relaxation_time_step(c), nullptr, false);
  EXPECT_LE(max_residual_force(system.particles) / mean_contact_force(system), 5.0 * c.relaxation.force_tolerance);
  // and the relaxed case's mobile slabs carry that pressure, as a sample of the box can: 230
  // spheres, half the box (builds with other floating-point contraction make other packings of
  // the seed; measured 0.99 and 0.92 of the target), within 15 %
  Progress quiet(true);
  const RelaxedCase relaxed = relax_case(c, quiet);
  EXPECT_NEAR(relaxed.info.pressure / 1e4, 1.0, 0.15);
  EXPECT_TRUE(relaxed.info.has_compression);
  EXPECT_EQ(relaxed.info.compression_pressure, report.pressure);
}

TEST(RandomPacking, AHertzianLognormalPackingIsCompressedToItsTargetPressure) {
  const Config c = parse(random_case("distribution = \"lognormal\"\n[contact]\nmodel = \"hertz\"\nyoungs_modulus = 7e10\n"
                                     "poisson_ratio = 0.2\n[wave]\ntime_step = 1e-8\n", 1e5));
  CompressionReport report;
  build_packing(c, nullptr, &report);
  EXPECT_NEAR(report.pressure / 1e5, 1.0, 1e-3);
  EXPECT_LE(report.final_relaxation.residual_ratio, c.relaxation.force_tolerance);
}

TEST(RandomPacking, FrictionlessPackingsApproachIsostaticityAsThePressureFalls) {
  Progress quiet(true);
  std::vector<double> z;
  for (const double p : {1e5, 1e4, 1e3}) z.push_back(relax_case(parse(random_case("", p)), quiet).info.coordination_nonrattlers);
  EXPECT_GT(z[0], z[1]);
  EXPECT_GT(z[1], z[2]);
  EXPECT_GT(z[0], 6.2);            // 10^5 Pa: delta / a0 = 3e-3, well above isostatic
  EXPECT_NEAR(z[2], 6.0, 0.1);     // 10^3 Pa: delta / a0 = 3e-5, Z -> 2d = 6
}

TEST(RandomPacking, SlabsHoldTheCentresInThemAndTheFrozenEndsAreTwoLargestDiametersThick) {
  const Config c = parse(random_case());
  const Packing packing = build_packing(c);
  const double t = layer_spacing(c), d_max = 2.0 * size_distribution(c).largest();
  EXPECT_DOUBLE_EQ(t, 2e-3);  // the mean diameter
  EXPECT_EQ(packing.layer_spacing, t);
  const auto& p = packing.particles;
  std::vector<int> count(8, 0);
  double top = -HUGE_VAL;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int k = p.layer[i];
    ASSERT_GE(k, -1);
    ASSERT_LE(k, 6);
    ++count[k + 1];
    EXPECT_EQ(p.frozen[i] != 0, k < 0 || k >= 6) << i;
    if (k >= 0 && k < 6) {
      EXPECT_GE(p.position[i].z, k * t);
      EXPECT_LT(p.position[i].z, (k + 1) * t);
    }
    if (i > 0) EXPECT_LE(p.layer[i - 1], k) << "ordered by layer";
    top = std::max(top, p.position[i].z);
  }
  for (int k = 0; k < 6; ++k) EXPECT_GT(count[k + 1], 25) << "slab " << k;  // about 5 x 5 x 0.64 / (pi / 6) spheres
  EXPECT_FALSE(packing.box.periodic[2]);
  EXPECT_LE(packing.box.lo.z, -2.0 * d_max + 1e-15);
  EXPECT_GE(packing.box.hi.z - 6 * t, 2.0 * d_max);
  // the frozen slabs are full: their spheres reach (within a diameter) both ends of the box
  EXPECT_GT(top, packing.box.hi.z - d_max);
}

TEST(RandomPacking, TheSpheresOfASlabAreStoredInRowsOneSlabWideAcrossYEachRowByX) {
  // (so that spheres near in space are near in memory: the force pass's blocks are patches)
  const Config c = parse(random_case("copies = 2\n"));
  const Packing packing = build_packing(c);
  const auto& p = packing.particles;
  const double t = packing.layer_spacing, y0 = packing.box.lo.y;
  auto row = [&](std::size_t i) { return std::floor((p.position[i].y - y0) / t); };
  std::size_t rows_started = 0;
  for (std::size_t i = 1; i < p.size(); ++i) {
    if (p.layer[i] != p.layer[i - 1]) continue;
    ASSERT_LE(row(i - 1), row(i)) << "sphere " << i << " of slab " << p.layer[i];
    if (row(i) == row(i - 1)) EXPECT_LE(p.position[i - 1].x, p.position[i].x) << "sphere " << i;
    else ++rows_started;
  }
  // 10 x 10 diameters across: about 10 rows in each of the 6 slabs and the two frozen ends
  EXPECT_GT(rows_started, 6u * 8u);
}

TEST(RandomPacking, ARelaxedPackingListsEachRowsSpheresWithMostNeighboursFirstAndKeepsItsState) {
  // (the force pass takes eight spheres at a time through as many neighbours as the eight's
  // largest count: like counts side by side waste fewer lanes)
  const Config c = parse(random_case("copies = 2\n"));
  Progress quiet(true);
  const RelaxedCase relaxed = relax_case(c, quiet);
  const Packing& packing = relaxed.packing;
  System s = make_system(packing, c);
  prepare_forces(s, relaxation_time_step(c), nullptr, false);
  const auto& p = s.particles;
  const double t = packing.layer_spacing, y0 = packing.box.lo.y;
  auto row = [&](std::size_t i) { return std::floor((p.position[i].y - y0) / t); };
  std::size_t unlike = 0;  // neighbours in a row where the count changes
  for (std::size_t i = 1; i < p.size(); ++i) {
    ASSERT_LE(p.layer[i - 1], p.layer[i]) << "ordered by layer";
    if (p.layer[i] != p.layer[i - 1]) continue;
    ASSERT_LE(row(i - 1), row(i)) << "sphere " << i;
    if (row(i) != row(i - 1)) continue;
    const std::uint32_t before = s.neighbours.count(i - 1), here = s.neighbours.count(i);
    ASSERT_GE(before, here) << "sphere " << i << " of slab " << p.layer[i];
    if (before == here) EXPECT_LE(p.position[i - 1].x, p.position[i].x) << "sphere " << i;
    else ++unlike;
  }
  EXPECT_GT(unlike, 0u) << "a random packing's spheres have unlike counts";
  // the reordered packing is the relaxed one: its stress is the one relax_case measured
  ForceSample sample;
  sample.geometry = layer_geometry(packing);
  prepare_forces(s, relaxation_time_step(c), &sample, false);
  const auto stress = mean_layer_stress(sample);
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(stress[k], relaxed.stress[k], 1e-9 * std::abs(relaxed.stress[8])) << k;
}

TEST(SlabShares, ASphereGivesEachSlabTheFractionOfItsVolumeInsideIt) {
  const double t = 1.0;
  double w[kShareSlots];
  // r = t / 2 at 0.3 t: a cap of height 0.2 t below the slab, h^2 (3r - h) / (4 r^3) of the sphere
  slab_shares(0.3, 0.5, 0, t, w);
  const double cap = 0.2 * 0.2 * (1.5 - 0.2) / (4.0 * 0.125);
  EXPECT_NEAR(w[kShareReach - 1], cap, 1e-15);
  EXPECT_NEAR(w[kShareReach], 1.0 - cap, 1e-15);
  EXPECT_EQ(w[kShareReach + 1], 0.0);
  // centred on a boundary: half each; inside its slab: whole
  slab_shares(3.0, 0.4, 3, t, w);
  EXPECT_DOUBLE_EQ(w[kShareReach - 1], 0.5);
  EXPECT_DOUBLE_EQ(w[kShareReach], 0.5);
  slab_shares(2.5, 0.4, 2, t, w);
  EXPECT_EQ(w[kShareReach], 1.0);
  // the largest sphere a slab of a quarter of its diameter allows spans five slabs; its shares add up to 1
  slab_shares(4.5, 2.0, 4, t, w);
  double sum = 0.0;
  for (const double x : w) {
    EXPECT_GT(x, 0.0);
    sum += x;
  }
  EXPECT_NEAR(sum, 1.0, 1e-15);
  // its own slab, planes at -/+ r/4 from the centre: (5/4)^2 (7/4) / 4 - (3/4)^2 (9/4) / 4 = 47/128
  EXPECT_NEAR(w[kShareReach], 47.0 / 128.0, 1e-15);
}

namespace {

// The slab stresses the force pass sums for case c's random packing, against each mobile
// sphere's own Love-Weber sum (probe/particle_stress.hpp with V_p = 1) shared by the cap volumes
// of the slab planes, computed here independently.
void expect_slab_stress_of_shared_spheres(const Config& c, const Packing& packing) {
  ASSERT_TRUE(packing.shared_slabs);
  const LayerGeometry g = layer_geometry(packing);
  EXPECT_EQ(g.slab_thickness, packing.layer_spacing);
  System system = make_system(packing, c);
  ForceSample sample;
  sample.geometry = g;
  prepare_forces(system, 1e-8, &sample, true);
  const auto sums = particle_stress(system.particles, system.contacts, 1.0);
  std::vector<double> expected(9 * g.layers, 0.0);
  const auto& p = system.particles;
  int crossing = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.frozen[i]) continue;
    const double z = p.position[i].z, r = p.radius[i];
    crossing += std::floor((z - r) / g.slab_thickness) != std::floor((z + r) / g.slab_thickness);
    for (int k = 0; k < g.layers; ++k) {
      auto below = [&](double plane) {
        const double h = std::clamp(plane - (z - r), 0.0, 2.0 * r);  // the cap below the plane
        return h * h * (3.0 * r - h) / (4.0 * r * r * r);
      };
      const double share = below((k + 1) * g.slab_thickness) - below(k * g.slab_thickness);
      for (int a = 0; a < 9; ++a) expected[9 * k + a] += share * sums[i][a] / g.volume;
    }
  }
  EXPECT_GT(crossing, 100);  // most spheres cross a slab plane: the test tests the sharing
  double largest = 0.0;
  for (const double v : expected) largest = std::max(largest, std::abs(v));
  for (int k = 0; k < g.layers; ++k)
    for (int a = 0; a < 9; ++a) EXPECT_NEAR(sample.layer_stress[9 * k + a], expected[9 * k + a], 1e-12 * largest) << k << " " << a;
}

}  // namespace

TEST(SlabShares, ARandomPackingsSlabStressIsItsSpheresStressesSharedByVolumeAndALatticeKeepsItsLayers) {
  // the normal-spring kernel (linear, frictionless) and the Hertz-Mindlin one
  expect_slab_stress_of_shared_spheres(parse(random_case()), build_packing(parse(random_case())));
  const Config c = parse(random_case("[contact]\nmodel = \"hertz\"\nyoungs_modulus = 7e10\ntangential = \"mindlin\"\n"
                                     "friction = 0.5\n[wave]\ntime_step = 1e-8\n", 1e5));
  const Packing packing = build_packing(c);
  expect_slab_stress_of_shared_spheres(c, packing);
  // a packing file keeps the sharing (from its case)
  const fs::path file = fs::temp_directory_path() / ("granwave-shares-" + std::to_string(::getpid()) + ".h5");
  PackingInfo info;
  info.config_toml = to_toml(c);
  save_packing(file, packing, info);
  EXPECT_TRUE(load_packing(file).shared_slabs);
  fs::remove(file);
  // the lattice: each sphere in its layer whole
  EXPECT_FALSE(build_packing(Config{}).shared_slabs);
  EXPECT_EQ(layer_geometry(build_packing(Config{})).slab_thickness, 0.0);
}

TEST(RandomPacking, TheSameSeedMakesTheSamePackingBitForBitAndAnotherSeedAnother) {
  const Config c = parse(random_case());
  const Packing a = build_packing(c), b = build_packing(c);
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    for (int axis = 0; axis < 3; ++axis) EXPECT_EQ(a.particles.position[i][axis], b.particles.position[i][axis]) << i;
    EXPECT_EQ(a.particles.radius[i], b.particles.radius[i]) << i;
  }
  Config other = c;
  other.packing.seed = 4;
  const Packing d = build_packing(other);
  EXPECT_NE(d.particles.radius[0], a.particles.radius[0]);
}

TEST(RandomPacking, ATargetVolumeFractionIsReachedAndOneBelowJammingIsRefusedByName) {
  const std::string base = "name = \"random\"\n[packing]\nkind = \"random\"\nnx = 5\nny = 5\nlayers = 6\nradius_spread = 0.2\n";
  CompressionReport report;
  build_packing(parse(base + "target_volume_fraction = 0.66\n"), nullptr, &report);
  EXPECT_NEAR(report.volume_fraction, 0.66, 1e-12);
  EXPECT_GT(report.pressure, 0.0);
  try {
    build_packing(parse(base + "target_volume_fraction = 0.55\n"));
    FAIL() << "a packing below jamming was made";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("packing.target_volume_fraction = 0.55"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not jammed"), std::string::npos) << e.what();
  }
}

// packing.copies = 2: the compressed box tiled 2 x 2 across x and y. Each copy holds the spheres
// of the one box, shifted by whole box lengths, and every sphere feels the forces its original
// feels (its neighbours across the box's sides are now those of the next copy): the tiling is
// as static as the box, to rounding.
TEST(RandomPacking, CopiesTileTheCompressedBoxAcrossXAndYAndEachSphereFeelsTheForceOfItsOriginal) {
  const Config one = parse(random_case()), four = parse(random_case("copies = 2\n"));
  const Packing a = build_packing(one), b = build_packing(four);
  ASSERT_EQ(b.particles.size(), 4 * a.particles.size());
  EXPECT_EQ(particle_count(four), 4 * particle_count(one));
  for (int axis = 0; axis < 2; ++axis) EXPECT_DOUBLE_EQ(b.box.length(axis), 2.0 * a.box.length(axis));
  EXPECT_EQ(b.box.length(2), a.box.length(2));
  System sa = make_system(a, one), sb = make_system(b, four);
  prepare_forces(sa, relaxation_time_step(one), nullptr, false);
  prepare_forces(sb, relaxation_time_step(four), nullptr, false);
  const double scale = mean_contact_force(sa);
  // the same spheres in each slab, four times: each sphere of the tiling sits at exactly one
  // original's place plus whole box lengths (cut_into_slabs orders a slab by rows across, so the
  // copies are interleaved, not one after the other)
  std::vector<int> copies(a.particles.size(), 0);
  double worst = 0.0, largest = 0.0;
  for (std::size_t j = 0; j < b.particles.size(); ++j) {
    std::vector<std::size_t> originals;
    for (std::size_t i = 0; i < a.particles.size(); ++i) {
      if (a.particles.layer[i] != b.particles.layer[j]) continue;
      const Vec3 d = b.particles.position[j] - a.particles.position[i];
      const double sx = d.x / a.box.length(0), sy = d.y / a.box.length(1);
      if (std::abs(sx - std::round(sx)) < 1e-9 && std::abs(sy - std::round(sy)) < 1e-9 && d.z == 0.0) originals.push_back(i);
    }
    ASSERT_EQ(originals.size(), 1u) << "sphere " << j << " of the tiling is not at one original's place plus whole box lengths";
    const std::size_t i = originals.front();
    ++copies[i];
    EXPECT_EQ(b.particles.radius[j], a.particles.radius[i]);
    worst = std::max(worst, norm(sb.particles.force[j] - sa.particles.force[i]));
    largest = std::max(largest, norm(sa.particles.force[i]));
  }
  for (std::size_t i = 0; i < a.particles.size(); ++i) EXPECT_EQ(copies[i], 4) << "sphere " << i;
  EXPECT_LE(worst, 1e-9 * scale) << "the largest net force of the box is " << largest;
}

TEST(RandomPacking, ACaseWithBothTargetsNeitherOrTheLatticesKeysIsRefusedWithTheKeyAndTheFix) {
  const std::string base = "[packing]\nkind = \"random\"\nnx = 5\nny = 5\nlayers = 6\n";
  auto refusal = [](const std::string& text) {
    try {
      parse_config(text, "case.toml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refusal(base + "target_pressure = 1e4\ntarget_volume_fraction = 0.66\n").find("exactly one of them"), std::string::npos);
  EXPECT_NE(refusal(base).find("exactly one of them"), std::string::npos);
  EXPECT_NE(refusal(base + "target_pressure = 1e4\npolydispersity = 1\n").find("packing.radius_spread"), std::string::npos);
  EXPECT_NE(refusal(base + "target_pressure = 1e4\nradius_spread = 1.0\n").find("radius_spread < 1"), std::string::npos);
  EXPECT_NE(refusal(base + "target_pressure = 1e4\nboundary_z = \"periodic\"\n").find("frozen_layers"), std::string::npos);
  EXPECT_NE(refusal("[packing]\ntarget_pressure = 1e4\n").find("kind = \"random\""), std::string::npos);
  EXPECT_NE(refusal("[packing]\ncopies = 2\n").find("copies"), std::string::npos);
  const std::string typo = refusal("[packing]\nkind = \"randm\"\n");
  EXPECT_NE(typo.find("packing.kind"), std::string::npos) << typo;
  EXPECT_NE(typo.find("\"random\""), std::string::npos) << typo;
}
