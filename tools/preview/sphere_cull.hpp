// The water spheres that can show over a depth buffer. The preview draws
// the spray's spheres in two passes: their depth, then their colour where
// a sphere's depth equals the nearest (GL_EQUAL). A sphere all of whose
// pixels hold something nearer than its nearest point after the depth
// pass has no fragment that passes the colour pass's test, so that pass
// can leave it out and the image is the same.
#pragma once

#include "preview/camera.hpp"
#include "preview/gl_api.hpp"

#include <cstdint>
#include <vector>

namespace fountain::preview {

class SphereCull {
public:
    // Each sphere's pixels and nearest depth (x y z radius, 4 floats each).
    SphereCull(const std::vector<float>& spheres, const Camera& cam);

    // The pixels the spheres may cover (window coordinates, bottom row
    // first; empty when none is on the image): the part of the depth
    // buffer shown() reads.
    struct Rect {
        int x = 0, y = 0, width = 0, height = 0;
    };
    const Rect& rect() const { return rect_; }

    // The indices, in order, of the spheres that may have a pixel whose
    // depth is not nearer than the sphere's nearest point, given the depth
    // buffer over rect() after the depth pass (rect().width x height values,
    // bottom row first, as glReadPixels gives them with GL_UNSIGNED_INT: 0
    // at the near plane, 2^32 - 1 at the far). Errs on the side of keeping:
    // a sphere that crosses the near plane, or lies wide of the view axis,
    // is kept; margins cover the float arithmetic of the shaders (1e-5 of
    // the depth range, 1 % of a sphere's reach in pixels).
    std::vector<uint32_t> shown(const std::vector<uint32_t>& depth) const;
    // shown() over the current context's depth buffer, read back over
    // rect() into `depth` (kept by the caller to reuse its memory).
    std::vector<uint32_t> shown(const GlApi& gl, std::vector<uint32_t>& depth) const;

private:
    struct Footprint {
        double x, y, reach, depth;  // centre's pixel, reach in pixels, nearest depth (as the buffer's values)
        bool keep;                  // kept without looking at the buffer
    };
    std::vector<Footprint> footprints_;
    Rect rect_;
};

}  // namespace fountain::preview
