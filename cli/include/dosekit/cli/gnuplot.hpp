// Writes CSV data and renders PNG plots with gnuplot (gnuplot-nox). Used by `figures`, `demo`.
#pragma once

#include <string>
#include <vector>

namespace dosekit::cli {

/// One line of a plot: a CSV file's columns (1-based) drawn with a title and style.
struct PlotSeries {
  std::string csv_path;
  int x_col = 1;
  int y_col = 2;
  std::string title;
  std::string style = "lines lw 2";  ///< gnuplot "with ..." clause
  int err_col = 0;  ///< > 0: column of a half-width drawn as y error bars (style "yerrorbars")
};

struct PlotSpec {
  std::string png_path;
  std::string title;
  std::string xlabel;
  std::string ylabel;
  bool logx = false;
  bool logy = false;
  std::string extra;  ///< extra gnuplot commands (set key, ranges ...)
  std::vector<PlotSeries> series;
};

/// Writes `header` and rows (17 significant digits) to `path`. Throws std::runtime_error.
void write_csv(const std::string& path, const std::string& header,
               const std::vector<std::vector<double>>& rows);

/// True if a gnuplot executable is on PATH.
bool gnuplot_available();

/// Writes `<png>.gp` beside the PNG and runs gnuplot on it. Throws std::runtime_error with
/// gnuplot's exit status if it fails.
void render_plot(const PlotSpec& spec);

}  // namespace dosekit::cli
