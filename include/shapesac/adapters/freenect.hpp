// shapesac/adapters/freenect.hpp — Kinect v1 depth frames from libfreenect.
// Needs libfreenect's header (Debian libfreenect-dev) at compile time and
// loads libfreenect itself at run time (dlopen, libdl), so a program can run
// the same code against a real Kinect or against libfreenect's fakenect replay
// library (Debian libfreenect-bin, .../fakenect/libfreenect.so.0.5). Without
// the header this file is empty and SHAPESAC_HAVE_FREENECT_ADAPTER is 0.
//
// The stream asks the driver for FREENECT_DEPTH_REGISTERED (millimetres,
// aligned with the RGB camera, 0 = no depth) and hands out depth images or
// organized clouds back-projected with the Kinect v1 intrinsics. The fakenect
// replay library of libfreenect 0.5 offers only the 11-bit mode and replays
// the recorded buffers unchanged; there the stream takes the 640 x 480
// 16-bit mode it offers and the recording must hold registered millimetres
// (registered() says which happened).
#pragma once

#if __has_include(<libfreenect.h>) && __has_include(<dlfcn.h>)

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/io/depth_image.hpp>

#include <dlfcn.h>
#include <libfreenect.h>
#include <sys/time.h>

#include <chrono>
#include <cstdint>
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#define SHAPESAC_HAVE_FREENECT_ADAPTER 1

namespace shapesac::adapters {

/// No library, no device, or the driver refused a request.
class FreenectError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct FreenectOptions {
    int device_index = 0;
    /// Registered depth lives in the RGB camera's frame: Kinect v1 defaults.
    io::PinholeIntrinsics intrinsics{};
    double metres_per_unit = io::depth_scale_millimetres;
    /// How long next_depth() waits for a frame.
    std::chrono::milliseconds timeout{3000};
    /// The library to load: the system libfreenect, or the fakenect replay
    /// library's path for recorded frames.
    std::string library = "libfreenect.so.0.5";
};

/// A running depth stream of one Kinect. Not copyable; one per process when
/// the fakenect library is used (it keeps global state).
class FreenectDepthStream {
public:
    explicit FreenectDepthStream(FreenectOptions options = {}) : options_(std::move(options)) {
        if (options_.device_index < 0) shapesac::detail::throw_invalid("FreenectOptions::device_index must be >= 0 (got " + std::to_string(options_.device_index) + ")");
        // fakenect exit()s the process when its recording is missing: refuse first.
        if (options_.library.find("fakenect") != std::string::npos) {
            const char* path = std::getenv("FAKENECT_PATH");
            if (!path || !std::filesystem::exists(std::filesystem::path(path) / "INDEX.txt"))
                throw FreenectError("shapesac: freenect: the fakenect library needs FAKENECT_PATH set to a recording folder with INDEX.txt (got " +
                                    std::string(path ? path : "unset") + ")");
        }
        lib_ = dlopen(options_.library.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!lib_) {
            const char* why = dlerror();
            throw FreenectError("shapesac: freenect: cannot load " + options_.library + " (" + (why ? why : "unknown error") +
                                "); install Debian libfreenect0.5 or pass the fakenect library's path");
        }
        try {
            resolve();
            open();
        } catch (...) {
            close();
            throw;
        }
    }
    FreenectDepthStream(const FreenectDepthStream&) = delete;
    FreenectDepthStream& operator=(const FreenectDepthStream&) = delete;
    ~FreenectDepthStream() { close(); }

    /// True when the driver delivers FREENECT_DEPTH_REGISTERED frames.
    bool registered() const noexcept { return registered_; }
    const FreenectOptions& options() const noexcept { return options_; }

    /// The next depth frame (640 x 480, units of options().metres_per_unit),
    /// or nullopt when the stream ended (end of a fakenect recording) or no
    /// frame came within options().timeout.
    std::optional<io::DepthImage> next_depth() {
        fresh_ = false;
        const auto deadline = std::chrono::steady_clock::now() + options_.timeout;
        while (!fresh_) {
            timeval tv{0, 100000};
            // The callback runs inside process_events on this thread.
            processing() = this;
            const int rc = fn_.process_events_timeout(ctx_, &tv);
            processing() = nullptr;
            if (rc < 0) return std::nullopt;
            if (!fresh_ && std::chrono::steady_clock::now() > deadline) return std::nullopt;
        }
        io::DepthImage img;
        img.width = width_;
        img.height = height_;
        img.pixels = frame_;
        return img;
    }

    /// The next frame as an organized cloud (paper 000, Eq. 2).
    std::optional<PointCloud> next_cloud() {
        auto d = next_depth();
        if (!d) return std::nullopt;
        return io::depth_to_cloud(*d, options_.intrinsics, options_.metres_per_unit);
    }

private:
    struct Functions {
        decltype(&::freenect_init) init = nullptr;
        decltype(&::freenect_shutdown) shutdown = nullptr;
        decltype(&::freenect_select_subdevices) select_subdevices = nullptr;
        decltype(&::freenect_num_devices) num_devices = nullptr;
        decltype(&::freenect_open_device) open_device = nullptr;
        decltype(&::freenect_close_device) close_device = nullptr;
        decltype(&::freenect_get_depth_mode_count) depth_mode_count = nullptr;
        decltype(&::freenect_get_depth_mode) depth_mode = nullptr;
        decltype(&::freenect_set_depth_mode) set_depth_mode = nullptr;
        decltype(&::freenect_set_depth_buffer) set_depth_buffer = nullptr;
        decltype(&::freenect_set_depth_callback) set_depth_callback = nullptr;
        decltype(&::freenect_start_depth) start_depth = nullptr;
        decltype(&::freenect_stop_depth) stop_depth = nullptr;
        decltype(&::freenect_process_events_timeout) process_events_timeout = nullptr;
    };

