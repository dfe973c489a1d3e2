#include "render/gl_program.h"

#include <glad/gl.h>

namespace crowd::render {

namespace {

GLuint compile(GLenum type, const std::string& src, std::string* error) {
    GLuint s = glCreateShader(type);
    const char* text = src.c_str();
    glShaderSource(s, 1, &text, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[2048];
        glGetShaderInfoLog(s, sizeof log, nullptr, log);
        if (error) *error = std::string("shader compile failed: ") + log;
        glDeleteShader(s);
        return 0;
    }
    return s;
}

} // namespace

unsigned linkProgram(const char* vs, const char* fs, std::string* error, const char* defines) {
    const std::string head = std::string("#version 330 core\n") + defines;
    GLuint v = compile(GL_VERTEX_SHADER, head + vs, error);
    if (!v) return 0;
    GLuint f = compile(GL_FRAGMENT_SHADER, head + fs, error);
    if (!f) {
        glDeleteShader(v);
        return 0;
    }
    GLuint p = glCreateProgram();
    glAttachShader(p, v);
    glAttachShader(p, f);
    glLinkProgram(p);
    glDeleteShader(v);
    glDeleteShader(f);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[2048];
        glGetProgramInfoLog(p, sizeof log, nullptr, log);
        if (error) *error = std::string("shader link failed: ") + log;
        glDeleteProgram(p);
        return 0;
    }
    return p;
}

} // namespace crowd::render
