// The run directory's index.html (issue 30, item 8): what a scientist opens first. It links, by
// relative paths through outputs/, every artifact, log and parameter block of the run, the
// manifest, the campaign table and the report pages, so that a copied store still resolves.
#include <fmt/format.h>

#include <cctype>
#include <string_view>

#include "tidepile/core/progress.hpp"
#include "tidepile/core/text_file.hpp"
#include "tidepile/core/version.hpp"
#include "tidepile/workflow/runner.hpp"

namespace fs = std::filesystem;

namespace tidepile::workflow {

namespace {

std::string escaped(std::string_view text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// A relative href: each path segment percent-encoded where a URL needs it (",", "=" and "/"
/// stay: they are the link tree's own names).
std::string href(const fs::path& relative) {
  std::string out;
  for (const unsigned char c : relative.generic_string()) {
    if (std::isalnum(c) || std::string_view("-._~/,=").find(static_cast<char>(c)) != std::string_view::npos) {
      out += static_cast<char>(c);
    } else {
      out += fmt::format("%{:02X}", c);
    }
  }
  return out;
}

std::string link(const fs::path& relative, const std::string& text) {
  return fmt::format("<a href=\"{}\">{}</a>", href(relative), escaped(text));
}

}  // namespace

void Runner::write_run_index(const std::vector<Outcome>& outcomes) const {
  const fs::path dir = run_dir();
  std::string rows, reports, versions;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const Instance& inst = graph_.instances[i];
    const Outcome& o = outcomes[i];
    const fs::path where = fs::path("outputs") / inst.stage / inst.point_name();
    std::string output = "—", log = "—", params = "—";
    if (!o.output.empty()) {
      const fs::path entry = where.string() + ".d";
      output =
          link(where.string() + o.output.extension().string(), o.output.extension() == ".h5" ? "artifact" : "output");
      log = link(entry / "log.txt", "log");
      params = link(entry / "params.yaml", "parameters");
      if (fs::exists(o.output.parent_path() / "index.html"))
        reports +=
            "<li>" + link(entry / "index.html", inst.label() + ": figures and the comparison with the paper") + "</li>";
    } else if (const fs::path failed_log = fs::path("logs") / (inst.label() + ".log"); fs::exists(dir / failed_log)) {
      log = link(failed_log, "log");
    }
    rows += fmt::format(
        "<tr class={}><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.1f}</td><td>{}</td><td>{}</td>"
        "<td>{}</td><td><code>{}</code></td></tr>\n",
        to_string(o.status), escaped(inst.label()), escaped(inst.run), escaped(to_string(o.status)),
        escaped(o.status == Status::cached ? "" : o.reason), o.wall_s, output, log, params,
        escaped(o.key.substr(0, 12)));
  }
  for (const auto& [run, t] : tools_)
    versions += fmt::format("<li>tidepile-{}: {}</li>", escaped(run), escaped(t.version));
  std::string tables = link("manifest.yaml", "manifest.yaml");
  for (const char* name : {"campaign.csv", "campaign-shared.csv", "campaign.h5"})
    if (fs::exists(dir / name)) tables += ", " + link(name, name);
  const std::string page = fmt::format(
      "<!doctype html><meta charset=utf-8><title>{0}</title>\n"
      "<style>body{{font-family:sans-serif;max-width:80em;margin:auto}}table{{border-collapse:collapse}}"
      "td,th{{border:1px solid #ccc;padding:.2em .4em;text-align:left}}tr.FAILED{{color:#b00}}</style>\n"
      "<h1>{0}</h1>\n<p>{1}</p>\n<ul><li>workflow: <code>{2}</code></li><li>runner: tidepile {3}</li>"
      "<li>written: {4}</li><li>store: <code>{5}</code></li><li>records: {6}</li></ul>\n"
      "{7}<h2>Instances</h2>\n<table><tr><th>instance</th><th>runs</th><th>status</th><th>why it ran</th>"
      "<th>run time [s]</th><th>artifact</th><th>log</th><th>parameters</th><th>key</th></tr>\n{8}</table>\n"
      "<h2>Stage versions</h2>\n<ul>{9}</ul>\n",
      escaped(workflow_.name), escaped(workflow_.description), escaped(workflow_.source), escaped(version()),
      utc_now_text(), escaped(fs::relative(store_.root(), dir).string()), tables,
      reports.empty() ? "" : "<h2>Report</h2>\n<ul>" + reports + "</ul>\n", rows, versions);
  write_text_file(run_index(), page);
}

}  // namespace tidepile::workflow
