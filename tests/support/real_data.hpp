// Locating the real frames of ../shared/data/real. Tests skip cleanly (with a
// message saying so) when the folder is absent; SHAPESAC_DATA overrides the
// path configured at build time.
#pragma once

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

/// Skips the rest of a doctest case when a real file is missing.
#define SHAPESAC_REQUIRE_REAL_FILE(var, relative)                                   \
    const auto var##_opt = ::shapesac::test::real_file(relative);                   \
    if (!var##_opt) {                                                              \
        MESSAGE("skipped: real data file " << (relative) << " not found under "    \
                                           << ::shapesac::test::real_data_dir());  \
        return;                                                                    \
    }                                                                              \
    const std::filesystem::path var = *var##_opt
