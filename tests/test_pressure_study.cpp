// `granwave study pressure` (study/pressure_study.hpp): the power-law fit against exact power
// laws, each pressure's time scales, the refusals, and a small study end to end: the speeds grow
// with the pressure, S below P, the measured P and S speeds near the relaxed theory and below the
// affine one, every realisation in the tables, and the figures.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "granwave/core/error.hpp"
#include "granwave/core/progress.hpp"
#include "granwave/io/config.hpp"
#include "granwave/study/pressure_study.hpp"
#include "test_support.hpp"

using namespace granwave;
namespace fs = std::filesystem;

namespace {

// 4 x 4 mean diameters, 12 slabs: a small frictional Hertz packing of glass.
Config small_glass(const std::string& extra = "") {
  return parse_config("name = \"small-glass\"\n[packing]\nkind = \"random\"\nnx = 4\nny = 4\nlayers = 12\nradius = 0.5e-3\n"
                      "density = 2500.0\nradius_spread = 0.1\ntarget_pressure = 1e5\n[contact]\nmodel = \"hertz\"\n"
                      "youngs_modulus = 7e10\npoisson_ratio = 0.22\ntangential = \"mindlin\"\nfriction = 0.5\n[wave]\n"
                      "velocity = 1e-5\n[analysis]\nreference_layer = 2\nfit_first_layer = 2\nfit_last_layer = 9\n" + extra,
                      "test");
}

using test::error_of;


fs::path scratch(const std::string& name) {
  return fs::temp_directory_path() / ("granwave-pressure-" + std::to_string(::getpid())) / name;
}

}  // namespace

TEST(PowerLaw, RecoversTheExponentOfAnExactPowerLawWithNoError) {
  std::vector<double> p, v;
  for (double x : {1e4, 3e4, 1e5, 1e6, 1e7}) {
    p.push_back(x);
    v.push_back(3.0 * std::pow(x, 0.25));
  }
  const PowerLaw law = power_law(p, v);
  EXPECT_EQ(law.points, 5);
  EXPECT_NEAR(law.exponent, 0.25, 1e-12);
  EXPECT_NEAR(law.error, 0.0, 1e-9);
  // scatter gives an error; NaN speeds (failed picks) are left out; two points have no error
  v[2] *= 1.1;
  v.push_back(NAN);
  p.push_back(2e7);
  const PowerLaw noisy = power_law(p, v);
  EXPECT_EQ(noisy.points, 5);
  EXPECT_GT(noisy.error, 0.0);
  EXPECT_TRUE(std::isnan(power_law({1e4, 1e5}, {1.0, 2.0}).error));
  EXPECT_NEAR(power_law({1e4, 1e5}, {1.0, 2.0}).exponent, std::log10(2.0), 1e-12);
}

