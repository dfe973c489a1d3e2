// The renderer's GLSL sources, without the "#version" line (linkProgram adds it). Internal to
// crowd_render: renderer.cpp links them; nothing outside render/ includes this.
#pragma once

namespace crowd::render {

/// The mesh program, compiled once per MODE (Renderer::Impl::MeshMode): 0 plain, 1 painting,
/// 2 textured, 3 agent body, 4 far agent quad. Per vertex: position, normal, uv; per
/// instance: model matrix, two colours, pick ID.
extern const char* const kMeshVs;
extern const char* const kMeshFs;
/// The flat program: overlay ribbons and the boxes behind texts (position, colour).
extern const char* const kFlatVs;
extern const char* const kFlatFs;
/// The text program: glyph quads cut from the atlas (position, colour, atlas uv).
extern const char* const kTextVs;
extern const char* const kTextFs;

} // namespace crowd::render
