#include "scenarios/reports/plots.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <functional>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"

namespace exo::scenarios {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// A gnuplot double-quoted string literal (backslash escapes are interpreted there).
std::string quoteGp(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + '"';
}

/// A POSIX shell single-quoted word.
std::string quoteSh(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string prettyJoint(std::string n) {
  std::replace(n.begin(), n.end(), '_', ' ');
  return n;
}

std::string formatScript(const PlotFigure& f) {
  std::ostringstream o;
  o << "# exozero: " << f.title << "\n"
    << "# Re-render from this directory: gnuplot " << f.stem << ".gp  (writes " << f.stem << ".png and "
    << f.stem << ".svg)\n"
    << "# Data: data/*.dat, whitespace-separated, columns named in each file's header.\n"
    << "set encoding utf8\n"
    << "do for [ext in \"png svg\"] {\n"
    << "  if (ext eq \"png\") {\n"
    << "    if (strstrt(GPVAL_TERMINALS, \"pngcairo\") > 0) {\n"
    << "      set terminal pngcairo size " << f.width << "," << f.height << " noenhanced font \"sans,10\"\n"
    << "    } else {\n"
    << "      set terminal png size " << f.width << "," << f.height << " noenhanced\n"
    << "    }\n"
    << "  } else {\n"
    << "    set terminal svg size " << f.width << "," << f.height
    << " noenhanced font \"sans,10\" background \"white\"\n"
    << "  }\n"
    << "  set output \"" << f.stem << ".\".ext\n"
    << "  set grid\n"
    << "  set lmargin 10  # panels aligned whatever their tick labels\n"
    << "  set offsets 0, 0, graph 0.05, graph 0.05  # curves on the y range ends stay visible\n"
    << "  set key outside right top vertical\n"
    << "  set multiplot layout " << f.panels.size() << ",1 title " << quoteGp(f.title) << "\n";
  for (std::size_t p = 0; p < f.panels.size(); ++p) {
    const PlotPanel& pn = f.panels[p];
    o << "  set title " << quoteGp(pn.title) << "\n"
      << "  set ylabel " << quoteGp(pn.ylabel) << "\n"
      << "  set yrange " << pn.yrange << "\n"
      << (pn.xlabel.empty() ? std::string("  unset xlabel\n") : "  set xlabel " + quoteGp(pn.xlabel) + "\n")
      << (pn.logx ? "  set logscale x\n" : "  unset logscale x\n")
      << (pn.logy ? "  set logscale y\n" : "  unset logscale y\n")
      << "  plot ";
    for (std::size_t c = 0; c < pn.curves.size(); ++c) {
      const PlotCurve& cv = pn.curves[c];
      o << (c ? ", \\\n       " : "") << quoteGp(cv.file) << " using " << cv.xcol << ":" << cv.ycol
        << " with " << cv.with << " " << cv.style << " title " << quoteGp(cv.title);
    }
    o << "\n";
  }
  o << "  unset multiplot\n"
    << "  set output\n"
    << "}\n";
  return o.str();
}

/// Column layout of a controller's data file (1-based, gnuplot's numbering).
/// Where the columns of a controller's data file start (1-based, gnuplot's), for an exo of n joints.
struct Columns {
  int q{2}, u{7}, e{12}, cuff{17};
  int gains{0};  ///< first K1 column, 0 when the file has no gains
  static Columns forJoints(int n) { return {2, 2 + n, 2 + 2 * n, 2 + 3 * n, 0}; }
};

/// `rows` gives the values of row k; the header names them.
std::string formatData(const std::vector<std::string>& header, std::size_t n,
                       const std::function<void(std::size_t, std::string&)>& row) {
  std::string out = "#";
  for (std::size_t i = 0; i < header.size(); ++i) out += fmt::format(" {}:{}", i + 1, header[i]);
  out += '\n';
  for (std::size_t k : calcDecimation(n, kMaxPlotPoints)) {
    row(k, out);
    out += '\n';
  }
  return out;
}

template <class V>
void appendVec(std::string& out, const V& v) {
  for (const double x : v) out += fmt::format(" {:.7g}", x);
}

std::vector<std::string> jointHeader(const std::vector<std::string>& joints, const std::string& prefix,
                                     const std::string& unit) {
  std::vector<std::string> h;
  for (const std::string& j : joints) h.push_back(fmt::format("{}_{}[{}]", prefix, j, unit));
  return h;
}

}  // namespace

const RunSeries& plottedSeries(const RunResult& r) {
  const bool whole = r.metrics.samples() > 0 && r.series.t.size() == static_cast<std::size_t>(r.metrics.samples());
  return whole || r.preview.t.empty() ? r.series : r.preview;
}

namespace {

std::string formatRunData(const RunResult& r, Columns& cols) {
  const RunSeries& s = plottedSeries(r);
  const std::vector<std::string>& joints = s.exoJoints;
  cols = Columns::forJoints(static_cast<int>(joints.size()));
  std::vector<std::string> h = {"t[s]"};
  for (const auto& part : {jointHeader(joints, "exo_q", "rad"), jointHeader(joints, "u_applied", "N_m"),
                           jointHeader(joints, "E", "N_m")})
    h.insert(h.end(), part.begin(), part.end());
  for (const auto& c : s.cuffNames) h.push_back(fmt::format("cuff_{}_|f|[N]", c));
  const bool gains = !s.gainK1.empty() && s.gainK1.size() == s.t.size();
  cols.gains = gains ? static_cast<int>(h.size()) + 1 : 0;
  if (gains)
    for (const auto& part : {jointHeader(joints, "K1", "N_m"), jointHeader(joints, "K2", "N^0.5_m^0.5"),
                             jointHeader(joints, "K3", "-")})
      h.insert(h.end(), part.begin(), part.end());
  return formatData(h, s.t.size(), [&](std::size_t k, std::string& out) {
    out += fmt::format("{:.6f}", s.t[k]);
    appendVec(out, s.exoQ[k]);
    appendVec(out, s.uApplied[k]);
    appendVec(out, s.tauTrue[k]);
    for (const auto& f : s.cuffForce) out += fmt::format(" {:.7g}", f[k].norm());
    if (gains) {
      appendVec(out, s.gainK1[k]);
      appendVec(out, s.gainK2[k]);
      appendVec(out, s.gainK3[k]);
    }
  });
}

std::string controllerStyle(std::size_t index) { return fmt::format("lw 1.5 lc {}", index + 1); }

}  // namespace

std::string renderFigure(const fs::path& gnuplot, const fs::path& plotsDir, const std::string& stem) {
  const fs::path log = plotsDir / (stem + ".log");
  const std::string cmd = fmt::format("cd {} && {} {} > {} 2>&1", quoteSh(plotsDir.string()),
                                      quoteSh(gnuplot.string()), quoteSh(stem + ".gp"),
                                      quoteSh(log.filename().string()));
  const int status = std::system(cmd.c_str());
  const int rc = status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::string err;
  if (std::error_code existsEc; fs::exists(log, existsEc)) {
    std::istringstream lines(readFile(log));
    // gnuplot's first non-empty line that says what went wrong.
    for (std::string line; std::getline(lines, line);)
      if (line.find_first_not_of(" \t^") != std::string::npos && err.empty() &&
          (rc != 0 || line.find("rror") != std::string::npos))
        err = line;
  }
  bool complete = rc == 0;
  for (const char* ext : {".png", ".svg"}) {
    std::error_code sizeEc;
    if (fs::file_size(plotsDir / (stem + ext), sizeEc) == 0 || sizeEc) complete = false;
  }
  std::error_code ec;
  if (complete && err.empty()) {
    fs::remove(log, ec);
    return {};
  }
  // No half-rendered figure: remove its images, keep the log beside the script.
  for (const char* ext : {".png", ".svg"}) fs::remove(plotsDir / (stem + ext), ec);
  return fmt::format("gnuplot failed on plots/{}.gp (exit status {}): {} (see plots/{}.log)", stem, rc,
                     err.empty() ? "no image written" : err, stem);
}


json PlotReport::toJson() const {
  return {{"rendered", rendered},
          {"reason", reason.empty() ? json(nullptr) : json(reason)},
          {"directory", "plots"},
          {"figures", figures},
          {"skipped", skipped},
          {"formats", json::array({"png", "svg"})},
          {"max_points_per_curve", kMaxPlotPoints}};
}

fs::path findOnPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (!path) return {};
  std::istringstream dirs(path);
  for (std::string d; std::getline(dirs, d, ':');) {
    if (d.empty()) continue;
    const fs::path p = fs::path(d) / program;
    std::error_code ec;
    if (fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0) return p;
  }
  return {};
}

