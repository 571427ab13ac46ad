// An OSMesa OpenGL core-profile context rendering into memory we own.
// Kept apart from the drawing code so that GL/osmesa.h (which pulls in the
// legacy GL/gl.h) never meets GL/glcorearb.h in one translation unit.
// A context is current on one thread at a time: make, use and destroy it on
// the same thread (the destructor releases it from the calling thread).
#pragma once

#include "output/image.hpp"

#include <cstdint>
#include <vector>

namespace fountain::preview {

class OffscreenContext {
public:
    // Sets MESA_SHADER_CACHE_DISABLE=true unless the environment says
    // otherwise, so no shader cache is written to the home folder.
    // OutputError when OSMesa cannot create a core-profile context.
    OffscreenContext(int width, int height);
    ~OffscreenContext();
    OffscreenContext(const OffscreenContext&) = delete;
    OffscreenContext& operator=(const OffscreenContext&) = delete;

    void make_current();
    // RGBA, bottom row first (OpenGL's order), valid after glFinish.
    const uint8_t* pixels() const { return buffer_.data(); }
    // The same pixels as an RGB image, top row first.
    output::Image image() const;
    int width() const { return width_; }
    int height() const { return height_; }

    using Proc = void (*)();
    static Proc proc(const char* name);

private:
    int width_, height_;
    std::vector<uint8_t> buffer_;
    void* context_ = nullptr;  // OSMesaContext
};

}  // namespace fountain::preview
