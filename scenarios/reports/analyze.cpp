#include "scenarios/reports/analyze.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/atomic_file.h"
#include "core/error.h"
#include "scenarios/reports/csv_table.h"
#include "scenarios/reports/series_h5.h"
#include "scenarios/reports/plots.h"
#include "scenarios/format/scenario.h"
#include "scenarios/reports/subject_features.h"

namespace exo::scenarios {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string g(const json& v, int w = 10) {
  return v.is_number() ? fmt::format("{:>{}.4g}", v.get<double>(), w) : fmt::format("{:>{}}", "-", w);
}

std::string style(std::size_t i) { return fmt::format("lw 1.5 lc {}", i + 1); }

struct Output {
  json result;
  std::string table;
  std::map<std::string, std::string> data;  ///< plots/data/NAME -> contents
  std::vector<PlotFigure> figures;
};

/// The vectors of the three columns from `column` ("cuff_forearm_fx", then _fy, _fz) of a run's
/// table; empty when the table lacks the column.
std::vector<Vector3> cuffVectors(const CsvTable& csv, const std::string& column) {
  std::vector<Vector3> v;
  const int k = csv.findColumn(column + " ");
  if (k < 0) return v;
  const auto i = static_cast<std::size_t>(k);
  for (const auto& r : csv.rows) v.emplace_back(r[i], r[i + 1], r[i + 2]);
  return v;
}

/// A run directory: the CSVs of each controller.
Output analyzeRunDir(const fs::path& dir, const json& summary, const StrapAnalysisOptions& o) {
  Output out;
  const Scenario sc = loadScenarioString(summary.at("scenario").dump(), (dir / "summary.json").string());
  const auto controllers = summary.at("controller_order").get<std::vector<std::string>>();
  const auto cuffs = summary.at("cuff_order").get<std::vector<std::string>>();
  EXO_THROW_UNLESS(!cuffs.empty(), "{}: the run has no cuffs to analyse (exo-only scenario?)", dir.string());
  out.table = fmt::format(
      "strap forces of {} ({}): threshold {} N, cut-off {} Hz; hf_share = power of |f| above the cut-off "
      "/ total (Hann-windowed FFT of |f| minus its mean)\n",
      sc.name, dir.string(), o.threshold, o.cutoff);
  out.table += fmt::format("{:<10} {:<10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}\n", "controller", "cuff",
                           "rms [N]", "peak [N]", "above [s]", "hf_share", "|Z| [Ns/m]", "phase [deg]");
  json res = json::object();
  std::vector<PlotPanel> panels(cuffs.size());
  for (std::size_t c = 0; c < cuffs.size(); ++c)
    panels[c] = PlotPanel{"cuff " + cuffs[c], c + 1 == cuffs.size() ? "f [Hz]" : "", "power of |f| [N^2]", {}, "[*:*]", true, true};
  for (std::size_t i = 0; i < controllers.size(); ++i) {
    const std::string& name = controllers[i];
    if (summary["controllers"][name]["status"] != "ok" && summary["controllers"][name]["status"] != "safety_stop") {
      res[name] = nullptr;
      continue;
    }
    const fs::path file = runTableSource(dir, name);  // <name>.csv, else series.h5 (output.format: hdf5)
    const CsvTable csv = readRunTable(dir, name);
    std::vector<double> t;
    for (const auto& r : csv.rows) t.push_back(r[0]);
    const auto drive = findDriveWindow(sc, t.back());
    std::vector<std::vector<double>> spectra;
    std::vector<double> freq;
    for (std::size_t c = 0; c < cuffs.size(); ++c) {
      const auto f = cuffVectors(csv, fmt::format("cuff_{}_fx", cuffs[c]));
      EXO_THROW_UNLESS(!f.empty(), "{}: no column 'cuff_{}_fx'", file.string(), cuffs[c]);
      const auto fG = cuffVectors(csv, fmt::format("cuff_{}_fGx", cuffs[c]));
      const auto vG = cuffVectors(csv, fmt::format("cuff_{}_vGx", cuffs[c]));
      const json a = analyzeCuff({cuffs[c], &t, &f, fG.empty() ? nullptr : &fG, vG.empty() ? nullptr : &vG}, o, drive);
      res[name][cuffs[c]] = a;
      const json z = a.contains("impedance") ? a["impedance"] : json::object();
      out.table += fmt::format("{:<10} {:<10} {} {} {} {} {} {}\n", name, cuffs[c], g(a["rms"]), g(a["peak"]),
                               g(a["time_above"]), g(a["hf_share"]), g(z.value("magnitude", json())),
                               g(z.value("phase", json())));
      std::vector<double> mag;
      for (const auto& x : f) mag.push_back(x.norm());
      const PowerSpectrum ps = calcPowerSpectrum(mag, (t.back() - t.front()) / static_cast<double>(t.size() - 1));
      freq = ps.frequency;
      spectra.push_back(ps.power);
    }
    // Spectrum data (bins 1.., at most kMaxPlotPoints of them by a constant stride).
    std::vector<std::string> header = {"f[Hz]"};
    for (const auto& c : cuffs) header.push_back("P_" + c + "[N^2]");
    std::vector<std::vector<double>> rows;
    for (std::size_t k : calcDecimation(freq.size() - 1, kMaxPlotPoints)) {
      std::vector<double> row = {freq[k + 1]};
      for (const auto& s : spectra) row.push_back(std::max(s[k + 1], 1e-30));
      rows.push_back(row);
    }
    out.data["spectrum_" + name + ".dat"] = formatPlotTable(header, rows);
    for (std::size_t c = 0; c < cuffs.size(); ++c)
      panels[c].curves.push_back({"data/spectrum_" + name + ".dat", name, style(i), 1, static_cast<int>(c) + 2});
  }
  out.result = {{"kind", "run"}, {"threshold", o.threshold}, {"cutoff", o.cutoff},
                {"method", "hf_share: one-sided power of the Hann-windowed, mean-removed |f| (radix-2 FFT, zero-padded "
                           "to a power of two) above the cut-off over all bins above 0 Hz; impedance: least-squares "
                           "Z = sum_a F_a conj(V_a) / sum_a |V_a|^2 of the ground-frame complex amplitudes at the "
                           "drive frequency over whole periods of the first sinusoid segment (its first period "
                           "skipped)"},
                {"controllers", res}};
  out.figures.push_back({"cuff_spectra", fmt::format("{}: power spectrum of the cuff force magnitude |f| (cut-off {} Hz)",
                                                     sc.name, o.cutoff),
                         1000, std::max(500, 300 * static_cast<int>(cuffs.size())), panels});
  return out;
}

/// A sweep directory: the records in summary.json.
Output analyzeSweepDir(const fs::path& dir, const json& summary) {
  Output out;
  const auto controllers = summary.at("controller_order").get<std::vector<std::string>>();
  const auto cuffs = summary.at("cuff_order").get<std::vector<std::string>>();
  const json& jobs = summary.at("jobs");
  const json& info = summary.at("info");
  const auto& features = subjectFeatureKeys();
  auto at = [](const json& j, const std::string& p) {
    const json::json_pointer ptr(p);
    return j.contains(ptr) && j.at(ptr).is_number() ? j.at(ptr).get<double>() : std::nan("");
  };
  out.table = fmt::format("strap forces over the sweep {} ({} jobs): threshold {} N, cut-off {} Hz\n", dir.string(),
                          jobs.size(), info.at("threshold").get<double>(), info.at("cutoff").get<double>());
  json dist = json::object(), corr = json::object();
  for (const auto& c : controllers) {
    out.table += fmt::format("\n{}: cuff metric distributions over jobs (mean, sd, min, max)\n", c);
    for (const auto& cu : cuffs)
      for (const char* m : {"rms", "peak", "time_above", "hf_share"}) {
        std::vector<double> x;
        for (const auto& j : jobs) x.push_back(at(j["controllers"][c], fmt::format("/strap_analysis/{}/{}", cu, m)));
        const Distribution d = calcDistribution(x);
        dist[c][cu][m] = {{"n", d.n}, {"mean", d.mean}, {"sd", d.sd}, {"min", d.min}, {"max", d.max}};
        out.table += fmt::format("  {:<10} {:<10} n {:>3} {} {} {} {}\n", cu, m, d.n, g(d.mean), g(d.sd), g(d.min), g(d.max));
      }
    out.table += fmt::format("{}: correlation of subject parameters with cuff RMS force (Pearson r | Spearman rho, n)\n", c);
    out.table += fmt::format("  {:<18}", "parameter");
    for (const auto& cu : cuffs) out.table += fmt::format(" {:>22}", cu);
    out.table += "\n";
    for (const auto& f : features) {
      std::vector<double> x;
      for (const auto& j : jobs) x.push_back(j["subject"][f].get<double>());
      out.table += fmt::format("  {:<18}", f);
      for (const auto& cu : cuffs)
        for (const char* m : {"rms", "peak"}) {
          std::vector<double> y;
          for (const auto& j : jobs) y.push_back(at(j["controllers"][c], fmt::format("/cuffs/{}/{}", cu, m)));
          const Correlation k = calcCorrelation(x, y);
          auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
          corr[c][cu][m][f] = {{"pearson", num(k.pearson)}, {"spearman", num(k.spearman)}, {"n", k.n}};
          if (std::string(m) == "rms")
            out.table += fmt::format(" {:>22}", std::isfinite(k.pearson)
                                                    ? fmt::format("{:+.2f} | {:+.2f}, {}", k.pearson, k.spearman, k.n)
                                                    : fmt::format("- ({})", k.n));
        }
      out.table += "\n";
    }
  }
  // Scatter data: one row per job, features then each cuff's rms and peak.
  const std::vector<std::string> plotted = {"body_mass", "height", "strength_factor", "upper_arm_length", "forearm_length"};
  for (std::size_t i = 0; i < controllers.size(); ++i) {
    std::vector<std::string> header = features;
    for (const auto& cu : cuffs) {
      header.push_back("rms_" + cu + "[N]");
      header.push_back("peak_" + cu + "[N]");
    }
    std::vector<std::vector<double>> rows;
    for (const auto& j : jobs) {
      std::vector<double> r;
      for (const auto& f : features) r.push_back(j["subject"][f].get<double>());
      for (const auto& cu : cuffs) {
        r.push_back(at(j["controllers"][controllers[i]], "/cuffs/" + cu + "/rms"));
        r.push_back(at(j["controllers"][controllers[i]], "/cuffs/" + cu + "/peak"));
      }
      rows.push_back(r);
    }
    out.data["sweep_" + controllers[i] + ".dat"] = formatPlotTable(header, rows);
  }
  for (std::size_t cu = 0; cu < cuffs.size(); ++cu) {
    PlotFigure f{"cuff_" + cuffs[cu] + "_vs_subject",
                 fmt::format("cuff {}: RMS force per job against subject parameters", cuffs[cu]), 1000, 1400, {}};
    for (const auto& p : plotted) {
      const int xcol = static_cast<int>(std::find(features.begin(), features.end(), p) - features.begin()) + 1;
      PlotPanel pn{p, p, "rms |f| [N]", {}, "[0:*]", false, false};
      for (std::size_t i = 0; i < controllers.size(); ++i)
        pn.curves.push_back({"data/sweep_" + controllers[i] + ".dat", controllers[i], fmt::format("pt 7 ps 0.8 lc {}", i + 1),
                             xcol, static_cast<int>(features.size() + 2 * cu) + 1, "points"});
      f.panels.push_back(pn);
    }
    out.figures.push_back(f);
  }
  out.result = {{"kind", "sweep"}, {"threshold", info["threshold"]}, {"cutoff", info["cutoff"]}, {"jobs", jobs.size()},
                {"distributions", dist}, {"correlations", corr}};

  // Apparent impedance against the drive frequency (mean over the subjects at each frequency).
  std::vector<double> freqs;
  for (const auto& j : jobs)
    if (j["frequency"].is_number()) freqs.push_back(j["frequency"].get<double>());
  std::sort(freqs.begin(), freqs.end());
  freqs.erase(std::unique(freqs.begin(), freqs.end()), freqs.end());
  if (!freqs.empty()) {
    json imp = json::object();
    out.table += "\napparent impedance at the drive frequency, mean over subjects: |Z| [N s/m], phase [deg]\n";
    out.table += fmt::format("{:<10} {:<10} {:>8} {:>10} {:>10} {:>4}\n", "controller", "cuff", "f [Hz]", "|Z|", "phase", "n");
    std::vector<PlotPanel> panels;
    for (std::size_t cu = 0; cu < cuffs.size(); ++cu) {
      panels.push_back({"cuff " + cuffs[cu] + ": |Z| = |F|/|v|", "", "|Z| [N s/m]", {}, "[*:*]", true, true});
      panels.push_back({"cuff " + cuffs[cu] + ": phase of Z", cu + 1 == cuffs.size() ? "drive frequency [Hz]" : "",
                        "phase [deg]", {}, "[*:*]", true, false});
    }
    for (std::size_t i = 0; i < controllers.size(); ++i) {
      const auto& c = controllers[i];
      std::vector<std::vector<double>> rows;
      for (double fr : freqs) {
        std::vector<double> row = {fr};
        for (const auto& cu : cuffs) {
          std::vector<double> mag, ph;
          for (const auto& j : jobs)
            if (j["frequency"].is_number() && j["frequency"].get<double>() == fr) {
              mag.push_back(at(j["controllers"][c], "/strap_analysis/" + cu + "/impedance/magnitude"));
              ph.push_back(at(j["controllers"][c], "/strap_analysis/" + cu + "/impedance/phase"));
            }
          const Distribution dm = calcDistribution(mag), dp = calcDistribution(ph);
          imp[c][cu].push_back({{"frequency", fr}, {"magnitude", dm.n ? json(dm.mean) : json(nullptr)},
                                {"phase", dp.n ? json(dp.mean) : json(nullptr)}, {"n", dm.n}});
          out.table += fmt::format("{:<10} {:<10} {:>8.3g} {} {} {:>4}\n", c, cu, fr, g(dm.n ? json(dm.mean) : json()),
                                   g(dp.n ? json(dp.mean) : json()), dm.n);
          row.push_back(dm.n ? dm.mean : std::nan(""));
          row.push_back(dp.n ? dp.mean : std::nan(""));
        }
        rows.push_back(row);
      }
      std::vector<std::string> header = {"f[Hz]"};
      for (const auto& cu : cuffs) {
        header.push_back("Z_" + cu + "[N_s/m]");
        header.push_back("phase_" + cu + "[deg]");
      }
      out.data["bode_" + c + ".dat"] = formatPlotTable(header, rows);
      for (std::size_t cu = 0; cu < cuffs.size(); ++cu) {
        panels[2 * cu].curves.push_back({"data/bode_" + c + ".dat", c, style(i) + " pt 7", 1, static_cast<int>(2 * cu) + 2, "linespoints"});
        panels[2 * cu + 1].curves.push_back({"data/bode_" + c + ".dat", c, style(i) + " pt 7", 1, static_cast<int>(2 * cu) + 3, "linespoints"});
      }
    }
    out.result["impedance"] = imp;
    out.figures.push_back({"bode", "apparent impedance at the cuffs (cuff force over cuff velocity at the drive frequency)",
                           1000, std::max(700, 450 * static_cast<int>(cuffs.size())), panels});
  }
  return out;
}

/// A sweep whose series were kept (--keep-series): each job's strap analysis again, from the
/// kept series at their output rate, at the options `o`.
json reanalyzeSweep(const fs::path& dir, json summary, const StrapAnalysisOptions& o) {
  const fs::path h5 = dir / kSeriesFile;
  const Scenario base = loadScenarioString(summary.at("scenario").dump(), (dir / "summary.json").string());
  for (json& job : summary.at("jobs")) {
    EXO_THROW_UNLESS(job.contains("series_group"), "{}: a job without 'series_group' (expected every job's series in {})",
                     (dir / "summary.json").string(), kSeriesFile);
    const std::string group = job["series_group"].get<std::string>();
    Scenario sc = base;  // the job's scenario: its sinusoids at the job's frequency (sweep --frequencies)
    if (job["frequency"].is_number())
      for (TaskSegment& seg : sc.task)
        if (seg.kind == TaskSegment::Kind::kSinusoid) seg.frequency = job["frequency"].get<double>();
    for (auto& [name, m] : job.at("controllers").items()) {
      if (!m.contains("strap_analysis") || m["strap_analysis"].empty()) continue;  // the run did not complete
      const CsvTable csv = readH5Table(h5, group + "/" + name);
      std::vector<double> t;
      for (const auto& r : csv.rows) t.push_back(r[0]);
      if (t.size() < 2) continue;
      const auto drive = findDriveWindow(sc, t.back());
      json a = json::object();
      for (const auto& [cuff, _] : m["strap_analysis"].items()) {
        const auto f = cuffVectors(csv, fmt::format("cuff_{}_fx", cuff));
        EXO_THROW_UNLESS(!f.empty(), "{}: group '{}/{}' has no column 'cuff_{}_fx' (the sweep's output.columns left it out)",
                         h5.string(), group, name, cuff);
        const auto fG = cuffVectors(csv, fmt::format("cuff_{}_fGx", cuff)), vG = cuffVectors(csv, fmt::format("cuff_{}_vGx", cuff));
        const bool withG = !fG.empty() && !vG.empty();
        a[cuff] = analyzeCuff({cuff, &t, &f, withG ? &fG : nullptr, withG ? &vG : nullptr}, o, drive);
      }
      m["strap_analysis"] = a;
    }
  }
  summary["info"]["threshold"] = o.threshold;
  summary["info"]["cutoff"] = o.cutoff;
  return summary;
}

}  // namespace

