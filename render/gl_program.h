#pragma once
// Shader programs from GLSL text, for the renderer's and the compositor's shaders.

#include <string>

namespace crowd::render {

/// Compiles and links a program from vertex and fragment shader bodies, each prefixed with
/// "#version 330 core" and `defines` (lines such as "#define MODE 2\n"). Needs a current GL
/// context; returns the program name, or 0 with the compiler's or linker's log in `error`.
unsigned linkProgram(const char* vs, const char* fs, std::string* error, const char* defines = "");

} // namespace crowd::render
