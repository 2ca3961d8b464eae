// The stoke command line. Every error ends in one clear message on stderr ("stoke: error: ...")
// and a non-zero exit status; the subcommands live in app/cmd_*.cpp.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/cmd_farm.h"
#include "app/commands.h"

#ifndef STOKE_VERSION
#define STOKE_VERSION "0.0.0"
#endif

int main(int argc, char** argv)
{
    using namespace stoke;
    CLI::App app{"stoke: an offline fire, smoke and water solver (semi-Lagrangian Navier-Stokes on a MAC grid)"};
    app.set_version_flag("--version", std::string("stoke ") + STOKE_VERSION);
    app.require_subcommand(1);
    std::vector<Command> commands = {addSimCommand(app), addInfoCommand(app), addBenchCommand(app)};
    for (Command& c : addRenderCommands(app)) commands.push_back(std::move(c));
    commands.push_back(addFarmCommand(app));
#ifdef STOKE_HAVE_OPENCL
    commands.push_back(addDevicesCommand(app));
#endif
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    try {
        for (const Command& c : commands)
            if (c.cli->parsed()) return c.run();
    } catch (const std::exception& e) {
        std::fflush(stdout);
        std::fprintf(stderr, "stoke: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
