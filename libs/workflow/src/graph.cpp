#include "tidepile/workflow/graph.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <functional>
#include <set>

#include "tidepile/core/error.hpp"

namespace tidepile::workflow {

namespace {

/// Stage names with every stage after the stages it reads (depth-first; a back edge is a cycle).
std::vector<std::string> topological_stages(const Workflow& wf) {
  std::vector<std::string> order, path;
  std::map<std::string, int> state;  // 0 unvisited, 1 on the current path, 2 done
  std::function<void(const StageDecl&)> visit = [&](const StageDecl& s) {
    if (state[s.name] == 2) return;
    path.push_back(s.name);
    if (state[s.name] == 1) {
      const auto first = std::find(path.begin(), path.end(), s.name);
      std::string cycle;
      for (auto it = first; it != path.end(); ++it) cycle += (cycle.empty() ? "" : " -> ") + *it;
      throw InputError(InputProblem{fmt::format("{}:{}", wf.source, s.line), "stages." + s.name, "a cycle " + cycle,
                                    "stages that do not depend on themselves"});
    }
    state[s.name] = 1;
    for (const auto& [input, ref] : s.inputs)
      if (!ref.is_file()) visit(*wf.find(ref.stage));
    state[s.name] = 2;
    path.pop_back();
    order.push_back(s.name);
  };
  for (const auto& s : wf.stages) visit(s);
  return order;
}

std::vector<std::string> stage_axes(const Workflow& wf, const StageDecl& s,
                                    const std::map<std::string, std::vector<std::string>>& known) {
  std::set<std::string> used(s.over.begin(), s.over.end());
  for (const auto& [key, text] : s.params)
    for (const auto& name : placeholders(text)) {
      const Lookup* lookup = wf.find_lookup(name);
      used.insert(lookup != nullptr ? lookup->by : name);
    }
  for (const auto& [input, ref] : s.inputs)
    if (!ref.is_file() && !ref.gather) used.insert(known.at(ref.stage).begin(), known.at(ref.stage).end());
  std::vector<std::string> ordered;  // matrix declaration order
  for (const auto& axis : wf.matrix)
    if (used.count(axis.name)) ordered.push_back(axis.name);
  return ordered;
}

/// Every combination of values of the given axes.
std::vector<Binding> product(const Workflow& wf, const std::vector<std::string>& axes) {
  std::vector<Binding> points{{}};
  for (const auto& name : axes) {
    const auto axis = std::find_if(wf.matrix.begin(), wf.matrix.end(), [&](const Axis& a) { return a.name == name; });
    std::vector<Binding> next;
    for (const auto& point : points)
      for (const auto& value : axis->values) {
        Binding b = point;
        b[name] = value;
        next.push_back(std::move(b));
      }
    points = std::move(next);
  }
  return points;
}

Binding restrict_to(const Binding& point, const std::vector<std::string>& axes) {
  Binding b;
  for (const auto& axis : axes) b[axis] = point.at(axis);
  return b;
}

/// "[axis=value,...]" of a binding ("" when empty).
std::string bracketed(const Binding& binding) {
  if (binding.empty()) return "";
  std::string text = "[";
  for (const auto& [axis, value] : binding) text += (text.size() > 1 ? "," : "") + axis + "=" + value;
  return text + "]";
}

}  // namespace

std::string Instance::point_name() const {
  std::string name;
  for (const auto& [axis, value] : binding) name += (name.empty() ? "" : ",") + axis + "=" + value;
  return name.empty() ? stage : name;
}

std::string Instance::label() const { return stage + bracketed(binding); }

std::size_t Graph::instance_for(const std::string& stage, const Binding& point) const {
  return lookup.at({stage, restrict_to(point, axes.at(stage))});
}

std::vector<std::size_t> Graph::instances_of(const std::string& stage) const {
  std::set<std::size_t> ids;
  for (const auto& [key, id] : lookup)
    if (key.first == stage) ids.insert(id);
  return {ids.begin(), ids.end()};
}

namespace {
/// The instances of `stage` whose bindings agree with `point` on the axes both have, by id.
std::set<std::size_t> gathered_instances(const Graph& g, const std::string& stage, const Binding& point) {
  std::set<std::size_t> ids;
  for (const auto& [key, id] : g.lookup) {
    if (key.first != stage) continue;
    const bool agrees = std::all_of(key.second.begin(), key.second.end(), [&](const auto& axis_value) {
      const auto it = point.find(axis_value.first);
      return it == point.end() || it->second == axis_value.second;
    });
    if (agrees) ids.insert(id);
  }
  return ids;
}
}  // namespace

Graph build_graph(const Workflow& wf) {
  Graph g;
  g.stage_order = topological_stages(wf);
  std::map<std::string, std::size_t> by_definition;
  for (const auto& name : g.stage_order) {
    const StageDecl& s = *wf.find(name);
    g.axes[name] = stage_axes(wf, s, g.axes);
    for (const Binding& binding : product(wf, g.axes[name])) {
      const auto values = wf.with_lookups(binding);
      Instance inst;
      inst.stage = name;
      inst.run = s.run;
      inst.binding = binding;
      inst.threads = s.threads;
      inst.batch = s.batch;
      inst.definition = "run=" + s.run + "\n";
      for (const auto& [key, text] : s.params) {
        inst.params.emplace_back(key, substitute(text, values));
        inst.definition += "param " + key + "=" + inst.params.back().second + "\n";
      }
      for (const auto& [input, ref] : s.inputs) {
        if (ref.is_file()) {
          inst.input_files[input] = ref.file;
          inst.definition += "file " + input + "=" + ref.file.string() + "\n";
        } else if (ref.gather) {
          for (const std::size_t up : gathered_instances(g, ref.stage, binding)) {
            const std::string tagged = input + bracketed(g.instances[up].binding);
            inst.input_instances[tagged] = up;
            inst.definition += fmt::format("input {}=#{}\n", tagged, up);
          }
        } else {
          const std::size_t up = g.lookup.at({ref.stage, restrict_to(binding, g.axes[ref.stage])});
          inst.input_instances[input] = up;
          inst.definition += fmt::format("input {}=#{}\n", input, up);
        }
      }
      const auto [it, fresh] = by_definition.emplace(inst.definition, g.instances.size());
      if (fresh) {
        inst.id = g.instances.size();
        g.instances.push_back(std::move(inst));
      }
      g.lookup[{name, binding}] = it->second;
    }
  }
  std::vector<std::string> all_axes;
  for (const auto& axis : wf.matrix) all_axes.push_back(axis.name);
  g.matrix_points = product(wf, all_axes);
  return g;
}

std::string graph_text(const Graph& g) {
  std::string out;
  for (const auto& inst : g.instances) {
    out += fmt::format("{} (tidepile-{})\n", inst.label(), inst.run);
    for (const auto& [input, up] : inst.input_instances)
      out += fmt::format("  {} <- {}\n", input, g.instances[up].label());
    for (const auto& [input, file] : inst.input_files) out += fmt::format("  {} <- {}\n", input, file.string());
  }
  return out;
}

std::string graph_dot(const Graph& g) {
  std::string out = "digraph tidepile {\n  rankdir=LR;\n  node [shape=box];\n";
  for (const auto& inst : g.instances) out += fmt::format("  n{} [label=\"{}\"];\n", inst.id, inst.label());
  for (const auto& inst : g.instances)
    for (const auto& [input, up] : inst.input_instances)
      out += fmt::format("  n{} -> n{} [label=\"{}\"];\n", up, inst.id, input);
  return out + "}\n";
}

}  // namespace tidepile::workflow
