// The scene format: round trip of the resolved scene, and a table of malformed scenes, each
// rejected with a message that names the field, the value and what is allowed.
#include <gtest/gtest.h>

#include <filesystem>

#include "scene.hpp"
#include "toml_reader.hpp"

using namespace granular::scene;

namespace {

const char* kMinimal = R"(version = 1
[system]
particles = 500
volume_fraction = 0.1
[run]
time = 1.0
)";

std::string with(const std::string& extra) {
  return std::string(kMinimal) + extra;
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  text.replace(text.find(from), from.size(), to);
  return text;
}

}  // namespace

TEST(Scene, ResolvedSceneRoundTrips) {
  const Scene s = parse_scene(default_scene_toml(), "default");
  const std::string resolved = to_toml(s);
  const Scene again = parse_scene(resolved, "resolved");
  EXPECT_EQ(to_toml(again), resolved);
  EXPECT_EQ(again.system.particles, 2000);
  ASSERT_TRUE(again.friction && again.heating && again.observe.vdf);
  EXPECT_DOUBLE_EQ(again.friction->mu, 0.1);
  EXPECT_DOUBLE_EQ(again.heating->xi, 0.25);
  EXPECT_DOUBLE_EQ(again.observe.vdf->from, 20.0);
}

TEST(Scene, AbsentSectionsMeanEffectsOff) {
  const Scene s = parse_scene(kMinimal, "minimal");
  EXPECT_FALSE(s.friction);
  EXPECT_FALSE(s.heating);
  EXPECT_FALSE(s.observe.thermo_every);
  EXPECT_FALSE(s.dsmc);
  EXPECT_DOUBLE_EQ(s.run.dt, 0.0005);  // documented default
  EXPECT_NEAR(s.box_length(), std::cbrt(500 * M_PI / 6 / 0.1), 1e-12);
}

// thermo.csv books the friction's work unless the scene says not to, and the resolved scene
// says so only then.
TEST(Scene, ThermoKeepsTheFrictionWorkUnlessTold) {
  const Scene kept = parse_scene(with("[observe]\nthermo_every = 0.1\n"), "x");
  EXPECT_TRUE(kept.observe.thermo_friction_work);
  EXPECT_EQ(to_toml(kept).find("thermo_friction_work"), std::string::npos);
  const Scene dropped =
      parse_scene(with("[observe]\nthermo_every = 0.1\nthermo_friction_work = false\n"), "x");
  EXPECT_FALSE(dropped.observe.thermo_friction_work);
  EXPECT_FALSE(parse_scene(to_toml(dropped), "resolved").observe.thermo_friction_work);
}

TEST(Scene, DefaultsAreWrittenIntoTheResolvedScene) {
  const std::string resolved = to_toml(parse_scene(with("[friction]\n"), "x"));
  EXPECT_NE(resolved.find("mu = 0.1"), std::string::npos);
  EXPECT_NE(resolved.find("dt = 0.0005"), std::string::npos);
  EXPECT_NE(resolved.find("V0 = 10.0"), std::string::npos);
}

TEST(Scene, TheSkinIsAdaptiveUnlessANumberIsNamed) {
  const Scene by_default = parse_scene(kMinimal, "x");
  EXPECT_TRUE(by_default.run.adaptive_skin);
  EXPECT_DOUBLE_EQ(by_default.run.skin, 0.15);  // the first list's
  const std::string resolved = to_toml(by_default);
  EXPECT_NE(resolved.find("auto", resolved.find("skin = ")), std::string::npos) << resolved;
  EXPECT_TRUE(parse_scene(resolved, "resolved").run.adaptive_skin);
  const Scene named_auto = parse_scene(with("skin = \"auto\"\n"), "x");
  EXPECT_TRUE(named_auto.run.adaptive_skin);
  const Scene fixed = parse_scene(with("skin = 0.08\n"), "x");
  EXPECT_FALSE(fixed.run.adaptive_skin);
  EXPECT_DOUBLE_EQ(fixed.run.skin, 0.08);
  const Scene again = parse_scene(to_toml(fixed), "resolved");  // the fixed skin survives
  EXPECT_FALSE(again.run.adaptive_skin);
  EXPECT_DOUBLE_EQ(again.run.skin, 0.08);
}

struct BadScene {
  const char* label;
  std::string text;
  std::vector<std::string> message_parts;
};

class MalformedScene : public ::testing::TestWithParam<BadScene> {};

