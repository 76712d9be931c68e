#pragma once
// sio-mapper's exit codes (documented in `sio-mapper --help`, README.md and docs/RELIABILITY.md) and the mapping of
// a failure to one, apart from main() so that tests/tools/sio-mapper checks it.
#include "engine/vk/error.h"
#include "tools/pipeline/files.h"

#include <exception>
#include <new>
#include <string>

namespace sio_cli {

enum Exit : int {
    kOk = 0,
    kFailure = 1,        // an internal error (a broken contract inside the engine, e.g. an op's shape: a bug to report)
                         // or another unexpected failure at run time
    kUsage = 2,          // bad command line or config file
    kBadInput = 3,       // an input is missing, unreadable or wrong; the output folder is unwritable or in use by
                         // another run
    kNoDevice = 4,       // no usable Vulkan device (engine::vk::NoDeviceError): no driver, no such device, too old
    kInterrupted = 130,  // SIGINT/SIGTERM: finished batches kept, the same command resumes
};

struct Failure {
    int code = kFailure;
    std::string message;  // one line, printed after "sio-mapper: "
};

// The exit code and message of a command that threw e.
inline Failure failure_of(const std::exception_ptr& e) {
    try {
        std::rethrow_exception(e);
    } catch (const pipeline::InputError& x) {
        return {kBadInput, x.what()};
    } catch (const engine::vk::NoDeviceError& x) { return {kNoDevice, x.what()}; } catch (const engine::vk::Error& x) {
        // Any other engine error is a broken contract (an op's shape, a buffer's size): a bug, not the device.
        return {kFailure, std::string("internal error: ") + x.what()};
    } catch (const std::bad_alloc&) { return {kFailure, "out of memory"}; } catch (const std::exception& x) {
        return {kFailure, x.what()};
    } catch (...) { return {kFailure, "internal error: an exception that is not a std::exception"}; }
}

}  // namespace sio_cli
