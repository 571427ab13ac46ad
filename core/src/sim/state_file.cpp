#include "sim/state_file.hpp"

#include <fmt/format.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace fountain {

namespace {

// magic, version, fingerprint, sections, payload size, payload checksum, header checksum
constexpr size_t kHeaderSize = sizeof kStateMagic + 4 + 8 * 5;

[[noreturn]] void refuse(const std::string& path, const std::string& message) {
    throw std::runtime_error(fmt::format("{}: not a usable saved state: {}", path, message));
}

}  // namespace

uint64_t state_checksum(const void* data, size_t n, uint64_t h) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

const unsigned char* StateCursor::take(size_t n, const char* what) {
    if (n > size_ - pos_) fail(fmt::format("truncated: it ends inside {}", what));
    const unsigned char* p = data_ + pos_;
    pos_ += n;
    return p;
}

double StateCursor::finite(const char* what) {
    double v = value<double>(what);
    if (!std::isfinite(v)) fail(fmt::format("{} is {} (a state never holds NaN or Inf)", what, v));
    return v;
}

void StateCursor::fail(const std::string& message) const {
    refuse(file_, part_.empty() ? message : fmt::format("{}: {}", part_, message));
}

StateBytes& StateWriter::section(std::string name) {
    sections_.emplace_back(std::move(name), StateBytes{});
    return sections_.back().second;
}

std::vector<unsigned char> StateWriter::finish(uint64_t fingerprint) const {
    StateBytes payload;
    for (const auto& [name, s] : sections_) {
        payload.string(name);
        payload.value(static_cast<uint64_t>(s.bytes.size()));
        payload.value(state_checksum(s.bytes.data(), s.bytes.size()));
        payload.raw(s.bytes.data(), s.bytes.size());
    }
    StateBytes h;
    h.raw(kStateMagic, sizeof kStateMagic);
    h.value(kStateVersion);
    h.value(fingerprint);
    h.value(static_cast<uint64_t>(sections_.size()));
    h.value(static_cast<uint64_t>(payload.bytes.size()));
    h.value(state_checksum(payload.bytes.data(), payload.bytes.size()));
    h.value(state_checksum(h.bytes.data(), h.bytes.size()));
    h.raw(payload.bytes.data(), payload.bytes.size());
    return std::move(h.bytes);
}

StateReader::StateReader(std::string path) : path_(std::move(path)) {
    uint64_t count = 0, payload_size = 0, payload_sum = 0;
    // The header is checked as soon as it is read: the payload is read (and
    // allocated) only when the header is sound and agrees with the file's size.
    auto check_header = [&](const unsigned char* data, size_t n, uint64_t file_size) {
        StateCursor h(path_, "the header", data, n);
        if (n < sizeof kStateMagic || std::memcmp(data, kStateMagic, sizeof kStateMagic) != 0)
            fail("it does not start like one");
        h.take(sizeof kStateMagic, "the magic");
        const uint32_t version = h.value<uint32_t>("the version");
        if (version != kStateVersion)
            fail(fmt::format("format version {}, this build reads version {} (save the state again with this build)",
                             version, kStateVersion));
        fingerprint_ = h.value<uint64_t>("the fingerprint");
        count = h.value<uint64_t>("the section count");
        payload_size = h.value<uint64_t>("the payload size");
        payload_sum = h.value<uint64_t>("the payload checksum");
        const uint64_t header_sum = h.value<uint64_t>("the header checksum");
        if (header_sum != state_checksum(data, kHeaderSize - 8)) fail("the header is damaged (checksum mismatch)");
        if (payload_size != file_size - kHeaderSize)
            fail(fmt::format("the header says {} bytes follow it, the file has {} (truncated or extended)", payload_size,
                             file_size - kHeaderSize));
    };
    bytes_ = read_state_file(path_, kHeaderSize, check_header);
    if (bytes_.size() != kHeaderSize + payload_size) fail("the file changed while it was read");
    // The section table: each entry's size is checked against what is left
    // before anything is taken, so a damaged size never allocates.
    StateCursor p(path_, "the section table", bytes_.data() + kHeaderSize, payload_size);
    std::vector<uint64_t> sums;
    for (uint64_t i = 0; i < count; ++i) {
        if (p.remaining() < 8) p.fail(fmt::format("truncated at section {} of {}", i + 1, count));
        Section s;
        s.name = p.string("a section name");
        s.size = p.value<uint64_t>("a section size");
        sums.push_back(p.value<uint64_t>("a section checksum"));
        s.offset = kHeaderSize + (payload_size - p.remaining());
        p.take(s.size, "a section");
        sections_.push_back(std::move(s));
    }
    if (!p.at_end()) p.fail("bytes follow the last section");
    for (size_t i = 0; i < sections_.size(); ++i)
        if (state_checksum(bytes_.data() + sections_[i].offset, sections_[i].size) != sums[i])
            fail(fmt::format("section '{}' is damaged (checksum mismatch)", sections_[i].name));
    if (state_checksum(bytes_.data() + kHeaderSize, payload_size) != payload_sum)
        fail("the section table is damaged (checksum mismatch)");
}

