#include <gtest/gtest.h>

#include <functional>

#include "tidepile/core/error.hpp"
#include "tidepile/workflow/graph.hpp"

using namespace tidepile;
using namespace tidepile::workflow;

namespace {

Workflow parse(const std::string& text) { return parse_workflow(text, "wf.yaml", "wf", "/tmp"); }

std::string error_of(const std::string& text) {
  try {
    build_graph(parse(text));
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

const char* campaign = R"(version: 1
matrix:
  material: [gravel, glass_beads, smooth]
  site: [p_x, p_y, p_z]
  trajectory: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]
stages:
  body: {run: rubblepile}
  pile: {run: sandpile, params: {material: "${material}"}}
  flyby: {run: flyby, params: {trajectory: "${trajectory}"}, inputs: {body: body}}
  forcing: {run: forcing, params: {site: "${site}"}, inputs: {flyby: flyby, body: body}}
  local: {run: local, inputs: {sandpile: pile, forcing: forcing}}
)";

}  // namespace

// 3 materials × 3 sites × 12 trajectories: each stage runs once per point of the axes it depends on.
TEST(Graph, CampaignExpandsToTheAxesEachStageUses) {
  const Graph g = build_graph(parse(campaign));
  EXPECT_EQ(g.instances_of("body").size(), 1u);
  EXPECT_EQ(g.instances_of("pile").size(), 3u);
  EXPECT_EQ(g.instances_of("flyby").size(), 12u);
  EXPECT_EQ(g.instances_of("forcing").size(), 36u);
  EXPECT_EQ(g.instances_of("local").size(), 108u);
  EXPECT_EQ(g.instances.size(), 1u + 3 + 12 + 36 + 108);
  EXPECT_EQ(g.matrix_points.size(), 108u);
  // Inputs come before their consumers, and a local run reads the matching pile and forcing.
  for (const auto& inst : g.instances)
    for (const auto& [name, up] : inst.input_instances) EXPECT_LT(up, inst.id);
  const Instance& local =
      g.instances[g.instance_for("local", {{"material", "smooth"}, {"site", "p_y"}, {"trajectory", "7"}})];
  EXPECT_EQ(g.instances[local.input_instances.at("sandpile")].binding.at("material"), "smooth");
  EXPECT_EQ(g.instances[local.input_instances.at("forcing")].binding.at("trajectory"), "7");
  EXPECT_EQ(local.label(), "local[material=smooth,site=p_y,trajectory=7]");
}

