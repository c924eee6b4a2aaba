#pragma once
#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "tidepile/workflow/workflow_file.hpp"

namespace tidepile::workflow {

using Binding = std::map<std::string, std::string>;  ///< axis -> value

/// One concrete run of a stage executable: a stage at one point of the axes it depends on.
struct Instance {
  std::size_t id = 0;
  std::string stage;  ///< the declaring stage (the first, when identical instances merged)
  std::string run;
  Binding binding;                                           ///< only the axes this stage depends on
  std::vector<std::pair<std::string, std::string>> params;   ///< after ${axis} substitution
  std::map<std::string, std::size_t> input_instances;        ///< input name -> upstream instance id
  std::map<std::string, std::filesystem::path> input_files;  ///< input name -> file
  int threads = 0;
  BatchResources batch;                     ///< not in `definition`: it changes no result
  std::string definition;                   ///< canonical text of run, params and inputs: equal text = same instance
  [[nodiscard]] std::string label() const;  ///< "local[material=gravel,site=p_y]"
  /// Its name under outputs/<stage>/: "material=gravel,site=p_y", or the stage's name without axes.
  [[nodiscard]] std::string point_name() const;
};

/// The expanded DAG: instances in topological order (inputs before consumers).
struct Graph {
  std::vector<Instance> instances;
  std::vector<std::string> stage_order;                  ///< stage names, topologically
  std::map<std::string, std::vector<std::string>> axes;  ///< stage -> axes it depends on
  std::vector<Binding> matrix_points;                    ///< the full product of all axes
  /// The instance of `stage` that serves a matrix point.
  [[nodiscard]] std::size_t instance_for(const std::string& stage, const Binding& point) const;
  [[nodiscard]] std::vector<std::size_t> instances_of(const std::string& stage) const;

  std::map<std::pair<std::string, Binding>, std::size_t> lookup;  ///< (stage, its binding) -> instance
};

/// Expands the matrix, merges identical instances (same executable, parameters and inputs) and
/// orders them. Cycles are InputErrors naming the stages on the cycle.
Graph build_graph(const Workflow& workflow);

/// Graphviz or plain-text rendering of the instance graph.
std::string graph_dot(const Graph& graph);
std::string graph_text(const Graph& graph);

}  // namespace tidepile::workflow
