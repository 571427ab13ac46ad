#include "output/safe_file.hpp"

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <system_error>
#include <unistd.h>

namespace fs = std::filesystem;

namespace fountain::output {
namespace {

std::atomic<size_t> g_fail_budget{SIZE_MAX};  // bytes left before an injected failure
std::atomic<uint64_t> g_counter{0};

// Takes `bytes` from the injected budget; false when the budget runs out.
bool take_budget(size_t bytes) {
    size_t left = g_fail_budget.load();
    if (left == SIZE_MAX) return true;
    if (bytes > left) {
        g_fail_budget = 0;
        return false;
    }
    g_fail_budget = left - bytes;
    return true;
}

fs::path temp_name_for(const fs::path& final_path) {
    // Hidden, unique per process and call, in the same folder (so rename is atomic).
    std::string name = "." + final_path.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                       std::to_string(g_counter++);
    return final_path.parent_path() / name;
}

}  // namespace

void inject_write_failure_after(size_t bytes) { g_fail_budget = bytes; }

void ensure_directory(const fs::path& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw OutputError(dir.string() + ": cannot create output folder: " + ec.message());
    if (!fs::is_directory(dir)) throw OutputError(dir.string() + ": output folder is not a directory");
}

SafeFile::SafeFile(fs::path final_path) : final_(std::move(final_path)), temp_(temp_name_for(final_)) {
    file_ = std::fopen(temp_.c_str(), "wb");
    if (!file_) throw OutputError(final_.string() + ": cannot open for writing: " + std::strerror(errno));
}

SafeFile::~SafeFile() {
    if (file_) std::fclose(file_);
    if (!committed_) {
        std::error_code ec;
        fs::remove(temp_, ec);
    }
}

void SafeFile::fail(const std::string& what) {
    if (file_) std::fclose(file_);
    file_ = nullptr;
    std::error_code ec;
    fs::remove(temp_, ec);
    throw OutputError(final_.string() + ": " + what);
}

void SafeFile::write(const void* data, size_t bytes) {
    if (!file_) throw OutputError(final_.string() + ": write after the file was closed");
    if (bytes == 0) return;
    if (!take_budget(bytes)) fail("write failed: No space left on device (injected)");
    if (std::fwrite(data, 1, bytes, file_) != bytes) fail(std::string("write failed: ") + std::strerror(errno));
}

void SafeFile::commit() {
    if (!file_) throw OutputError(final_.string() + ": commit after the file was closed");
    // fflush/fclose report delayed errors (ENOSPC shows up here on many systems).
    if (std::fflush(file_) != 0 || std::ferror(file_)) fail(std::string("write failed: ") + std::strerror(errno));
    std::FILE* f = file_;
    file_ = nullptr;
    if (std::fclose(f) != 0) fail(std::string("close failed: ") + std::strerror(errno));
    std::error_code ec;
    fs::rename(temp_, final_, ec);
    if (ec) fail("cannot rename the finished file into place: " + ec.message());
    committed_ = true;
}

void write_via_temp_path(const fs::path& final_path, const std::function<void(const fs::path&)>& write_to) {
    const fs::path temp = temp_name_for(final_path);
    auto cleanup = [&] {
        std::error_code ec;
        fs::remove(temp, ec);
    };
    try {
        write_to(temp);
        std::error_code ec;
        if (!fs::is_regular_file(temp, ec)) throw OutputError("the writer produced no file");
        if (!take_budget(static_cast<size_t>(fs::file_size(temp, ec))))
            throw OutputError("write failed: No space left on device (injected)");
    } catch (const OutputError& e) {
        cleanup();
        throw OutputError(final_path.string() + ": " + e.what());
    } catch (const std::exception& e) {
        cleanup();
        throw OutputError(final_path.string() + ": write failed: " + e.what());
    }
    std::error_code ec;
    fs::rename(temp, final_path, ec);
    if (ec) {
        cleanup();
        throw OutputError(final_path.string() + ": cannot rename the finished file into place: " + ec.message());
    }
}

}  // namespace fountain::output
