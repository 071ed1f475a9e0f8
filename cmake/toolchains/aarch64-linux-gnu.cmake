# Cross build for 64-bit ARM Linux (Jetson, Raspberry Pi 3/4/5 with a 64-bit
# OS, most robot controllers) on a Debian/Ubuntu x86-64 host:
#
#   cmake -S . -B build/arm64 -G Ninja \
#         -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake
#
# Compiler: Debian's g++-aarch64-linux-gnu. Libraries: Debian multiarch, the
# compiled dependencies as :arm64 packages in /usr/lib/aarch64-linux-gnu
# (libpng-dev:arm64, liblzf-dev:arm64, librapidcheck-dev:arm64) and the
# header-only ones (Eigen, nanoflann, doctest, CLI11, nlohmann-json) from
# /usr/include and /usr/share, which serve every architecture. No sysroot: the
# cross compiler already searches /usr/include/aarch64-linux-gnu and
# /usr/include, and CMAKE_LIBRARY_ARCHITECTURE makes find_library() and
# find_package() look in /usr/lib/aarch64-linux-gnu, never in the host's
# /usr/lib/x86_64-linux-gnu.
#
# Tests run under qemu-user (Debian qemu-user): CTest prefixes every test of
# an executable target with CMAKE_CROSSCOMPILING_EMULATOR; -L points qemu at
# the arm64 dynamic loader and libraries.
#
# Floating point: GCC contracts a*b+c into one fused multiply-add by default
# (-ffp-contract=fast, also under -std=c++17), and every aarch64 core has FMA,
# so an aarch64 build would round differently from an x86-64 one (where
# x86-64's baseline has no FMA). -ffp-contract=off keeps each product and sum
# rounded on its own, so the results equal x86-64's bit for bit
# (docs/portability.md). Drop it for the last few percent of speed where
# cross-architecture equality does not matter.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(_shapesac_triple aarch64-linux-gnu)
find_program(CMAKE_C_COMPILER ${_shapesac_triple}-gcc REQUIRED)
find_program(CMAKE_CXX_COMPILER ${_shapesac_triple}-g++ REQUIRED)
# -Wno-psabi: GCC notes on aarch64 that GCC 10.1 changed how std::pair is
# passed; every object here comes from the same compiler, so it cannot bite.
set(CMAKE_CXX_FLAGS_INIT "-ffp-contract=off -Wno-psabi")

find_program(SHAPESAC_QEMU_AARCH64 NAMES qemu-aarch64 qemu-aarch64-static
             DOC "qemu-user, to run the arm64 tests on the host (Debian qemu-user)")
if(SHAPESAC_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${SHAPESAC_QEMU_AARCH64};-L;/usr/${_shapesac_triple}")
endif()

# pkg-config (used for ROS 1, for one) reads the arm64 .pc files only: the
# host's x86-64 ones would link x86-64 libraries into arm64 programs.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/${_shapesac_triple}/pkgconfig:/usr/share/pkgconfig")

# Programs (compilers, code generators) come from the host; libraries, headers
# and packages from the target's multiarch folders and the shared /usr/include.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
