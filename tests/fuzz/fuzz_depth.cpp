// libFuzzer target for the depth-image readers: the same bytes go to the
// 16-bit PNG (libpng) and PGM readers; each parses or throws ParseError.
// Build and run from the repository root:
//   clang++ -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined -Iinclude -I/usr/include/eigen3 tests/fuzz/fuzz_depth.cpp -lpng -o build/fuzz_depth
//   mkdir -p /tmp/fuzz_depth && build/fuzz_depth -max_total_time=20 /tmp/fuzz_depth tests/fuzz/corpus/depth
#include <shapesac/io/pgm.hpp>
#include <shapesac/io/png.hpp>

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    for (int reader = 0; reader < 2; ++reader) {
        try {
            const auto img = reader == 0 ? shapesac::io::read_png16_buffer(bytes, "fuzz.png") : shapesac::io::read_pgm16_buffer(bytes, "fuzz.pgm");
            if (std::int64_t(img.width) * img.height <= 4096) (void)shapesac::io::depth_to_cloud(img, shapesac::io::PinholeIntrinsics{});
        } catch (const shapesac::ParseError&) {
        }
    }
    return 0;
}
