#include <gtest/gtest.h>

#include "tidepile/cli/params.hpp"
#include "tidepile/core/error.hpp"

using namespace tidepile;
using namespace tidepile::cli;

namespace {

ParamTable demo_table() {
  ParamTable t;
  t.real("gravity", "m/s^2", 1.0e-4, "uniform gravity", positive())
      .integer("grains", "1", 1683, "number of free grains", at_least(1))
      .flag("coriolis", true, "include the Coriolis term")
      .choice("material", "glass_beads", {"gravel", "glass_beads", "smooth"}, "material")
      .real_list("distances", "m", {1.0, 2.0}, "distances", non_negative())
      .text("label", "run", "free text");
  return t;
}

std::string error_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const InputError& e) {
    EXPECT_EQ(e.code(), ExitCode::bad_input);
    return e.what();
  }
  return "no InputError";
}

}  // namespace

TEST(Params, DefaultsThenYamlThenCommandLine) {
  const ParamTable t = demo_table();
  Params p(t);
  EXPECT_EQ(p.real("gravity"), 1.0e-4);
  p.apply_yaml("gravity: 2.5e-4\ngrains: 10\ndistances: [3, 4.5]\nmaterial: gravel\n", "run.yaml");
  p.apply_assignment("gravity=3e-4");
  p.apply_assignment("coriolis=false");
  EXPECT_EQ(p.real("gravity"), 3e-4);
  EXPECT_EQ(p.integer("grains"), 10);
  EXPECT_FALSE(p.flag("coriolis"));
  EXPECT_EQ(p.text("material"), "gravel");
  EXPECT_EQ(p.real_list("distances"), (std::vector<double>{3.0, 4.5}));
  EXPECT_TRUE(p.is_default("label"));
  EXPECT_FALSE(p.is_default("gravity"));
}

TEST(Params, UnknownKeySuggestsTheClosest) {
  const ParamTable t = demo_table();
  Params p(t);
  const std::string msg = error_of([&] { p.apply_assignment("gravty=1e-4"); });
  EXPECT_NE(msg.find("'gravty'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'gravity'"), std::string::npos) << msg;
  const std::string far = error_of([&] { p.apply_assignment("zzzzzzzzzz=1"); });
  EXPECT_EQ(far.find("did you mean"), std::string::npos) << far;
}

TEST(Params, WrongTypeRangeAndNonFiniteNameKeyValueAndExpectation) {
  const ParamTable t = demo_table();
  Params p(t);
  const std::string type = error_of([&] { p.apply_yaml("gravity: fast\n", "run.yaml"); });
  EXPECT_NE(type.find("run.yaml:1"), std::string::npos) << type;
  EXPECT_NE(type.find("'gravity'"), std::string::npos) << type;
  EXPECT_NE(type.find("found 'fast'"), std::string::npos) << type;
  EXPECT_NE(type.find("a finite number in m/s^2, > 0"), std::string::npos) << type;
  const std::string range = error_of([&] { p.apply_assignment("gravity=-1"); });
  EXPECT_NE(range.find("found '-1'"), std::string::npos) << range;
  const std::string nan = error_of([&] { p.apply_assignment("gravity=nan"); });
  EXPECT_NE(nan.find("found 'nan'"), std::string::npos) << nan;
  EXPECT_NE(error_of([&] { p.apply_assignment("gravity=inf"); }), "no InputError");
  EXPECT_NE(error_of([&] { p.apply_assignment("grains=1.5"); }), "no InputError");
  EXPECT_NE(error_of([&] { p.apply_assignment("material=sand"); }).find("one of gravel, glass_beads, smooth"),
            std::string::npos);
  EXPECT_NE(error_of([&] { p.apply_yaml("distances: [1, -2]\n", "run.yaml"); }), "no InputError");
  EXPECT_NE(error_of([&] { p.apply_yaml("grains: [1, 2]\n", "run.yaml"); }), "no InputError");
  EXPECT_NE(error_of([&] { p.apply_yaml("gravity: [1\n", "bad.yaml"); }).find("invalid YAML"), std::string::npos);
  EXPECT_EQ(p.real("gravity"), 1.0e-4) << "a rejected value must not be applied";
}

// A key given twice in a parameter block is an error naming both lines, not "the last wins".
TEST(Params, ARepeatedKeyIsAnError) {
  Params p(demo_table());
  const std::string msg = error_of([&] { p.apply_yaml("grains: 10\ngravity: 1e-4\ngrains: 20\n", "run.yaml"); });
  EXPECT_NE(msg.find("run.yaml:3: 'grains': found a second time (first on line 1)"), std::string::npos) << msg;
}

TEST(Params, YamlRoundTripsExactly) {
  const ParamTable t = demo_table();
  Params p(t);
  p.apply_assignment("gravity=0.1");
  p.apply_assignment("distances=1e-10,3");
  Params q(t);
  q.apply_yaml(p.to_yaml(), "printed");
  EXPECT_EQ(q.real("gravity"), 0.1);
  EXPECT_EQ(q.real_list("distances"), (std::vector<double>{1e-10, 3.0}));
  EXPECT_EQ(q.to_yaml(), p.to_yaml());
  EXPECT_NE(p.to_yaml().find("distances: [1.0e-10, 3.0]  # [m] distances"), std::string::npos) << p.to_yaml();
}

TEST(Params, JsonSchemaCarriesTypesBoundsDefaultsAndUnits) {
  const std::string schema = params_json_schema("demo", demo_table());
  EXPECT_NE(schema.find("\"gravity\": {\"type\": \"number\", \"exclusiveMinimum\": 0, \"default\": 0.0001"),
            std::string::npos)
      << schema;
  EXPECT_NE(schema.find("\"x-unit\": \"m/s^2\""), std::string::npos);
  EXPECT_NE(schema.find("\"enum\": [\"gravel\", \"glass_beads\", \"smooth\"]"), std::string::npos);
  EXPECT_NE(schema.find("\"additionalProperties\": false"), std::string::npos);
}
