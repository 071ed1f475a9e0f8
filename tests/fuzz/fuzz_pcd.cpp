// libFuzzer target for the PCD reader: any input either parses or throws
// shapesac::ParseError; anything else (a crash, another exception, an
// allocation the input cannot justify) is a bug.
// Build and run from the repository root:
//   clang++ -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined -Iinclude -I/usr/include/eigen3 -I/usr/include/liblzf tests/fuzz/fuzz_pcd.cpp -llzf -o build/fuzz_pcd
//   mkdir -p /tmp/fuzz_pcd && build/fuzz_pcd -max_total_time=20 /tmp/fuzz_pcd tests/fuzz/corpus/pcd
#include <shapesac/io/pcd.hpp>

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const auto d = shapesac::io::read_pcd_buffer(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.pcd");
        // Whatever was read must write and read back.
        (void)shapesac::io::read_pcd_buffer(shapesac::io::encode_pcd(d.cloud, d.fields, shapesac::io::PcdEncoding::Binary), "again.pcd");
    } catch (const shapesac::ParseError&) {
    }
    return 0;
}
