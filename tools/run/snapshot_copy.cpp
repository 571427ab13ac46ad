#include "run/snapshot_copy.hpp"

#include <cstring>

namespace fountain {

template <class T>
const T* SnapshotCopy::keep(const T* data, size_t n) {
    if (!data) return nullptr;
    // Elements of T are trivially copyable; the vector's storage is
    // allocated by operator new, aligned for any of them.
    std::vector<unsigned char>& a = arrays_.emplace_back(n * sizeof(T));
    if (n) std::memcpy(a.data(), data, n * sizeof(T));
    bytes_ += n * sizeof(T);
    return reinterpret_cast<const T*>(a.data());
}

const char* SnapshotCopy::keep(const char* text) { return text ? names_.emplace_back(text).c_str() : nullptr; }

SnapshotCopy::SnapshotCopy(const output::Snapshot& from) : view_(from) {
    for (output::ParticleSet& p : view_.particles) {
        p.position = keep(p.position, 3 * p.count);
        p.velocity = keep(p.velocity, 3 * p.count);
        p.mass = keep(p.mass, p.count);
        p.id = keep(p.id, p.count);
    }
    for (output::FieldView& f : view_.fields) {
        const size_t n = size_t(f.grid.nx) * f.grid.ny;
        f.grid.height = keep(f.grid.height, n);
        f.grid.ground = keep(f.grid.ground, n);
        f.grid.mask = keep(f.grid.mask, n);
    }
    for (output::WetmapView& w : view_.wetmaps) {
        w.map.geometry = keep(w.map.geometry);
        w.map.texels = keep(w.map.texels, size_t(w.map.triangle_count) * w.map.resolution * w.map.resolution);
    }
    for (output::FilmView& v : view_.films) {
        const size_t n = size_t(v.field.triangle_count) * v.field.resolution * v.field.resolution;
        v.field.geometry = keep(v.field.geometry);
        v.field.thickness = keep(v.field.thickness, n);
        v.field.velocity = keep(v.field.velocity, 3 * n);
    }
}

}  // namespace fountain
