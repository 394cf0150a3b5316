// The case file: defaults, the reference configs, and clear errors for bad input.
#include <gtest/gtest.h>

#include <filesystem>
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
