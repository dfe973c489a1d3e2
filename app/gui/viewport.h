// The 3D view: rendered into a framebuffer of its own at a share of the window's size
// (timing.h's ViewScale), read back under the mouse for picking, and put on the window
// where no panel covers it. Thread rule: main thread, the window's context current.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace crowd::render {
struct Camera;
class Compositor;
class Framebuffer;
struct PixelRect;
class Renderer;
struct RenderScene;
} // namespace crowd::render

namespace crowd::app {

class Viewport {
public:
    Viewport();
    ~Viewport();
    Viewport(const Viewport&) = delete;
    Viewport& operator=(const Viewport&) = delete;

    /// Compiles the shaders; false with `error`.
    bool init(std::string* error);
    /// Sizes the view's framebuffer to w x h [px] if it is not; false with `error`.
    bool resize(int w, int h, std::string* error);
    int width() const;
    int height() const;
    /// Draws `scene` into the view and has the rasterizer start on it, while the caller
    /// builds the panels. `scale`: the view's share of the window; `agents`: how many there are.
    void draw(const render::RenderScene& scene, const render::Camera& camera, float scale, size_t agents);
    /// The pick ID at pixel (x, y) of the view, y up (render::pick::).
    uint32_t idAt(int x, int y) const;
    /// The view stretched over the window's framebuffer (w x h [px]) outside `covered`
    /// (opaque panels); bilinear when it is smaller than the window.
    void composite(int w, int h, const std::vector<render::PixelRect>& covered, bool smooth);

private:
    std::unique_ptr<render::Renderer> mRenderer;
    std::unique_ptr<render::Compositor> mCompositor;
    std::unique_ptr<render::Framebuffer> mFb;
};

} // namespace crowd::app
