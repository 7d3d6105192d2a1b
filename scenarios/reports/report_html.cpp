#include "scenarios/reports/report_html.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "scenarios/reports/csv_table.h"
#include "scenarios/reports/series_h5.h"
#include "scenarios/reports/export_gltf.h"

namespace exo::scenarios {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr std::size_t kMaxPlotPoints = 1500;  // per curve; a constant stride keeps the shape
constexpr double kViewerFrameRate = 25.0;     // key frames per second of the 3D viewer [1/s]
/// At most this many key frames per controller (a long run's viewer steps more coarsely, so the
/// page stays a few megabytes): 2 minutes at kViewerFrameRate.
constexpr double kMaxViewerFrames = 3000.0;

/// x rounded to `digits` significant digits (the page shows 4; the file stays small), or null.
json rounded(double x, int digits = 5) {
  if (!std::isfinite(x)) return nullptr;
  if (x == 0.0) return 0.0;
  // strtod, not stod: a subnormal (a damped hold decays to one) is a value, not an error.
  return std::strtod(fmt::format("{:.{}g}", x, digits).c_str(), nullptr);
}

json numberOrNull(const json& j) { return j.is_number() ? rounded(j.get<double>()) : json(nullptr); }

/// A value at a JSON pointer ("/cuffs/forearm/rms"), or null where there is none.
json at(const json& j, const std::string& pointer) {
  const json::json_pointer p(pointer);
  return j.contains(p) ? numberOrNull(j.at(p)) : json(nullptr);
}

const json& require(const json& j, const char* key, const fs::path& file, const char* expected) {
  EXO_THROW_UNLESS(j.is_object() && j.contains(key), "{}: key '{}' missing (expected {})", file.string(), key,
                   expected);
  return j.at(key);
}

std::vector<std::string> strings(const json& j) {
  std::vector<std::string> out;
  if (j.is_array())
    for (const auto& s : j)
      if (s.is_string()) out.push_back(s.get<std::string>());
  return out;
}

struct Column {
  std::string name, unit;
};

json tableJson(const std::string& title, const std::vector<Column>& columns, const json& rows,
               const std::string& note = "") {
  json cols = json::array();
  for (const auto& c : columns) cols.push_back({{"name", c.name}, {"unit", c.unit}});
  return {{"title", title}, {"columns", cols}, {"rows", rows}, {"note", note}};
}

// ---- run directories (compare / run) -------------------------------------------------------

/// A run CSV read back: only the rows the page shows (the plots' and the viewer's), the others
/// scanned past.
struct RunCsv {
  std::string controller;
  CsvTable csv;
  fs::path file;
  int column(const std::string& name) const { return csv.findColumn(name + " "); }
  std::size_t rows() const { return csv.totalRows; }
  /// Row `row` of the file (past the end: the last row).
  double value(std::size_t row, int col) const {
    const auto& r = csv.row(std::min(row, csv.totalRows - 1));
    return col >= 0 ? r[static_cast<std::size_t>(col)] : NAN;
  }
};

/// The rows the plots show of runs whose longest has `rows` rows: a constant stride, the last row kept.
std::vector<std::size_t> plotRows(std::size_t rows) {
  const std::size_t stride = std::max<std::size_t>(1, (rows + kMaxPlotPoints - 1) / kMaxPlotPoints);
  std::vector<std::size_t> idx;
  for (std::size_t k = 0; k < rows; k += stride) idx.push_back(k);
  if (rows > 0 && idx.back() != rows - 1) idx.push_back(rows - 1);
  return idx;
}

json runTables(const json& summary, const fs::path& file, const std::vector<std::string>& controllers,
               const std::vector<std::string>& cuffs) {
  std::vector<Column> cols = {{"status", ""},          {"ISE", "N^2 m^2 s"},         {"ITSE", "N^2 m^2 s^2"},
                              {"CE", "N^2 m^2 s"},      {"chattering", "N m/s"},      {"effort ratio", "-"},
                              {"tracking deviation", "rad"}};
  std::vector<std::string> ptrs = {"/status", "/ISE", "/ITSE", "/CE", "/chattering", "/effort_ratio",
                                   "/tracking_deviation"};
  for (const auto& c : cuffs) {
    cols.push_back({c + " cuff RMS", "N"});
    ptrs.push_back("/cuffs/" + c + "/rms");
  }
  for (const auto& c : cuffs) {
    cols.push_back({c + " cuff peak", "N"});
    ptrs.push_back("/cuffs/" + c + "/peak");
  }
  const json& all = require(summary, "controllers", file, "the metrics of each controller");
  json rows = json::array();
  for (const auto& name : controllers) {
    const json& m = require(all, name.c_str(), file, "an entry per controller of controller_order");
    json cells = json::array();
    for (const auto& p : ptrs)
      cells.push_back(p == "/status" ? json(m.value("status", std::string("?"))) : at(m, p));
    rows.push_back({{"label", name}, {"cells", cells}, {"status", m.value("status", std::string("?"))}});
  }
  return json::array({tableJson("Metrics per controller", cols, rows,
                                "E is the true interaction torque from the straps; ISE = int E'E dt; "
                                "cuff forces are the force part of each cuff's wrench, cuff frame. "
                                "Definitions: summary.json 'definitions'.")});
}

/// One figure: a panel per joint (or cuff, or gain) with a curve per controller.
json runFigures(const std::vector<RunCsv>& runs, const std::vector<std::string>& cuffs) {
  static const char* const kJoints[] = {"shoulder_flexion", "shoulder_abduction", "shoulder_rotation",
                                        "elbow_flexion", "pronation"};
  std::size_t rows = 0;
  for (const auto& r : runs) rows = std::max(rows, r.rows());
  const std::vector<std::size_t> idx = plotRows(rows);
  const RunCsv* longest = &runs.front();
  for (const auto& r : runs)
    if (r.rows() > longest->rows()) longest = &r;
  const int tCol = longest->column("t");
  json t = json::array();
  for (std::size_t k : idx) t.push_back(rounded(longest->value(k, tCol), 7));

  auto seriesOf = [&](const RunCsv& r, auto&& valueAt) {
    json v = json::array();
    for (std::size_t k : idx) v.push_back(k < r.rows() ? rounded(valueAt(k)) : json(nullptr));
    return v;
  };
  auto jointFigure = [&](const std::string& title, const std::string& prefix, const std::string& unit,
                         bool withIntended) {
    json panels = json::array();
    for (const char* j : kJoints) {
      json series = json::array();
      for (const auto& r : runs) {
        const int c = r.column(prefix + "_" + j);
        if (c < 0) continue;
        series.push_back({{"name", r.controller}, {"values", seriesOf(r, [&](std::size_t k) { return r.value(k, c); })}});
      }
      if (withIntended) {
        const int c = runs.front().column(std::string("intended_q_") + j);
        if (c >= 0)
          series.push_back({{"name", "intended"}, {"dash", true},
                            {"values", seriesOf(runs.front(), [&](std::size_t k) { return runs.front().value(k, c); })}});
      }
      if (!series.empty()) panels.push_back({{"title", j}, {"series", series}});
    }
    return json{{"title", title}, {"unit", unit}, {"x", "t [s]"}, {"panels", panels}};
  };
  json figures = json::array();
  figures.push_back(jointFigure("Interaction torque E = tau_int (true, from the straps)", "tau_int_true", "N m", false));
  if (!cuffs.empty()) {
    json panels = json::array();
    for (const auto& cuff : cuffs) {
      json series = json::array();
      for (const auto& r : runs) {
        const int fx = r.column("cuff_" + cuff + "_fx"), fy = r.column("cuff_" + cuff + "_fy"),
                  fz = r.column("cuff_" + cuff + "_fz");
        if (fx < 0 || fy < 0 || fz < 0) continue;
        series.push_back({{"name", r.controller}, {"values", seriesOf(r, [&](std::size_t k) {
                             return std::hypot(r.value(k, fx), r.value(k, fy), r.value(k, fz));
                           })}});
      }
      if (!series.empty()) panels.push_back({{"title", cuff}, {"series", series}});
    }
    figures.push_back({{"title", "Cuff force |f| (the force the human applies to the exo at each cuff)"},
                       {"unit", "N"}, {"x", "t [s]"}, {"panels", panels}});
  }
  figures.push_back(jointFigure("Exo joint angles q (the human's intended motion dashed)", "exo_q", "rad", true));
  figures.push_back(jointFigure("Exo joint torque u (applied, after the actuator model)", "u_applied", "N m", false));
  for (const auto& r : runs) {
    if (r.column("gain_k1_shoulder_flexion") < 0) continue;
    json panels = json::array();
    for (const char* g : {"k1", "k2", "k3"}) {
      json series = json::array();
      for (const char* j : kJoints) {
        const int c = r.column(std::string("gain_") + g + "_" + j);
        if (c >= 0) series.push_back({{"name", j}, {"values", seriesOf(r, [&](std::size_t k) { return r.value(k, c); })}});
      }
      panels.push_back({{"title", std::string("K") + g[1]}, {"series", series}});
    }
    figures.push_back({{"title", r.controller + "'s reaching-law gains K1 [N m], K2 [N^0.5 m^0.5], K3 [-] per joint"},
                       {"unit", ""}, {"x", "t [s]"}, {"panels", panels}, {"series_are_joints", true}});
  }
  return {{"t", t}, {"figures", figures}};
}

/// The 3D viewer's data: the bodies' meshes and, per controller, their poses, the cuffs' origins
/// and forces (in ground) at kViewerFrameRate.
json runMotion(const fs::path& summaryFile, const json& summary, const std::vector<RunCsv>& runs,
               const std::vector<std::size_t>& frames) {
  RunGeometry geometry(summaryFile, summary);
  json nodes = json::array();
  for (const auto& n : geometry.nodes()) {
    json v = json::array(), f = json::array();
    for (const auto& p : n.mesh.vertices)
      for (int a = 0; a < 3; ++a) v.push_back(rounded(p[a], 4));
    for (const auto& tri : n.mesh.triangles)
      for (auto i : tri) f.push_back(i);
    nodes.push_back({{"name", n.name}, {"color", {n.color[0], n.color[1], n.color[2]}}, {"vertices", v}, {"triangles", f}});
  }
  const std::vector<std::string>& cuffs = geometry.cuffNames();
  const RunCsv& ref = runs.front();
  const int tCol = ref.column("t");
  json times = json::array();
  for (std::size_t k : frames) times.push_back(rounded(ref.value(k, tCol), 7));
  static const char* const kJoints[] = {"shoulder_flexion", "shoulder_abduction", "shoulder_rotation",
                                        "elbow_flexion", "pronation"};
  json perController = json::object();
  const std::vector<std::string>& exoJoints = geometry.exoJoints();
  const auto nExo = static_cast<Eigen::Index>(exoJoints.size());
  for (const auto& r : runs) {
    std::vector<int> qe;
    std::array<int, 5> qh{};
    for (const std::string& j : exoJoints) qe.push_back(r.csv.column("exo_q_" + j + " ", r.file));
    for (int i = 0; i < 5; ++i) qh[static_cast<std::size_t>(i)] = r.csv.column(std::string("human_q_") + kJoints[i] + " ", r.file);
    std::vector<std::array<int, 3>> fcol;
    for (const auto& c : cuffs)
      fcol.push_back({r.csv.column("cuff_" + c + "_fGx ", r.file), r.csv.column("cuff_" + c + "_fGy ", r.file),
                      r.csv.column("cuff_" + c + "_fGz ", r.file)});
    json poses = json::array(), origins = json::array(), forces = json::array();
    for (std::size_t k : frames) {
      ExoVector a(nExo);
      Vector5 b;
      for (Eigen::Index i = 0; i < nExo; ++i) a[i] = r.value(k, qe[static_cast<std::size_t>(i)]);
      for (int i = 0; i < 5; ++i) b[i] = r.value(k, qh[static_cast<std::size_t>(i)]);
      json p = json::array();
      for (const auto& pose : geometry.posesAt(a, b)) {
        for (int d = 0; d < 3; ++d) p.push_back(rounded(pose.p_GN[d], 5));
        for (double q : {pose.q_GN.x(), pose.q_GN.y(), pose.q_GN.z(), pose.q_GN.w()}) p.push_back(rounded(q, 5));
      }
      poses.push_back(p);
      json o = json::array(), f = json::array();
      for (const auto& x : geometry.cuffOrigins())
        for (int d = 0; d < 3; ++d) o.push_back(rounded(x[d], 5));
      for (const auto& c : fcol)
        for (int d = 0; d < 3; ++d) f.push_back(rounded(r.value(k, c[static_cast<std::size_t>(d)]), 4));
      origins.push_back(o);
      forces.push_back(f);
    }
    perController[r.controller] = {{"poses", poses}, {"cuff_origins", origins}, {"cuff_forces", forces}};
  }
  return {{"nodes", nodes}, {"cuffs", cuffs}, {"t", times}, {"controllers", perController},
          {"force_note", "arrows: the force the human applies to the exo at each cuff (ground frame), from the "
                         "cuff's exo-side origin"}};
}

json runPage(const fs::path& dir, const json& summary) {
  const fs::path file = dir / "summary.json";
  const std::vector<std::string> controllers = strings(require(summary, "controller_order", file, "a list of controllers"));
  EXO_THROW_UNLESS(!controllers.empty(), "{}: key 'controller_order' is empty (expected the controllers that ran)",
                   file.string());
  const std::vector<std::string> cuffs = strings(summary.value("cuff_order", json::array()));
  const json& sc = require(summary, "scenario", file, "the resolved scenario");
  // The CSVs are scanned first (rows, the first one's end time), then read keeping only the rows
  // shown: the plots' and, chosen from the first run's times as it is read, the viewer's frames.
  std::vector<CsvScan> scans;
  std::size_t rows = 0;
  for (const auto& c : controllers) {
    // <controller>.csv, else its group of series.h5 (output.format: hdf5).
    const fs::path csv = runTableSource(dir, c);
    scans.push_back(scanRunTable(dir, c));
    const CsvScan& sc0 = scans.back();
    EXO_THROW_UNLESS(std::any_of(sc0.header.begin(), sc0.header.end(), [](const std::string& h) { return h.rfind("t ", 0) == 0; }),
                     "{}: expected a header with 't [s]' and at least one row", csv.string());
    rows = std::max(rows, sc0.rows);
  }
  const std::vector<std::size_t> shown = plotRows(rows);
  const double frameStep = scans.front().lastFirst / kMaxViewerFrames > 1.0 / kViewerFrameRate
                               ? scans.front().lastFirst / kMaxViewerFrames
                               : 1.0 / kViewerFrameRate;
  std::vector<std::size_t> frames;
  std::vector<RunCsv> runs;
  for (std::size_t i = 0; i < controllers.size(); ++i) {
    const fs::path csv = runTableSource(dir, controllers[i]);
    const std::size_t n = scans[i].rows;
    auto listed = [](const std::vector<std::size_t>& v, std::size_t k) { return std::binary_search(v.begin(), v.end(), k); };
    double next = -1e300;
    auto keep = [&](std::size_t k, double t) {
      bool frame = false;
      if (i == 0) {  // the viewer's frames, from the first run's times
        if (!(t + 1e-12 < next && k + 1 != n)) {
          next = t + frameStep;
          frames.push_back(k);
          frame = true;
        }
      } else {
        frame = listed(frames, k);
      }
      return frame || k + 1 == n || listed(shown, k);
    };
    runs.push_back({controllers[i], readRunTable(dir, controllers[i], keep), csv});
  }
  json page;
  page["kind"] = "run";
  page["title"] = fmt::format("{}: {}", sc.value("name", std::string("run")), fmt::join(controllers, ", "));
  page["subtitle"] = sc.value("description", std::string());
  page["controllers"] = controllers;
  page["tables"] = runTables(summary, file, controllers, cuffs);
  const json plots = runFigures(runs, cuffs);
  page["t"] = plots["t"];
  page["figures"] = plots["figures"];
  page["notes"] = json::array();
  // The viewer needs the joint angles and the ground-frame cuff forces (output.columns may leave them out).
  bool viewerColumns = true;
  for (const auto& r : runs) {
    viewerColumns = viewerColumns && r.csv.findColumn("exo_q_") >= 0 && r.csv.findColumn("human_q_") >= 0;
    for (const auto& c : cuffs) viewerColumns = viewerColumns && r.csv.findColumn("cuff_" + c + "_fGx ") >= 0;
  }
  if (sc.value("mode", std::string("cosim")) == "cosim" && !viewerColumns) {
    page["notes"].push_back("No 3D viewer: the CSVs lack the joint angles or the ground-frame cuff forces "
                            "(the scenario's output.columns left them out).");
  } else if (sc.value("mode", std::string("cosim")) == "cosim") {
    page["motion"] = runMotion(file, summary, runs, frames);
  } else {
    page["notes"].push_back("No 3D viewer: an exo-only run has no human and no cuffs.");
  }
  return page;
}

// ---- sweep directories ---------------------------------------------------------------------

/// From a sweep's kept series (series.h5): the cuff force |f| over time of every controller on
/// the job with the largest ISE (of any controller), at most kMaxPlotPoints per curve.
std::optional<json> sweepSeriesFigure(const fs::path& h5, const json& summary, const std::vector<std::string>& controllers) {
  const json& jobs = summary.at("jobs");
  const std::vector<std::string> cuffs = strings(summary.value("cuff_order", json::array()));
  std::optional<std::size_t> worst;
  double worstIse = -1;
  for (std::size_t j = 0; j < jobs.size(); ++j)
    for (const auto& c : controllers) {
      const json v = at(jobs[j].value("controllers", json::object()).value(c, json::object()), "/ISE");
      if (v.is_number() && v.get<double>() > worstIse && jobs[j].contains("series_group")) {
        worstIse = v.get<double>();
        worst = j;
      }
    }
  if (!worst || cuffs.empty()) return std::nullopt;
  const std::string group = jobs[*worst]["series_group"].get<std::string>();
  std::vector<RunCsv> runs;
  std::size_t rows = 0;
  for (const auto& c : controllers) rows = std::max(rows, scanH5Table(h5, group + "/" + c).rows);
  const std::vector<std::size_t> shown = plotRows(rows);
  for (const auto& c : controllers)
    runs.push_back({c, readH5Table(h5, group + "/" + c, [&](std::size_t k, double) {
                      return std::binary_search(shown.begin(), shown.end(), k);
                    }), h5});
  json t = json::array();
  const RunCsv& first = runs.front();
  for (std::size_t k : shown) t.push_back(k < first.rows() ? rounded(first.value(k, first.column("t")), 7) : json(nullptr));
  json panels = json::array();
  for (const auto& cuff : cuffs) {
    json series = json::array();
    for (const auto& r : runs) {
      const int fx = r.column("cuff_" + cuff + "_fx"), fy = r.column("cuff_" + cuff + "_fy"), fz = r.column("cuff_" + cuff + "_fz");
      if (fx < 0 || fy < 0 || fz < 0) continue;
      json v = json::array();
      for (std::size_t k : shown)
        v.push_back(k < r.rows() ? rounded(std::hypot(r.value(k, fx), r.value(k, fy), r.value(k, fz))) : json(nullptr));
      series.push_back({{"name", r.controller}, {"values", v}});
    }
    if (!series.empty()) panels.push_back({{"title", cuff}, {"series", series}});
  }
  if (panels.empty()) return std::nullopt;
  return json{{"title", fmt::format("Cuff force |f| of {} (the job with the largest ISE, {:.4g} N^2 m^2 s), from {}",
                                    jobs[*worst]["subject"].value("name", group), worstIse, kSeriesFile)},
              {"unit", "N"}, {"x", "t [s]"}, {"t", t}, {"panels", panels}};
}

json sweepPage(const fs::path& dir, const json& summary) {
  const fs::path file = dir / "summary.json";
  const std::vector<std::string> controllers = strings(require(summary, "controller_order", file, "a list of controllers"));
  const json& dist = require(summary, "distributions", file, "the metric distributions per controller");
  const json& jobs = require(summary, "jobs", file, "one record per job");
  const json& sc = require(summary, "scenario", file, "the resolved scenario");
  json page;
  page["kind"] = "sweep";
  page["title"] = fmt::format("sweep of {}: {} jobs", sc.value("name", std::string("?")), jobs.size());
  page["subtitle"] = sc.value("description", std::string());
  page["controllers"] = controllers;
  // One table: a row per metric, per controller its mean, sd and max over the jobs.
  std::vector<std::string> metrics;
  for (const auto& c : controllers)
    for (const auto& [name, v] : require(dist, c.c_str(), file, "a distribution per controller").items())
      if (std::find(metrics.begin(), metrics.end(), name) == metrics.end()) metrics.push_back(name);
  std::vector<Column> cols = {{"unit", ""}, {"n", ""}};
  for (const auto& c : controllers)
    for (const char* s : {"mean", "sd", "max"}) cols.push_back({c + " " + s, ""});
  json rows = json::array();
  for (const auto& m : metrics) {
    const json& first = dist[controllers.front()].contains(m) ? dist[controllers.front()][m] : json::object();
    json cells = {first.value("unit", std::string()), first.value("n", 0)};
    for (const auto& c : controllers) {
      const json& v = dist[c].contains(m) ? dist[c][m] : json::object();
      for (const char* s : {"mean", "sd", "max"}) cells.push_back(numberOrNull(v.value(s, json())));
    }
    rows.push_back({{"label", m}, {"cells", cells}});
  }
  json tables = json::array({tableJson("Distribution over the jobs (summary.json 'distributions'; the worst "
                                       "subject of each metric is in table.txt)", cols, rows)});
  page["tables"] = tables;
  json x = json::array(), labels = json::array();
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    x.push_back(j);
    labels.push_back(jobs[j].contains("subject") ? jobs[j]["subject"].value("name", std::string("?")) : "?");
  }
  json panels = json::array();
  for (const auto& m : metrics) {
    const bool wanted = m == "ISE" || m == "chattering" || m == "effort_ratio" || m == "tracking_deviation" ||
                        (m.rfind("cuffs/", 0) == 0 && m.size() > 4 && m.substr(m.size() - 4) == "/rms");
    if (!wanted) continue;
    json series = json::array();
    for (const auto& c : controllers) {
      json v = json::array();
      for (const auto& job : jobs) v.push_back(job.contains("controllers") ? at(job["controllers"].value(c, json::object()), "/" + m) : json(nullptr));
      series.push_back({{"name", c}, {"values", v}});
    }
    const std::string unit = dist[controllers.front()].contains(m) ? dist[controllers.front()][m].value("unit", std::string()) : "";
    panels.push_back({{"title", fmt::format("{} [{}]", m, unit)}, {"series", series}});
  }
  page["t"] = x;
  page["x_labels"] = labels;
  page["figures"] = json::array({{{"title", "Per job (one point per subject and controller)"}, {"unit", ""},
                                  {"x", "job"}, {"points", true}, {"panels", panels}}});
  page["notes"] = json::array();
  const fs::path h5 = dir / kSeriesFile;
  const json info = summary.value("info", json::object());
  if (info.contains("series") && fs::exists(h5)) {
    if (auto fig = sweepSeriesFigure(h5, summary, controllers)) page["figures"].push_back(*fig);
    page["notes"].push_back(fmt::format("Every run's time series is kept in {} (one group per subject and run; "
                                        "exozero.load_run(DIR, controller, group=...)); no 3D viewer.", kSeriesFile));
  } else {
    page["notes"].push_back("A sweep keeps each run's metrics, not its time series (run it with --keep-series to "
                            "keep them): no 3D viewer.");
  }
  return page;
}

