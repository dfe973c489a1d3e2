// Texts (RenderScene::texts: id labels and speech bubbles) in screen space on top of the
// scene: one quad per character, cut from a glyph atlas of stb_easy_font's characters.
// Internal to crowd_render (renderer.cpp); nothing outside render/ includes this. Thread
// rule as Renderer: every call with the GL context current.
#pragma once

#include <vector>

#include <glm/fwd.hpp>

#include "render/renderer.h"

namespace crowd::render {

/// A vertex of the text program: position [px, y down], colour, atlas coordinate.
struct TextVertex {
    float p[3];
    float c[4];
    float uv[2];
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
    /// as DrawOptions text, textScale and declutterText say. Expects the flat program bound
    /// (`flatViewProj`: its uniform) with its VAO, buffer and blending: the boxes and bubbles
    /// behind the texts are drawn with it. Leaves the depth test on.
    void draw(const std::vector<SceneText>& texts, const glm::mat4& vp, int w, int h,
              const DrawOptions& o, int flatViewProj);
};

} // namespace crowd::render
