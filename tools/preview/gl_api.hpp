// The OpenGL functions the renderer uses, loaded through
// OSMesaGetProcAddress (we do not link libGL: with glvnd its entry points
// would dispatch to GLX, not to OSMesa).
#pragma once

#include <GL/glcorearb.h>

namespace fountain::preview {

#define FOUNTAIN_GL_FUNCTIONS(X)                                                                                 \
    X(PFNGLGETERRORPROC, GetError)                                                                               \
    X(PFNGLGETSTRINGPROC, GetString)                                                                             \
    X(PFNGLGETINTEGERVPROC, GetIntegerv)                                                                         \
    X(PFNGLVIEWPORTPROC, Viewport)                                                                               \
    X(PFNGLCLEARCOLORPROC, ClearColor)                                                                           \
    X(PFNGLCLEARPROC, Clear)                                                                                     \
    X(PFNGLENABLEPROC, Enable)                                                                                   \
    X(PFNGLDISABLEPROC, Disable)                                                                                 \
    X(PFNGLBLENDFUNCPROC, BlendFunc)                                                                             \
    X(PFNGLDEPTHMASKPROC, DepthMask)                                                                             \
    X(PFNGLDEPTHFUNCPROC, DepthFunc)                                                                             \
    X(PFNGLCOLORMASKPROC, ColorMask)                                                                             \
    X(PFNGLFINISHPROC, Finish)                                                                                   \
    X(PFNGLREADPIXELSPROC, ReadPixels)                                                                           \
    X(PFNGLPIXELSTOREIPROC, PixelStorei)                                                                         \
    X(PFNGLCREATESHADERPROC, CreateShader)                                                                       \
    X(PFNGLSHADERSOURCEPROC, ShaderSource)                                                                       \
    X(PFNGLCOMPILESHADERPROC, CompileShader)                                                                     \
    X(PFNGLGETSHADERIVPROC, GetShaderiv)                                                                         \
    X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                                                               \
    X(PFNGLDELETESHADERPROC, DeleteShader)                                                                       \
    X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                                                     \
    X(PFNGLATTACHSHADERPROC, AttachShader)                                                                       \
    X(PFNGLBINDATTRIBLOCATIONPROC, BindAttribLocation)                                                           \
    X(PFNGLLINKPROGRAMPROC, LinkProgram)                                                                         \
    X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                                                       \
    X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                                                             \
    X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                                                     \
    X(PFNGLUSEPROGRAMPROC, UseProgram)                                                                           \
    X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                                                           \
    X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                                                               \
    X(PFNGLUNIFORM1FPROC, Uniform1f)                                                                             \
    X(PFNGLUNIFORM1IPROC, Uniform1i)                                                                             \
    X(PFNGLUNIFORM2FPROC, Uniform2f)                                                                             \
    X(PFNGLUNIFORM2IPROC, Uniform2i)                                                                             \
    X(PFNGLUNIFORM3FPROC, Uniform3f)                                                                             \
    X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                                                                 \
    X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                                                                 \
    X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                                                           \
    X(PFNGLGENBUFFERSPROC, GenBuffers)                                                                           \
    X(PFNGLBINDBUFFERPROC, BindBuffer)                                                                           \
    X(PFNGLBUFFERDATAPROC, BufferData)                                                                           \
    X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                                                     \
    X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                                                         \
    X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)                                                 \
    X(PFNGLDRAWARRAYSPROC, DrawArrays)                                                                           \
    X(PFNGLDRAWELEMENTSPROC, DrawElements)                                                                       \
    X(PFNGLGENTEXTURESPROC, GenTextures)                                                                         \
    X(PFNGLBINDTEXTUREPROC, BindTexture)                                                                         \
    X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                                                   \
    X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                                                           \
    X(PFNGLTEXPARAMETERIPROC, TexParameteri)                                                                     \
    X(PFNGLACTIVETEXTUREPROC, ActiveTexture)

struct GlApi {
#define FOUNTAIN_GL_MEMBER(type, name) type name = nullptr;
    FOUNTAIN_GL_FUNCTIONS(FOUNTAIN_GL_MEMBER)
#undef FOUNTAIN_GL_MEMBER
    // Loads every function of the current context; OutputError naming the
    // first one missing.
    void load();
};

}  // namespace fountain::preview
