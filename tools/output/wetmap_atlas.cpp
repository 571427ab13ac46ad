#include "output/wetmap_atlas.hpp"

#include "output/safe_file.hpp"

#if defined(__SSE2__) && !defined(FOUNTAIN_PORTABLE_KERNELS)
#include <emmintrin.h>
#define FOUNTAIN_ATLAS_SSE2 1
#endif

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>

namespace fountain::output {

AtlasLayout atlas_layout(uint32_t triangles, uint32_t resolution) {
    AtlasLayout l;
    l.resolution = resolution;
    l.cols = triangles == 0 ? 1 : uint32_t(std::ceil(std::sqrt(double(triangles))));
    l.rows = triangles == 0 ? 1 : (triangles + l.cols - 1) / l.cols;
    const uint64_t w = uint64_t(l.cols) * resolution, h = uint64_t(l.rows) * resolution;
    if (w > uint64_t(std::numeric_limits<int>::max() / 4) || h > uint64_t(std::numeric_limits<int>::max() / 4))
        throw OutputError("wet map atlas of " + std::to_string(triangles) + " triangles at resolution " +
                          std::to_string(resolution) + " is too large");
    l.width = int(w);
    l.height = int(h);
    return l;
}

void check_wetmap(const WetmapView& v) {
    const std::string who = "wet map of module '" + v.module + "'";
    if (!v.mesh) throw OutputError(who + ": no mesh");
    if (v.map.resolution == 0) throw OutputError(who + ": resolution is 0");
    if (v.map.triangle_count != v.mesh->triangle_count())
        throw OutputError(who + ": covers " + std::to_string(v.map.triangle_count) + " triangles but mesh '" +
                          v.mesh->name + "' has " + std::to_string(v.mesh->triangle_count()));
    if (v.map.triangle_count > 0 && !v.map.texels) throw OutputError(who + ": no texels");
}

Image wetmap_atlas(const WetmapView& v) {
    check_wetmap(v);
    const uint32_t res = v.map.resolution, nt = v.map.triangle_count;
    const AtlasLayout l = atlas_layout(nt, res);
    Image img(l.width, l.height, 1);
    // One long pass over all texels, 16 at a time with SSE2 where the
    // target has it (the compiler left the clamp and the finiteness test
    // scalar: most of the atlas's time; the same bytes), then the tile
    // layout on bytes.
    const size_t n = size_t(nt) * res * res;
    std::vector<uint8_t> bytes(n);
    bool finite = true;
    size_t i = 0;
#ifdef FOUNTAIN_ATLAS_SSE2
    {
        const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.f), scale = _mm_set1_ps(255.f),
                     half = _mm_set1_ps(0.5f), largest = _mm_set1_ps(std::numeric_limits<float>::max()),
                     magnitude = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
        __m128 ok = _mm_castsi128_ps(_mm_set1_epi32(-1));
        auto quantise = [&](const float* w4) {
            const __m128 w = _mm_loadu_ps(w4);
            ok = _mm_and_ps(ok, _mm_cmple_ps(_mm_and_ps(w, magnitude), largest));  // false for NaN and inf
            // The scalar loop's clamp, product and sum, then truncation.
            const __m128 c = _mm_min_ps(_mm_max_ps(w, zero), one);
            return _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(c, scale), half));
        };
        for (; i + 16 <= n; i += 16) {
            const float* w = v.map.texels + i;
            const __m128i lo = _mm_packs_epi32(quantise(w), quantise(w + 4)),
                          hi = _mm_packs_epi32(quantise(w + 8), quantise(w + 12));
            _mm_storeu_si128(reinterpret_cast<__m128i*>(bytes.data() + i), _mm_packus_epi16(lo, hi));
        }
        finite = _mm_movemask_ps(ok) == 0xf;
    }
