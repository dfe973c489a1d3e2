// RGB(A) pixel buffers and PNG encoding (stb_image_write) for views, goldens and video.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace crowd::render {

/// An 8-bit image, rows from the top.
struct Pixels {
    int width = 0, height = 0; ///< [px]
    int channels = 4;          ///< 3 (RGB) or 4 (RGBA).
    std::vector<uint8_t> data; ///< width * height * channels bytes.
};

/// PNG bytes of `p`. `level`: zlib compression level, 1 (fast; views sent to models) to 9
/// (small; committed goldens). Thread-safe.
std::vector<uint8_t> encodePng(const Pixels& p, int level = 1);

/// Writes `p` as a PNG file; false with `error` naming the file on failure.
bool writePng(const std::string& path, const Pixels& p, std::string* error, int level = 6);

/// Reads a PNG (or any format stb_image reads) as RGBA; false with `error` on failure.
bool readPng(const std::string& path, Pixels& out, std::string* error);

/// Difference between two images of the same size: the fraction of pixels whose largest
/// channel difference exceeds `threshold` (0..255), and the mean absolute channel
/// difference. Sizes or channel counts that differ give fraction 1.
struct ImageDiff {
    double fractionOver = 1.0; ///< [0..1]
    double meanAbs = 255.0;    ///< [0..255]
};
ImageDiff compareImages(const Pixels& a, const Pixels& b, int threshold = 24);

} // namespace crowd::render
