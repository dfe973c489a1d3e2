// The drawing of a frame: a RenderScene's boxes, picture canvases and agents as instanced
// meshes (meshes.cpp) and its environment primitives, then the overlays as flat ribbons
// (overlay_lines.cpp) and the texts in screen space (text.cpp). The shader sources are in
// shaders.cpp, cameras in camera.cpp, Framebuffer in framebuffer.cpp.
#include "render/renderer.h"

#include <glad/gl.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "render/gl_program.h"
#include "render/meshes.h"
#include "render/overlay_lines.h"
#include "render/projection.h"
#include "render/shaders.h"
#include "render/text.h"

namespace crowd::render {

namespace {

void toArray(const glm::mat4& m, float out[16]) { std::memcpy(out, glm::value_ptr(m), 16 * sizeof(float)); }

void setColor(float out[4], const Color& c) {
    out[0] = c.r;
    out[1] = c.g;
    out[2] = c.b;
    out[3] = c.a;
}

} // namespace

struct Renderer::Impl {
    // One mesh program per mode: plain, painting, textured, agent body, far agent quad.
    enum MeshMode { kPlain, kPainting, kTextured, kBody, kFarBody, kMeshModes };
    struct MeshProgram {
        GLuint id = 0;
        GLint viewProj = -1, skip = -1, texture = -1, eye = -1;
    };
    MeshProgram mesh[kMeshModes];
    GLuint flatProgram = 0;
    bool ready = false; // every program linked and the meshes built
    GLint flatViewProj = -1;
    Mesh cube, agent, agentLow, agentFar, canvas;
    GLuint visibleInst = 0; // the agents inside the view and near enough for a full mesh
    GLuint flatVao = 0, flatVbo = 0;
    TextLayer text;
    GLuint whiteTexture = 0;
    EnvMeshGpu env; // uploaded once per EnvMesh
    // The uploaded scene.
    std::vector<EnvPlacement> envPlacements;
    OverlayLines overlay;
    std::vector<SceneText> texts;
    std::vector<ScreenRect> screenRects;
    std::vector<ScreenText> screenTexts;
    std::vector<Instance> scratch;
    std::vector<Instance> agentInst;           // what uploadAgents() put in agent.inst
    std::vector<Instance> nearInst, farInst;   // per draw: agents in view, by detail

    /// Splits the uploaded agents into those inside the view volume of `vp` (bounding
    /// spheres against its six planes) drawn with the full mesh (nearInst) and those
    /// shorter on screen than `farPixels` drawn with the far mesh (farInst). `h`: viewport
    /// height [px]; farPixels <= 0: no far mesh.
    void sortAgents(const glm::mat4& vp, const Camera& camera, int h, float farPixels) {
        nearInst.clear();
        farInst.clear();
        // Planes of the clip volume (Gribb & Hartmann): row 3 +- row k of vp, each
        // normalised so distances are in metres.
        glm::vec4 planes[6];
        const glm::mat4 t = glm::transpose(vp);
        for (int k = 0; k < 3; ++k) {
            planes[2 * k] = t[3] + t[k];
            planes[2 * k + 1] = t[3] - t[k];
        }
        for (glm::vec4& p : planes) p /= glm::length(glm::vec3(p));
        // Pixels per metre at distance 1 along the view axis.
        const float fov = std::clamp(camera.fovYDeg, 1.0f, 170.0f) * kPi / 180.0f;
        const float focal = float(h) * 0.5f / std::tan(fov * 0.5f);
        // An orthographic view draws every agent at the same size: pixels per metre.
        const float orthoScale = camera.orthoHeight > 0 ? float(h) / camera.orthoHeight : 0;
        const glm::vec3 eye(camera.eye[0], camera.eye[1], camera.eye[2]);
        const glm::vec3 forward = glm::normalize(glm::vec3(camera.target[0], camera.target[1], camera.target[2]) - eye);
        constexpr float kHeight = 1.7f; // agent mesh height [m]
        for (const Instance& in : agentInst) {
            // Model columns: x and y scaled by radius / 0.25, the translation in column 3.
            const float s = std::sqrt(in.model[0] * in.model[0] + in.model[1] * in.model[1]);
            const glm::vec3 c(in.model[12], in.model[13], in.model[14] + kHeight * 0.5f);
            const float radius = std::sqrt(0.25f * s * 0.25f * s + 0.25f * kHeight * kHeight);
            bool inside = true;
            for (const glm::vec4& p : planes)
                if (glm::dot(glm::vec3(p), c) + p.w < -radius) {
                    inside = false;
                    break;
                }
            if (!inside) continue;
            const float depth = glm::dot(c - eye, forward);
            const bool far = farPixels > 0 && (orthoScale > 0 ? kHeight * orthoScale < farPixels
                                                               : depth > 0 && kHeight * focal < farPixels * depth);
            (far ? farInst : nearInst).push_back(in);
        }
    }

