#include "riderless/plant/model_inspection.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "riderless/input/environment.h"
#include "riderless/model/analysis.h"

namespace riderless::plant {
namespace {

bool ParseNumber(const std::string& s, double* out) {
  std::size_t used = 0;
  try {
    *out = std::stod(s, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == s.size() && std::isfinite(*out);
}

std::string Quote(const std::string& s) {  // for a gnuplot string literal
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

}  // namespace

std::size_t SpeedRange::count() const {
  return static_cast<std::size_t>(std::floor((stop - start) / step + 1e-9)) + 1;
}

SpeedRange ParseSpeedRange(const std::string& text) {
  const auto fail = [&](const std::string& what) -> SpeedRange {
    throw std::invalid_argument("--speeds '" + text + "': " + what +
                                "; expected start:stop:step in m/s, e.g. 0:10:0.5");
  };
  std::vector<std::string> parts;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ':')) parts.push_back(part);
  if (parts.size() != 3 || text.back() == ':') return fail("not three fields");
  SpeedRange r;
  if (!ParseNumber(parts[0], &r.start)) return fail("start '" + parts[0] + "' is not a finite number");
  if (!ParseNumber(parts[1], &r.stop)) return fail("stop '" + parts[1] + "' is not a finite number");
  if (!ParseNumber(parts[2], &r.step)) return fail("step '" + parts[2] + "' is not a finite number");
  if (r.start < 0) return fail("start < 0 (the model is for forward motion)");
  if (r.stop < r.start) return fail("stop < start");
  if (!(r.step > 0)) return fail("step ≤ 0");
  if ((r.stop - r.start) / r.step > 1e5) return fail("more than 100000 speeds");
  return r;
}

nlohmann::json EigenvalueReport(const model::LpvModel& m, const SpeedRange& speeds) {
  nlohmann::json out;
  out["model"] = m.name();
  out["source"] = m.source();
  const auto weave = model::WeaveSpeed(m);
  const auto capsize = model::CapsizeSpeed(m);
  out["weave_speed"] = weave ? nlohmann::json(*weave) : nlohmann::json(nullptr);
  out["capsize_speed"] = capsize ? nlohmann::json(*capsize) : nlohmann::json(nullptr);
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t i = 0; i < speeds.count(); ++i) {
    const double v = speeds.at(i);
    nlohmann::json ev = nlohmann::json::array();
    for (const auto& z : model::Eigenvalues(m, v)) ev.push_back({z.real(), z.imag()});
    list.push_back({{"v", v}, {"eigenvalues", ev}});
  }
  out["speeds"] = std::move(list);
  return out;
}

void PlotEigenvalues(const nlohmann::json& report, const std::string& png_path) {
  const std::string gnuplot = input::FindOnPath("gnuplot");
  if (gnuplot.empty()) {
    throw std::runtime_error("--plot " + png_path + ": gnuplot not found on PATH; install the "
                             "Debian package gnuplot-nox (apt-get install gnuplot-nox)");
  }
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() /
                       ("riderless-plot-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path data = dir / "eigenvalues.dat";
  const fs::path script = dir / "plot.gp";
  const fs::path errors = dir / "gnuplot.err";
  {
    std::ofstream d(data);
    // One block per eigenvalue index (sorted by real part): v re im.
    for (int k = 0; k < 4; ++k) {
      for (const auto& s : report.at("speeds")) {
        const auto& z = s.at("eigenvalues").at(k);
        d << s.at("v").get<double>() << ' ' << z.at(0).get<double>() << ' '
          << z.at(1).get<double>() << '\n';
      }
      d << "\n\n";
    }
  }
  {
    std::ofstream g(script);
    const std::string name = report.at("model").get<std::string>();
    g << "set terminal pngcairo size 1400,600 enhanced font 'Sans,11'\n"
      << "set output " << Quote(png_path) << "\n"
      << "set multiplot layout 1,2 title " << Quote("Eigenvalues of A(v), model " + name) << "\n"
      << "set grid\nset key off\n"
      << "set title 'Complex plane (cf. Fig. 3); red: Re > 0, blue: Re < 0; o: lowest speed'\n"
      << "set xlabel 'Re {/Symbol l} (1/s)'\nset ylabel 'Im {/Symbol l} (1/s)'\n"
      << "plot for [k=0:3] " << Quote(data.string())
      << " index k using 2:3:($2 > 0 ? 0xd62728 : 0x1f77b4) with points pt 7 ps 0.6 lc rgb variable, "
      << "for [k=0:3] " << Quote(data.string())
      << " index k every ::0::0 using 2:3 with points pt 6 ps 2.5 lw 2 lc rgb 'red'\n"
      << "set title 'Real parts (red > 0, blue < 0; cf. Fig. 4) and imaginary parts (gray) vs speed'\n"
      << "set xlabel 'v (m/s)'\nset ylabel '{/Symbol l} (1/s)'\n"
      << "set xzeroaxis lt -1\n";
    for (const char* key : {"weave_speed", "capsize_speed"}) {
      if (!report.at(key).is_null()) {
        const double v = report.at(key).get<double>();
        g << "set arrow from " << v << ", graph 0 to " << v
          << ", graph 1 nohead dt 2 lc rgb 'gray40'\n"
          << "set label " << Quote(std::string(key[0] == 'w' ? "v_w" : "v_c") + " = " +
                                   std::to_string(v).substr(0, 5))
          << " at " << v << ", graph " << (key[0] == 'w' ? 0.95 : 0.89) << " offset 0.5,0\n";
      }
    }
    g << "plot for [k=0:3] " << Quote(data.string())
      << " index k using 1:2:($2 > 0 ? 0xd62728 : 0x1f77b4) with points pt 7 ps 0.5 lc rgb variable, "
      << "for [k=0:3] " << Quote(data.string())
      << " index k using 1:($3 > 0 ? $3 : 1/0) with points pt 7 ps 0.2 lc rgb 'gray60'\n"
      << "unset multiplot\n";
  }
  // posix_spawn, not system(): no shell, so no quoting of paths.
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, errors.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::string arg0 = gnuplot, arg1 = script.string();
  char* argv[] = {arg0.data(), arg1.data(), nullptr};
  pid_t pid = 0;
  int status = posix_spawn(&pid, gnuplot.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (status == 0) {
    int wstatus = 0;
    while (::waitpid(pid, &wstatus, 0) < 0 && errno == EINTR) {
    }
    status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : 128 + WTERMSIG(wstatus);
  }
  std::string err;
  {
    std::ifstream e(errors);
    std::getline(e, err, '\0');
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  if (status != 0) {
    throw std::runtime_error("--plot " + png_path + ": gnuplot failed (status " +
                             std::to_string(status) + "): " + err);
  }
}

}  // namespace riderless::plant
