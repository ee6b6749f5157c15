#include "tools/plot.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <stdexcept>

namespace twinbench {

namespace {
std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}
}  // namespace

namespace {

// Writes <stem>.dat and <stem>.gp; returns the script's path.
std::string WritePlotFiles(const std::string& stem, const PlotSpec& spec) {
  // One data block per series, separated by two blank lines (gnuplot's "index").
  const std::string dat = stem + ".dat", gp = stem + ".gp";
  {
    std::ofstream f(dat);
    if (!f) throw std::runtime_error(dat + ": could not open for writing");
    f << std::setprecision(10);
    for (const auto& s : spec.series) {
      f << "# " << s.title << "\n";
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
        f << s.x[i] << ' ' << s.y[i] << '\n';
      f << "\n\n";
    }
  }
  std::ofstream f(gp);
  if (!f) throw std::runtime_error(gp + ": could not open for writing");
  auto body = [&](std::ostream& o) {
    o << "set title " << Quote(spec.title) << "\nset xlabel " << Quote(spec.xlabel)
      << "\nset ylabel " << Quote(spec.ylabel) << "\nset grid\nset key outside right\n";
    for (const auto& e : spec.extra) o << e << '\n';
    o << "plot ";
    for (std::size_t i = 0; i < spec.series.size(); ++i) {
      o << (i ? ", \\\n     " : "") << Quote(dat) << " index " << i << " using 1:2 with "
        << spec.series[i].style << " title " << Quote(spec.series[i].title);
    }
    o << '\n';
  };
  const char* text = spec.enhanced ? "" : " noenhanced";
  f << "set terminal pngcairo size 1000,600 font \"sans,10\"" << text << "\nset output "
    << Quote(stem + ".png") << '\n';
  body(f);
  f << "set terminal svg size 1000,600 dynamic" << text << "\nset output " << Quote(stem + ".svg")
    << '\n';
  f << "replot\nunset output\n";
  if (!f) throw std::runtime_error(gp + ": could not write");
  return gp;
}

FILE* StartGnuplot(const std::string& gp) {
  const std::string cmd = "gnuplot " + Quote(gp) + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) throw std::runtime_error(gp + ": could not start gnuplot (is gnuplot-nox installed?)");
  return p;
}

// Reads the child's output to its end; its failure names the script.
std::string FinishGnuplot(FILE* p, const std::string& gp) {
  std::string output;
  char buf[256];
  while (fgets(buf, sizeof(buf), p)) output += buf;
  const int status = pclose(p);
  return status != 0 ? gp + ": gnuplot failed: " + output : "";
}

}  // namespace

void Plot(const std::string& stem, const PlotSpec& spec) { Plots({{stem, spec}}); }

void Plots(const std::vector<std::pair<std::string, PlotSpec>>& figures) {
  std::vector<std::string> scripts;
  for (const auto& [stem, spec] : figures) scripts.push_back(WritePlotFiles(stem, spec));
  // All at once (each gnuplot mostly starts up: ~60 ms serial, ~35 ms side by side here);
  // every child is waited for before the first failure is thrown.
  std::vector<FILE*> children;
  std::string failure;
  for (const std::string& gp : scripts) {
    try {
      children.push_back(StartGnuplot(gp));
    } catch (const std::runtime_error& e) {
      failure = e.what();
      break;
    }
  }
  for (std::size_t i = 0; i < children.size(); ++i) {
    const std::string f = FinishGnuplot(children[i], scripts[i]);
    if (failure.empty()) failure = f;
  }
  if (!failure.empty()) throw std::runtime_error(failure);
}

void WriteCsv(const std::string& path, const std::vector<std::string>& header,
              const std::vector<std::vector<double>>& rows) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": could not open for writing");
  for (std::size_t i = 0; i < header.size(); ++i) f << (i ? "," : "") << header[i];
  f << '\n' << std::setprecision(10);
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < r.size(); ++i) f << (i ? "," : "") << r[i];
    f << '\n';
  }
  if (!f) throw std::runtime_error(path + ": could not write");
}

}  // namespace twinbench