    void setInstances(Mesh& m, const std::vector<Instance>& inst) {
        glBindBuffer(GL_ARRAY_BUFFER, m.inst);
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(inst.size() * sizeof(Instance)), inst.data(), GL_DYNAMIC_DRAW);
        m.instances = GLsizei(inst.size());
    }
};

Renderer::Renderer() : mImpl(std::make_unique<Impl>()) {}

Renderer::~Renderer() {
    Impl& r = *mImpl;
    if (!r.ready) return;
    freeMesh(r.cube);
    freeMesh(r.agent);
    freeMesh(r.agentLow);
    freeMesh(r.agentFar);
    glDeleteBuffers(1, &r.visibleInst);
    freeMesh(r.canvas);
    r.env.release();
    glDeleteVertexArrays(1, &r.flatVao);
    glDeleteBuffers(1, &r.flatVbo);
    glDeleteTextures(1, &r.whiteTexture);
    r.text.release();
    for (const Impl::MeshProgram& m : r.mesh) glDeleteProgram(m.id);
    glDeleteProgram(r.flatProgram);
}

bool Renderer::init(std::string* error) {
    Impl& r = *mImpl;
    if (r.ready) return true;
    if (!glCreateShader) {
        if (error) *error = "no OpenGL context is current (or the GL loader did not run)";
        return false;
    }
    auto unlink = [&r] {
        for (Impl::MeshProgram& m : r.mesh) glDeleteProgram(m.id), m = {};
        glDeleteProgram(r.flatProgram);
        glDeleteProgram(r.text.program);
        r.flatProgram = r.text.program = 0;
    };
    for (int mode = 0; mode < Impl::kMeshModes; ++mode) {
        Impl::MeshProgram& m = r.mesh[mode];
        const std::string define = "#define MODE " + std::to_string(mode) + "\n";
        m.id = linkProgram(kMeshVs, kMeshFs, error, define.c_str());
        if (!m.id) {
            unlink();
            return false;
        }
        m.viewProj = glGetUniformLocation(m.id, "uViewProj");
        m.skip = glGetUniformLocation(m.id, "uSkipId");
        m.texture = glGetUniformLocation(m.id, "uTexture");
        m.eye = glGetUniformLocation(m.id, "uEye");
    }
    r.flatProgram = linkProgram(kFlatVs, kFlatFs, error);
    r.text.program = r.flatProgram ? linkProgram(kTextVs, kTextFs, error) : 0;
    if (!r.text.program) {
        unlink();
        return false;
    }
    r.flatViewProj = glGetUniformLocation(r.flatProgram, "uViewProj");
    r.text.viewProj = glGetUniformLocation(r.text.program, "uViewProj");
    glUseProgram(r.text.program);
    glUniform1i(glGetUniformLocation(r.text.program, "uGlyphs"), 0);
    glUseProgram(0);

    std::vector<Vertex> v;
    std::vector<uint32_t> idx;
    cubeMesh(v, idx);
    r.cube = makeMesh(v, idx);
    v.clear();
    idx.clear();
    agentMesh(v, idx, 12);
    r.agent = makeMesh(v, idx);
    v.clear();
    idx.clear();
    agentMesh(v, idx, 6);
    r.agentLow = makeMesh(v, idx);
    v.clear();
    idx.clear();
    agentFarMesh(v, idx);
    r.agentFar = makeMesh(v, idx);
    v.clear();
    idx.clear();
    glGenBuffers(1, &r.visibleInst);
    canvasMesh(v, idx);
    r.canvas = makeMesh(v, idx);

    glGenVertexArrays(1, &r.flatVao);
    glBindVertexArray(r.flatVao);
    glGenBuffers(1, &r.flatVbo);
    glBindBuffer(GL_ARRAY_BUFFER, r.flatVbo);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(FlatVertex), (void*)offsetof(FlatVertex, p));
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(FlatVertex), (void*)offsetof(FlatVertex, c));
    glEnableVertexAttribArray(0);
    glEnableVertexAttribArray(1);
    r.text.build();

    const uint8_t white[4] = {255, 255, 255, 255};
    glGenTextures(1, &r.whiteTexture);
    glBindTexture(GL_TEXTURE_2D, r.whiteTexture);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 1, 1, 0, GL_RGBA, GL_UNSIGNED_BYTE, white);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glBindTexture(GL_TEXTURE_2D, 0);
    r.ready = true;
    return true;
}

