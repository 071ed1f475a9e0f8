#include "input_loading.hpp"

#include <shapesac/core/result.hpp>

namespace shapesac::cli {

LoadedInput load_input(const std::string& path, const io::PinholeIntrinsics& intrinsics, double depth_scale) {
    const Stopwatch clock;
    LoadedInput in;
    static_cast<io::InputFrame&>(in) = io::read_input(path, intrinsics, depth_scale);
    in.load_ms = clock.elapsed_ms();
    return in;
}

}  // namespace shapesac::cli
