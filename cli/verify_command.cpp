// `shearband verify [--quick|--full] [-o DIR]` (DESIGN.md §4, §6): runs the verification studies
// (hard cases, work-precision, iso-error maps, localisation onset) and writes DIR/report.md with
// its tables and figures. Progress lines go to stderr.
#include <iostream>
#include <memory>
#include <string>

#include "app/jobs.hpp"
#include "cli/commands.hpp"

namespace shearband::cli {

namespace {
// Everything the parser writes lives as long as the handler that reads it (the ASan build
// found `--quick` written into a flag that had been freed when add_verify returned).
struct VerifyOptions {
  std::string output = "verification-report";
  bool quick = false;
  bool full = false;
};
}  // namespace

CLI::App* add_verify(CLI::App& app, Handler& handler) {
  auto options = std::make_shared<VerifyOptions>();
  CLI::App* command = app.add_subcommand(
      "verify", "Run the verification suite: iso-error maps, work-precision, hard cases, report");
  auto* quick_flag = command->add_flag("--quick", options->quick, "The quick suite (the default)");
  command->add_flag("--full", options->full, "The full suite (fine grids, up to 1e5 steps)")
      ->excludes(quick_flag);
  command->add_option("-o,--output", options->output,
                      "Output folder for report.md, tables and figures");
  command->callback([&handler, options]() {
    handler = [options] {
      return run_verify_job(options->full, options->output, std::cout, std::cerr);
    };
  });
  return command;
}

}  // namespace shearband::cli
