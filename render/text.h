// Texts (RenderScene::texts: id labels and speech bubbles) in screen space on top of the
// scene: one quad per character, cut from a glyph atlas of stb_easy_font's characters.
// Internal to crowd_render (renderer.cpp); nothing outside render/ includes this. Thread
// rule as Renderer: every call with the GL context current.
#pragma once

#include <string>
#include <vector>

#include <glm/fwd.hpp>

#include "render/renderer.h"

namespace crowd::render {

struct FlatVertex; // render/meshes.h

/// A vertex of the text program: position [px, y down], colour, atlas coordinate.
struct TextVertex {
    float p[3];
    float c[4];
    float uv[2];
};

/// The renderer's flat program (boxes, bubbles, screen panels) as the text layer finds it
/// bound, and leaves it bound. GL names.
struct FlatPass {
    unsigned program = 0, vao = 0, vbo = 0;
    int viewProj = -1; // its uniform uViewProj
};

/// The text program, its vertex buffer and the glyph atlas. GL names; 0: none.
struct TextLayer {
    /// Linked by Renderer::init with its other programs (kTextVs, kTextFs; uGlyphs on
    /// texture unit 0): one failing unlinks them all.
    unsigned program = 0;
    int viewProj = -1; // its uniform uViewProj
    unsigned vao = 0, vbo = 0, glyphAtlas = 0;
    float glyphAdvance[95] = {};   // [px at scale 1], per character from ' '
    std::vector<TextVertex> verts; // per draw

    /// Makes the vertex buffer and the glyph atlas.
    void build();
    /// Frees whatever it holds.
    void release();
    /// Draws `texts` anchored at world points seen through `vp` in the w x h viewport [px],
    /// as DrawOptions text, textScale and declutterText say, then the screen panels and
    /// their texts over them. Expects the flat program bound (`flat`) with its VAO, buffer
    /// and blending: the boxes and bubbles behind the texts are drawn with it. Leaves the
    /// depth test on and the flat program bound.
    void draw(const std::vector<SceneText>& texts, const std::vector<ScreenRect>& screenRects,
              const std::vector<ScreenText>& screenTexts, const glm::mat4& vp, int w, int h,
              const DrawOptions& o, const FlatPass& flat);

private:
    /// Appends the quads of one printable line at (x0, y0) [px, top-left] at scale `s`.
    void glyphs(const std::string& printableText, float x0, float y0, float s, const Color& color);
    /// Draws `bg` with the flat program, then the glyphs gathered, and empties both.
    void flush(std::vector<FlatVertex>& bg, int w, int h, const FlatPass& flat);
};

} // namespace crowd::render
