// shapesac — the command-line tool (docs/cli.md).
//
//   shapesac fit --model plane|cylinder|cuboid --engine ransac|msac|mlesac|lmeds|prosac|rht|lsq [...] INPUT...
//   shapesac table INPUT... [--intrinsics FX,FY,CX,CY] [--depth-scale S] [--engine NAME]
//   shapesac objects INPUT... [...]
//   shapesac ground INPUT... [--sphere-radius R] [--prev-normal X,Y,Z] [--method lsf|pca|ransac|rht]
//   shapesac shapes INPUT... [--models plane,cylinder,sphere,cone] [--min-points N] [--threshold M]
//   shapesac simulate --kind tabletop|tabletop_tof|lidar --count N --seed S --out DIR
//
// Every input-reading subcommand takes PCD, PLY, KITTI .bin or 16-bit PNG/PGM
// depth images, prints a summary or (--json) one JSON document per input, and
// draws its result with --output FILE.png|FILE.ply. Bad flags or files: one
// line on stderr and exit code 2 (flags) or 1 (an input that failed).
#include "cli_arguments.hpp"
#include "command.hpp"
#include "json_writing.hpp"
#include "shapes_command.hpp"
#include "simulate_command.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <iostream>
#include <memory>
#include <new>
#include <string>
#include <vector>

#ifndef SHAPESAC_VERSION
#define SHAPESAC_VERSION "unknown"
#endif

using namespace shapesac::cli;

namespace {

/// One line: the library's "shapesac: " prefix dropped (we add our own), newlines folded.
std::string one_line(std::string what) {
    const std::string prefix = "shapesac: ";
    if (what.compare(0, prefix.size(), prefix) == 0) what.erase(0, prefix.size());
    for (char& c : what)
        if (c == '\n' || c == '\r') c = ' ';
    return what;
}

void report(const std::string& command, const std::string& input, const std::string& what) {
    std::string msg = one_line(what);
    if (!input.empty() && msg.find(input) == std::string::npos) msg = input + ": " + msg;
    std::cerr << "shapesac " << command << ": " << msg << '\n';
}

/// Loads, runs and prints every input; 0 when all succeeded, 1 otherwise.
int run_inputs(const Command& command, const std::string& name, const InputOptions& in) {
    try {
        in.validate();
        command.validate();
    } catch (const std::exception& e) {
        report(name, "", e.what());
        return 2;
    }
    const auto intrinsics = in.intrinsics();
    int failed = 0;
    for (const std::string& path : in.inputs) {
        try {
            const LoadedInput input = load_input(path, intrinsics, in.depth_scale);
            CommandOutput out = command.run(input);
            const std::string picture = in.output_for(path, in.inputs.size());
            if (!picture.empty()) {
                write_output(picture, input, out.overlay);
                out.doc["output"] = picture;
            }
            if (in.json) {
                print_json_line(out.doc);
            } else {
                std::cout << command.summary(out.doc) << '\n';
                if (!picture.empty()) std::cout << "  drawn to " << picture << '\n';
                std::cout << std::flush;
            }
        } catch (const std::bad_alloc&) {
            report(name, path, "out of memory");
            ++failed;
        } catch (const std::exception& e) {
            report(name, path, e.what());
            ++failed;
        }
    }
    return failed ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"shapesac " SHAPESAC_VERSION " - robust geometric estimators for point clouds and depth images (docs/cli.md)"};
    app.set_version_flag("--version", std::string("shapesac ") + SHAPESAC_VERSION);
    app.require_subcommand(1, 1);

    InputOptions inputs;  // only one subcommand parses, so they share the flags' storage
    std::vector<std::unique_ptr<Command>> commands;
    commands.push_back(add_fit_command(app));
    commands.push_back(add_table_command(app));
    commands.push_back(add_objects_command(app));
    commands.push_back(add_ground_command(app));
    commands.push_back(add_shapes_command(app));
    for (const auto& command : commands) add_input_options(*command->app, inputs);
    SimulateCommand simulate;
    CLI::App* simulate_app = simulate.attach(app);

    if (argc > 1 && argv[1][0] != '-') {  // CLI11 would only say "a subcommand is required"
        const std::string first = argv[1];
        bool known = first == "simulate";
        for (const auto& command : commands) known = known || first == command->name;
        if (!known) {
            std::cerr << "shapesac: unknown subcommand '" << first << "' (choose fit, table, objects, ground, shapes or simulate; see 'shapesac --help')\n";
            return 2;
        }
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
        std::string where;
        for (CLI::App* sub : app.get_subcommands()) where = " " + sub->get_name();
        std::cerr << "shapesac" << where << ": " << one_line(e.what()) << " (see 'shapesac" << where << " --help')\n";
        return 2;
    }
    for (const auto& command : commands)
        if (command->app->parsed()) return run_inputs(*command, command->name, inputs);
    if (simulate_app->parsed()) {
        try {
            return simulate.run();
        } catch (const std::exception& e) {
            report("simulate", "", e.what());
            return 1;
        }
    }
    return 2;
}
