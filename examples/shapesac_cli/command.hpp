// command.hpp — what a subcommand that reads INPUT files does with one of them.
#pragma once

#include "drawing.hpp"
#include "input_loading.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <utility>

namespace shapesac::cli {

struct CommandOutput {
    nlohmann::json doc;  ///< the --json document
    Overlay overlay;     ///< what --output draws
};

class Command {
public:
    virtual ~Command() = default;
    /// Checks the flags once, before any input is read (throws UsageError).
    virtual void validate() const {}
    virtual CommandOutput run(const LoadedInput& input) const = 0;
    /// The readable one-line-or-few summary printed without --json.
    virtual std::string summary(const nlohmann::json& doc) const = 0;

    std::string name;          ///< "fit", "table", ...
    CLI::App* app = nullptr;   ///< the subcommand, to ask whether it was parsed
};

// Each subcommand registers itself on the main app; the returned command owns
// its flags' storage. The pipelines' headers stay out of main.cpp, so it
// compiles fast and sees no pipeline types.
std::unique_ptr<Command> add_fit_command(CLI::App& parent);
std::unique_ptr<Command> add_table_command(CLI::App& parent);
std::unique_ptr<Command> add_objects_command(CLI::App& parent);
std::unique_ptr<Command> add_ground_command(CLI::App& parent);

/// The body of every add_*_command: a C whose attach(parent) declares its
/// subcommand and flags and returns the CLI::App it made.
template <class C>
std::unique_ptr<Command> attach_command(CLI::App& parent, std::string name) {
    auto command = std::make_unique<C>();
    command->name = std::move(name);
    command->app = command->attach(parent);
    return command;
}

}  // namespace shapesac::cli
