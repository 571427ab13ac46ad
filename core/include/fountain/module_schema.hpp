// The parameters a module declares in its schema (sdk::Param), and their
// C descriptors for the ABI. Part of the header-only SDK in module.hpp.
#pragma once

#include <fountain/plugin.h>

#include <cstdint>
#include <string>

namespace fountain::sdk {

struct Param {
    std::string path, default_yaml, unit, doc;
    uint32_t types = 0;
    bool has_default = false, has_range = false, optional = false;
    double min = 0, max = 0;
    uint32_t length = 0;

    static Param make(std::string path, uint32_t types, std::string doc) {
        Param p;
        p.path = std::move(path);
        p.types = types;
        p.doc = std::move(doc);
        return p;
    }
    static Param number(std::string path, std::string def, std::string unit, std::string doc) {
        return make(std::move(path), FTN_TYPE_NUMBER, std::move(doc)).defaults(std::move(def)).in(std::move(unit));
    }
    static Param integer(std::string path, std::string def, std::string doc) {
        return make(std::move(path), FTN_TYPE_INTEGER, std::move(doc)).defaults(std::move(def));
    }
    static Param boolean(std::string path, std::string def, std::string doc) {
        return make(std::move(path), FTN_TYPE_BOOL, std::move(doc)).defaults(std::move(def));
    }
    static Param string(std::string path, std::string doc) {
        return make(std::move(path), FTN_TYPE_STRING, std::move(doc));
    }
    static Param map(std::string path, std::string doc) {
        return make(std::move(path), FTN_TYPE_MAP, std::move(doc)).defaults("{}");
    }
    // A fixed-length list of numbers (vec2, vec3) with a default.
    static Param vector(std::string path, uint32_t n, std::string def, std::string unit, std::string doc) {
        Param p = make(std::move(path), FTN_TYPE_LIST, std::move(doc)).defaults(std::move(def)).in(std::move(unit));
        p.length = n;
        return p;
    }
    Param& defaults(std::string def) {
        default_yaml = std::move(def);
        has_default = true;
        return *this;
    }
    Param& required() {
        has_default = false;
        return *this;
    }
    Param& in(std::string u) {
        unit = std::move(u);
        return *this;
    }
    Param& range(double lo, double hi) {
        has_range = true;
        min = lo;
        max = hi;
        return *this;
    }
    Param& sized(uint32_t n) {
        length = n;
        return *this;
    }
    Param& also(uint32_t more_types) {
        types |= more_types;
        return *this;
    }
    Param& may_be_absent() {
        optional = true;
        has_default = false;
        return *this;
    }
};

namespace detail {

// The C descriptor of `p`; its strings point into `p`, which must outlive it.
inline ftn_param_desc describe(const Param& p) {
    ftn_param_desc d{};
    d.struct_size = sizeof d;
    d.path = p.path.c_str();
    d.types = p.types;
    d.default_yaml = p.has_default ? p.default_yaml.c_str() : nullptr;
    d.unit = p.unit.c_str();
    d.doc = p.doc.c_str();
    d.has_range = p.has_range;
    d.min = p.min;
    d.max = p.max;
    d.length = p.length;
    d.optional = p.optional;
    return d;
}

}  // namespace detail

}  // namespace fountain::sdk