std::vector<std::size_t> calcDecimation(std::size_t n, std::size_t maxPoints) {
  EXO_THROW_UNLESS(maxPoints >= 3, "plots: at least 3 points per curve, got {}", maxPoints);
  std::vector<std::size_t> idx;
  if (n == 0) return idx;
  const std::size_t stride = calcDecimationStride(n, maxPoints);
  for (std::size_t k = 0; k < n; k += stride) idx.push_back(k);
  if (idx.back() != n - 1) idx.push_back(n - 1);
  return idx;
}

PlotReport writeComparisonPlots(const fs::path& runDir, const std::string& scenarioName,
                                const std::vector<const RunResult*>& allRuns) {
  PlotReport rep;
  const fs::path plotsDir = runDir / "plots";
  std::vector<const RunResult*> runs;
  for (const RunResult* r : allRuns)
    if (!plottedSeries(*r).t.empty()) runs.push_back(r);
  if (runs.empty()) {
    rep.reason = "no run has any samples";
    return rep;
  }

  // Data: one file per controller; the human's intended posture from the longest run (the
  // intended motion is the same function of t in every run).
  std::vector<Columns> cols(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i)
    writeFileAtomically(plotsDir / "data" / (runs[i]->controller + ".dat"), formatRunData(*runs[i], cols[i]));
  const RunResult* longest = *std::max_element(runs.begin(), runs.end(), [](const RunResult* a, const RunResult* b) {
    return plottedSeries(*a).t.back() < plottedSeries(*b).t.back();
  });
  std::vector<std::string> ih = {"t[s]"};
  const std::vector<std::string> humanJoints(kJointNames.begin(), kJointNames.end());
  for (const auto& h : jointHeader(humanJoints, "intended_q", "rad")) ih.push_back(h);
  const RunSeries& ls = plottedSeries(*longest);
  writeFileAtomically(plotsDir / "data" / "intended.dat",
                      formatData(ih, ls.t.size(), [&](std::size_t k, std::string& out) {
                        out += fmt::format("{:.6f}", ls.t[k]);
                        appendVec(out, ls.desiredQ[k]);
                      }));
  auto dataFile = [](const RunResult* r) { return "data/" + r->controller + ".dat"; };

  std::vector<PlotFigure> figs;
  // Every run of a comparison has the same exo; the human's intended posture goes over the exo's
  // angles when the exo's joints are the human's (the anatomical exo).
  const std::vector<std::string>& exoJoints = runs.front()->series.exoJoints;
  const int nJoints = static_cast<int>(exoJoints.size());
  const bool sharedJoints = exoJoints == humanJoints;
  auto perJoint = [&](const std::string& stem, const std::string& what, const std::string& symbol,
                      const std::string& unit, int firstCol, bool intended) {
    PlotFigure f{stem, fmt::format("{}: {}", scenarioName, what), 1000, 1400, {}};
    for (int j = 0; j < nJoints; ++j) {
      PlotPanel p{prettyJoint(exoJoints[static_cast<std::size_t>(j)]), j + 1 == nJoints ? "t [s]" : "",
                  fmt::format("{} [{}]", symbol, unit), {}, "[*:*]", false, false};
      for (std::size_t i = 0; i < runs.size(); ++i)
        p.curves.push_back({dataFile(runs[i]), runs[i]->controller, controllerStyle(i), 1, firstCol + j});
      if (intended && sharedJoints) p.curves.push_back({"data/intended.dat", "human intended", "lw 1.5 dt 2 lc rgb \"black\"", 1, 2 + j});
      f.panels.push_back(p);
    }
    figs.push_back(f);
  };
  perJoint("joint_angles", "exo joint angles q per controller (dashed: the human's intended posture)",
           "q", "rad", cols.front().q, true);
  perJoint("exo_torques", "joint torque applied by the exo u (after the actuator model)", "u", "N·m",
           cols.front().u, false);
  perJoint("interaction_torque", "true interaction torque E = tau_int = sum_c J_c' w_c (from the straps)",
           "E", "N·m", cols.front().e, false);

  const std::vector<std::string>& cuffs = runs.front()->series.cuffNames;
  PlotFigure cf{"cuff_forces", fmt::format("{}: cuff force magnitude |f| (force part of the cuff wrench)", scenarioName),
            1000, std::max(500, 280 * static_cast<int>(cuffs.size())), {}};
  for (std::size_t c = 0; c < cuffs.size(); ++c) {
    PlotPanel p{fmt::format("cuff {}", cuffs[c]), c + 1 == cuffs.size() ? "t [s]" : "", "|f| [N]", {}, "[0:*]", false, false};
    for (std::size_t i = 0; i < runs.size(); ++i)
      if (runs[i]->series.cuffNames == cuffs)
        p.curves.push_back({dataFile(runs[i]), runs[i]->controller, controllerStyle(i), 1, cols[i].cuff + static_cast<int>(c)});
    cf.panels.push_back(p);
  }
  if (cuffs.empty()) rep.skipped.push_back("cuff_forces: no cuffs recorded");
  else figs.push_back(cf);

  const auto gainRun = std::find_if(runs.begin(), runs.end(), [](const RunResult* r) { return r->controller == "aitsmc"; });
  const std::size_t gi = static_cast<std::size_t>(gainRun - runs.begin());
  if (gainRun == runs.end()) {
    rep.skipped.push_back("gains: no aitsmc run in this comparison");
  } else if (cols[gi].gains == 0) {
    rep.skipped.push_back("gains: aitsmc recorded no gains");
  } else {
    const std::string source = (*gainRun)->gainSource.empty() ? "" : " - " + (*gainRun)->gainSource;
    PlotFigure gf{"gains", fmt::format("{}: aitsmc reaching-law gains per joint{}", scenarioName, source), 1000, 900, {}};
    const std::vector<std::pair<std::string, std::string>> gains = {
        {"K1", "K1 [N·m]"}, {"K2", "K2 [N^0.5 m^0.5]"}, {"K3", "K3 [-]"}};
    for (std::size_t g = 0; g < gains.size(); ++g) {
      PlotPanel p{gains[g].first, g + 1 == gains.size() ? "t [s]" : "", gains[g].second, {}, "[*:*]", false, false};
      for (int j = 0; j < nJoints; ++j)
        p.curves.push_back({dataFile(*gainRun), prettyJoint(exoJoints[static_cast<std::size_t>(j)]),
                            fmt::format("lw 1.5 lc {}", j + 1), 1, cols[gi].gains + static_cast<int>(g) * nJoints + j});
      gf.panels.push_back(p);
    }
    figs.push_back(gf);
  }

  PlotReport drawn = writeFigures(plotsDir, figs);
  drawn.skipped.insert(drawn.skipped.begin(), rep.skipped.begin(), rep.skipped.end());
  return drawn;
}

