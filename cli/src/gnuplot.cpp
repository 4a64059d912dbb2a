#include "dosekit/cli/gnuplot.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace dosekit::cli {

void write_csv(const std::string& path, const std::string& header,
               const std::vector<std::vector<double>>& rows) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write " + path);
  std::fprintf(f, "%s\n", header.c_str());
  for (const auto& row : rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      std::fprintf(f, i ? ",%.17g" : "%.17g", row[i]);
    }
    std::fputc('\n', f);
  }
  if (std::fclose(f) != 0) throw std::runtime_error("cannot write " + path);
}

bool gnuplot_available() {
  return std::system("command -v gnuplot >/dev/null 2>&1") == 0;
}

static std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "''";  // gnuplot single-quote escape
    else
      out.push_back(c);
  }
  return out + "'";
}

static std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out.push_back(c);
  }
  return out + "'";
}

void render_plot(const PlotSpec& spec) {
  const std::string script = spec.png_path + ".gp";
  {
    std::ofstream gp(script);
    if (!gp) throw std::runtime_error("cannot write " + script);
    gp << "set terminal pngcairo size 900,600 enhanced font 'Sans,11'\n"
       << "set output " << quote(spec.png_path) << "\n"
       << "set datafile separator ','\n"
       << "set key top right\nset grid\n"
       << "set title " << quote(spec.title) << "\n"
       << "set xlabel " << quote(spec.xlabel) << "\n"
       << "set ylabel " << quote(spec.ylabel) << "\n";
    if (spec.logx) gp << "set logscale x\n";
    if (spec.logy) gp << "set logscale y\n";
    gp << spec.extra << "\n";
    gp << "plot ";
    for (std::size_t i = 0; i < spec.series.size(); ++i) {
      const auto& s = spec.series[i];
      gp << (i ? ", \\\n     " : "") << quote(s.csv_path) << " skip 1 using " << s.x_col << ":"
         << s.y_col << (s.err_col > 0 ? ":" + std::to_string(s.err_col) : std::string()) << " with "
         << s.style << " title " << quote(s.title);
    }
    gp << "\n";
  }
  const std::string cmd = "gnuplot " + shell_quote(script) + " 2>" + shell_quote(script + ".log");
  int rc = std::system(cmd.c_str());
  if (rc != 0) {
    throw std::runtime_error("gnuplot failed on " + script + " (see " + script + ".log)");
  }
}

}  // namespace dosekit::cli