void Renderer::upload(const RenderScene& scene) {
    Impl& r = *mImpl;
    std::vector<Instance>& inst = r.scratch;

    // Boxes and picture frames share the cube mesh.
    inst.clear();
    for (const SceneBox& b : scene.boxes) {
        Instance i{};
        glm::mat4 m = glm::translate(glm::mat4(1), glm::vec3(b.center.x, b.center.y, b.bottom));
        m = glm::rotate(m, b.rotation, glm::vec3(0, 0, 1));
        m = glm::scale(m, glm::vec3(b.size.x, b.size.y, b.height));
        toArray(m, i.model);
        setColor(i.color, b.color);
        setColor(i.color2, b.color);
        i.id = b.id;
        inst.push_back(i);
    }
    std::vector<glm::mat4> pictureFrames;
    for (const ScenePicture& p : scene.pictures) {
        glm::mat4 m = glm::translate(glm::mat4(1), glm::vec3(p.position.x, p.position.y, p.elevation));
        m = glm::rotate(m, p.facing, glm::vec3(0, 0, 1));
        // Tilt backwards: the front (+x) turns toward +z.
        m = glm::rotate(m, -p.tilt, glm::vec3(0, 1, 0));
        pictureFrames.push_back(m);
        Instance i{};
        const glm::mat4 frame = glm::scale(glm::translate(m, glm::vec3(-0.025f, 0, -p.height * 0.5f - 0.06f)),
                                           glm::vec3(0.05f, p.width + 0.12f, p.height + 0.12f));
        toArray(frame, i.model);
        setColor(i.color, {0.45f, 0.32f, 0.12f, 1});
        setColor(i.color2, {0.45f, 0.32f, 0.12f, 1});
        i.id = p.id;
        inst.push_back(i);
    }
    r.setInstances(r.cube, inst);

    inst.clear();
    for (size_t k = 0; k < scene.pictures.size(); ++k) {
        const ScenePicture& p = scene.pictures[k];
        Instance i{};
        const glm::mat4 m = glm::scale(glm::translate(pictureFrames[k], glm::vec3(0.002f, 0, 0)),
                                       glm::vec3(1, p.width, p.height));
        toArray(m, i.model);
        setColor(i.color, p.canvas);
        setColor(i.color2, p.accent);
        i.id = p.id;
        inst.push_back(i);
    }
    r.setInstances(r.canvas, inst);

    uploadAgents(scene.agents);

    r.env.upload(scene.env);

    r.envPlacements = scene.envPlacements;
    // Lines are turned into ribbons per draw, with their points thinned out by screen size.
    r.overlay.upload(scene.lines);
    r.texts = scene.texts;
    r.screenRects = scene.screenRects;
    r.screenTexts = scene.screenTexts;
}

void Renderer::uploadAgents(const std::vector<SceneAgent>& agents) {
    Impl& r = *mImpl;
    std::vector<Instance>& inst = r.scratch;
    inst.clear();
    for (const SceneAgent& a : agents) {
        Instance i{};
        glm::mat4 m = glm::translate(glm::mat4(1), glm::vec3(a.position.x, a.position.y, 0));
        m = glm::rotate(m, std::atan2(a.heading.y, a.heading.x), glm::vec3(0, 0, 1));
        const float s = a.radius / 0.25f;
        m = glm::scale(m, glm::vec3(s, s, 1));
        toArray(m, i.model);
        setColor(i.color, a.color);
        setColor(i.color2, a.color);
        i.id = pick::kAgent + uint32_t(a.index);
        inst.push_back(i);
    }
    r.setInstances(r.agent, inst);
    r.agentInst = inst;
    // The low-detail mesh draws the same instances.
    glBindVertexArray(r.agentLow.vao);
    glBindBuffer(GL_ARRAY_BUFFER, r.agent.inst);
    instanceLayout();
    glBindVertexArray(0);
    r.agentLow.instances = r.agent.instances;
}

