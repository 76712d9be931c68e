#pragma once
// Outputs are written to a temporary name in the same folder and renamed when complete, so a reader (or a
// resumed run) never sees a half-written file.
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <stdexcept>
#include <string>

namespace pipeline {

class InputError : public std::runtime_error {  // bad input: exit code 3
public:
    using std::runtime_error::runtime_error;
};

// The imagery failed to read in the middle of a run (a truncated file, a bad block): bad input too, but the run
// folder is marked so that the run resumes once the file is repaired, though its size then differs
// (run_folder.h).
class ImageryReadError : public InputError {
public:
    using InputError::InputError;
};

void write_file_atomic(const std::filesystem::path& path, const std::string& bytes);
void write_file_atomic(const std::filesystem::path& path, const void* data, size_t size);
// Streams the file through `write` instead of holding it whole: a 300 km region's map.osm is 115 MB, and the
// string it was built in took 250 MB at the export's peak (two copies). If `write` throws, the temporary file
// is removed and the exception passes on; the old file at `path`, if any, stays.
void write_file_atomic(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);
std::string read_file(const std::filesystem::path& path);
// Creates the folder (and parents) and checks that it is writable; InputError naming it otherwise.
void ensure_writable_dir(const std::filesystem::path& dir);

}  // namespace pipeline
