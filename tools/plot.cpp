#include "tools/plot.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "tools/engine/output_file.hpp"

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
    std::ostringstream f;
    f << std::setprecision(10);
    for (const auto& s : spec.series) {
      f << "# " << s.title << "\n";
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
        f << s.x[i] << ' ' << s.y[i] << '\n';
      f << "\n\n";
    }
    WriteFileAtomically(dat, f.str());
  }
  std::ostringstream f;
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
  WriteFileAtomically(gp, f.str());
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

// gnuplot says nothing when its output cannot be written (a full disk): a figure is whole
// when its SVG ends with </svg> and its PNG is there.
std::string CheckFigure(const std::string& gp) {
  const std::string stem = gp.substr(0, gp.size() - 3);
  std::ifstream svg(stem + ".svg", std::ios::binary | std::ios::ate);
  const std::streamoff size = svg ? static_cast<std::streamoff>(svg.tellg()) : 0;
  std::string tail(static_cast<std::size_t>(std::min<std::streamoff>(size, 64)), '\0');
  if (size > 0) {
    svg.seekg(size - static_cast<std::streamoff>(tail.size()));
    svg.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  }
  std::error_code ec;
  if (tail.find("</svg>") == std::string::npos ||
      std::filesystem::file_size(stem + ".png", ec) == 0) {
    const std::filesystem::space_info space =
        std::filesystem::space(std::filesystem::path(stem).parent_path(), ec);
    return stem + ".svg/.png: gnuplot wrote no whole figure (" +
           (ec ? std::string("its disk full?") : std::to_string(space.available) + " bytes free") +
           ")";
  }
  return "";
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
    std::string f = FinishGnuplot(children[i], scripts[i]);
    if (f.empty()) f = CheckFigure(scripts[i]);
    if (failure.empty()) failure = f;
  }
  if (!failure.empty()) throw std::runtime_error(failure);
}

void WriteCsv(const std::string& path, const std::vector<std::string>& header,
              const std::vector<std::vector<double>>& rows) {
  std::ostringstream f;
  for (std::size_t i = 0; i < header.size(); ++i) f << (i ? "," : "") << header[i];
  f << '\n' << std::setprecision(10);
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < r.size(); ++i) f << (i ? "," : "") << r[i];
    f << '\n';
  }
  WriteFileAtomically(path, f.str());
}

}  // namespace twinbench
