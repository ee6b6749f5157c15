#pragma once
// Plots made with a real plotting tool: gnuplot (Debian's gnuplot-nox), run as a child
// process on a data file and a script that are kept beside the images.

#include <string>
#include <utility>
#include <vector>

namespace twinbench {

struct PlotSeries {
  std::string title;
  std::vector<double> x, y;
  std::string style = "linespoints";  ///< gnuplot "with" style
};

struct PlotSpec {
  std::string title, xlabel, ylabel;
  std::vector<PlotSeries> series;
  std::vector<std::string> extra;  ///< extra gnuplot commands (e.g. "set yrange [0:100]")
  /// gnuplot's enhanced text (e_{theta} as a subscript); off for titles holding names with
  /// underscores (joints, frames).
  bool enhanced = true;
};

/// Writes <stem>.dat and <stem>.gp and runs gnuplot to make <stem>.png (pngcairo) and
/// <stem>.svg. Throws std::runtime_error naming the file when gnuplot is missing or fails.
void Plot(const std::string& stem, const PlotSpec& spec);

/// Plot for several figures (stem, spec), their gnuplot children run side by side; throws
/// after all have finished, naming the first file that failed.
void Plots(const std::vector<std::pair<std::string, PlotSpec>>& figures);

/// Writes a CSV file with a header row; throws std::runtime_error naming the file.
void WriteCsv(const std::string& path, const std::vector<std::string>& header,
              const std::vector<std::vector<double>>& rows);

}  // namespace twinbench