PlotReport writeFigures(const fs::path& plotsDir, const std::vector<PlotFigure>& figs) {
  PlotReport rep;
  for (const PlotFigure& f : figs) {
    writeFileAtomically(plotsDir / (f.stem + ".gp"), formatScript(f));
    rep.figures.push_back(f.stem);
  }
  const fs::path gnuplot = findOnPath("gnuplot");
  if (gnuplot.empty()) {
    rep.reason = "gnuplot not found on PATH (scripts and data written; render with: cd plots && gnuplot FIGURE.gp)";
    return rep;
  }
  for (const PlotFigure& f : figs) {
    const std::string err = renderFigure(gnuplot, plotsDir, f.stem);
    if (!err.empty() && rep.reason.empty()) rep.reason = err;
  }
  rep.rendered = rep.reason.empty();
  return rep;
}

std::string formatPlotTable(const std::vector<std::string>& header, const std::vector<std::vector<double>>& rows) {
  std::string out = "#";
  for (std::size_t i = 0; i < header.size(); ++i) out += fmt::format(" {}:{}", i + 1, header[i]);
  out += '\n';
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (i) out += ' ';
      out += fmt::format("{:.9g}", r[i]);
    }
    out += '\n';
  }
  return out;
}

}  // namespace exo::scenarios