void Renderer::clearAll(const Color& sky, int w, int h) {
    glDisable(GL_SCISSOR_TEST);
    glViewport(0, 0, w, h);
    const float c[4] = {sky.r, sky.g, sky.b, 1};
    const GLuint none[4] = {0, 0, 0, 0};
    glDepthMask(GL_TRUE);
    glClearBufferfv(GL_COLOR, 0, c);
    glClearBufferuiv(GL_COLOR, 1, none);
    glClear(GL_DEPTH_BUFFER_BIT);
}

void Renderer::drawUploaded(const Camera& camera, int x, int y, int w, int h, const DrawOptions& o) {
    Impl& r = *mImpl;
    if (!r.ready || w <= 0 || h <= 0) return;
    glViewport(x, y, w, h);
    glEnable(GL_SCISSOR_TEST);
    glScissor(x, y, w, h);
    if (o.clear) {
        const float sky[4] = {o.sky.r, o.sky.g, o.sky.b, 1};
        const GLuint none[4] = {0, 0, 0, 0};
        glClearBufferfv(GL_COLOR, 0, sky);
        glClearBufferuiv(GL_COLOR, 1, none);
        glClear(GL_DEPTH_BUFFER_BIT);
    }
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    const glm::mat4 vp = viewProj(camera, float(w) / float(h));

    // Binds the program of `mode` with this view's uniforms.
    auto use = [&](int mode) {
        const Impl::MeshProgram& m = r.mesh[mode];
        glUseProgram(m.id);
        glUniformMatrix4fv(m.viewProj, 1, GL_FALSE, glm::value_ptr(vp));
        glUniform1ui(m.skip, o.skipAgent >= 0 ? pick::kAgent + uint32_t(o.skipAgent) : 0u);
        if (m.texture >= 0) glUniform1i(m.texture, 0);
        if (m.eye >= 0) glUniform3fv(m.eye, 1, camera.eye);
    };
    glActiveTexture(GL_TEXTURE0);
    auto drawMesh = [&](const Mesh& m, int mode) {
        if (m.instances == 0) return;
        use(mode);
        glBindVertexArray(m.vao);
        glDrawElementsInstanced(GL_TRIANGLES, m.indices, GL_UNSIGNED_INT, nullptr, m.instances);
    };
    drawMesh(r.cube, Impl::kPlain);
    drawMesh(r.canvas, Impl::kPainting);
    const Mesh& agentMesh = o.lowDetail ? r.agentLow : r.agent;
    // Agents are closed meshes seen from outside: their back faces are always hidden, and
    // not rasterizing them halves the work of the most numerous triangles in the scene.
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    if (o.agentCount < 0) {
        r.sortAgents(vp, camera, h, o.farLodPixels);
        // The agents in view, near ones from their own buffer (the uploaded one stays
        // whole for range draws), far ones as the coarse body.
        if (!r.nearInst.empty()) {
            glBindVertexArray(agentMesh.vao);
            glBindBuffer(GL_ARRAY_BUFFER, r.visibleInst);
            glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(r.nearInst.size() * sizeof(Instance)), r.nearInst.data(),
                         GL_STREAM_DRAW);
            instanceLayout();
            use(Impl::kBody);
            glDrawElementsInstanced(GL_TRIANGLES, agentMesh.indices, GL_UNSIGNED_INT, nullptr,
                                    GLsizei(r.nearInst.size()));
            glBindBuffer(GL_ARRAY_BUFFER, r.agent.inst);
            instanceLayout(); // back to the whole buffer
        }
        r.setInstances(r.agentFar, r.farInst);
        drawMesh(r.agentFar, Impl::kFarBody);
    } else if (o.agentCount > 0 && o.agentFirst >= 0 && o.agentFirst + o.agentCount <= r.agent.instances) {
        // GL 3.3 has no base instance: point the instance attributes at the range instead.
        glBindVertexArray(agentMesh.vao);
        glBindBuffer(GL_ARRAY_BUFFER, r.agent.inst);
        const size_t base = size_t(o.agentFirst) * sizeof(Instance);
        for (GLuint c = 0; c < 4; ++c)
            glVertexAttribPointer(3 + c, 4, GL_FLOAT, GL_FALSE, sizeof(Instance),
                                  (void*)(base + offsetof(Instance, model) + c * 4 * sizeof(float)));
        glVertexAttribPointer(7, 4, GL_FLOAT, GL_FALSE, sizeof(Instance), (void*)(base + offsetof(Instance, color)));
        glVertexAttribPointer(8, 4, GL_FLOAT, GL_FALSE, sizeof(Instance), (void*)(base + offsetof(Instance, color2)));
        glVertexAttribIPointer(9, 1, GL_UNSIGNED_INT, sizeof(Instance), (void*)(base + offsetof(Instance, id)));
        use(Impl::kBody);
        glDrawElementsInstanced(GL_TRIANGLES, agentMesh.indices, GL_UNSIGNED_INT, nullptr, o.agentCount);
        instanceLayout(); // back to the whole buffer
    }
    glDisable(GL_CULL_FACE);
    if (r.env.source) {
        // Environment primitives are drawn one instance each, with the instance attributes
        // as constants: identity transform, material colour, the primitive's pick ID.
        // Parts without a texture (the floor and walls: most of the picture) use the plain
        // program: the same colour as the white texture's, without a texture fetch per
        // fragment, which a software rasterizer pays for dearly.
        const sim::EnvMesh& env = *r.env.source;
        int bound = -1;
        for (size_t k = 0; k < r.env.parts.size(); ++k) {
            EnvMeshGpu::Part& part = r.env.parts[k];
            const sim::EnvMaterial* mat =
                part.material >= 0 && part.material < int(env.materials.size()) ? &env.materials[part.material] : nullptr;
            const int tex = mat ? mat->texture : -1;
            const bool textured = tex >= 0 && tex < int(r.env.textures.size());
            const int mode = textured ? Impl::kTextured : Impl::kPlain;
            if (mode != bound) use(mode), bound = mode;
            glBindVertexArray(part.mesh.vao);
            for (GLuint c = 0; c < 4; ++c) glDisableVertexAttribArray(3 + c);
            for (GLuint a = 7; a <= 9; ++a) glDisableVertexAttribArray(a);
            const EnvPlacement place = k < r.envPlacements.size() ? r.envPlacements[k] : EnvPlacement{};
            for (GLuint c = 0; c < 4; ++c) glVertexAttrib4fv(3 + c, place.model + 4 * c);
            const float* bc = mat ? mat->baseColor : nullptr;
            glVertexAttrib4f(7, bc ? bc[0] : 0.7f, bc ? bc[1] : 0.7f, bc ? bc[2] : 0.7f, 1);
            glVertexAttribI1ui(9, k < r.envPlacements.size() ? place.id : pick::kEnv + uint32_t(k));
            if (textured) glBindTexture(GL_TEXTURE_2D, r.env.textures[tex]);
            glDrawElements(GL_TRIANGLES, part.mesh.indices, GL_UNSIGNED_INT, nullptr);
        }
        glBindTexture(GL_TEXTURE_2D, 0);
    }

    glBindVertexArray(r.flatVao);
    glBindBuffer(GL_ARRAY_BUFFER, r.flatVbo);
    glUseProgram(r.flatProgram);
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    if (o.overlays) r.overlay.buildRibbons(vp, w, h);
    if (o.overlays && !r.overlay.lineVerts.empty()) {
        glUniformMatrix4fv(r.flatViewProj, 1, GL_FALSE, glm::value_ptr(vp));
        glDepthMask(GL_FALSE);
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(r.overlay.lineVerts.size() * sizeof(FlatVertex)),
                     r.overlay.lineVerts.data(), GL_STREAM_DRAW);
        glDrawArrays(GL_TRIANGLES, 0, GLsizei(r.overlay.lineVerts.size()));
        glDepthMask(GL_TRUE);
    }
    if (o.text && (!r.texts.empty() || !r.screenTexts.empty() || !r.screenRects.empty()))
        r.text.draw(r.texts, r.screenRects, r.screenTexts, vp, w, h, o,
                    FlatPass{r.flatProgram, r.flatVao, r.flatVbo, r.flatViewProj});
    glDisable(GL_BLEND);
    glDisable(GL_SCISSOR_TEST);
    glBindVertexArray(0);
    glUseProgram(0);
}

void Renderer::draw(const RenderScene& scene, const Camera& camera, int x, int y, int w, int h,
                    const DrawOptions& o) {
    upload(scene);
    drawUploaded(camera, x, y, w, h, o);
}

bool renderToPixels(Renderer& renderer, const RenderScene& scene, const Camera& camera, int w, int h,
                    const DrawOptions& o, Pixels& out, std::string* error) {
    if (!renderer.init(error)) return false;
    Framebuffer fb;
    if (!fb.create(w, h, error)) return false;
    fb.bind();
    renderer.draw(scene, camera, 0, 0, w, h, o);
    fb.readColor(0, 0, w, h, out);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return true;
}

} // namespace crowd::render
