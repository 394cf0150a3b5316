// The case file: defaults, the reference configs, and clear errors for bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <limits>
#include <string>

#include "granwave/core/error.hpp"
#include "granwave/io/config.hpp"

using namespace granwave;

namespace {

// The message of the Error that parsing `text` raises ("" if none).
std::string error_of(const std::string& text) {
  try {
    parse_config(text, "case.toml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Config, DefaultsAreTheReferenceStudy) {
  const Config c = parse_config("", "empty.toml");
  EXPECT_EQ(c.packing.nx, 4);
  EXPECT_EQ(c.packing.ny, 4);
  EXPECT_EQ(c.packing.layers, 200);
  EXPECT_DOUBLE_EQ(c.packing.radius, 1e-3);
  EXPECT_DOUBLE_EQ(c.packing.density, 2000.0);
  EXPECT_DOUBLE_EQ(c.packing.overlap(), 1e-6);
  EXPECT_DOUBLE_EQ(c.contact.stiffness, 1e5);
  EXPECT_DOUBLE_EQ(c.contact.tangential_stiffness, 0.0);
  EXPECT_DOUBLE_EQ(c.contact.damping, 0.0);
  EXPECT_DOUBLE_EQ(c.wave.velocity, 1e-3);
  EXPECT_LE(c.wave.sample_interval, 1e-6);
  // the automatic duration lets the front reach the far end (about 1.5 ms here)
  EXPECT_GT(wave_duration(c), 1.25e-3);
  EXPECT_LT(wave_duration(c), 1.6e-3);
}

TEST(Config, ReferenceConfigsLoadWithTheirPolydispersity) {
  const std::filesystem::path dir = std::filesystem::path(GRANWAVE_SOURCE_DIR) / "configs";
  const std::pair<const char*, double> cases[] = {
      {"monodisperse.toml", 0.0}, {"poly-half-delta.toml", 0.5}, {"poly-delta.toml", 1.0}, {"poly-2delta.toml", 2.0}};
  for (const auto& [file, da] : cases) {
    const Config c = load_config(dir / file);
    EXPECT_DOUBLE_EQ(c.packing.polydispersity, da) << file;
    EXPECT_EQ(c.packing.layers, 200) << file;
  }
}

TEST(Config, ResolvedTomlRoundTrips) {
  Config c = parse_config("name = \"x\"\n[packing]\npolydispersity = 1.5\nseed = 9\n[wave]\nvelocity = 2e-3\n", "a.toml");
  const Config back = parse_config(to_toml(c), "resolved.toml");
  EXPECT_EQ(to_toml(back), to_toml(c));
  EXPECT_EQ(back.name, "x");
  EXPECT_DOUBLE_EQ(back.packing.polydispersity, 1.5);
  EXPECT_EQ(back.packing.seed, 9);
  EXPECT_DOUBLE_EQ(back.wave.velocity, 2e-3);
}

TEST(Config, UnknownKeyNamesItAndSuggestsTheNearest) {
  const std::string m = error_of("[packing]\nradious = 1e-3\n");
  EXPECT_NE(m.find("radious"), std::string::npos) << m;
  EXPECT_NE(m.find("packing.radius"), std::string::npos) << m;
  EXPECT_NE(m.find("case.toml:2"), std::string::npos) << m;
  const std::string s = error_of("[packnig]\nradius = 1e-3\n");
  EXPECT_NE(s.find("[packnig]"), std::string::npos) << s;
  EXPECT_NE(s.find("[packing]"), std::string::npos) << s;
}

TEST(Config, TheDerivedDatasetsOfResultsAreAskedForInTheOutputSection) {
  EXPECT_EQ(Config{}.output.derived, "none");
  EXPECT_EQ(parse_config("[output]\nderived = \"all\"\n", "case.toml").output.derived, "all");
  const std::string typo = error_of("[output]\nderivd = \"all\"\n");
  EXPECT_NE(typo.find("unknown key output.derivd"), std::string::npos) << typo;
  EXPECT_NE(typo.find("did you mean output.derived"), std::string::npos) << typo;
  const std::string value = error_of("[output]\nderived = \"yes\"\n");
  EXPECT_NE(value.find("output.derived"), std::string::npos) << value;
  EXPECT_NE(value.find("\"none\" | \"all\""), std::string::npos) << value;
  EXPECT_EQ(Config{}.output.deflate_level, 1);
  EXPECT_EQ(parse_config("[output]\ndeflate_level = 0\n", "case.toml").output.deflate_level, 0);
  const std::string level = error_of("[output]\ndeflate_level = 12\n");
  EXPECT_NE(level.find("output.deflate_level"), std::string::npos) << level;
  EXPECT_NE(level.find("<= 9"), std::string::npos) << level;
  const std::string section = error_of("[outptu]\nderived = \"all\"\n");
  EXPECT_NE(section.find("did you mean [output]"), std::string::npos) << section;
}

TEST(Config, WrongTypeNamesTheKeyAndTheExpectedType) {
  const std::string m = error_of("[packing]\nlayers = \"many\"\n");
  EXPECT_NE(m.find("packing.layers"), std::string::npos) << m;
  EXPECT_NE(m.find("integer"), std::string::npos) << m;
  const std::string r = error_of("[contact]\nstiffness = \"stiff\"\n");
  EXPECT_NE(r.find("contact.stiffness"), std::string::npos) << r;
  EXPECT_NE(r.find("number"), std::string::npos) << r;
}

TEST(Config, SyntaxErrorGivesTheLine) {
  const std::string m = error_of("[packing]\nnx = 4\nny = = 4\n");
  EXPECT_NE(m.find("case.toml:3"), std::string::npos) << m;
  EXPECT_NE(m.find("syntax"), std::string::npos) << m;
}

TEST(Config, OutOfRangeValuesAreRefusedWithTheAllowedRange) {
  const std::pair<const char*, const char*> cases[] = {
      {"[packing]\nradius = -1e-3\n", "packing.radius"},
      {"[packing]\nradius = 0\n", "packing.radius"},
      {"[packing]\ndensity = 0\n", "packing.density"},
      {"[contact]\nstiffness = -5\n", "contact.stiffness"},
      {"[packing]\nlayers = 0\n", "packing.layers"},
      {"[packing]\nnx = 2\n", "packing.nx"},
      {"[packing]\noverlap_ratio = 1.5\n", "packing.overlap_ratio"},
      {"[packing]\nboundary_z = \"walls\"\n", "packing.boundary_z"},
      {"[wave]\ntime_step = 0\n", "wave.time_step"},
  };
  for (const auto& [text, key] : cases) {
    const std::string m = error_of(text);
    EXPECT_NE(m.find(key), std::string::npos) << text << " -> " << m;
    EXPECT_NE(m.find("allowed"), std::string::npos) << text << " -> " << m;
  }
}

TEST(Config, PolydispersityThatMakesRadiiNonPositiveIsRefused) {
  const std::string m = error_of("[packing]\npolydispersity = 1000\n");
  EXPECT_NE(m.find("packing.polydispersity"), std::string::npos) << m;
  EXPECT_NE(m.find("< 1000"), std::string::npos) << m;  // the largest allowed value
}

TEST(Config, UnstableTimeStepIsRefusedWithASafeValue) {
  const std::string m = error_of("[wave]\ntime_step = 1e-5\nsample_interval = 1e-5\n");
  EXPECT_NE(m.find("wave.time_step"), std::string::npos) << m;
  EXPECT_NE(m.find("stability"), std::string::npos) << m;
  EXPECT_NE(m.find("safe value"), std::string::npos) << m;
}

TEST(Config, SamplingFasterThanTheTimeStepIsRefused) {
  const std::string m = error_of("[wave]\ntime_step = 1e-7\nsample_interval = 1e-8\n");
  EXPECT_NE(m.find("wave.sample_interval"), std::string::npos) << m;
}

TEST(Config, MissingFileIsNamed) {
  try {
    load_config("/nonexistent/case.toml");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/case.toml"), std::string::npos);
  }
}

TEST(Config, TheResolvedCaseWritesEveryNumberInItsShortestFormAndReadsItBackExactly) {
  // 1e-9 as 1e-09, not 1.0000000000000001e-09 (17 digits); and a value with no short form
  // (0.1 + 0.2) keeps every digit it needs: the file still reads back bit for bit.
  Config c = parse_config("[relaxation]\nforce_tolerance = 1e-9\n[wave]\nvelocity = 2e-3\n", "a.toml");
  c.wave.velocity = 0.1 + 0.2;
  const std::string text = to_toml(c);
  EXPECT_NE(text.find("force_tolerance = 1e-09\n"), std::string::npos) << text;
  EXPECT_NE(text.find("velocity = 0.30000000000000004\n"), std::string::npos) << text;
  EXPECT_NE(text.find("stiffness = 100000.0\n"), std::string::npos) << text;  // a float to TOML, not an integer
  EXPECT_EQ(text.find("0000000001"), std::string::npos) << text;
  const Config back = parse_config(text, "resolved.toml");
  EXPECT_EQ(back.relaxation.force_tolerance, 1e-9);
  EXPECT_EQ(back.wave.velocity, 0.1 + 0.2);
  EXPECT_EQ(to_toml(back), text);
  const std::string ref = config_reference();
  EXPECT_EQ(ref.find("0000000001"), std::string::npos) << ref;
  EXPECT_EQ(ref.find("9999999999"), std::string::npos) << ref;
}

TEST(Config, TheReferenceTableHasSevenCellsInEveryRowWhateverItsTextsHold) {
  // Texts such as "max |F|" or the choices "linear" | "hertz" hold bars: escaped (\|), so
  // that a Markdown table keeps its columns.
  const std::string ref = config_reference();
  std::istringstream in(ref);
  int rows = 0;
  for (std::string line; std::getline(in, line);) {
    int bars = 0;
    for (std::size_t i = 0; i < line.size(); ++i) bars += line[i] == '|' && (i == 0 || line[i - 1] != '\\');
    EXPECT_EQ(bars, 8) << line;
    ++rows;
  }
  EXPECT_EQ(static_cast<std::size_t>(rows), schema_keys().size() + 2);  // the header and its rule
  EXPECT_NE(ref.find("\"linear\" \\| \"hertz\""), std::string::npos) << ref;
  EXPECT_NE(ref.find("max \\|F\\|"), std::string::npos) << ref;
}

TEST(Config, AnUnknownKeyIsMatchedAgainstTheKeysOfItsOwnSectionFirst) {
  // wave.time_stpe: wave.time_step, not relaxation.time_step (the same key of another section)
  const std::string wave = error_of("[wave]\ntime_stpe = 1e-7\n");
  EXPECT_NE(wave.find("did you mean wave.time_step?"), std::string::npos) << wave;
  EXPECT_EQ(wave.find("relaxation."), std::string::npos) << wave;
  const std::string relaxation = error_of("[relaxation]\ntime_stpe = 1e-7\n");
  EXPECT_NE(relaxation.find("did you mean relaxation.time_step?"), std::string::npos) << relaxation;
  // the contact law under the names users give it: contact.model, never the top-level name
  for (const char* alias : {"law", "normal", "contact_model", "type"}) {
    const std::string m = error_of(fmt::format("[contact]\n{} = \"hertz\"\nyoungs_modulus = 7e10\n", alias));
    EXPECT_NE(m.find(fmt::format("contact.{}", alias)), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean contact.model?"), std::string::npos) << m;
    EXPECT_EQ(m.find("did you mean name"), std::string::npos) << m;
  }
  // the law written at the top level, or under [packing]: the key and its section
  const std::string top = error_of("model = \"hertz\"\n");
  EXPECT_NE(top.find("did you mean contact.model? (a key of [contact], not of the top level)"), std::string::npos) << top;
  const std::string packing = error_of("[packing]\nstiffness = 1e5\n");
  EXPECT_NE(packing.find("did you mean contact.stiffness? (a key of [contact], not of [packing])"), std::string::npos) << packing;
  // near nothing: the section's keys
  const std::string none = error_of("[wave]\nqqqqqqqq = 1\n");
  EXPECT_NE(none.find("wave.qqqqqqqq"), std::string::npos) << none;
  EXPECT_NE(none.find("the keys of [wave] are velocity, duration, time_step, sample_interval, excited_layer"), std::string::npos) << none;
  // --set of `granwave analyse` suggests the same way
  try {
    with_assignments(Config{}, {"fit_lst_layer=120"}, "analysis", "--set");
    ADD_FAILURE() << "a --set of an unknown key was taken";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean analysis.fit_last_layer?"), std::string::npos) << e.what();
  }
}

TEST(Config, TheReferenceCasesPointOnlyToDocumentsThatExist) {
  const std::filesystem::path source(GRANWAVE_SOURCE_DIR);
  const std::regex document(R"(([A-Za-z0-9_./-]+)\.md\b)");
  int named = 0;
  for (const auto& entry : std::filesystem::directory_iterator(source / "configs")) {
    std::ifstream in(entry.path());
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    for (std::sregex_iterator it(text.begin(), text.end(), document), end; it != end; ++it, ++named)
      EXPECT_TRUE(std::filesystem::exists(source / ((*it)[1].str() + ".md"))) << entry.path() << " names " << (*it)[0];
  }
  EXPECT_GT(named, 0);
}

TEST(Config, ReferenceListsEveryKey) {
  const std::string ref = config_reference();
  for (const char* key : {"packing.nx", "packing.polydispersity", "contact.stiffness", "relaxation.force_tolerance",
                          "wave.sample_interval", "neighbours.skin"})
    EXPECT_NE(ref.find(key), std::string::npos) << key;
}

#include "granwave/study/reference_study.hpp"

TEST(Config, ReferenceConfigFilesAreTheBuiltInReferenceCases) {
  const std::filesystem::path dir = std::filesystem::path(GRANWAVE_SOURCE_DIR) / "configs";
  for (const Config& c : reference_cases()) {
    const Config file = load_config(dir / (c.name + ".toml"));
    EXPECT_EQ(to_toml(file), to_toml(c)) << c.name;
  }
}

TEST(Config, NamesWithQuotesAndBackslashesRoundTrip) {
  const Config c = parse_config("name = 'C:\\x \"quoted\"'\n", "a.toml");
  const Config back = parse_config(to_toml(c), "resolved.toml");
  EXPECT_EQ(back.name, "C:\\x \"quoted\"");
}

// ---- derived counts and limits (one home for validation and the wave run)

TEST(ConfigCounts, TheReferenceCaseTakes15000StepsAndRecords1501Samples) {
  const Config c = load_config(std::filesystem::path(GRANWAVE_SOURCE_DIR) / "configs" / "monodisperse.toml");
  EXPECT_EQ(wave_steps(c), 15000);  // 1.5e-3 s / 1e-7 s
  EXPECT_EQ(sample_every(c), 10);   // 1e-6 s / 1e-7 s
  EXPECT_EQ(wave_samples(c), 1501);
  EXPECT_EQ(particle_count(c), 4 * 4 * 202);  // with the two frozen layers
  EXPECT_EQ(recording_bytes(c), std::size_t{1501} * (200 * 12 + 3) * 8);
  EXPECT_GE(run_memory_bytes(c), 2 * recording_bytes(c));
}

TEST(ConfigCounts, TheCountsAreTheRoundedRatiosTheRunUsedBefore) {
  for (const char* text : {"", "[packing]\nlayers = 30\n", "[wave]\nduration = 2e-4\nsample_interval = 2e-7\n",
                           "[packing]\nlayers = 31\nboundary_z = \"free\"\n"}) {
    const Config c = parse_config(text, "case.toml");
    EXPECT_EQ(wave_steps(c), std::llround(wave_duration(c) / c.wave.time_step)) << text;
    EXPECT_EQ(sample_every(c), std::max<long long>(1, std::llround(c.wave.sample_interval / c.wave.time_step))) << text;
    EXPECT_EQ(wave_samples(c), wave_steps(c) / sample_every(c) + 1) << text;
  }
  EXPECT_EQ(particle_count(parse_config("[packing]\nlayers = 31\nboundary_z = \"free\"\n", "case.toml")), 4 * 4 * 31);
}

TEST(ConfigCounts, CountsThatDoNotFitThrowInsteadOfOverflowing) {
  Config c;
  c.wave.duration = 1e300;  // validate() refuses this; a library user may still ask
  EXPECT_THROW(wave_steps(c), Error);
  c.wave.duration = 0.0;
  c.wave.sample_interval = 1e300;
  EXPECT_THROW(sample_every(c), Error);
}

TEST(ConfigCounts, RecordingBytesSaturateInsteadOfWrappingAround) {
  Config c;
  c.packing.layers = 1'000'000;
  c.wave.duration = 1e5;  // 1e12 steps, every one sampled
  c.wave.sample_interval = c.wave.time_step;
  EXPECT_EQ(recording_bytes(c), std::numeric_limits<std::size_t>::max());
}

TEST(ConfigCounts, ThisMachinesMemoryIsKnown) { EXPECT_GT(physical_memory_bytes(), std::size_t{1} << 26); }

TEST(ConfigLimits, WithoutDampingTheStabilityLimitAndTheRelaxationStepAreAsBefore) {
  const Config c;
  const double m = smallest_mass(c), k = c.contact.stiffness;
  EXPECT_EQ(stability_limit(c), 2.0 / std::sqrt(24.0 * k / m));
  EXPECT_EQ(relaxation_time_step(c), 0.03 * std::sqrt(m / k));
}

TEST(ConfigLimits, DampingLowersTheStabilityLimitAsTheDampedVerletFormulaSays) {
  Config c;
  c.contact.damping = 0.5 * critical_damping(c);
  const double m = smallest_mass(c), k = c.contact.stiffness;
  EXPECT_NEAR(critical_damping(c), 2.0 * std::sqrt(k * m / 2.0), 1e-15);
  const double omega = std::sqrt(24.0 * k / m), zeta = 24.0 * c.contact.damping / m / (2.0 * omega);
  EXPECT_NEAR(stability_limit(c) / ((2.0 / omega) * (std::sqrt(1.0 + zeta * zeta) - zeta)), 1.0, 1e-12);
  EXPECT_LT(stability_limit(c), 2.0 / omega);
  // FIRE's 10x growth stays below the damped limit, so the case validates and relaxes
  EXPECT_LT(10.0 * relaxation_time_step(c), stability_limit(c));
  EXPECT_NO_THROW(validate(c));
}

TEST(ConfigLimits, TheDampedLimitIsWhereTheSchemeOfTheForcePassTurnsUnstable) {
  // One mode x'' + r x' + omega^2 x = 0 stepped as the force pass does (the dashpot force from
  // the half-step velocity): bounded just below the limit, growing just above it.
  const double omega = 1.0;
  for (const double r : {0.0, 0.5, 2.0, 8.0}) {
    const double limit = 2.0 / (std::sqrt(omega * omega + r * r / 4.0) + r / 2.0);
    auto peak = [&](double h) {
      double x = 1.0, v = 0.0, a = -omega * omega * x, biggest = 0.0;
      for (int n = 0; n < 20000; ++n) {
        const double half = v + 0.5 * h * a;
        x += h * half;
        a = -omega * omega * x - r * half;
        v = half + 0.5 * h * a;
        biggest = std::max(biggest, std::abs(x));
      }
      return biggest;
    };
    EXPECT_LT(peak(0.999 * limit), 10.0) << r;
    EXPECT_GT(peak(1.001 * limit), 1e3) << r;
  }
}

TEST(ConfigLimits, BlowUpAdviceNeverSuggestsALargerStep) {
  Config c;
  c.wave.time_step = 1e-5;  // far above the limit (validation refuses it; the run may still be asked)
  std::string m = instability_advice(c);
  const auto at = m.find("try wave.time_step = ");
  ASSERT_NE(at, std::string::npos) << m;
  const double suggested = std::strtod(m.c_str() + at + 21, nullptr);
  EXPECT_GT(suggested, 0.0) << m;
  EXPECT_LE(suggested, 0.5 * c.wave.time_step) << m;
  EXPECT_LE(suggested, 0.5 * stability_limit(c)) << m;
  // a step well below the limit is probably not the cause, and no step is suggested
  c.wave.time_step = 1e-7;
  m = instability_advice(c);
  EXPECT_NE(m.find("probably not the cause"), std::string::npos) << m;
  EXPECT_EQ(m.find("try wave.time_step"), std::string::npos) << m;
}

TEST(ConfigLimits, SafeValuesInMessagesArePositiveAndFinite) {
  // the smallest spheres, the lightest material, the stiffest contacts the ranges allow
  const std::string m = error_of("[packing]\nradius = 1e-9\ndensity = 1e-3\n[contact]\nstiffness = 1e15\n");
  const auto at = m.find("a safe value is ");
  ASSERT_NE(at, std::string::npos) << m;
  const double safe = std::strtod(m.c_str() + at + 16, nullptr);
  EXPECT_GT(safe, 0.0) << m;
  EXPECT_TRUE(std::isfinite(safe)) << m;
}

TEST(ConfigRanges, IntegersAreRangeCheckedBeforeTheyAreNarrowed) {
  const std::string m = error_of("[packing]\nlayers = 30\n[wave]\nexcited_layer = 4294967297\n");
  EXPECT_NE(m.find("wave.excited_layer = 4294967297 is out of range"), std::string::npos) << m;
  EXPECT_NE(m.find("allowed: >= 0 and <= 999999"), std::string::npos) << m;
  for (const KeyInfo& key : schema_keys()) {
    if (key.kind != KeyKind::Integer) continue;
    const auto dot = key.name.find('.');
    const std::string text = fmt::format("[{}]\n{} = 2147483648\n", key.name.substr(0, dot), key.name.substr(dot + 1));
    EXPECT_NE(error_of(text).find(key.name + " = 2147483648 is out of range"), std::string::npos) << key.name;
  }
}

TEST(ConfigRanges, AnIntegerBeyond64BitsNamesTheKeyTheLineAndTheRange) {
  const std::string m = error_of("name = \"x\"\n[packing]\nnx = 4\nseed = 9223372036854775808 # too big\n");
  EXPECT_NE(m.find("case.toml:4:"), std::string::npos) << m;
  EXPECT_NE(m.find("packing.seed = 9223372036854775808 is beyond the 64-bit integers"), std::string::npos) << m;
  EXPECT_NE(m.find("allowed: >= 0 and <= 2147483647"), std::string::npos) << m;
  EXPECT_NE(m.find("fix line 4"), std::string::npos) << m;
}

TEST(ConfigRanges, SubnormalAndAbsurdRealsAreRefusedWithThePlausibleRange) {
  std::string m = error_of("[packing]\nradius = 1e-320\n");
  EXPECT_NE(m.find("packing.radius = 1e-320 is a subnormal number"), std::string::npos) << m;
  EXPECT_NE(m.find("1e-09 .. 10 m"), std::string::npos) << m;
  m = error_of("[wave]\nvelocity = -1e300\n");
  EXPECT_NE(m.find("wave.velocity = -1e+300 m/s is outside the plausible range 0 or 1e-15 .. 1000 m/s in magnitude"), std::string::npos) << m;
  EXPECT_EQ(error_of("[wave]\nvelocity = -1e-3\n"), "");  // a kick downwards is fine
  EXPECT_EQ(error_of("[wave]\nvelocity = 0\n"), "");
}

TEST(ConfigRanges, EveryRealKeyShowsItsPlausibleRangeInTheReference) {
  const std::string ref = config_reference();
  EXPECT_NE(ref.find("| plausible |"), std::string::npos);
  EXPECT_NE(ref.find("| `packing.radius` | number | m | 0.001 | > 0 | 1e-09 .. 10 m |"), std::string::npos) << ref;
  std::size_t reals = 0;
  for (const KeyInfo& key : schema_keys()) reals += key.kind == KeyKind::Real;
  EXPECT_GE(reals, 16u);
}

TEST(ConfigSampling, ASampleIntervalOfTwoStepsIsValidAndRecordsEveryOtherStep) {
  const Config c = parse_config("[wave]\nsample_interval = 2e-7\n", "case.toml");
  EXPECT_EQ(sample_every(c), 2);
}

TEST(ConfigSampling, ASampleIntervalBetweenTwoMultiplesQuotesBoth) {
  const std::string m = error_of("[wave]\nsample_interval = 1.5e-7\n");
  EXPECT_NE(m.find("wave.sample_interval = 1.5e-07 s is not a whole multiple of wave.time_step = 1e-07 s"), std::string::npos) << m;
  EXPECT_NE(m.find("use 1e-07 s or 2e-07 s"), std::string::npos) << m;
  // a multiple off by rounding only is fine
  EXPECT_EQ(error_of("[wave]\ntime_step = 1e-7\nsample_interval = 3e-7\n"), "");
}
