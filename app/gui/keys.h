// The keys the app reads and the UI script presses, by name: indices into ImGuiIO::KeysDown,
// which is what ImGui::IsKeyPressed takes.
//
// Debian's Dear ImGui is 1.86, with the legacy key input: its GLFW backend sets KeysDown at
// GLFW key codes and fills io.KeyMap with the GLFW codes of ImGui's named keys, so
// ImGui::GetKeyIndex(ImGuiKey_Enter) == GLFW_KEY_ENTER (ui/, which includes no GLFW, asks it
// that way). 1.86 names only the keys text editing needs (Tab, the arrows, Enter, Escape,
// Space, A, C, V, X, Y, Z), not T, F, S or ".", so the names here are GLFW's codes, which
// app/gui.cpp, where the backend is chosen, checks against GLFW's header.
#pragma once

namespace crowd::app::key {

inline constexpr int kSpace = 32;   ///< GLFW_KEY_SPACE
inline constexpr int kPeriod = 46;  ///< GLFW_KEY_PERIOD
// GLFW codes a letter key by its upper-case ASCII code.
inline constexpr int kA = 'A', kF = 'F', kP = 'P', kS = 'S', kT = 'T', kY = 'Y', kZ = 'Z';
inline constexpr int kEscape = 256; ///< GLFW_KEY_ESCAPE
inline constexpr int kEnter = 257;  ///< GLFW_KEY_ENTER
inline constexpr int kTab = 258;    ///< GLFW_KEY_TAB
inline constexpr int kHome = 268;   ///< GLFW_KEY_HOME

} // namespace crowd::app::key