TEST(PressureStudy, SummariesGroupTheSeedsOfEachPressureAndGiveLocalExponents) {
  std::vector<PressureRealisation> all;
  for (double p : {1e6, 1e4, 1e5})  // any order
    for (int seed = 1; seed <= 2; ++seed) {
      PressureRealisation r;
      r.target = p;
      r.seed = seed;
      r.pressure = p * (seed == 1 ? 0.99 : 1.01);
      // v ~ p^(1/4) up to 100 kPa, p^(1/6) above
      r.v_p = p <= 1e5 ? std::pow(r.pressure, 0.25) : std::pow(1e5, 0.25) * std::pow(r.pressure / 1e5, 1.0 / 6.0);
      r.v_s = 0.6 * r.v_p;
      r.v_p_affine = r.v_s_affine = r.v_p_relaxed = r.v_s_relaxed = r.v_p_medium = r.v_s_medium = 1.0;
      r.v_p_relaxed = seed == 1 ? NAN : 2.0;  // not computed for one seed
      all.push_back(r);
    }
  const PressureStudy s = summarise_pressure_study(all);
  ASSERT_EQ(s.rows.size(), 3u);
  EXPECT_EQ(s.rows[0].target, 1e4);
  EXPECT_EQ(s.rows[2].target, 1e6);
  EXPECT_EQ(s.rows[1].pressure.count, 2);
  EXPECT_NEAR(s.rows[1].pressure.mean, 1e5, 1e-6);
  EXPECT_EQ(s.rows[1].v_p_relaxed.count, 1);  // the NaN left out
  EXPECT_EQ(s.realisations.size(), 6u);
  ASSERT_EQ(s.exponents.size(), 8u);
  EXPECT_EQ(s.exponents[0].name, "P measured");
  ASSERT_EQ(s.exponents[0].local.size(), 2u);
  // the speed steepens at low pressure: the local exponent above 1/6 there
  EXPECT_NEAR(s.exponents[0].local[0], 0.25, 1e-3);
  EXPECT_NEAR(s.exponents[0].local[1], 1.0 / 6.0, 1e-3);
  EXPECT_GT(s.exponents[0].overall.exponent, 1.0 / 6.0);
  EXPECT_LT(s.exponents[0].overall.exponent, 0.25);
  EXPECT_NEAR(s.exponents[4].overall.exponent, s.exponents[0].overall.exponent, 1e-12);  // S = 0.6 P
  EXPECT_NEAR(s.exponents[1].overall.exponent, 0.0, 1e-12);
  const std::string md = pressure_table_markdown(s);
  EXPECT_NE(md.find("| 1e+04 - 1e+05 Pa |"), std::string::npos) << md;
  EXPECT_NE(md.find("| P measured |"), std::string::npos) << md;
}

TEST(PressureStudy, EachPressureGetsATimeStepThatShrinksAsTheContactsStiffenAndAWholeNumberOfStepsASample) {
  const Config base = small_glass();
  const Config low = pressure_study_run_case(base, 1e4, 1, "p"), high = pressure_study_run_case(base, 1e7, 2, "s");
  EXPECT_EQ(low.packing.target_pressure, 1e4);
  EXPECT_EQ(high.packing.seed, 2);
  EXPECT_EQ(high.wave.mode, "s");
  EXPECT_EQ(low.wave.mode, "p");
  // Hertz: k_n ~ delta^(1/2) ~ p^(1/3), so the contact time ~ p^(-1/6): 1000^(1/6) = 3.16
  EXPECT_NEAR(low.wave.time_step / high.wave.time_step, std::pow(1e3, 1.0 / 6.0), 0.05);
  EXPECT_LE(high.wave.time_step, 0.5 * stability_limit(high) * (1 + 1e-12));
  for (const Config* c : {&low, &high}) {
    const double every = c->wave.sample_interval / c->wave.time_step;
    EXPECT_NEAR(every, std::round(every), 1e-9);
    EXPECT_GE(std::round(every), 1.0);
  }
}

TEST(PressureStudy, RefusesALatticeCaseAFrictionlessLawABadPressureAndARepeatedOne) {
  Config fcc = small_glass();
  fcc.packing.kind = "fcc";
  EXPECT_NE(error_of([&] { pressure_study_run_case(fcc, 1e5, 1, "p"); }).find("packing.kind = \"random\""), std::string::npos);
  Config smooth = small_glass();
  smooth.contact.friction = 0.0;
  EXPECT_NE(error_of([&] { pressure_study_run_case(smooth, 1e5, 1, "p"); }).find("contact.friction"), std::string::npos);
  EXPECT_NE(error_of([&] { pressure_study_run_case(small_glass(), -1e5, 1, "p"); }).find("--pressures"), std::string::npos);
  Progress quiet(true);
  PressureStudySettings twice;
  twice.out = scratch("twice");
  twice.pressures = {1e5, 1e5};
  twice.figures = false;
  EXPECT_NE(error_of([&] { run_pressure_study(small_glass(), twice, quiet); }).find("given twice"), std::string::npos);
  EXPECT_FALSE(fs::exists(twice.out));  // refused before anything is written
  PressureStudySettings none = twice;
  none.pressures.clear();
  EXPECT_NE(error_of([&] { run_pressure_study(small_glass(), none, quiet); }).find("--pressures"), std::string::npos);
}

