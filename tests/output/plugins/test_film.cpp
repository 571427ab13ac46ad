// Test plugin: a film module with a fixed, synthetic thickness field
// (fountain.film/1) and wet map (fountain.wetmap/1) on its geometry:
// `thickness` metres on every texel whose point lies above `wet_above`,
// moving at (0, 0, -0.5) m/s there; dry elsewhere. It holds no mass.
#include <fountain/ext/film.h>
#include <fountain/module.hpp>

#include <cstring>
#include <string>
#include <vector>

namespace {

using fountain::sdk::Param;

struct Film {
    static fountain::sdk::ModuleInfo info() {
        fountain::sdk::ModuleInfo i;
        i.id = "org.fountain.test.film";
        i.type = "test_film";
        i.version = {1, 0, 0};
        i.doc = "test: a fixed film thickness field on a mesh";
        i.kind = FTN_MODULE_FIELD;
        i.params = {
            Param::string("geometry", "the mesh the film lies on"),
            Param::number("thickness", "0.001", "m", "thickness of the wet texels").range(0, 1),
            Param::number("wet_above", "0", "m", "texels above this height are wet"),
            Param::integer("resolution", "4", "texels per triangle edge").range(1, 64),
        };
        return i;
    }

    Film(const fountain::sdk::Host& host, const ftn_create_info&) {
        geometry = host.string("geometry");
        const ftn_mesh m = host.geometry(geometry);
        res = uint32_t(host.number("resolution"));
        const double h = host.number("thickness"), above = host.number("wet_above");
        triangles = m.triangle_count;
        thickness.assign(size_t(triangles) * res * res, 0.0);
        velocity.assign(thickness.size() * 3, 0.f);
        texels.assign(thickness.size(), 0.f);
        for (uint32_t t = 0; t < triangles; ++t) {
            const double* A = &m.vertices[3 * m.triangles[3 * t]];
            const double* B = &m.vertices[3 * m.triangles[3 * t + 1]];
            const double* C = &m.vertices[3 * m.triangles[3 * t + 2]];
            for (uint32_t b = 0; b < res; ++b)
                for (uint32_t a = 0; a + b < res; ++a) {
                    const double u = (a + 0.5) / res, v = (b + 0.5) / res;
                    const double z = A[2] + u * (B[2] - A[2]) + v * (C[2] - A[2]);
                    if (z <= above) continue;
                    const size_t i = (size_t(t) * res + b) * res + a;
                    thickness[i] = h;
                    velocity[3 * i + 2] = -0.5f;
                    texels[i] = 1.f;
                }
        }
        film = {sizeof(ftn_film_api), &Film::get_film};
        wetmap = {sizeof(ftn_wetmap_api), &Film::get_wetmap};
    }

    void step(const ftn_step_info&) {}
    ftn_field_mass field_mass() const {
        ftn_field_mass m{};
        m.struct_size = sizeof m;
        return m;
    }
    void save_state(fountain::sdk::StateWriter&) const {}
    void load_state(fountain::sdk::StateReader&) {}

    const void* capability(const char* id) {
        if (std::strcmp(id, FTN_CAP_FILM) == 0) return &film;
        if (std::strcmp(id, FTN_CAP_WETMAP) == 0) return &wetmap;
        return nullptr;
    }

    static ftn_status get_film(void* instance, ftn_film_field* out) {
        const Film* f = static_cast<const Film*>(instance);
        *out = {sizeof(ftn_film_field), f->geometry.c_str(), f->triangles, f->res, f->thickness.data(),
                f->velocity.data(), 1000.0};
        return FTN_OK;
    }
    static ftn_status get_wetmap(void* instance, ftn_wetmap* out) {
        const Film* f = static_cast<const Film*>(instance);
        *out = {sizeof(ftn_wetmap), f->geometry.c_str(), f->triangles, f->res, f->texels.data()};
        return FTN_OK;
    }

    std::string geometry;
    uint32_t res = 4, triangles = 0;
    std::vector<double> thickness;
    std::vector<float> velocity, texels;
    ftn_film_api film{};
    ftn_wetmap_api wetmap{};
};

}  // namespace

FOUNTAIN_PLUGIN("fountain-test-film", 1, 0, 0, fountain::sdk::module_descriptor<Film>())
