#include "sim/state_file.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace fountain {

const unsigned char* StateCursor::take(size_t n, const char* what) {
    if (n > bytes_.size() - pos_) fail(fmt::format("truncated: it ends inside {}", what));
    const unsigned char* p = bytes_.data() + pos_;
    pos_ += n;
    return p;
}

void StateCursor::fail(const std::string& message) const {
    throw std::runtime_error(fmt::format("{}: not a usable saved state: {}", file_, message));
}

// Written under a temporary name and renamed, so a crash never leaves a
// half-written state under the final name.
void write_state_file(const std::string& path, const std::vector<unsigned char>& bytes) {
    const std::string temp = path + ".part";
    {
        std::ofstream out(temp, std::ios::binary | std::ios::trunc);
        if (!out) throw std::runtime_error(fmt::format("{}: cannot write the state: {}", path, std::strerror(errno)));
        out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
        out.close();
        if (!out) throw std::runtime_error(fmt::format("{}: writing the state failed", path));
    }
    std::error_code ec;
    std::filesystem::rename(temp, path, ec);
    if (ec) throw std::runtime_error(fmt::format("{}: cannot write the state: {}", path, ec.message()));
}

std::vector<unsigned char> read_state_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(fmt::format("{}: cannot open the saved state: {}", path, std::strerror(errno)));
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return bytes;
}

}  // namespace fountain