TEST(Graph, IdenticalInstancesMerge) {
  const Graph g = build_graph(parse(R"(version: 1
matrix: {x: [1, 2]}
stages:
  a: {run: teststage, params: {value: 3}}
  b: {run: teststage, params: {value: 3}}
  c: {run: teststage, params: {value: 3}, over: [x]}
  d: {run: teststage, inputs: {a: c}}
)"));
  // a, b and both points of c have the same executable, parameters and inputs: one instance.
  EXPECT_EQ(g.instances_of("a"), g.instances_of("b"));
  EXPECT_EQ(g.instances_of("c"), g.instances_of("a"));
  EXPECT_EQ(g.instances_of("d").size(), 1u);
  EXPECT_EQ(g.instances.size(), 2u);
}

TEST(Graph, CycleNamesTheStages) {
  const std::string msg = error_of(R"(version: 1
stages:
  a: {run: teststage, inputs: {a: c}}
  b: {run: teststage, inputs: {a: a}}
  c: {run: teststage, inputs: {a: b}}
)");
  EXPECT_NE(msg.find("a cycle a -> c -> b -> a"), std::string::npos) << msg;
}

TEST(Graph, ValidationErrorsNameFileLineAndKey) {
  const auto expect = [](const std::string& text, const std::string& where) {
    const std::string msg = error_of(text);
    EXPECT_NE(msg.find(where), std::string::npos) << msg;
  };
  expect("version: 1\nstages:\n  a: {run: teststage, inputs: {a: nowhere}}\n",
         "wf.yaml:3: 'stages.a.inputs.a': found 'nowhere', expected the name of a stage");
  expect("version: 1\nstages:\n  a:\n    run: teststage\n    params: {value: \"${nope}\"}\n",
         "wf.yaml:5: 'stages.a.params.value': found ${nope}, expected a matrix axis");
  expect("version: 1\nstages:\n  a: {run: teststage, thread: 2}\n", "'stages.a.thread': found an unknown key");
  expect("version: 1\nstages:\n  a: {params: {}}\n", "'stages.a.run': found nothing");
  expect("version: 2\nstages: {a: {run: x}}\n", "wf.yaml:1: 'version': found '2', expected 1");
  expect("version: 1\nmatrix: {x: []}\nstages: {a: {run: x}}\n", "'matrix.x'");
  expect("version: 1\nstages: {a: {run: x, threads: 0}}\n", "'stages.a.threads': found '0'");
  expect("version: 1\nstages: [a, b]\n", "'stages': found a list");
  expect("version: 1\nstages: {a: {run: x}\n", "invalid YAML");
  // Matrix values name files: '../' or a '/' would make links outside the store (issue 29, item 9).
  expect("version: 1\nmatrix: {x: [a, ../up]}\nstages: {a: {run: x}}\n",
         "wf.yaml:2: 'matrix.x': found '../up', expected a value of letters, digits");
  expect("version: 1\nmatrix: {x: [a/b]}\nstages: {a: {run: x}}\n", "'matrix.x': found 'a/b'");
  expect("version: 1\nmatrix: {x: [.hidden]}\nstages: {a: {run: x}}\n", "'matrix.x': found '.hidden'");
  // A repeated key is an error, at any depth (yaml-cpp keeps both; the second stage was dropped).
  expect("version: 1\nstages:\n  a: {run: x}\n  a: {run: y}\n",
         "wf.yaml:4: 'stages.a': found a second time (first on line 3), expected each key once");
  expect("version: 1\nstages:\n  a: {run: x, params: {v: 1, v: 2}}\n", "'stages.a.params.v': found a second time");
  expect("version: 1\n? [a, b]\n: 1\nstages: {a: {run: x}}\n", "found a key that is a list or a map");
  // A list or a map where a text belongs was exit 1 from yaml-cpp ("bad conversion"; item 16).
  expect("version: 1\ndescription: [a, b]\nstages: {a: {run: x}}\n", "wf.yaml:2: 'description': found a list");
  expect("version: 1\nstore: {a: 1}\nstages: {a: {run: x}}\n", "'store': found a map, expected a directory path");
  expect("version: 1\nmatrix: {x: [1]}\nstages: {a: {run: x, over: [[x]]}}\n", "'stages.a.over': found a list");
}

TEST(Graph, SubstitutionAndPlaceholders) {
  EXPECT_EQ(placeholders("${a}-${b}-x"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(substitute("${a}/${a}-${b}", {{"a", "1"}, {"b", "two"}}), "1/1-two");
}

TEST(Graph, DotNamesEveryInstanceAndEdge) {
  const Graph g = build_graph(parse(campaign));
  const std::string dot = graph_dot(g);
  std::size_t edges = 0;
  for (auto pos = dot.find("->"); pos != std::string::npos; pos = dot.find("->", pos + 2)) ++edges;
  EXPECT_EQ(edges, 12u + 2 * 36 + 2 * 108);
  EXPECT_NE(dot.find("label=\"pile[material=gravel]\""), std::string::npos);
}

// {gather: STAGE} fans in: a summary over materials gets every local run of its site, tagged by
// the axes it does not share, and varies only over the axes of its own (site here).
TEST(Graph, GatherFansInTheInstancesThatAgreeOnTheCommonAxes) {
  const Graph g = build_graph(parse(std::string(campaign) + R"(  summary:
    run: report
    params: {site: "${site}"}
    inputs: {local: {gather: local}}
  overview: {run: report, inputs: {pile: {gather: pile}}}
)"));
  EXPECT_EQ(g.instances_of("summary").size(), 3u);  // one per site, not per material or trajectory
  const Instance& summary = g.instances[g.instance_for("summary", {{"site", "p_y"}})];
  EXPECT_EQ(summary.input_instances.size(), 36u);  // 3 materials × 12 trajectories
  for (const auto& [name, up] : summary.input_instances) {
    EXPECT_EQ(g.instances[up].stage, "local");
    EXPECT_EQ(g.instances[up].binding.at("site"), "p_y");
    EXPECT_EQ(name, "local" + g.instances[up].label().substr(std::string("local").size()));
  }
  EXPECT_TRUE(summary.input_instances.count("local[material=gravel,site=p_y,trajectory=2]"));
  const Instance& overview = g.instances[g.instance_for("overview", {})];
  EXPECT_EQ(overview.input_instances.size(), 3u);
  EXPECT_TRUE(overview.input_instances.count("pile[material=smooth]"));
}

TEST(Graph, GatherOfAnUnknownStageIsADanglingInput) {
  EXPECT_NE(error_of("version: 1\nstages:\n  a: {run: report, inputs: {x: {gather: nowhere}}}\n").find("dangling"),
            std::string::npos);
}

// A lookup writes a setting that belongs to one axis value once (a material's quiescence level):
// the stage that uses it varies along that axis alone and gets each value's text.
TEST(Graph, LookupGivesEachAxisValueItsSettingAndVariesAlongThatAxis) {
  const Graph g = build_graph(parse(R"(version: 1
matrix:
  material: [gravel, smooth]
  site: [p_x, p_y]
lookup:
  level: {by: material, values: {gravel: 1.0e-17, smooth: 0}}
stages:
  pile: {run: teststage, params: {value: "${material}"}}
  tuned: {run: teststage, params: {value: "${level}"}}
  local: {run: teststage, params: {value: "${site}", level: "${level}"}, inputs: {a: pile}}
)"));
  ASSERT_EQ(g.axes.at("tuned"), (std::vector<std::string>{"material"}));
  ASSERT_EQ(g.instances_of("local").size(), 4u);
  const auto param = [&](const std::string& stage, const Binding& point, const std::string& key) {
    for (const auto& [k, v] : g.instances[g.instance_for(stage, point)].params)
      if (k == key) return v;
    return std::string("none");
  };
  EXPECT_EQ(param("tuned", {{"material", "gravel"}, {"site", "p_x"}}, "value"), "1.0e-17");
  EXPECT_EQ(param("tuned", {{"material", "smooth"}, {"site", "p_x"}}, "value"), "0");
  EXPECT_EQ(param("local", {{"material", "smooth"}, {"site", "p_y"}}, "level"), "0");
  EXPECT_EQ(param("local", {{"material", "smooth"}, {"site", "p_y"}}, "value"), "p_y");
  // the binding (and so the label and the output's file name) holds the axes, not the lookup
  EXPECT_EQ(g.instances[g.instance_for("tuned", {{"material", "gravel"}})].label(), "tuned[material=gravel]");
}

TEST(Graph, LookupErrorsNameTheKeyAndTheMissingValue) {
  const auto expect = [](const std::string& lookup, const std::string& where) {
    const std::string msg =
        error_of("version: 1\nmatrix: {m: [a, b]}\nlookup:\n  " + lookup + "\nstages: {s: {run: x}}\n");
    EXPECT_NE(msg.find(where), std::string::npos) << msg;
  };
  expect("l: {by: m, values: {a: 1}}", "'lookup.l.values': found no entry for 'b', expected one per value of matrix.m");
  expect("l: {by: m, values: {a: 1, b: 2, c: 3}}", "'lookup.l.values': found 'c', expected a value of matrix.m");
  expect("l: {by: q, values: {a: 1, b: 2}}", "'lookup.l.by': found 'q', expected a matrix axis");
  expect("m: {by: m, values: {a: 1, b: 2}}", "'lookup.m': found 'm', expected a name that is not a matrix axis");
  expect("l: {by: m, value: {a: 1}}", "'lookup.l.value': found an unknown key");
}

// A batch job's resources (--executor slurm) reach each instance and change no definition (so no
// cache key: a result is the same on a cluster and a workstation); a bad value names its key.
TEST(Graph, BatchResourcesReachTheInstancesAndStayOutOfTheirDefinitions) {
  const std::string stage = "version: 1\nstages:\n  s: {run: teststage, params: {value: 1}";
  const Graph plain = build_graph(parse(stage + "}\n"));
  const Graph batch = build_graph(parse(stage + ", memory_mb: 4000, time_limit_s: 7200, resubmits: 3}\n"));
  const Instance& b = batch.instances.at(0);
  EXPECT_DOUBLE_EQ(b.batch.memory_mb, 4000.0);
  EXPECT_DOUBLE_EQ(b.batch.time_limit_s, 7200.0);
  EXPECT_EQ(b.batch.resubmits, 3);
  EXPECT_EQ(b.definition, plain.instances.at(0).definition);
  EXPECT_NE(error_of(stage + ", time_limit_s: -5}\n").find("'stages.s.time_limit_s': found '-5'"), std::string::npos)
      << error_of(stage + ", time_limit_s: -5}\n");
  EXPECT_NE(error_of(stage + ", resubmits: two}\n").find("'stages.s.resubmits': found 'two', expected an integer >= 0"),
            std::string::npos)
      << error_of(stage + ", resubmits: two}\n");
}

// A shard keeps some values of an axis; its instances are the whole campaign's, with the same
// parameters and inputs (so the same cache keys), and its run gets a name of its own.
TEST(Graph, ShardKeepsTheCampaignsInstancesForItsValues) {
  Workflow shard = parse(campaign);
  restrict_matrix(shard, "trajectory=9,1,5");
  restrict_matrix(shard, "material=smooth");
  EXPECT_EQ(shard.name, "wf.trajectory-1-5-9.material-smooth");
  const Graph part = build_graph(shard), whole = build_graph(parse(campaign));
  EXPECT_EQ(part.matrix_points.size(), 9u);
  EXPECT_EQ(part.instances_of("local").size(), 9u);
  EXPECT_EQ(part.instances_of("flyby").size(), 3u);
  for (const auto& inst : part.instances) {
    const Instance& same = whole.instances[whole.instance_for(inst.stage, inst.binding)];
    EXPECT_EQ(inst.params, same.params) << inst.label();
    for (const auto& [input, up] : inst.input_instances)
      EXPECT_EQ(part.instances[up].label(), whole.instances[same.input_instances.at(input)].label());
  }
  const auto error = [&](const std::string& restriction) {
    try {
      Workflow wf = parse(campaign);
      restrict_matrix(wf, restriction);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no InputError");
  };
  EXPECT_NE(error("trajectory=13").find("'--only trajectory': found '13', expected a value of matrix.trajectory"),
            std::string::npos);
  EXPECT_NE(error("pole=p_x").find("a matrix axis of wf.yaml (material, site, trajectory)"), std::string::npos);
  EXPECT_NE(error("material=").find("found no value"), std::string::npos);
}