    template <class F>
    void bind(F& f, const char* symbol) {
        void* p = dlsym(lib_, symbol);
        if (!p) throw FreenectError(std::string("shapesac: freenect: ") + options_.library + " has no symbol " + symbol + " (not libfreenect 0.5?)");
        static_assert(sizeof(F) == sizeof(void*), "function pointers must fit a data pointer (POSIX dlsym)");
        std::memcpy(&f, &p, sizeof p);
    }

    void resolve() {
        bind(fn_.init, "freenect_init");
        bind(fn_.shutdown, "freenect_shutdown");
        bind(fn_.select_subdevices, "freenect_select_subdevices");
        bind(fn_.num_devices, "freenect_num_devices");
        bind(fn_.open_device, "freenect_open_device");
        bind(fn_.close_device, "freenect_close_device");
        bind(fn_.depth_mode_count, "freenect_get_depth_mode_count");
        bind(fn_.depth_mode, "freenect_get_depth_mode");
        bind(fn_.set_depth_mode, "freenect_set_depth_mode");
        bind(fn_.set_depth_buffer, "freenect_set_depth_buffer");
        bind(fn_.set_depth_callback, "freenect_set_depth_callback");
        bind(fn_.start_depth, "freenect_start_depth");
        bind(fn_.stop_depth, "freenect_stop_depth");
        bind(fn_.process_events_timeout, "freenect_process_events_timeout");
    }

    void open() {
        if (fn_.init(&ctx_, nullptr) < 0 || !ctx_) throw FreenectError("shapesac: freenect: freenect_init failed (is libusb usable?)");
        fn_.select_subdevices(ctx_, FREENECT_DEVICE_CAMERA);
        const int devices = fn_.num_devices(ctx_);
        if (devices <= options_.device_index)
            throw FreenectError("shapesac: freenect: no Kinect found at index " + std::to_string(options_.device_index) + " (" +
                                std::to_string(std::max(devices, 0)) + " device(s) present); plug one in, check USB permissions, or replay a recording with fakenect");
        if (fn_.open_device(ctx_, &dev_, options_.device_index) < 0 || !dev_)
            throw FreenectError("shapesac: freenect: cannot open Kinect " + std::to_string(options_.device_index) + " (in use, or no permission?)");
        // Prefer registered millimetres; else the VGA mode with one uint16
        // per pixel (fakenect 0.5 offers only that and replays the recording).
        std::optional<freenect_frame_mode> chosen;
        const int modes = fn_.depth_mode_count();
        for (int i = 0; i < modes; ++i) {
            const freenect_frame_mode m = fn_.depth_mode(i);
            if (!m.is_valid || m.resolution != FREENECT_RESOLUTION_MEDIUM) continue;
            if (m.depth_format == FREENECT_DEPTH_REGISTERED) {
                chosen = m;
                registered_ = true;
                break;
            }
            if (!chosen && m.bytes == m.width * m.height * 2) chosen = m;
        }
        if (!chosen) throw FreenectError("shapesac: freenect: the driver offers no 640 x 480 depth mode with one uint16 per pixel");
        width_ = chosen->width;
        height_ = chosen->height;
        if (fn_.set_depth_mode(dev_, *chosen) < 0) throw FreenectError("shapesac: freenect: freenect_set_depth_mode refused the depth mode");
        buffer_.assign(std::size_t(width_) * std::size_t(height_), 0);
        fn_.set_depth_buffer(dev_, buffer_.data());
        fn_.set_depth_callback(dev_, &FreenectDepthStream::on_depth);
        if (fn_.start_depth(dev_) < 0) throw FreenectError("shapesac: freenect: freenect_start_depth failed");
        started_ = true;
    }

    void close() noexcept {
        if (dev_) {
            if (started_) fn_.stop_depth(dev_);
            fn_.close_device(dev_);
            dev_ = nullptr;
        }
        if (ctx_) {
            fn_.shutdown(ctx_);
            ctx_ = nullptr;
        }
        if (lib_) {
            dlclose(lib_);
            lib_ = nullptr;
        }
    }

    static FreenectDepthStream*& processing() {
        static thread_local FreenectDepthStream* stream = nullptr;
        return stream;
    }

    // libfreenect calls this from freenect_process_events on our thread.
    static void on_depth(freenect_device* dev, void* depth, std::uint32_t) {
        FreenectDepthStream* self = processing();
        if (!self || !depth || dev != self->dev_) return;
        const auto* px = static_cast<const std::uint16_t*>(depth);
        self->frame_.assign(px, px + self->buffer_.size());
        self->fresh_ = true;
    }

    FreenectOptions options_;
    void* lib_ = nullptr;
    Functions fn_;
    freenect_context* ctx_ = nullptr;
    freenect_device* dev_ = nullptr;
    bool started_ = false, registered_ = false, fresh_ = false;
    int width_ = 640, height_ = 480;
    std::vector<std::uint16_t> buffer_, frame_;
};

}  // namespace shapesac::adapters

#else
#define SHAPESAC_HAVE_FREENECT_ADAPTER 0
#endif
