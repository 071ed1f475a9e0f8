// shapesac/io/io.hpp — every reader and writer of shapesac::io in one include.
// Links liblzf and libpng; use CMake target shapesac::io.
#pragma once

#include <shapesac/io/cloud_data.hpp>
#include <shapesac/io/depth_image.hpp>
#include <shapesac/io/kitti.hpp>
#include <shapesac/io/pcd.hpp>
#include <shapesac/io/pgm.hpp>
#include <shapesac/io/ply.hpp>
#include <shapesac/io/png.hpp>
#include <shapesac/io/read_input.hpp>
