#include "preview/gl_api.hpp"

#include "output/output_error.hpp"
#include "preview/offscreen_context.hpp"

#include <string>

namespace fountain::preview {

void GlApi::load() {
#define FOUNTAIN_GL_LOAD(type, name)                                                              \
    name = reinterpret_cast<type>(OffscreenContext::proc("gl" #name));                            \
    if (!name) throw output::OutputError("preview: OpenGL function gl" #name " is not available");
    FOUNTAIN_GL_FUNCTIONS(FOUNTAIN_GL_LOAD)
#undef FOUNTAIN_GL_LOAD
}

}  // namespace fountain::preview
