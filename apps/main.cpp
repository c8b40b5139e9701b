// tubewalk: certified gain-scheduled tube MPC along reference walks. See README.md.
#include <exception>
#include <iostream>

#include "commands.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/input_file.hpp"

int main(int argc, char** argv) {
  using namespace tubewalk::apps;
  CLI::App app{"tubewalk: certified gain-scheduled tube MPC along reference walks"};
  app.set_version_flag("--version", std::string("tubewalk ") + TUBEWALK_VERSION);
  app.require_subcommand(1);
  CommandContext ctx;
  registerSimulateCommand(app, ctx);
  registerQpDumpCommand(app, ctx);
  registerGraphCommand(app, ctx);
  registerSetsCommand(app, ctx);
  registerDesignCommand(app, ctx);
  registerStudyCommand(app, ctx);
  registerPlanCommand(app, ctx);
  registerMissionCommand(app, ctx);
  registerMonteCarloCommand(app, ctx);
  registerExportCommand(app, ctx);
  registerCheckCommand(app, ctx);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kExitBadInput;
  } catch (const tubewalk::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << tubewalk::core::printable(e.what(), 800) << "\n";
    return kExitInternal;
  }
  return ctx.exit_code;
}
