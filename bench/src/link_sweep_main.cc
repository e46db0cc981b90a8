// riderless-bench-link: the paper's run across a grid of links (issue 26, item 7); also
// `riderless-bench --link-sweep`. See link_sweep.h.
//
//   riderless-bench-link --delays 0,20,40,60 --losses 0,0.1 --plot sweep.png --out sweep.json

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>

#include <CLI/CLI.hpp>

#include "link_sweep.h"
#include "riderless/process/cli.h"

int main(int argc, char** argv) {
  using namespace riderless;
  CLI::App app{"riderless-bench-link: the paper's run through the real services (lockstep) across a "
               "grid of modelled links, plain and with the controller's --predict",
               "riderless-bench-link"};
  app.footer("Exit status: 0 the sweep ran (the points where the bicycle fell are results, not "
             "errors); 1 an error; 2 usage. Progress on stderr; a table of the region where the "
             "bicycle stayed up on stdout (one JSON object with --json).");
  bench::SweepOptions o;
  std::string out, plot;
  bool json = false;
  app.add_option("--delays", o.delays_ms, "one-way delays, ms")->delimiter(',')->capture_default_str();
  app.add_option("--losses", o.losses, "loss shares")->delimiter(',')->capture_default_str();
  app.add_option("--jitter-fraction", o.jitter_fraction, "jitter as a share of the delay")
      ->check(CLI::Range(0.0, 2.0))->capture_default_str();
  app.add_option("--burst", o.burst, "mean run of losses, packets")->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  app.add_option("--pairings", o.pairings, "plant:controller vendor pairings")->delimiter(',')
      ->capture_default_str();
  app.add_option("--variants", o.variants,
                 "plain | predict (the controller's --predict) | designed (the schedule of "
                 "--delay-design; default with it: all three)")
      ->delimiter(',')->check(CLI::IsMember({"plain", "predict", "designed"}))->capture_default_str();
  app.add_option("--delay-design", o.delay_design,
                 "variant designed: a schedule designed for a delay (riderless-synth --delay-ms)")
      ->check(CLI::ExistingFile);
  app.add_option("--scenario", o.scenario, "the run")->capture_default_str();
  app.add_option("--gains", o.gains, "the controllers' schedule (default: the shipped one)")
      ->check(CLI::ExistingFile);
  if (const char* d = std::getenv("RIDERLESS_DOMAIN")) o.domain = std::atoi(d);
  app.add_option("--domain", o.domain, "DDS domain id of the runs (default: $RIDERLESS_DOMAIN, else 0)")
      ->check(CLI::Range(0, 230));
  app.add_option("--staleness-budget-ms", o.staleness_budget_ms,
                 "the plant's staleness budget (wide by default: the loop's own limit shows)")
      ->check(CLI::Range(0.0, 310.0))->capture_default_str();
  app.add_option("--out", out, "write the sweep (JSON) to this file");
  app.add_option("--plot", plot, "draw the region to FILE.png or FILE.svg");
  app.add_flag("--json", json, "the sweep as one JSON object on stdout");
  process::ParseOrExit(app, argc, argv);
  if (!o.delay_design.empty() && app.count("--variants") == 0) o.variants.push_back("designed");
  try {
    const double margin = bench::SweepMarginMs(o);
    const bool designed = std::find(o.variants.begin(), o.variants.end(), "designed") != o.variants.end();
    const double designed_margin = designed && !o.delay_design.empty() ? bench::SweepMarginMs(o, true) : -1;
    const auto points = bench::RunSweep(o, [](const bench::SweepPoint& p) {
      std::fprintf(stderr, "  %-22s %-8s delay %5.1f ms loss %.2f: %s (|phi| max %.2f°, p99 %.1f ms)\n",
                   p.pairing.c_str(), p.variant.c_str(), p.delay_ms, p.loss, p.up ? "up" : "FELL",
                   p.phi_max_deg, p.latency_p99_ms);
    });
    const nlohmann::json j = bench::SweepJson(o, points, margin, designed_margin);
    if (!out.empty()) std::ofstream(out) << j.dump(2) << "\n";
    if (!plot.empty()) bench::DrawSweep(points, o, margin, designed_margin, plot);
    if (json) {
      std::cout << j.dump() << std::endl;
    } else {
      std::printf("delay margin at the run's slowest speed %.1f ms round trip (%.1f one way); "
                  "largest one-way delay with the bicycle up at every delay up to it:\n",
                  margin, margin / 2);
      if (designed_margin >= 0) {
        std::printf("the designed schedule's (variant designed) %.1f ms round trip (%.1f one way)\n",
                    designed_margin, designed_margin / 2);
      }
      for (const auto& [pairing, variants] : j["up_to_one_way_ms"].items()) {
        for (const auto& [variant, per_loss] : variants.items()) {
          std::printf("  %-22s %-8s", pairing.c_str(), variant.c_str());
          for (const auto& [loss, up_to] : per_loss.items()) {
            std::printf("  loss %s: %s", loss.c_str(),
                        up_to.get<double>() < 0 ? "none" : (std::to_string(up_to.get<int>()) + " ms").c_str());
          }
          std::printf("\n");
        }
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "riderless-bench-link: " << e.what() << "\n";
    return 1;
  }
}
