// Framebuffer (renderer.h): the offscreen colour, pick-ID and depth attachments, and reading
// them back.
#include "render/renderer.h"

#include <glad/gl.h>

#include <cstring>

namespace crowd::render {

Framebuffer::~Framebuffer() { release(); }

void Framebuffer::release() {
    if (mFbo) glDeleteFramebuffers(1, &mFbo);
    GLuint tex[2] = {mColor, mIds};
    if (mColor || mIds) glDeleteTextures(2, tex);
    if (mDepth) glDeleteRenderbuffers(1, &mDepth);
    if (mPbo) glDeleteBuffers(1, &mPbo);
    mFbo = mColor = mIds = mDepth = mPbo = 0;
    mPboBytes = 0;
    mWidth = mHeight = 0;
}

bool Framebuffer::create(int w, int h, std::string* error, ColorOrder order) {
    release();
    if (w < 1 || h < 1 || w > 8192 || h > 8192) {
        if (error) *error = "framebuffer size " + std::to_string(w) + "x" + std::to_string(h) + " outside 1..8192";
        return false;
    }
    mWidth = w;
    mHeight = h;
    glGenFramebuffers(1, &mFbo);
    glBindFramebuffer(GL_FRAMEBUFFER, mFbo);
    glGenTextures(1, &mColor);
    glBindTexture(GL_TEXTURE_2D, mColor);
    // Mesa keeps a sized GL_RGBA8 as R8G8B8A8 whatever the data format; the unsized
    // GL_RGBA with BGRA data gives B8G8R8A8.
    if (order == kBgra) glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, w, h, 0, GL_BGRA, GL_UNSIGNED_BYTE, nullptr);
    else glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, mColor, 0);
    glGenTextures(1, &mIds);
    glBindTexture(GL_TEXTURE_2D, mIds);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R32UI, w, h, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, mIds, 0);
    glGenRenderbuffers(1, &mDepth);
    glBindRenderbuffer(GL_RENDERBUFFER, mDepth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, mDepth);
    const GLenum bufs[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glDrawBuffers(2, bufs);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glBindTexture(GL_TEXTURE_2D, 0);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
        if (error) *error = "offscreen framebuffer incomplete (status 0x" + std::to_string(status) + ")";
        release();
        return false;
    }
    glGenBuffers(1, &mPbo);
    return true;
}

void Framebuffer::bind() const {
    glBindFramebuffer(GL_FRAMEBUFFER, mFbo);
    const GLenum bufs[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glDrawBuffers(2, bufs);
}

uint32_t Framebuffer::readId(int x, int y) const {
    if (x < 0 || y < 0 || x >= mWidth || y >= mHeight) return pick::kNone;
    GLuint id = pick::kNone;
    glBindFramebuffer(GL_READ_FRAMEBUFFER, mFbo);
    glReadBuffer(GL_COLOR_ATTACHMENT1);
    glReadPixels(x, y, 1, 1, GL_RED_INTEGER, GL_UNSIGNED_INT, &id);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    return id;
}

void Framebuffer::readColor(int x, int y, int w, int h, Pixels& out) const {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, mFbo);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    std::vector<uint8_t> raw(size_t(w) * h * 3);
    glReadPixels(x, y, w, h, GL_RGB, GL_UNSIGNED_BYTE, raw.data());
    out.width = w;
    out.height = h;
    out.channels = 3;
    out.data.resize(raw.size());
    const size_t row = size_t(w) * 3;
    for (int r = 0; r < h; ++r) std::memcpy(&out.data[size_t(r) * row], &raw[size_t(h - 1 - r) * row], row);
}

void Framebuffer::reservePbo(size_t bytes) const {
    // Storage is kept between reads: reallocating a buffer of megabytes per batch costs
    // more than the read.
    if (bytes <= mPboBytes) return;
    glBufferData(GL_PIXEL_PACK_BUFFER, GLsizeiptr(bytes), nullptr, GL_STREAM_READ);
    mPboBytes = bytes;
}

void Framebuffer::readColorRaw(std::vector<uint8_t>& out, int rows) const {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, mFbo);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    rows = rows < 0 || rows > mHeight ? mHeight : rows;
    out.resize(size_t(mWidth) * rows * 4);
    // Through a pixel-pack buffer: the copy out of the driver happens once, in one map.
    glBindBuffer(GL_PIXEL_PACK_BUFFER, mPbo);
    reservePbo(out.size());
    glReadPixels(0, 0, mWidth, rows, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    if (const void* p = glMapBuffer(GL_PIXEL_PACK_BUFFER, GL_READ_ONLY)) {
        std::memcpy(out.data(), p, out.size());
        glUnmapBuffer(GL_PIXEL_PACK_BUFFER);
    }
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
}

void Framebuffer::readIds(std::vector<uint32_t>& out, int rows) const {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, mFbo);
    glReadBuffer(GL_COLOR_ATTACHMENT1);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    rows = rows < 0 || rows > mHeight ? mHeight : rows;
    out.resize(size_t(mWidth) * rows);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, mPbo);
    reservePbo(out.size() * 4);
    glReadPixels(0, 0, mWidth, rows, GL_RED_INTEGER, GL_UNSIGNED_INT, nullptr);
    if (const void* p = glMapBuffer(GL_PIXEL_PACK_BUFFER, GL_READ_ONLY)) {
        std::memcpy(out.data(), p, out.size() * 4);
        glUnmapBuffer(GL_PIXEL_PACK_BUFFER);
    }
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
}

} // namespace crowd::render
