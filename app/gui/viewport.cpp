#include "app/gui/viewport.h"

#include <glad/gl.h>

#include <algorithm>

#include "render/composite.h"
#include "render/renderer.h"

namespace crowd::app {

Viewport::Viewport()
    : mRenderer(std::make_unique<render::Renderer>()), mCompositor(std::make_unique<render::Compositor>()),
      mFb(std::make_unique<render::Framebuffer>()) {}

Viewport::~Viewport() = default;

bool Viewport::init(std::string* error) { return mRenderer->init(error) && mCompositor->init(error); }

bool Viewport::resize(int w, int h, std::string* error) {
    if (mFb->width() == w && mFb->height() == h) return true;
    return mFb->create(w, h, error, render::Framebuffer::kBgra);
}

int Viewport::width() const { return mFb->width(); }

int Viewport::height() const { return mFb->height(); }

void Viewport::draw(const render::RenderScene& scene, const render::Camera& camera, float scale, size_t agents) {
    mFb->bind();
    render::DrawOptions dopt;
    dopt.textScale = std::max(1.0f, 2.0f * scale);
    // Hundreds of bodies: the coarse mesh (on a software renderer vertices dominate).
    dopt.lowDetail = agents > 300;
    // and the coarsest where bodies are a few pixels tall: a crowd seen whole.
    if (dopt.lowDetail) dopt.farLodPixels = 24;
    dopt.declutterText = true;
    mRenderer->draw(scene, camera, 0, 0, mFb->width(), mFb->height(), dopt);
    // The rasterizer starts on the 3D view now, while this thread builds the panels; the
    // view is read (pick) and put on the window after them.
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glFlush();
}

uint32_t Viewport::idAt(int x, int y) const { return mFb->readId(x, y); }

void Viewport::composite(int w, int h, const std::vector<render::PixelRect>& covered, bool smooth) {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    mCompositor->draw(mFb->colorTexture(), w, h, render::uncoveredRects(w, h, covered), smooth);
    glFlush(); // the composite in a scene of its own, not binned with the panels (see Compositor)
}

} // namespace crowd::app