TEST_P(MalformedScene, IsRejectedWithAClearMessage) {
  const BadScene& c = GetParam();
  try {
    parse_scene(c.text, "bad.toml");
    FAIL() << c.label << ": accepted";
  } catch (const SceneError& e) {
    const std::string what = e.what();
    for (const auto& part : c.message_parts)
      EXPECT_NE(what.find(part), std::string::npos)
          << c.label << ": '" << what << "' lacks '" << part << "'";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Table, MalformedScene,
    ::testing::Values(
        BadScene{"not toml", "version = = 1", {"bad.toml:1", "not valid TOML"}},
        BadScene{"skin neither number nor auto",
                 with("skin = \"fast\"\n"),
                 {"[run] skin = \"fast\"", "(0, 2]", "\"auto\""}},
        BadScene{"skin out of range", with("skin = 3.0\n"), {"[run] skin = 3", "(0, 2]", "auto"}},
        BadScene{"no version", "[system]\nparticles = 5\n", {"version", "required"}},
        BadScene{"unknown version",
                 replace(kMinimal, "version = 1", "version = 7"),
                 {"version = 7", "version 1"}},
        BadScene{"version as string",
                 replace(kMinimal, "version = 1", "version = \"1\""),
                 {"version", "integer"}},
        BadScene{"no system", "version = 1\n[run]\ntime = 1.0\n", {"[system]", "required"}},
        BadScene{
            "no particles", replace(kMinimal, "particles = 500\n", ""), {"particles", "required"}},
        BadScene{"zero particles",
                 replace(kMinimal, "particles = 500", "particles = 0"),
                 {"[system] particles = 0", "in [2, 2147483647]"}},
        BadScene{"negative particles",
                 replace(kMinimal, "particles = 500", "particles = -4"),
                 {"particles = -4"}},
        // Beyond the 32-bit particle indices: refused before anything is allocated.
        BadScene{"too many particles",
                 replace(kMinimal, "particles = 500", "particles = 3000000000"),
                 {"[system] particles = 3000000000", "2147483647"}},
        BadScene{"fractional particles",
                 replace(kMinimal, "particles = 500", "particles = 12.5"),
                 {"particles = 12.5", "integer"}},
        BadScene{"particles as string",
                 replace(kMinimal, "particles = 500", "particles = \"many\""),
                 {"particles = \"many\"", "integer"}},
        BadScene{"phi zero",
                 replace(kMinimal, "volume_fraction = 0.1", "volume_fraction = 0.0"),
                 {"volume_fraction = 0", "(0, 0.74)"}},
        BadScene{"phi negative",
                 replace(kMinimal, "volume_fraction = 0.1", "volume_fraction = -0.2"),
                 {"volume_fraction = -0.2"}},
        BadScene{"phi too large",
                 replace(kMinimal, "volume_fraction = 0.1", "volume_fraction = 0.74"),
                 {"volume_fraction = 0.74", "(0, 0.74)"}},
        BadScene{"phi nan",
                 replace(kMinimal, "volume_fraction = 0.1", "volume_fraction = nan"),
                 {"volume_fraction = nan", "finite"}},
        BadScene{"phi inf",
                 replace(kMinimal, "volume_fraction = 0.1", "volume_fraction = inf"),
                 {"volume_fraction = inf", "finite"}},
        BadScene{"no run", replace(kMinimal, "[run]\ntime = 1.0\n", ""), {"[run]", "required"}},
        BadScene{"no time", replace(kMinimal, "time = 1.0", ""), {"time", "required"}},
        BadScene{
            "zero time", replace(kMinimal, "time = 1.0", "time = 0.0"), {"[run] time = 0", "> 0"}},
        BadScene{"negative dt", with("dt = -0.001\n"), {"[run] dt = -0.001", "(0, 0.05]"}},
        BadScene{"zero dt", with("dt = 0\n"), {"[run] dt = 0"}},
        BadScene{"dt beyond time",
                 replace(kMinimal, "time = 1.0", "time = 0.01\ndt = 0.02"),
                 {"dt = 0.02", "must not exceed"}},
        BadScene{"R2 below R1",
                 with("[potential]\nR1 = 1.0\nR2 = 0.9\n"),
                 {"[potential] R2 = 0.9", "greater than R1 = 1"}},
        BadScene{"R2 equal R1", with("[potential]\nR2 = 1.0\n"), {"R2 = 1", "greater than R1"}},
        BadScene{"negative V0", with("[potential]\nV0 = -1.0\n"), {"V0 = -1", "> 0"}},
        BadScene{"negative mu", with("[friction]\nmu = -0.1\n"), {"[friction] mu = -0.1", ">= 0"}},
        BadScene{"mu as string", with("[friction]\nmu = \"high\"\n"), {"mu = \"high\""}},
        BadScene{"negative xi", with("[heating]\nxi = -0.5\n"), {"[heating] xi = -0.5", ">= 0"}},
        BadScene{"xi nan", with("[heating]\nxi = nan\n"), {"xi = nan", "finite"}},
        BadScene{"unknown key, near",
                 with("[heating]\nxii = 0.5\n"),
                 {"unknown key 'xii' in [heating]", "did you mean 'xi'", "valid: xi"}},
        BadScene{"unknown section",
                 with("[heat]\nxi = 0.5\n"),
                 {"unknown section or key 'heat'", "did you mean 'heating'"}},
        BadScene{"misspelt required section",
                 replace(kMinimal, "[system]", "[sytem]"),
                 {"unknown section or key 'sytem'", "did you mean 'system'"}},
        BadScene{"misspelt run section",
                 replace(kMinimal, "[run]", "[rn]"),
                 {"unknown section or key 'rn'", "did you mean 'run'"}},
        BadScene{"unknown key in system",
                 replace(kMinimal, "particles = 500", "particles = 500\nparticle = 3"),
                 {"'particle'", "did you mean 'particles'"}},
        BadScene{
            "section as value", "version = 1\nsystem = 3\n", {"system = 3", "must be a table"}},
        BadScene{"interval below dt",
                 with("[observe]\nthermo_every = 0.0001\n"),
                 {"thermo_every = 0.0001", ">= [run] dt"}},
        BadScene{"friction work without thermo",
                 with("[observe]\nthermo_friction_work = false\n"),
                 {"[observe] thermo_friction_work", "needs [observe] thermo_every"}},
        BadScene{"friction work not a boolean",
                 with("[observe]\nthermo_every = 0.1\nthermo_friction_work = 0\n"),
                 {"thermo_friction_work", "true or false"}},
        BadScene{"vdf from beyond time",
                 with("[observe]\nvdf = { from = 5.0 }\n"),
                 {"[observe.vdf] from = 5", "< [run] time"}},
        BadScene{"vdf bad key",
                 with("[observe]\nvdf = { form = 0.5 }\n"),
                 {"'form'", "did you mean 'from'"}},
        BadScene{"tagged too many", with("[observe]\ntagged = { count = 501 }\n"), {"count = 501"}},
        BadScene{"negative temperature",
                 with("[init]\ntemperature = -1.0\n"),
                 {"[init] temperature = -1", ">= 0"}},
        BadScene{"empty from", with("[init]\nfrom = \"\"\n"), {"[init] from", "extended-XYZ"}},
        BadScene{"box too small",
                 replace(kMinimal, "particles = 500", "particles = 2"),
                 {"box edge L", "use more particles"}},
        BadScene{"dsmc restitution",
                 with("[dsmc]\nrestitution = 1.5\n"),
                 {"[dsmc] restitution = 1.5", "[0, 1]"}},
        BadScene{"dsmc burn-in",
                 with("[dsmc]\ntime = 10.0\nburn_in = 20.0\n"),
                 {"burn_in = 20", "< [dsmc] time"}},
        BadScene{"non-ASCII text (toml++ 3.3 UB, found by the fuzzer)",
                 "version = 1 \xc3\xa9\n",
                 {"bad.toml:1:13", "non-ASCII"}},
        BadScene{"table header with a bad first character (toml++ 3.3 assert)",
                 "version = 1\n[?nit]\n",
                 {"bad.toml:2:1", "table header"}},
        BadScene{"boolean as number",
                 with("[dsmc]\nfixed_energy = 1\n"),
                 {"fixed_energy = 1", "true or false"}},
        BadScene{"unknown kick law",
                 with("[dsmc]\nkicks = \"laplace\"\n"),
                 {"kicks", "laplace", "\"gaussian\" or \"uniform\""}}),
    [](const ::testing::TestParamInfo<BadScene>& info) {
      std::string name = info.param.label;
      for (char& ch : name)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return name;
    });

TEST(Scene, NonAsciiIsRejectedEvenInComments) {
  // toml++ 3.3 reaches undefined behaviour on some non-ASCII input (found by the fuzzer), so scene
  // files are ASCII throughout; the message says why.
  try {
    parse_scene(std::string("# caf\xc3\xa9\n") + kMinimal, "utf8.toml");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("utf8.toml:1:6: a non-ASCII character"), std::string::npos)
        << e.what();
  }
}

TEST(Scene, UnreadableFileIsAClearError) {
  try {
    load_scene("/nonexistent/scene.toml");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scene.toml: cannot read"),
              std::string::npos);
  }
}

TEST(Scene, MessagesCarryTheLine) {
  try {
    parse_scene(with("[heating]\nxi = -2.0\n"), "bad.toml");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.toml:8"), std::string::npos) << e.what();
  }
}

TEST(EditDistance, SuggestsOnlyNearNames) {
  EXPECT_EQ(nearest("volume_fractoin", {"particles", "volume_fraction", "seed"}),
            "volume_fraction");
  EXPECT_EQ(nearest("zzz", {"particles", "volume_fraction", "seed"}), "");
}

// Every scene the project ships parses: a campaign or a README command that names one must not
// meet a malformed file.
TEST(ShippedScenes, AllParse) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(GRANULAR_DATA_DIR "/scenes")) {
    if (entry.path().extension() != ".toml") continue;
    EXPECT_NO_THROW(load_scene(entry.path().string())) << entry.path();
    ++count;
  }
  EXPECT_GE(count, 8);
}