StateCursor StateReader::section(const std::string& name) {
    if (next_ == sections_.size()) fail(fmt::format("section '{}' is missing", name));
    const Section& s = sections_[next_++];
    if (s.name != name) fail(fmt::format("expected section '{}', found '{}'", name, s.name));
    return StateCursor(path_, "section '" + name + "'", bytes_.data() + s.offset, s.size);
}

void StateReader::fail(const std::string& message) const { refuse(path_, message); }

// Written under a temporary name and renamed, so a crash never leaves a
// half-written state under the final name; a failed write leaves nothing.
void write_state_file(const std::string& path, const std::vector<unsigned char>& bytes) {
    const std::string temp = path + ".part";
    std::FILE* f = std::fopen(temp.c_str(), "wb");
    if (!f) throw std::runtime_error(fmt::format("{}: cannot write the state: {}", path, std::strerror(errno)));
    const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    const int err = errno;
    const bool closed = std::fclose(f) == 0;
    std::error_code ec;
    if (!written || !closed) {
        std::filesystem::remove(temp, ec);
        throw std::runtime_error(
            fmt::format("{}: writing the state failed: {}", path, std::strerror(written ? errno : err)));
    }
    std::filesystem::rename(temp, path, ec);
    if (ec) {
        std::error_code ignored;
        std::filesystem::remove(temp, ignored);
        throw std::runtime_error(fmt::format("{}: cannot write the state: {}", path, ec.message()));
    }
}

std::vector<unsigned char> read_state_file(const std::string& path, size_t header_size, const HeaderCheck& check) {
    // stat first: a FIFO is never opened (it would block), a device never read.
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
        throw std::runtime_error(fmt::format("{}: cannot open the saved state: {}", path, std::strerror(errno)));
    auto not_regular = [&](mode_t mode) {
        const char* what = S_ISDIR(mode)                     ? "a folder"
                           : S_ISFIFO(mode)                  ? "a FIFO"
                           : S_ISCHR(mode) || S_ISBLK(mode)  ? "a device"
                                                             : "not a regular file";
        throw std::runtime_error(
            fmt::format("{}: not a usable saved state: it is {} (give the file --save-state wrote)", path, what));
    };
    if (!S_ISREG(st.st_mode)) not_regular(st.st_mode);
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) throw std::runtime_error(fmt::format("{}: cannot open the saved state: {}", path, std::strerror(errno)));
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) not_regular(st.st_mode);  // replaced since the stat
    const uint64_t size = static_cast<uint64_t>(st.st_size);
    std::vector<unsigned char> bytes;
    auto read_up_to = [&](size_t n) {
        const size_t start = bytes.size();
        bytes.resize(start + n);
        size_t got = 0;
        while (got < n) {
            const ssize_t r = ::read(fd, bytes.data() + start + got, n - got);
            if (r < 0 && errno == EINTR) continue;
            if (r < 0)
                throw std::runtime_error(fmt::format("{}: reading the saved state failed: {}", path, std::strerror(errno)));
            if (r == 0) break;  // shrunk while reading: the size checks refuse it
            got += static_cast<size_t>(r);
        }
        bytes.resize(start + got);
    };
    read_up_to(static_cast<size_t>(std::min<uint64_t>(size, header_size)));
    if (check) check(bytes.data(), bytes.size(), size);
    if (size > bytes.size()) read_up_to(static_cast<size_t>(size - bytes.size()));
    return bytes;
}

}  // namespace fountain
