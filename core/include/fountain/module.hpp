// Header-only C++ helper over the C ABI in plugin.h: write a module as a
// class, and this file produces its ftn_module_desc. Exceptions thrown by the
// class are caught at the boundary and turned into a status + message.
//
//   struct MyModule {
//       static fountain::sdk::ModuleInfo info();          // id, type, schema
//       MyModule(const fountain::sdk::Host&, const ftn_create_info&);
//       void step(const ftn_step_info&, fountain::sdk::Particles&); // particle module
//    or void step(const ftn_step_info&);                              // field module
//       // optional:
//       void insert(const ftn_insert_info&, fountain::sdk::Particles&, size_t first, size_t count);
//       size_t claim(const ftn_claim_info&, fountain::sdk::Particles&, uint32_t* claims);
//       ftn_field_mass field_mass() const;
//       const void* capability(const char* id);
//       void save_state(fountain::sdk::StateWriter&) const;  // both or neither:
//       void load_state(fountain::sdk::StateReader&);        // restarts
//   };
//   FOUNTAIN_PLUGIN("my-plugin", 1, 0, 0, fountain::sdk::module_descriptor<MyModule>())
#pragma once

#include <fountain/module_schema.hpp>
#include <fountain/plugin.h>

#include <cstddef>
#include <cstdio>
#include <cstring>
#include <deque>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace fountain::sdk {

// Thrown inside a module; its message reaches the user through the host.
struct Error : std::runtime_error {
    using std::runtime_error::runtime_error;
};

inline void write_error(char* err, size_t err_size, const char* message) {
    if (err && err_size) std::snprintf(err, err_size, "%s", message);
}

// Hands `full` out into the caller's `out`, whose struct_size says how much
// of the struct the caller knows (0: all of it; an older caller knows less):
// copies what both sides know and sets out->struct_size to what was
// written, so the caller never reads past its own struct.
template <class T>
ftn_status hand_out(const T& full, T* out) {
    const size_t n = out->struct_size && out->struct_size < sizeof full ? out->struct_size : sizeof full;
    std::memcpy(out, &full, n);
    out->struct_size = uint32_t(n);
    return FTN_OK;
}

// A step's FTN_STEP_* bits; 0 from a host whose ftn_step_info predates them.
inline uint32_t step_flags(const ftn_step_info& info) {
    return info.struct_size >= offsetof(ftn_step_info, flags) + sizeof info.flags ? info.flags : 0u;
}

struct Channel {
    std::string name;
    uint32_t scalar = FTN_F64;
    uint32_t components = 1;
    double default_value = 0.0;
    std::string doc;
};

struct Port {
    std::string name;
    uint32_t kind = FTN_PORT_EXIT;
    std::string default_peers;
    std::string doc;
};

struct ModuleInfo {
    std::string id, type, doc;
    ftn_version version{1, 0, 0};
    uint32_t kind = FTN_MODULE_PARTICLES;
    uint32_t flags = 0;
    std::vector<Param> params;
    std::vector<Channel> channels;
    std::vector<Port> ports;
    // Capability ids its instances answer in capability() (ABI 1.3), for
    // default wiring before any instance exists.
    std::vector<std::string> capabilities;
};

// --- Host wrapper -------------------------------------------------------------

class Host {
public:
    Host() = default;
    explicit Host(const ftn_host* host) : h_(host) {}

    const ftn_host* raw() const { return h_; }

