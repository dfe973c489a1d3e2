// An offscreen OpenGL context through OSMesa (llvmpipe here): tests, headless runs, video
// and the first-person views render into it without a display (DESIGN §9).
#pragma once

#include <memory>
#include <string>

namespace crowd::render {

/// An OSMesa core-profile context (3.3 requested; Mesa gives 4.5 on llvmpipe) with the GL
/// loader (glad) resolved through OSMesaGetProcAddress. Rendering goes into framebuffer
/// objects; the context's own small buffer only exists because OSMesa needs one to make
/// the context current.
/// Thread rule: current on one thread at a time; makeCurrent() on the thread that draws.
/// The glad function pointers are process-wide, so contexts of different drivers (OSMesa
/// and a GLFW window) must not be used by the same process at once.
class OsMesaContext {
public:
    /// Creates the context and makes it current on the calling thread; null with `error`
    /// set when OSMesa cannot make a 3.3 core context or the loader fails.
    static std::unique_ptr<OsMesaContext> create(std::string* error);
    ~OsMesaContext();
    OsMesaContext(const OsMesaContext&) = delete;
    OsMesaContext& operator=(const OsMesaContext&) = delete;

    /// Makes this context current on the calling thread. False if OSMesa refuses.
    bool makeCurrent();
    /// Leaves the calling thread with no current context, so that another thread may make
    /// this one current. False if OSMesa refuses.
    static bool release();
    /// GL_VERSION and GL_RENDERER of the context, e.g. "4.5 (Core Profile) Mesa 22.3.6".
    const std::string& version() const { return mVersion; }
    const std::string& renderer() const { return mRenderer; }

private:
    OsMesaContext() = default;
    struct Impl;
    std::unique_ptr<Impl> mImpl;
    std::string mVersion, mRenderer;
};

} // namespace crowd::render
