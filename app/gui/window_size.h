// The window's size this UI frame, in both of its units.
#pragma once

namespace crowd::app {

struct WindowSize {
    int fbWidth = 0, fbHeight = 0; ///< The framebuffer [px].
    int width = 0, height = 0;     ///< The window [window units: GLFW's and ImGui's coordinates].
    /// Framebuffer pixels per window unit (more than 1 on a HiDPI screen).
    float scaleX() const { return width > 0 ? float(fbWidth) / float(width) : 1; }
    float scaleY() const { return height > 0 ? float(fbHeight) / float(height) : 1; }
};

} // namespace crowd::app