    bool has(const std::string& path) const { return h_->config_type(h_->ctx, path.c_str()) != 0; }
    uint32_t type(const std::string& path) const { return h_->config_type(h_->ctx, path.c_str()); }
    std::string where(const std::string& path) const {
        const char* loc = h_->config_location(h_->ctx, path.c_str());
        return loc ? loc : "";
    }
    double number(const std::string& path) const {
        double v = 0;
        check(h_->config_number(h_->ctx, path.c_str(), &v), path, "a number");
        return v;
    }
    long long integer(const std::string& path) const { return static_cast<long long>(number(path)); }
    bool boolean(const std::string& path) const {
        int v = 0;
        check(h_->config_bool(h_->ctx, path.c_str(), &v), path, "true or false");
        return v != 0;
    }
    std::string string(const std::string& path) const {
        const char* s = nullptr;
        check(h_->config_string(h_->ctx, path.c_str(), &s), path, "a string");
        return s ? s : "";
    }
    size_t length(const std::string& path) const {
        size_t n = 0;
        check(h_->config_length(h_->ctx, path.c_str(), &n), path, "a list");
        return n;
    }
    std::vector<double> numbers(const std::string& path) const {
        std::vector<double> out(length(path));
        for (size_t i = 0; i < out.size(); ++i) out[i] = number(path + "[" + std::to_string(i) + "]");
        return out;
    }

    ftn_mesh geometry(const std::string& name) const {
        ftn_mesh m{};
        m.struct_size = sizeof(ftn_mesh);
        if (h_->geometry(h_->ctx, name.c_str(), &m) != FTN_OK)
            throw Error("unknown geometry '" + name + "'");
        return m;
    }
    std::vector<ftn_mesh> geometries() const {
        std::vector<ftn_mesh> out;
        uint32_t n = h_->geometry_count(h_->ctx);
        for (uint32_t i = 0; i < n; ++i) {
            ftn_mesh m{};
            m.struct_size = sizeof(ftn_mesh);
            if (h_->geometry_at(h_->ctx, i, &m) == FTN_OK) out.push_back(m);
        }
        return out;
    }

    ftn_status spawn(uint32_t port, size_t n, const double* position, const double* velocity,
                     const double* mass) const {
        return h_->spawn(h_->ctx, port, n, position, velocity, mass);
    }
    bool port_connected(uint32_t port) const { return h_->port_connected(h_->ctx, port) != 0; }

    void log(uint32_t level, const std::string& message) const { h_->log(h_->ctx, level, message.c_str()); }
    void info(const std::string& message) const { log(FTN_LOG_INFO, message); }
    void warn(const std::string& message) const { log(FTN_LOG_WARNING, message); }

private:
    void check(ftn_status s, const std::string& path, const char* what) const {
        if (s == FTN_OK) return;
        std::string loc = where(path);
        throw Error((loc.empty() ? std::string() : loc + ": ") + "'" + path + "' is missing or not " + what);
    }
    const ftn_host* h_ = nullptr;
};

// --- Particle view wrapper -----------------------------------------------------

class Particles {
public:
    explicit Particles(ftn_particles* p) : p_(p) {}
    ftn_particles* raw() const { return p_; }
    size_t size() const { return p_->count; }
    double* position() const { return p_->position; }
    double* velocity() const { return p_->velocity; }
    double* mass() const { return p_->mass; }
    uint64_t* id() const { return p_->id; }
    double* position_prev() const { return p_->position_prev; }
    uint32_t* fate() const { return p_->fate; }
    void set_fate_count(size_t n) const {
        if (p_->fate_count) *p_->fate_count = n;
    }
    template <class T>
    T* channel(uint32_t j) const {
        if (j >= p_->channel_count) throw Error("channel index out of range");
        return static_cast<T*>(p_->channels[j]);
    }

private:
    ftn_particles* p_;
};

// --- The adapter: class -> C descriptor -----------------------------------------

// A module's state for restarts (save_state / load_state): plain values and
// arrays of trivially copyable types, read back in the order written.
class StateWriter {
public:
    explicit StateWriter(const ftn_state_writer* w) : w_(w) {}
    template <class T>
    void value(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        w_->write(w_->ctx, &v, sizeof v);
    }
    // The count first, then the elements.
    template <class T>
    void array(const T* data, size_t n) {
        static_assert(std::is_trivially_copyable_v<T>);
        value(static_cast<uint64_t>(n));
        if (n) w_->write(w_->ctx, data, n * sizeof(T));
    }

private:
    const ftn_state_writer* w_;
};

