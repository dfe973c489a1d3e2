// Procedural paintings for the museum: each evokes a famous work with shapes, palette and
// brushwork of our own (not a copy of any image).
#pragma once

#include <string>

#include "tools/assetgen/paint.h"

namespace crowd::assetgen {

/// The painting for the scene object called `title`, `width` x `height` px. Titles the
/// generator does not know get an abstract composition seeded by the title.
Canvas paintPainting(const std::string& title, int width, int height);

/// A booth or room sign: `text` centred in capitals on `background`, with a border.
Canvas paintSign(const std::string& text, int width, int height, Rgb background, Rgb ink);

} // namespace crowd::assetgen
