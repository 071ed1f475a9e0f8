// objects_command.hpp — `shapesac objects`: paper 003's cups and boxes on the
// table (pipelines/tabletop_objects.hpp).
#pragma once

#include "command.hpp"
#include "table_flags.hpp"

#include <shapesac/pipelines/tabletop_objects.hpp>

#include <CLI/CLI.hpp>

namespace shapesac::cli {

class ObjectsCommand : public Command {
public:
    CLI::App* attach(CLI::App& parent);
    void validate() const override;
    CommandOutput run(const LoadedInput& input) const override;
    std::string summary(const nlohmann::json& doc) const override;

    TableFlags table;
    pipelines::TabletopObjectsOptions options;

private:
    pipelines::TabletopObjectsOptions resolved() const;
};

}  // namespace shapesac::cli
