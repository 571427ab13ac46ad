// The bytes of a saved simulation state (Simulation::save_state): a small
// binary writer and a bounds-checked reader whose errors name the file and
// the part of it. Little-endian host layout.
//
// Format version 2: a header (magic, version, scene fingerprint, number of
// sections, payload size, payload checksum, header checksum), then named
// sections, each with its size and checksum. Every checksum is checked
// before anything is used, so a flipped bit is refused, naming the part.
#pragma once

#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

namespace fountain {

inline constexpr char kStateMagic[16] = "FOUNTAIN-STATE\n";
inline constexpr uint32_t kStateVersion = 2;

// 64-bit FNV-1a: detects damage (bit flips, overwrites), not tampering.
uint64_t state_checksum(const void* data, size_t n, uint64_t h = 1469598103934665603ull);

class StateBytes {
public:
    template <class T>
    void value(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        raw(&v, sizeof v);
    }
    void string(const std::string& s) {
        value(static_cast<uint64_t>(s.size()));
        raw(s.data(), s.size());
    }
    void blob(const void* data, size_t n) {
        value(static_cast<uint64_t>(n));
        raw(data, n);
    }
    void raw(const void* data, size_t n) {
        // Grown, then copied into (GCC 12 warns, falsely, that a range
        // insert here overflows the vector: -Wstringop-overflow).
        const size_t at = bytes.size();
        bytes.resize(at + n);
        if (n) std::memcpy(bytes.data() + at, data, n);
    }
    std::vector<unsigned char> bytes;
};

// Reads one section (or the header); never reads past its end.
class StateCursor {
public:
    StateCursor(std::string file, std::string part, const unsigned char* data, size_t size)
        : file_(std::move(file)), part_(std::move(part)), data_(data), size_(size) {}
    template <class T>
    T value(const char* what) {
        static_assert(std::is_trivially_copyable_v<T>);
        T v;
        std::memcpy(&v, take(sizeof v, what), sizeof v);
        return v;
    }
    // A double that must be finite (a state never holds NaN or Inf).
    double finite(const char* what);
    std::string string(const char* what) {
        uint64_t n = value<uint64_t>(what);
        const unsigned char* p = take(n, what);
        return std::string(reinterpret_cast<const char*>(p), n);
    }
    // A blob's bytes (valid while the file's bytes live).
    const unsigned char* blob(const char* what, size_t* n) {
        *n = value<uint64_t>(what);
        return take(*n, what);
    }
    const unsigned char* take(size_t n, const char* what);
    bool at_end() const { return pos_ == size_; }
    size_t remaining() const { return size_ - pos_; }
    [[noreturn]] void fail(const std::string& message) const;

private:
    std::string file_, part_;
    const unsigned char* data_;
    size_t size_;
    size_t pos_ = 0;
};

// Assembles a state file from named sections.
class StateWriter {
public:
    StateBytes& section(std::string name);
    std::vector<unsigned char> finish(uint64_t fingerprint) const;

private:
    std::vector<std::pair<std::string, StateBytes>> sections_;
};

// A state file read and checked whole: header, sizes, every checksum.
class StateReader {
public:
    // Throws std::runtime_error naming the file (and the damaged part).
    explicit StateReader(std::string path);
    uint64_t fingerprint() const { return fingerprint_; }
    // The next section, which must be called `name`.
    StateCursor section(const std::string& name);
    bool at_end() const { return next_ == sections_.size(); }
    [[noreturn]] void fail(const std::string& message) const;

private:
    struct Section {
        std::string name;
        size_t offset = 0, size = 0;
    };
    std::string path_;
    std::vector<unsigned char> bytes_;
    std::vector<Section> sections_;
    size_t next_ = 0;
    uint64_t fingerprint_ = 0;
};

// Whole-file IO; errors (std::runtime_error) name the file. Reading accepts
// only a regular file (no folder, device or FIFO, which is never opened).
// `check` sees the first `header_size` bytes (fewer if the file is shorter)
// and the file's size before the rest is read, and throws to refuse it.
using HeaderCheck = std::function<void(const unsigned char* data, size_t n, uint64_t file_size)>;
void write_state_file(const std::string& path, const std::vector<unsigned char>& bytes);
std::vector<unsigned char> read_state_file(const std::string& path, size_t header_size = 0,
                                           const HeaderCheck& check = {});

}  // namespace fountain
