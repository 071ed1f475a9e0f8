// libFuzzer target for the PLY reader (see fuzz_pcd.cpp for the contract).
// Build and run from the repository root:
//   clang++ -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined -Iinclude -I/usr/include/eigen3 tests/fuzz/fuzz_ply.cpp -o build/fuzz_ply
//   mkdir -p /tmp/fuzz_ply && build/fuzz_ply -max_total_time=20 /tmp/fuzz_ply tests/fuzz/corpus/ply
#include <shapesac/io/ply.hpp>

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const auto d = shapesac::io::read_ply_buffer(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.ply");
        (void)shapesac::io::read_ply_buffer(shapesac::io::encode_ply(d.cloud, d.fields), "again.ply");
    } catch (const shapesac::ParseError&) {
    }
    return 0;
}
