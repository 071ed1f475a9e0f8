// Locating the real frames of ../shared/data/real. A case whose file is
// absent is skipped (support/skip.hpp: CTest reports it as Skipped, not as
// passed); SHAPESAC_DATA overrides the path configured at build time, e.g.
// SHAPESAC_DATA=/nonexistent ctest ... shows every real-data case skipped.
#pragma once

#include <support/skip.hpp>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

namespace shapesac::test {

inline std::filesystem::path real_data_dir() {
    if (const char* env = std::getenv("SHAPESAC_DATA")) return env;
    return SHAPESAC_DATA_DIR;
}

/// The file's path when it exists, else nullopt (the caller skips).
inline std::optional<std::filesystem::path> real_file(const std::string& relative) {
    auto path = real_data_dir() / relative;
    if (std::filesystem::exists(path)) return path;
    return std::nullopt;
}

}  // namespace shapesac::test

/// Declares `var`, the path of the real file `relative`, or skips the rest of
/// the doctest case (SHAPESAC_SKIP) when the file is absent.
#define SHAPESAC_REQUIRE_REAL_FILE(var, relative)                                                 \
    const auto var##_opt = ::shapesac::test::real_file(relative);                                 \
    if (!var##_opt)                                                                                \
        SHAPESAC_SKIP("real data file " << (relative) << " not found under "                       \
                                        << ::shapesac::test::real_data_dir().string());            \
    const std::filesystem::path var = *var##_opt
