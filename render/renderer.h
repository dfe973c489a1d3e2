// The OpenGL 3.3 core renderer (DESIGN §9): draws a RenderScene with a camera into the
// bound framebuffer. One renderer serves the app's window, the overview video and the
// first-person views; it only needs a current context with the GL loader resolved.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "render/image.h"
#include "render/render_scene.h"

namespace crowd::render {

/// A perspective or orthographic camera, z up [m].
struct Camera {
    float eye[3] = {0, -10, 10};
    float target[3] = {0, 0, 0};
    float up[3] = {0, 0, 1};
    float fovYDeg = 45;  ///< Vertical field of view [degrees]. [Limit: 1..170]
    float nearZ = 0.05f; ///< [m]
    float farZ = 500;    ///< [m]
    /// More than 0: orthographic, seeing this much of the world from bottom to top [m];
    /// fovYDeg is then unused.
    float orthoHeight = 0;
    /// Where the target appears, as an offset from the picture's centre in normalised
    /// device units (-1..1 spans the picture): a view whose free part is off-centre (panels
    /// on one side) looks at its target in the middle of that part.
    float shift[2] = {0, 0};
};

/// A camera that frames `bounds` from the south, looking down at `elevationDeg` above the
/// horizon [Limit: 10..89]. `aspect`: width / height of the viewport. The bounds fill the
/// middle `fillHeight` of the picture's height [Limit: 0.1..0.97] (less leaves bands above
/// and below them, for the video's overlay) and at most 0.97 of its width.
Camera overviewCamera(const sim::Rect& bounds, float aspect, float elevationDeg = 60,
                      float fillHeight = 0.97f);

/// A camera looking at an agent standing at `target` (the middle of its body) from the
/// south, `distance` [m] away and `elevationDeg` above the horizon [Limit: 10..89]: the
/// video's view of a followed agent (steeper than the overview's 60 degrees: at 55 the
/// south wall of the club fair hid the lower half of an agent standing at it).
Camera followCamera(sim::Vec2 target, float distance, float elevationDeg = 65);

/// Where world point (x, y, z) [m] appears in a w × h window, in pixels from the top-left
/// (GLFW's and ImGui's convention); false when it is behind the camera.
bool projectToWindow(const Camera& c, int w, int h, const float point[3], float* px, float* py);
/// The floor point (z = 0) under window pixel (px, py) [m]; false when that ray misses the floor.
bool floorUnderPixel(const Camera& c, int w, int h, float px, float py, sim::Vec2* out);

/// An agent's first-person camera: eye `eyeHeight` above `position`, looking level along
/// `heading`, with horizontal field of view `hfovDeg` [Limit: 1..160] at `aspect`, seeing
/// to `range` [m].
Camera eyeCamera(sim::Vec2 position, sim::Vec2 heading, float eyeHeight, float hfovDeg,
                 float aspect, float range);

/// An offscreen framebuffer: RGBA8 colour, R32UI pick IDs (render_scene.h pick::) and depth.
/// Thread rule: created, used and destroyed with its context current.
class Framebuffer {
public:
    Framebuffer() = default;
    ~Framebuffer();
    Framebuffer(const Framebuffer&) = delete;
    Framebuffer& operator=(const Framebuffer&) = delete;
    /// How the colour attachment stores a pixel. kBgra (B8G8R8A8) is what llvmpipe's fast
    /// path samples when the picture is put on a window (Compositor); kRgba reads back
    /// as RGBA without a swizzle (first-person views, video).
    enum ColorOrder { kRgba, kBgra };
    /// (Re)allocates at w x h [px] [Limit: 1..8192]; false with `error` if incomplete.
    bool create(int w, int h, std::string* error, ColorOrder order = kRgba);
    /// Binds it for drawing (both attachments).
    void bind() const;
    int width() const { return mWidth; }
    int height() const { return mHeight; }
    /// The colour attachment's GL texture name (to show it: Compositor).
    unsigned colorTexture() const { return mColor; }
    /// The ID attachment at pixel (x, y), y from the bottom (pick::kNone outside).
    uint32_t readId(int x, int y) const;
    /// Reads the colour attachment (RGB, rows from the top) of the rectangle (x, y, w, h),
    /// y measured from the bottom as in GL.
    void readColor(int x, int y, int w, int h, Pixels& out) const;
    /// Reads the bottom `rows` rows (all when < 0) of the ID attachment, full width, rows
    /// from the bottom (GL order), through a pixel-pack buffer.
    void readIds(std::vector<uint32_t>& out, int rows = -1) const;
    /// Same for the colour attachment as RGBA.
    void readColorRaw(std::vector<uint8_t>& out, int rows = -1) const;

private:
    void release();
    void reservePbo(size_t bytes) const;
    unsigned mFbo = 0, mColor = 0, mIds = 0, mDepth = 0, mPbo = 0;
    mutable size_t mPboBytes = 0;
    int mWidth = 0, mHeight = 0;
};

/// Draw switches.
struct DrawOptions {
    bool overlays = true;     ///< RenderScene::lines.
    bool text = true;         ///< RenderScene::texts (labels, bubbles).
    float textScale = 2.0f;   ///< Text size: multiples of the 6x7 px stb_easy_font glyph.
    int skipAgent = -1;       ///< Agent index not drawn (the eye of a first-person view).
    Color sky{0.62f, 0.74f, 0.86f, 1};
    bool clear = true;        ///< Clears the viewport (colour, IDs, depth) first.
    /// Draws only the uploaded agents [agentFirst, agentFirst + agentCount) (all when
    /// agentCount < 0): first-person batches upload each view's candidates back to back.
    int agentFirst = 0, agentCount = -1;
    bool lowDetail = false;   ///< Coarser agent meshes (small first-person views).
    /// Agents shorter on screen than this [px] are drawn as impostors, one quad facing the
    /// eye cut to the body's outline (crowds seen from afar); <= 0: never. Only for
    /// whole-set draws (agentCount < 0).
    float farLodPixels = 0;
    /// Texts are drawn in their order, and one whose box (background, bubble and tail) would
    /// overlap a box already drawn is left out: the caller orders them by importance. Off:
    /// every text is drawn, over one another where they meet.
    bool declutterText = false;
};

/// Draws render scenes. Thread rule: every call with its context current; GL objects are
/// freed by the destructor, which needs the same context current.
class Renderer {
public:
    Renderer();
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    /// Compiles the shaders and builds the meshes; false with `error` on failure.
    bool init(std::string* error);
    /// Uploads the scene's instances, environment mesh and overlay geometry; the next
    /// drawUploaded() calls draw it (many cameras, one upload: the first-person batches).
    void upload(const RenderScene& scene);
    /// Replaces the uploaded agents (instances in this order; DrawOptions::agentFirst and
    /// agentCount select a range of them).
    void uploadAgents(const std::vector<SceneAgent>& agents);
    /// Clears the whole bound framebuffer (colour `sky`, IDs, depth).
    void clearAll(const Color& sky, int w, int h);
    /// Draws the uploaded scene into the viewport (x, y, w, h) [px] of the bound
    /// framebuffer.
    void drawUploaded(const Camera& camera, int x, int y, int w, int h, const DrawOptions& o);
    /// upload() then drawUploaded().
    void draw(const RenderScene& scene, const Camera& camera, int x, int y, int w, int h,
              const DrawOptions& o);

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

/// Renders `scene` from `camera` at w x h into a new offscreen context-free image: a
/// convenience for tests and tools. Needs a current context; false with `error` on failure.
bool renderToPixels(Renderer& renderer, const RenderScene& scene, const Camera& camera, int w,
                    int h, const DrawOptions& o, Pixels& out, std::string* error);

} // namespace crowd::render