class StateReader {
public:
    StateReader(const void* data, size_t size) : p_(static_cast<const unsigned char*>(data)), left_(size) {}
    template <class T>
    T value() {
        static_assert(std::is_trivially_copyable_v<T>);
        T v;
        take(&v, sizeof v);
        return v;
    }
    // An array written by StateWriter::array, which must hold exactly n.
    template <class T>
    void array(T* data, size_t n, const char* what) {
        uint64_t got = value<uint64_t>();
        if (got != n)
            throw Error(std::string("saved state: ") + what + " has " + std::to_string(got) + " elements, expected " +
                        std::to_string(n) + " (saved from a different scene?)");
        if (n) take(data, n * sizeof(T));
    }
    void finish() const {
        if (left_) throw Error("saved state: " + std::to_string(left_) + " bytes more than the module reads");
    }
    // Bytes not read yet: a module that appended a value in a later version
    // reads it only where the file has it.
    size_t left() const { return left_; }

private:
    void take(void* out, size_t n) {
        if (n > left_) throw Error("saved state: truncated (the module's part ends early)");
        std::memcpy(out, p_, n);
        p_ += n, left_ -= n;
    }
    const unsigned char* p_;
    size_t left_;
};

namespace detail {

template <class M>
struct Storage {
    ModuleInfo info;
    std::vector<ftn_param_desc> params;
    std::vector<ftn_channel_desc> channels;
    std::vector<ftn_port_desc> ports;
    std::string capabilities;  // comma separated
    ftn_module_desc desc{};
};

template <class F>
ftn_status guarded(char* err, size_t err_size, F&& f) {
    try {
        f();
        return FTN_OK;
    } catch (const std::bad_alloc&) {
        write_error(err, err_size, "out of memory");
        return FTN_OUT_OF_MEMORY;
    } catch (const std::exception& e) {
        write_error(err, err_size, e.what());
        return FTN_ERROR;
    } catch (...) {
        write_error(err, err_size, "unknown exception");
        return FTN_ERROR;
    }
}

template <class M>
const ftn_module_desc* build() {
    static Storage<M> s = [] {
        Storage<M> st;
        st.info = M::info();
        for (const Param& p : st.info.params) st.params.push_back(describe(p));
        for (const Channel& c : st.info.channels) {
            ftn_channel_desc d{};
            d.struct_size = sizeof d;
            d.name = c.name.c_str();
            d.scalar = c.scalar;
            d.components = c.components;
            d.default_value = c.default_value;
            d.doc = c.doc.c_str();
            st.channels.push_back(d);
        }
        for (const Port& p : st.info.ports) {
            ftn_port_desc d{};
            d.struct_size = sizeof d;
            d.name = p.name.c_str();
            d.kind = p.kind;
            d.default_peers = p.default_peers.c_str();
            d.doc = p.doc.c_str();
            st.ports.push_back(d);
        }
        for (const std::string& c : st.info.capabilities)
            st.capabilities += (st.capabilities.empty() ? "" : ",") + c;
        return st;
    }();
    ftn_module_desc& d = s.desc;
    d.struct_size = sizeof d;
    d.id = s.info.id.c_str();
    d.type = s.info.type.c_str();
    d.version = s.info.version;
    d.doc = s.info.doc.c_str();
    d.kind = s.info.kind;
    d.flags = s.info.flags;
    d.params = s.params.data();
    d.param_count = static_cast<uint32_t>(s.params.size());
    d.channels = s.channels.data();
    d.channel_count = static_cast<uint32_t>(s.channels.size());
    d.ports = s.ports.data();
    d.port_count = static_cast<uint32_t>(s.ports.size());
    d.capabilities = s.capabilities.c_str();

    d.create = [](const ftn_host* host, const ftn_create_info* info, void** instance, char* err,
                  size_t err_size) {
        return guarded(err, err_size, [&] {
            if (!info) throw Error("create called without create info");
            *instance = new M(Host(host), *info);
        });
    };
    d.destroy = [](void* instance) { delete static_cast<M*>(instance); };
    d.step = [](void* instance, const ftn_step_info* info, ftn_particles* p, char* err, size_t err_size) {
        return guarded(err, err_size, [&] {
            M& m = *static_cast<M*>(instance);
            if constexpr (requires(Particles& ps) { m.step(*info, ps); }) {
                if (!p) throw Error("particle module stepped without particles");
                Particles ps(p);
                m.step(*info, ps);
            } else {
                m.step(*info);
            }
        });
    };
    if constexpr (requires(M& m, const ftn_insert_info& i, Particles& ps) { m.insert(i, ps, size_t{}, size_t{}); }) {
        d.insert = [](void* instance, const ftn_insert_info* info, ftn_particles* p, size_t first, size_t count,
                      char* err, size_t err_size) {
            return guarded(err, err_size, [&] {
                Particles ps(p);
                static_cast<M*>(instance)->insert(*info, ps, first, count);
            });
        };
    }
    if constexpr (requires(M& m, const ftn_claim_info& i, Particles& ps, uint32_t* c) { m.claim(i, ps, c); }) {
        d.claim = [](void* instance, const ftn_claim_info* info, ftn_particles* p, uint32_t* claims,
                     size_t* claimed, char* err, size_t err_size) {
            return guarded(err, err_size, [&] {
                Particles ps(p);
                size_t n = static_cast<M*>(instance)->claim(*info, ps, claims);
                if (claimed) *claimed = n;
            });
        };
    }
    if constexpr (requires(const M& m) { m.field_mass(); }) {
        d.field_mass = [](void* instance, ftn_field_mass* out) {
            char err[8];
            return guarded(err, sizeof err, [&] {
                ftn_field_mass fm = static_cast<const M*>(instance)->field_mass();
                fm.struct_size = sizeof fm;
                hand_out(fm, out);
            });
        };
    }
    if constexpr (requires(M& m) { m.capability("x"); }) {
        d.get_capability = [](void* instance, const char* id) -> const void* {
            try {
                return static_cast<M*>(instance)->capability(id);
            } catch (...) {
                return nullptr;
            }
        };
    }
    if constexpr (requires(const M& m, StateWriter& w) { m.save_state(w); }) {
        d.save_state = [](void* instance, const ftn_state_writer* writer, char* err, size_t err_size) {
            return guarded(err, err_size, [&] {
                StateWriter w(writer);
                static_cast<const M*>(instance)->save_state(w);
            });
        };
        d.load_state = [](void* instance, const void* data, size_t size, char* err, size_t err_size) {
            return guarded(err, err_size, [&] {
                StateReader r(data, size);
                static_cast<M*>(instance)->load_state(r);
                r.finish();
            });
        };
    }
    return &d;
}

}  // namespace detail

// The descriptor of module class M (built once, valid while the library is loaded).
template <class M>
const ftn_module_desc* module_descriptor() {
    return detail::build<M>();
}

}  // namespace fountain::sdk

// Exports the plugin entry with the given modules (descriptor pointers).
#define FOUNTAIN_PLUGIN(NAME, MAJOR, MINOR, PATCH, ...)                                         \
    static const ftn_module_desc* const fountain_plugin_modules_[] = {__VA_ARGS__};             \
    extern "C" FTN_EXPORT const ftn_plugin_entry fountain_plugin_entry;                          \
    extern "C" FTN_EXPORT const ftn_plugin_entry fountain_plugin_entry = {                       \
        sizeof(ftn_plugin_entry),                                                                \
        {FTN_ABI_MAJOR, FTN_ABI_MINOR, FTN_ABI_PATCH},                                           \
        NAME,                                                                                    \
        {MAJOR, MINOR, PATCH},                                                                   \
        static_cast<uint32_t>(sizeof(fountain_plugin_modules_) / sizeof(fountain_plugin_modules_[0])), \
        fountain_plugin_modules_};
