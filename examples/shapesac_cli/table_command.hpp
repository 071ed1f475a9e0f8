// table_command.hpp — `shapesac table`: paper 000's table plane
// (pipelines/table_plane.hpp) of a depth frame or a camera-frame cloud.
#pragma once

#include "command.hpp"
#include "table_flags.hpp"

namespace shapesac::cli {

class TableCommand : public Command {
public:
    CLI::App* attach(CLI::App& parent);
    void validate() const override;
    CommandOutput run(const LoadedInput& input) const override;
    std::string summary(const nlohmann::json& doc) const override;

    TableFlags flags;
};

}  // namespace shapesac::cli