// ---- evaluation directories ----------------------------------------------------------------

json evaluatePage(const fs::path& dir, const json& summary) {
  const fs::path file = dir / "summary.json";
  const json& scenarios = require(summary, "scenarios", file, "the results per scenario");
  json page;
  page["kind"] = "evaluate";
  page["title"] = fmt::format("evaluation: {} scenarios", scenarios.size());
  page["subtitle"] = "held-out subjects; means over the subjects on which every controller finished";
  std::vector<std::string> controllers;
  const std::vector<std::pair<std::string, std::string>> metrics = {
      {"ISE", "N^2 m^2 s"}, {"ITSE", "N^2 m^2 s^2"}, {"CE", "N^2 m^2 s"}, {"chattering", "N m/s"},
      {"cuff_rms", "N"},   {"cuff_peak", "N"},       {"effort_ratio", "-"}, {"tracking_deviation", "rad"}};
  json tables = json::array(), figures = json::array();
  std::size_t maxSubjects = 0;
  for (const auto& [name, s] : scenarios.items()) {
    const json& cs = require(s, "controllers", file, "the results per controller");
    std::vector<Column> cols;
    for (const auto& [m, u] : metrics) {
      cols.push_back({m + " mean", u});
      cols.push_back({m + " sd", u});
    }
    cols.push_back({"stops", ""});
    cols.push_back({"wins", ""});
    json rows = json::array(), panels = json::array();
    for (const auto& [c, v] : cs.items()) {
      if (std::find(controllers.begin(), controllers.end(), c) == controllers.end()) controllers.push_back(c);
      json cells = json::array();
      for (const auto& [m, u] : metrics) {
        cells.push_back(at(v, "/" + m + "/finished/mean"));
        cells.push_back(at(v, "/" + m + "/finished/sd"));
      }
      cells.push_back(v.value("stops", 0));
      cells.push_back(s.contains("wins") ? s["wins"].value(c, json(0)) : json(0));
      rows.push_back({{"label", c}, {"cells", cells}});
    }
    for (const char* m : {"ISE", "cuff_rms", "chattering"}) {
      json series = json::array();
      for (const auto& [c, v] : cs.items()) {
        json vals = json::array();
        if (v.contains(m) && v[m].contains("values"))
          for (const auto& x : v[m]["values"]) vals.push_back(numberOrNull(x));
        maxSubjects = std::max(maxSubjects, vals.size());
        series.push_back({{"name", c}, {"values", vals}});
      }
      panels.push_back({{"title", m}, {"series", series}});
    }
    tables.push_back(tableJson(name, cols, rows));
    figures.push_back({{"title", name + ": per subject"}, {"unit", ""}, {"x", "subject"}, {"points", true},
                       {"panels", panels}});
  }
  json x = json::array();
  for (std::size_t i = 0; i < maxSubjects; ++i) x.push_back(i);
  for (auto& f : figures)  // uPlot wants every series as long as x
    for (auto& p : f["panels"])
      for (auto& s : p["series"])
        while (s["values"].size() < maxSubjects) s["values"].push_back(nullptr);
  page["controllers"] = controllers;
  page["tables"] = tables;
  page["t"] = x;
  page["figures"] = figures;
  page["notes"] = json::array({"An evaluation keeps each run's metrics, not its time series: no 3D viewer."});
  return page;
}

