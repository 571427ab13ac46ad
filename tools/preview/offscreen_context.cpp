#include "preview/offscreen_context.hpp"

#include "output/output_error.hpp"

#include <GL/osmesa.h>

#include <cstdlib>
#include <string>

namespace fountain::preview {

OffscreenContext::OffscreenContext(int width, int height)
    : width_(width), height_(height), buffer_(size_t(width) * size_t(height) * 4) {
    ::setenv("MESA_SHADER_CACHE_DISABLE", "true", /*overwrite=*/0);
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                           OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx) throw output::OutputError("preview: OSMesa could not create an OpenGL 3.3 core context");
    context_ = ctx;
    make_current();
}

OffscreenContext::~OffscreenContext() {
    if (!context_) return;
    // Released from this thread (the one that used it) before it goes.
    if (OSMesaGetCurrentContext() == static_cast<OSMesaContext>(context_)) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

void OffscreenContext::make_current() {
    if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(context_), buffer_.data(), GL_UNSIGNED_BYTE, width_, height_))
        throw output::OutputError("preview: OSMesaMakeCurrent failed for a " + std::to_string(width_) + " x " +
                                  std::to_string(height_) + " buffer");
    // Our rows bottom-up, as OpenGL draws them (OSMesa's default, said explicitly).
    OSMesaPixelStore(OSMESA_Y_UP, 1);
}

OffscreenContext::Proc OffscreenContext::proc(const char* name) {
    return reinterpret_cast<Proc>(OSMesaGetProcAddress(name));
}

output::Image OffscreenContext::image() const {
    output::Image img(width_, height_, 3);
    for (int y = 0; y < height_; ++y) {
        const uint8_t* row = buffer_.data() + size_t(height_ - 1 - y) * size_t(width_) * 4;
        uint8_t* dst = img.at(0, y);
        for (int x = 0; x < width_; ++x, row += 4, dst += 3) dst[0] = row[0], dst[1] = row[1], dst[2] = row[2];
    }
    return img;
}

}  // namespace fountain::preview
