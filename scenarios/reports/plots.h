#pragma once
/// Figures of a comparison, shaped like the reference paper's Figs. 2-3, drawn by gnuplot into
/// a run directory:
///   plots/data/<controller>.dat, plots/data/intended.dat   whitespace-separated, columns named
///                                                         in each file's '#' header
///   plots/<figure>.gp                                     one gnuplot script per figure, kept
///                                                         (re-render: cd plots && gnuplot F.gp)
///   plots/<figure>.png, plots/<figure>.svg                rendered when gnuplot is on PATH
/// Figures: joint_angles, exo_torques, cuff_forces, interaction_torque, gains (aitsmc only).
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scenarios/run/runner.h"

namespace exo::scenarios {

/// Longer series are decimated by a constant stride to at most this many samples per curve
/// (the first and last samples are always kept).
inline constexpr std::size_t kMaxPlotPoints = 2000;

struct PlotReport {
  bool rendered{false};              ///< every written figure rendered as PNG and SVG
  std::string reason;                ///< why not (empty when rendered)
  std::vector<std::string> figures;  ///< figure stems whose data and script were written
  std::vector<std::string> skipped;  ///< "stem: why" for figures not written
  nlohmann::json toJson() const;     ///< summary.json's "plots"
};

/// One curve: column ycol against column xcol (1-based, gnuplot's numbering) of a data file
/// given relative to the plots directory; `with` is gnuplot's plot style (lines, points, ...).
struct PlotCurve {
  std::string file, title, style;
  int xcol{1}, ycol{2};
  std::string with{"lines"};
};
struct PlotPanel {
  std::string title, xlabel, ylabel;  ///< an empty xlabel leaves the axis unlabelled
  std::vector<PlotCurve> curves;
  std::string yrange{"[*:*]"};        ///< gnuplot range; a magnitude starts at 0
  bool logx{false}, logy{false};
};
/// A figure of panels stacked vertically, rendered to STEM.png and STEM.svg.
struct PlotFigure {
  std::string stem, title;
  int width{1000}, height{1400};
  std::vector<PlotPanel> panels;
};

/// Writes each figure's script STEM.gp into `plotsDir` (its data files must be there already)
/// and renders them when gnuplot is on PATH. Failures are reported, never thrown.
PlotReport writeFigures(const std::filesystem::path& plotsDir, const std::vector<PlotFigure>& figs);

/// A data file gnuplot reads: a '#' header naming the columns, one row per line.
std::string formatPlotTable(const std::vector<std::string>& header, const std::vector<std::vector<double>>& rows);

/// The executable `program` in one of PATH's directories, or empty when there is none.
std::filesystem::path findOnPath(const std::string& program);

/// Runs `gnuplot` on plotsDir/STEM.gp inside plotsDir, which must write STEM.png and STEM.svg;
/// empty on success, else one line saying why (the images are removed, the log is kept).
std::string renderFigure(const std::filesystem::path& gnuplot, const std::filesystem::path& plotsDir,
                         const std::string& stem);

/// Indices 0 = k_0 < k_1 < ... = n-1 with a constant stride (calcDecimationStride), at most
/// maxPoints (>= 3) of them.
std::vector<std::size_t> calcDecimation(std::size_t n, std::size_t maxPoints);

/// The samples a run's figures draw: its whole series when kept, else its preview (the samples
/// calcDecimation picks of a run of the planned length, RecordPlan::previewPoints).
const RunSeries& plottedSeries(const RunResult& r);

/// Writes the data and scripts into `runDir/plots` and renders them with gnuplot when it is on
/// PATH. `runs` are the controllers' runs in compare order (not the human-only baseline). A
/// missing or failing gnuplot is reported, never thrown; unwritable files throw exo::Error.
PlotReport writeComparisonPlots(const std::filesystem::path& runDir, const std::string& scenarioName,
                                const std::vector<const RunResult*>& runs);

}  // namespace exo::scenarios