#endif
    for (; i < n; ++i) {
        const float w = v.map.texels[i];
        finite &= std::fabs(w) <= std::numeric_limits<float>::max();
        const float c = w < 0.f ? 0.f : (w > 1.f ? 1.f : w);
        bytes[i] = uint8_t(c * 255.f + 0.5f);
    }
    if (!finite) {
        size_t i = 0;
        while (std::isfinite(v.map.texels[i])) ++i;
        throw OutputError("wet map of module '" + v.module + "': non-finite texel in triangle " +
                          std::to_string(i / (size_t(res) * res)));
    }
    for (uint32_t t = 0; t < nt; ++t) {
        const uint32_t col = t % l.cols, row = t / l.cols;
        const uint8_t* tile = bytes.data() + size_t(t) * res * res;
        for (uint32_t b = 0; b < res; ++b) {
            uint8_t* out = img.at(int(col * res), l.height - 1 - int(row * res + b));
            // Inside: u + v <= 1 at the texel centre.
            std::memcpy(out, tile + size_t(b) * res, res - b);
            // Outside: the nearest inside texel, stepping back along the diagonal.
            for (uint32_t a = res - b; a < res; ++a) {
                const uint32_t excess = a + b + 1 - res;
                out[a] = tile[size_t(b - excess / 2) * res + (a - (excess + 1) / 2)];
            }
        }
    }
    return img;
}

std::vector<float> atlas_uvs(const AtlasLayout& l, uint32_t triangles) {
    std::vector<float> uv(size_t(triangles) * 6);
    const double W = l.width, H = l.height, r = l.resolution;
    for (uint32_t t = 0; t < triangles; ++t) {
        const double x0 = (t % l.cols) * r, y0 = (t / l.cols) * r;
        const double c[6] = {x0 / W, y0 / H, (x0 + r) / W, y0 / H, x0 / W, (y0 + r) / H};
        for (int k = 0; k < 6; ++k) uv[size_t(t) * 6 + k] = float(c[k]);
    }
    return uv;
}

void write_mesh_obj(const std::filesystem::path& path, const geometry::Mesh& mesh, const AtlasLayout* atlas) {
    const uint32_t nt = mesh.triangle_count();
    const std::vector<float> uv = atlas ? atlas_uvs(*atlas, nt) : std::vector<float>();
    SafeFile file(path);
    std::string out;
    if (atlas) {
        out = "# Fountain wet-map mesh '" + mesh.name + "': UVs into the MODULE_NNNN.png atlas\n";
        out += "# " + std::to_string(atlas->cols) + " x " + std::to_string(atlas->rows) + " tiles of " +
               std::to_string(atlas->resolution) + " texels, one per triangle\n";
    } else {
        out = "# Fountain scene mesh '" + mesh.name + "', world space, metres, z up\n";
    }
    out += "o " + (mesh.name.empty() ? std::string(atlas ? "wetmap" : "mesh") : mesh.name) + "\n";
    char line[160];
    auto flush_if_big = [&] {
        if (out.size() > (1 << 20)) {
            file.write(out);
            out.clear();
        }
    };
    for (uint32_t i = 0; i < mesh.vertex_count(); ++i) {
        std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", mesh.vertices[3 * i], mesh.vertices[3 * i + 1],
                      mesh.vertices[3 * i + 2]);
        out += line;
        flush_if_big();
    }
    for (size_t k = 0; k < uv.size(); k += 2) {
        std::snprintf(line, sizeof line, "vt %.9g %.9g\n", uv[k], uv[k + 1]);
        out += line;
        flush_if_big();
    }
    for (uint32_t t = 0; t < nt; ++t) {
        const uint32_t* tri = &mesh.triangles[size_t(t) * 3];
        const size_t vt = size_t(t) * 3 + 1;  // OBJ indices are 1-based
        if (atlas)
            std::snprintf(line, sizeof line, "f %u/%zu %u/%zu %u/%zu\n", tri[0] + 1, vt, tri[1] + 1, vt + 1,
                          tri[2] + 1, vt + 2);
        else
            std::snprintf(line, sizeof line, "f %u %u %u\n", tri[0] + 1, tri[1] + 1, tri[2] + 1);
        out += line;
        flush_if_big();
    }
    file.write(out);
    file.commit();
}

}  // namespace fountain::output
