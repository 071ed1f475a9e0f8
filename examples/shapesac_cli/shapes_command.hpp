// shapes_command.hpp — `shapesac shapes`: every plane, cylinder, sphere and
// cone of a scene (pipelines/scene_shapes.hpp). The command's class lives in
// shapes_command.cpp, so main.cpp sees no pipeline types.
#pragma once

#include "command.hpp"

#include <CLI/CLI.hpp>

#include <memory>

namespace shapesac::cli {

std::unique_ptr<Command> add_shapes_command(CLI::App& parent);

}  // namespace shapesac::cli
