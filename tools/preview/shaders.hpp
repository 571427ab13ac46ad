// The preview's shader programs: their GLSL sources (one per kind of
// draw, the water's shading shared) and how a program is built from them.
#pragma once

#include "preview/gl_api.hpp"

#include <vector>

namespace fountain::preview {

namespace shaders {
extern const char* const kMeshVS;
extern const char* const kMeshFS;
extern const char* const kPointVS;
extern const char* const kPointFS;
extern const char* const kWaterVS;
extern const char* const kVersion;
extern const char* const kWaterShade;
extern const char* const kWaterFS;
extern const char* const kPoolVS;
extern const char* const kPoolFS;
extern const char* const kSphereVS;
extern const char* const kSphereFS;
}  // namespace shaders

// The program of vertex shader `vs` and the fragment shader of the sources
// `fs` in order (joined, as GL joins them); an OutputError naming `name`
// with GL's log if a shader does not compile or the program does not link.
GLuint build_program(GlApi& gl, const char* vs, const std::vector<const char*>& fs, const char* name);

}  // namespace fountain::preview
