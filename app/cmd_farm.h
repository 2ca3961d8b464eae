// `stoke farm` (app/cmd_farm.cpp): render and wedge on a Slurm cluster; docs/farm.md.
#pragma once

#include "app/commands.h"

namespace stoke {

Command addFarmCommand(CLI::App& parent);

}  // namespace stoke
