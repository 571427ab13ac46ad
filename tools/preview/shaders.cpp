#include "preview/shaders.hpp"

#include "output/output_error.hpp"

#include <string>

namespace fountain::preview {

namespace shaders {

const char* const kMeshVS = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
uniform mat4 u_mvp;
out vec3 v_normal;
out vec2 v_uv;
void main() {
    v_normal = a_normal;
    v_uv = a_uv;
    gl_Position = u_mvp * vec4(a_pos, 1.0);
})";

const char* const kMeshFS = R"(#version 330 core
in vec3 v_normal;
in vec2 v_uv;
uniform vec3 u_light;
uniform int u_has_wet;
uniform float u_darkening;
uniform sampler2D u_wet;
out vec4 o_color;
void main() {
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;
    float diffuse = max(dot(n, u_light), 0.0);
    // The atlas is uploaded top row first, so flip v.
    float wet = u_has_wet != 0 ? texture(u_wet, vec2(v_uv.x, 1.0 - v_uv.y)).r : 0.0;
    vec3 stone = vec3(0.72, 0.69, 0.64) * (1.0 - u_darkening * wet);
    o_color = vec4(stone * (0.35 + 0.65 * diffuse), 1.0);
})";

const char* const kPointVS = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
uniform mat4 u_mvp;
uniform float u_size;   // world diameter * focal length in pixels
void main() {
    gl_Position = u_mvp * vec4(a_pos, 1.0);
    gl_PointSize = clamp(u_size / max(gl_Position.w, 1e-6), 2.0, 12.0);
})";

const char* const kPointFS = R"(#version 330 core
uniform vec3 u_color;
out vec4 o_color;
void main() {
    vec2 d = gl_PointCoord * 2.0 - 1.0;
    float r2 = dot(d, d);
    if (r2 > 1.0) discard;
    o_color = vec4(u_color * (0.65 + 0.35 * sqrt(1.0 - r2)), 1.0);
})";

const char* const kWaterVS = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_mvp;
out vec3 v_normal;
out vec3 v_pos;
void main() {
    v_normal = a_normal;
    v_pos = a_pos;
    gl_Position = u_mvp * vec4(a_pos, 1.0);
})";

// The water's shading at a point of its surface (unit normal n), seen from
// u_eye: the start of both water fragment shaders (after kVersion).
const char* const kVersion = "#version 330 core\n";
const char* const kWaterShade = R"(uniform vec3 u_light;
uniform vec3 u_eye;
vec4 water(vec3 n, vec3 pos) {
    vec3 v = normalize(u_eye - pos);
    if (dot(n, v) < 0.0) n = -n;
    float diffuse = max(dot(n, u_light), 0.0);
    float spec = pow(max(dot(n, normalize(u_light + v)), 0.0), 60.0);
    float fresnel = 0.1 + 0.9 * pow(1.0 - max(dot(n, v), 0.0), 5.0);
    vec3 deep = vec3(0.08, 0.25, 0.42), sky = vec3(0.65, 0.78, 0.9);
    vec3 c = mix(deep * (0.5 + 0.5 * diffuse), sky, fresnel) + vec3(spec);
    return vec4(c, 0.8);
}
)";

const char* const kWaterFS = R"(
in vec3 v_normal;
in vec3 v_pos;
out vec4 o_color;
void main() {
    o_color = water(normalize(v_normal), v_pos);
})";

// A pool drawn per pixel: coarse quads carry the depth; each pixel takes
// the normal of the heightfield's mesh there (its nodes' normals,
// interpolated) and is dropped outside the mesh's cells, so the cost no
// longer grows with the number of cells (two triangles each, a few pixels
// wide, were most of the preview's rasterising).
const char* const kPoolVS = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
uniform mat4 u_mvp;
out vec3 v_pos;
void main() {
    v_pos = a_pos;
    gl_Position = u_mvp * vec4(a_pos, 1.0);
})";

const char* const kPoolFS = R"(
in vec3 v_pos;
uniform vec2 u_origin, u_spacing;
uniform ivec2 u_nodes;
uniform sampler2D u_normals;  // per node, linear
uniform sampler2D u_cells;    // per cell: 1 in the mesh
out vec4 o_color;
void main() {
    vec2 c = (v_pos.xy - u_origin) / u_spacing;
    ivec2 cell = ivec2(floor(c));
    if (any(lessThan(cell, ivec2(0))) || any(greaterThanEqual(cell, u_nodes - 1)) ||
        texelFetch(u_cells, cell, 0).r < 0.5)
        discard;
    o_color = water(normalize(texture(u_normals, (c + 0.5) / vec2(u_nodes)).xyz), v_pos);
})";

