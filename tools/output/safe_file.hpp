// Safe writing: every file is written under a temporary name in the same
// folder and renamed to its final name only when complete, so a reader
// never sees a half-written file under a final name. (No fsync: the rename
// protects against our own failures, not against power loss.)
#pragma once

#include "output/output_error.hpp"

#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>

namespace fountain::output {

// Creates `dir` and its parents; OutputError naming the folder on failure.
void ensure_directory(const std::filesystem::path& dir);

// A file open for writing under a temporary name. write() throws OutputError
// (naming the final file) on a short write; commit() closes, checks and
// renames. If destroyed without commit(), the temporary file is removed.
class SafeFile {
public:
    explicit SafeFile(std::filesystem::path final_path);
    ~SafeFile();
    SafeFile(const SafeFile&) = delete;
    SafeFile& operator=(const SafeFile&) = delete;

    void write(const void* data, size_t bytes);
    void write(const std::string& text) { write(text.data(), text.size()); }
    void commit();

    const std::filesystem::path& final_path() const { return final_; }

private:
    [[noreturn]] void fail(const std::string& what);
    std::filesystem::path final_, temp_;
    std::FILE* file_ = nullptr;
    bool committed_ = false;
};

// For libraries that write to a path themselves (OpenVDB): `write_to` writes
// the whole file to the temporary path it is given; then it is renamed.
// Any exception leaves no file behind and comes out as OutputError.
void write_via_temp_path(const std::filesystem::path& final_path,
                         const std::function<void(const std::filesystem::path& temp)>& write_to);

// Test hook: after `bytes` more bytes written through SafeFile (or at the
// next write_via_temp_path), writes fail as on a full disk. Pass SIZE_MAX
// to switch it off.
void inject_write_failure_after(size_t bytes);

}  // namespace fountain::output