TEST(PressureStudy, ASmallStudyMeasuresSpeedsThatGrowWithPressureNearTheRelaxedTheoryAndWritesItsTablesAndFigures) {
  PressureStudySettings settings;
  settings.out = scratch("study");
  settings.pressures = {1e4, 1e6};
  settings.seeds = 2;
  settings.force = true;
  settings.figures = std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") == 0;
  Progress quiet(true);
  const PressureStudy study = run_pressure_study(small_glass(), settings, quiet);
  ASSERT_EQ(study.realisations.size(), 4u);
  ASSERT_EQ(study.rows.size(), 2u);
  for (const auto& r : study.realisations) {
    SCOPED_TRACE(testing::Message() << "p " << r.target << " seed " << r.seed);
    // the slabs are a sample of the compressed box (its pressure is held to 5e-4 elsewhere)
    EXPECT_NEAR(r.pressure / r.target, 1.0, 0.2);
    ASSERT_TRUE(std::isfinite(r.v_p) && std::isfinite(r.v_s));
    EXPECT_LT(r.v_s, r.v_p);
    // a disordered packing relaxes: the measured speeds fall below the affine theory, near the relaxed one
    EXPECT_LT(r.v_p, r.v_p_affine);
    EXPECT_LT(r.v_s, r.v_s_affine);
    EXPECT_NEAR(r.v_p / r.v_p_relaxed, 1.0, 0.1);
    EXPECT_NEAR(r.v_s / r.v_s_relaxed, 1.0, 0.1);
    // Walton / Digby is affine too: near the network's affine speed (its fabric is nearly isotropic)
    EXPECT_NEAR(r.v_p_medium / r.v_p_affine, 1.0, 0.1);
    for (const char* mode : {"p", "s"}) {
      const fs::path dir = settings.out / (r.target == 1e4 ? "p-10kPa" : "p-1000kPa") / ("seed-" + std::to_string(r.seed)) / mode;
      EXPECT_TRUE(fs::exists(dir / "results.h5")) << dir;
      EXPECT_TRUE(fs::exists(dir / "analysis.h5")) << dir;
    }
  }
  // 100x the pressure: Hertz's 100^(1/6) = 2.15 at a fixed network; more contacts make it steeper
  EXPECT_GT(study.rows[1].v_p.mean / study.rows[0].v_p.mean, 1.8);
  EXPECT_GT(study.rows[1].v_s.mean / study.rows[0].v_s.mean, 1.8);
  EXPECT_GT(study.rows[1].coordination.mean, study.rows[0].coordination.mean);
  for (const auto& e : study.exponents) {
    EXPECT_EQ(e.overall.points, 4) << e.name;
    EXPECT_GT(e.overall.exponent, 0.12) << e.name;
    EXPECT_LT(e.overall.exponent, 0.25) << e.name;
  }
  std::ifstream csv(settings.out / "realisations.csv");
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 5);  // header + 4
  EXPECT_TRUE(fs::exists(settings.out / "pressure.md"));
  EXPECT_TRUE(fs::exists(settings.out / "pressure.csv"));
  if (settings.figures) {
    EXPECT_TRUE(fs::exists(settings.out / "figures" / "pressure_speeds.png"));
    EXPECT_TRUE(fs::exists(settings.out / "figures" / "pressure_state.png"));
  }
  // a second study into the same folder is refused without --force, naming it
  PressureStudySettings again = settings;
  again.force = false;
  EXPECT_NE(error_of([&] { run_pressure_study(small_glass(), again, quiet); }).find("--force"), std::string::npos);
  fs::remove_all(settings.out.parent_path());
}