/// JSON placed inside <script type="application/json">: "</" would end the element.
std::string scriptSafe(std::string s) {
  for (std::size_t p = s.find("</"); p != std::string::npos; p = s.find("</", p + 3)) s.replace(p, 2, "<\\/");
  return s;
}

std::string htmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

std::string formatReport(const fs::path& dir) {
  const json summary = readRunSummary(dir);
  const fs::path file = dir / "summary.json";
  json page;
  if (summary.value("kind", std::string()) == "sweep") page = sweepPage(dir, summary);
  else if (summary.contains("scenarios") && summary.contains("subjects")) page = evaluatePage(dir, summary);
  else if (summary.contains("controller_order") && summary.contains("controllers")) page = runPage(dir, summary);
  else
    EXO_THROW("{}: not a run, sweep or evaluation summary (expected key 'controller_order', 'kind: sweep' or "
              "'scenarios')", file.string());
  page["versions"] = summary.value("versions", json::object());
  std::string html;
  html += "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += "<title>exozero: " + htmlEscape(page["title"].get<std::string>()) + "</title>\n";
  // Errors are collected from the first line on, so the browser test sees every one.
  html += "<script>window.exozeroErrors=[];addEventListener('error',function(e){exozeroErrors.push(String("
          "e.message||(e.target&&e.target.src)||e));},true);addEventListener('unhandledrejection',function(e)"
          "{exozeroErrors.push(String(e.reason));});(function(){var ce=console.error.bind(console);console.error="
          "function(){exozeroErrors.push(Array.prototype.map.call(arguments,String).join(' '));ce.apply(null,"
          "arguments);};})();</script>\n";
  html += "<style>\n" + reportPageStyle() + "\n</style>\n</head>\n<body>\n";
  html += "<noscript>This report needs JavaScript (inlined in this file; nothing is downloaded).</noscript>\n";
  html += "<div id=\"app\"></div>\n";
  html += "<script id=\"exozero-data\" type=\"application/json\">" + scriptSafe(page.dump()) + "</script>\n";
  html += "<script>\n" + reportPageScript() + "\n</script>\n</body>\n</html>\n";
  return html;
}

fs::path writeReport(const fs::path& dir) {
  const fs::path out = dir / "report.html";
  writeFileAtomically(out, formatReport(dir));
  return out;
}

}  // namespace exo::scenarios
