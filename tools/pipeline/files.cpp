#include "files.h"

#include <fstream>
#include <functional>
#include <iterator>
#include <unistd.h>

namespace pipeline {
namespace fs = std::filesystem;

void write_file_atomic(const fs::path& path, const std::function<void(std::ostream&)>& write) {
    const fs::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw InputError(path.parent_path().string() + ": cannot write (permission denied or no space)");
        try {
            write(out);
        } catch (...) {
            out.close();
            std::error_code ec;
            fs::remove(tmp, ec);
            throw;
        }
        out.flush();
        if (!out) {
            std::error_code ec;
            fs::remove(tmp, ec);
            throw InputError(path.string() + ": write failed (disk full?)");
        }
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
        std::error_code ignored;  // ec keeps the rename's reason for the message
        fs::remove(tmp, ignored);
        throw InputError(path.string() + ": cannot rename the finished file into place: " + ec.message());
    }
}

void write_file_atomic(const fs::path& path, const void* data, size_t size) {
    write_file_atomic(path, [&](std::ostream& out) {
        out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
    });
}

void write_file_atomic(const fs::path& path, const std::string& bytes) {
    write_file_atomic(path, bytes.data(), bytes.size());
}

std::string read_file(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path.string() + ": cannot open");
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void ensure_writable_dir(const fs::path& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir))
        throw InputError(dir.string() + ": cannot create the output folder" + (ec ? ": " + ec.message() : ""));
    if (::access(dir.c_str(), W_OK) != 0) throw InputError(dir.string() + ": the output folder is not writable");
}

}  // namespace pipeline
