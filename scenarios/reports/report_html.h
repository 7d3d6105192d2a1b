#pragma once
/// `report.html`: one self-contained page per output directory (a `compare`/`run` directory, a
/// `sweep` directory or an `evaluate` directory), made from the directory's own files
/// (summary.json and, for a run, the CSVs). The page holds the metrics table, interactive plots
/// (zoom, controllers toggled, a time cursor) and, for a co-simulation run, a 3D viewer of the
/// exo, the human's segments and the cuffs animated over the run, with the cuff forces as arrows
/// scaled in newtons. Its JavaScript (scenarios/reports/page/report.js with three.js and uPlot,
/// bundled at build time) is inlined, so the page opens offline from file:// and loads nothing.
#include <filesystem>
#include <string>

namespace exo::scenarios {

/// The page for `dir`. Throws exo::Error naming the file and key when `dir` is not a run, sweep
/// or evaluation directory (no summary.json, not JSON, a missing key or CSV column).
std::string formatReport(const std::filesystem::path& dir);

/// Writes `dir`/report.html atomically (formatReport) and returns its path.
std::filesystem::path writeReport(const std::filesystem::path& dir);

/// The inlined page code: the bundle's JavaScript and CSS (generated at build time from
/// scenarios/reports/page/ by esbuild; report_assets.cpp in the build tree).
const std::string& reportPageScript();
const std::string& reportPageStyle();

}  // namespace exo::scenarios
