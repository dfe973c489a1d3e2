// OSMesa context creation. GL/osmesa.h pulls in GL/gl.h, which cannot live beside glad's
// gl.h, so this file talks to GL only through the loader's entry point and a function
// pointer it resolves itself.
#include "render/osmesa_context.h"

#include <GL/osmesa.h>

#include <vector>

// glad 2's entry point (glad/gl.h), declared here to keep its header out of this file.
extern "C" {
typedef void (*GLADapiproc)(void);
typedef GLADapiproc (*GLADloadfunc)(const char* name);
int gladLoadGL(GLADloadfunc load);
}

namespace crowd::render {

struct OsMesaContext::Impl {
    OSMesaContext ctx = nullptr;
    std::vector<unsigned char> buffer; // the context's drawable; we draw into FBOs
};

std::unique_ptr<OsMesaContext> OsMesaContext::create(std::string* error) {
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24,
                           OSMESA_STENCIL_BITS, 0, OSMESA_ACCUM_BITS, 0,
                           OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    std::unique_ptr<OsMesaContext> c(new OsMesaContext);
    c->mImpl = std::make_unique<Impl>();
    c->mImpl->ctx = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!c->mImpl->ctx) {
        if (error) *error = "OSMesa could not create an OpenGL 3.3 core context (is Mesa's libOSMesa "
                            "with llvmpipe installed? Debian package libosmesa6)";
        return nullptr;
    }
    c->mImpl->buffer.resize(4 * 4 * 4);
    if (!c->makeCurrent()) {
        if (error) *error = "OSMesaMakeCurrent failed for the new context";
        return nullptr;
    }
    // OSMesaGetProcAddress has the loader's signature (a name in, a void(void) function out).
    if (!gladLoadGL(OSMesaGetProcAddress)) {
        if (error) *error = "the GL loader found no OpenGL version in the OSMesa context";
        return nullptr;
    }
    using GetString = const unsigned char* (*)(unsigned);
    auto getString = reinterpret_cast<GetString>(OSMesaGetProcAddress("glGetString"));
    auto str = [&](unsigned e) {
        const unsigned char* s = getString ? getString(e) : nullptr;
        return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
    };
    c->mVersion = str(GL_VERSION);
    c->mRenderer = str(GL_RENDERER);
    return c;
}

OsMesaContext::~OsMesaContext() {
    if (mImpl && mImpl->ctx) OSMesaDestroyContext(mImpl->ctx);
}

bool OsMesaContext::makeCurrent() {
    return OSMesaMakeCurrent(mImpl->ctx, mImpl->buffer.data(), GL_UNSIGNED_BYTE, 4, 4) == GL_TRUE;
}

bool OsMesaContext::release() {
    return OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0) == GL_TRUE;
}

} // namespace crowd::render