AnalyzeReport analyzeDirectory(const fs::path& dir, const AnalyzeOptions& opt) {
  const fs::path file = dir / "summary.json";
  EXO_THROW_UNLESS(fs::exists(file), "{}: no summary.json (expected a run or sweep directory)", dir.string());
  json summary;
  try {
    summary = json::parse(readFile(file));
  } catch (const json::exception& e) {
    EXO_THROW("{}: not valid JSON: {}", file.string(), e.what());
  }
  StrapAnalysisOptions o;
  if (opt.threshold) o.threshold = *opt.threshold;
  if (opt.cutoff) o.cutoff = *opt.cutoff;
  EXO_THROW_UNLESS(o.threshold >= 0, "--threshold must be >= 0 N, got {}", o.threshold);
  EXO_THROW_UNLESS(o.cutoff > 0, "--cutoff must be > 0 Hz, got {}", o.cutoff);
  Output out;
  if (summary.value("kind", "") == "sweep") {
    // The strap analysis was computed at the sweep's settings while it ran. Other settings need
    // the series: kept (--keep-series), they are analysed again; else the sweep must run again.
    const json& info = summary.at("info");
    const bool kept = info.contains("series") && fs::exists(dir / kSeriesFile);
    bool other = false;
    for (const auto& [given, key, flag] : {std::tuple{opt.threshold, "threshold", "--threshold"},
                                           std::tuple{opt.cutoff, "cutoff", "--cutoff"}}) {
      other = other || (given && *given != info.at(key).get<double>());
      EXO_THROW_UNLESS(kept || !given || *given == info.at(key).get<double>(),
                       "{}: this sweep was analysed at {} {} while it ran (its time series are not kept); "
                       "rerun the sweep with {} {} (or with --keep-series)", dir.string(), key,
                       info.at(key).get<double>(), flag, *given);
    }
    if (other) {
      StrapAnalysisOptions so;
      so.threshold = opt.threshold.value_or(info.at("threshold").get<double>());
      so.cutoff = opt.cutoff.value_or(info.at("cutoff").get<double>());
      summary = reanalyzeSweep(dir, summary, so);
    }
    out = analyzeSweepDir(dir, summary);
    if (other) out.result["from_series"] = kSeriesFile;
  } else {
    out = analyzeRunDir(dir, summary, o);
  }
  AnalyzeReport rep{out.result, out.table};
  if (opt.write) {
    AtomicDirectory ad(dir / "analysis");
    if (opt.plots) {
      for (const auto& [name, text] : out.data) writeFileAtomically(ad.path() / "plots" / "data" / name, text);
      const PlotReport pr = writeFigures(ad.path() / "plots", out.figures);
      rep.result["plots"] = pr.toJson();
    }
    writeFileAtomically(ad.path() / "analysis.json", rep.result.dump(2) + "\n");
    writeFileAtomically(ad.path() / "table.txt", rep.table);
    ad.commit();
  }
  return rep;
}

}  // namespace exo::scenarios
