// The bytes of a saved simulation state (Simulation::save_state): a small
// binary writer and a bounds-checked reader whose errors name the file.
// Little-endian host layout; the file says which format version it is.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace fountain {

inline constexpr char kStateMagic[16] = "FOUNTAIN-STATE\n";
inline constexpr uint32_t kStateVersion = 1;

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
        const auto* p = static_cast<const unsigned char*>(data);
        bytes.insert(bytes.end(), p, p + n);
    }
    std::vector<unsigned char> bytes;
};

class StateCursor {
public:
    StateCursor(std::string file, std::vector<unsigned char> bytes) : file_(std::move(file)), bytes_(std::move(bytes)) {}
    template <class T>
    T value(const char* what) {
        static_assert(std::is_trivially_copyable_v<T>);
        T v;
        std::memcpy(&v, take(sizeof v, what), sizeof v);
        return v;
    }
    std::string string(const char* what) {
        uint64_t n = value<uint64_t>(what);
        const unsigned char* p = take(n, what);
        return std::string(reinterpret_cast<const char*>(p), n);
    }
    // A blob's bytes (valid while the cursor lives).
    const unsigned char* blob(const char* what, size_t* n) {
        *n = value<uint64_t>(what);
        return take(*n, what);
    }
    const unsigned char* take(size_t n, const char* what);
    bool at_end() const { return pos_ == bytes_.size(); }
    size_t remaining() const { return bytes_.size() - pos_; }
    [[noreturn]] void fail(const std::string& message) const;

private:
    std::string file_;
    std::vector<unsigned char> bytes_;
    size_t pos_ = 0;
};

// Whole-file IO; errors (std::runtime_error) name the file.
void write_state_file(const std::string& path, const std::vector<unsigned char>& bytes);
std::vector<unsigned char> read_state_file(const std::string& path);

}  // namespace fountain
