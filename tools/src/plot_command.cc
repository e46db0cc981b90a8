// riderless plot RECORD.csv: a run's record drawn as the paper draws its experiments
// (run_plot.h).

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "riderless/plant/recorder.h"
#include "run_plot.h"
#include "subcommand.h"

namespace riderless::tools {

Subcommand AddPlot(CLI::App& riderless) {
  struct Options {
    std::string record, out, title;
    RunPlotOptions plot;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = riderless.add_subcommand(
      "plot", "draw a run's record (riderless run --record FILE): roll, steer, torque against "
              "the limit, speed, roll disturbance, command latency");
  cmd->add_option("RECORD", o->record, "the plant's CSV record (plant/README.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "the picture, FILE.png or FILE.svg (default: RECORD with .png)")
      ->check(PictureFile);
  cmd->add_option("--title", o->title, "the picture's title (default: the record's name)");
  cmd->add_option("--torque-limit", o->plot.torque_limit, "the actuator limit drawn, N·m")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->footer("Exit status: 0 drawn; 1 the record cannot be read or gnuplot failed; 2 usage.");
  return {cmd, [o] {
            const std::string out =
                o->out.empty() ? std::filesystem::path(o->record).replace_extension(".png").string()
                               : o->out;
            RunPlotOptions plot = o->plot;
            plot.title = o->title.empty() ? std::filesystem::path(o->record).filename().string() : o->title;
            PlotRun(plant::ReadRecordFile(o->record), out, plot);
            std::cout << "drew " << out << "\n";
            return 0;
          }};
}

}  // namespace riderless::tools