// A sphere of water as a point sprite just large enough to hold its
// outline: the rays that meet it lie within the angle a = asin(r / d) of the
// ray to its centre (d away, at the angle t off the view axis), and such a
// ray's pixel lies at most f (tan(t + a) - tan t) pixels from the centre's
// (f the focal length in pixels; the most is outward, along t), and half a
// pixel more each side. Never more than the looser size of before (1.5
// times the radius at the centre's depth, and a pixel each side), which
// also serves where t + a nears a right angle. The pixels the sprite adds
// or leaves out are ones whose rays miss the sphere: the same image, with
// fewer pixels to shade.
const char* const kSphereVS = R"(#version 330 core
layout(location = 0) in vec4 a_sphere;  // centre, radius
uniform mat4 u_mvp;
uniform float u_focal;  // pixels per metre at unit depth
uniform vec3 u_eye;
uniform vec3 u_forward;  // the view axis, unit
flat out vec4 v_sphere;
void main() {
    v_sphere = a_sphere;
    gl_Position = u_mvp * vec4(a_sphere.xyz, 1.0);
    float loose = 3.0 * a_sphere.w * u_focal / max(gl_Position.w, 1e-6) + 2.0;
    vec3 to_centre = a_sphere.xyz - u_eye;
    float d2 = dot(to_centre, to_centre), along = dot(to_centre, u_forward), r2 = a_sphere.w * a_sphere.w;
    float size = loose;
    if (along > 0.0 && d2 > r2) {
        float tan_t = sqrt(max(d2 - along * along, 0.0)) / along, tan_a = a_sphere.w / sqrt(d2 - r2);
        float below = 1.0 - tan_t * tan_a;  // tan(t + a) = (tan t + tan a) / below
        if (below > 0.05) size = min(loose, 2.0 * u_focal * ((tan_t + tan_a) / below - tan_t) + 1.0);
    }
    gl_PointSize = size;
})";

// Each pixel's ray meets the sphere (or misses it: discarded); the depth is
// that of the hit, so spheres cut each other and the scene exactly.
const char* const kSphereFS = R"(
flat in vec4 v_sphere;
uniform mat4 u_mvp;
uniform vec3 u_forward, u_right, u_up;  // right and up scaled by the half field of view's tangent
uniform vec2 u_viewport;
out vec4 o_color;
void main() {
    vec2 ndc = gl_FragCoord.xy / u_viewport * 2.0 - 1.0;
    vec3 dir = normalize(u_forward + ndc.x * u_right + ndc.y * u_up);
    vec3 to_centre = v_sphere.xyz - u_eye;
    float along = dot(to_centre, dir);
    vec3 across = to_centre - along * dir;  // small: no cancellation in the discriminant
    float d2 = v_sphere.w * v_sphere.w - dot(across, across);
    if (d2 < 0.0 || along <= 0.0) discard;
    vec3 p = u_eye + (along - sqrt(d2)) * dir;
    vec4 clip = u_mvp * vec4(p, 1.0);
    gl_FragDepth = 0.5 * clip.z / clip.w + 0.5;
#ifdef DEPTH_ONLY
    o_color = vec4(0.0);  // the depth pass draws no colour
#else
    o_color = water((p - v_sphere.xyz) / v_sphere.w, p);
#endif
})";

}  // namespace shaders

namespace {

// The shader of the sources in order (one string, as GL joins them).
GLuint shader(GlApi& gl, GLenum type, const std::vector<const char*>& sources, const char* name) {
    GLuint s = gl.CreateShader(type);
    gl.ShaderSource(s, GLsizei(sources.size()), sources.data(), nullptr);
    gl.CompileShader(s);
    GLint ok = 0;
    gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[2048] = {};
        gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
        gl.DeleteShader(s);
        throw output::OutputError(std::string("preview: the ") + name + " shader does not compile: " + log);
    }
    return s;
}

}  // namespace

GLuint build_program(GlApi& gl, const char* vs, const std::vector<const char*>& fs, const char* name) {
    GLuint v = shader(gl, GL_VERTEX_SHADER, {vs}, name), f = shader(gl, GL_FRAGMENT_SHADER, fs, name);
    GLuint p = gl.CreateProgram();
    gl.AttachShader(p, v);
    gl.AttachShader(p, f);
    gl.LinkProgram(p);
    gl.DeleteShader(v);
    gl.DeleteShader(f);
    GLint ok = 0;
    gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[2048] = {};
        gl.GetProgramInfoLog(p, sizeof log, nullptr, log);
        throw output::OutputError(std::string("preview: the ") + name + " program does not link: " + log);
    }
    return p;
}

}  // namespace fountain::preview
