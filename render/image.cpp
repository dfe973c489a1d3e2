#include "render/image.h"

#include <cstdlib>
#include <cstring>

#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBIW_ZLIB_COMPRESS crowdZlibCompress
#include <zlib.h>
namespace {
// stb's own deflate is slow at every level; zlib's level 1 is several times faster and
// the views are encoded at every decision tick.
thread_local int tCompressLevel = 1;
unsigned char* crowdZlibCompress(unsigned char* data, int len, int* outLen, int /*quality*/) {
    uLongf size = compressBound(uLong(len));
    auto* out = static_cast<unsigned char*>(std::malloc(size));
    if (!out) return nullptr;
    if (compress2(out, &size, data, uLong(len), tCompressLevel) != Z_OK) {
        std::free(out);
        return nullptr;
    }
    *outLen = int(size);
    return out;
}
} // namespace
#include <stb_image_write.h>
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#include <stb_image.h>

namespace crowd::render {

namespace {
void appendBytes(void* context, void* data, int size) {
    auto* out = static_cast<std::vector<uint8_t>*>(context);
    const auto* p = static_cast<const uint8_t*>(data);
    out->insert(out->end(), p, p + size);
}
} // namespace

std::vector<uint8_t> encodePng(const Pixels& p, int level) {
    std::vector<uint8_t> out;
    if (p.width <= 0 || p.height <= 0 || p.data.size() < size_t(p.width) * p.height * p.channels)
        return out;
    tCompressLevel = level < 1 ? 1 : level > 9 ? 9 : level;
    out.reserve(size_t(p.width) * p.height);
    stbi_write_png_to_func(appendBytes, &out, p.width, p.height, p.channels, p.data.data(),
                           p.width * p.channels);
    return out;
}

bool writePng(const std::string& path, const Pixels& p, std::string* error, int level) {
    const std::vector<uint8_t> png = encodePng(p, level);
    FILE* f = png.empty() ? nullptr : std::fopen(path.c_str(), "wb");
    if (!f) {
        if (error) *error = png.empty() ? "cannot encode an empty image as " + path : "cannot write " + path;
        return false;
    }
    const bool ok = std::fwrite(png.data(), 1, png.size(), f) == png.size();
    if (std::fclose(f) != 0 || !ok) {
        if (error) *error = "failed writing " + path + " (disk full?)";
        return false;
    }
    return true;
}

bool readPng(const std::string& path, Pixels& out, std::string* error) {
    int w = 0, h = 0, n = 0;
    unsigned char* data = stbi_load(path.c_str(), &w, &h, &n, 4);
    if (!data) {
        if (error) *error = "cannot read " + path + ": " + stbi_failure_reason();
        return false;
    }
    out.width = w;
    out.height = h;
    out.channels = 4;
    out.data.assign(data, data + size_t(w) * h * 4);
    stbi_image_free(data);
    return true;
}

ImageDiff compareImages(const Pixels& a, const Pixels& b, int threshold) {
    ImageDiff d;
    if (a.width != b.width || a.height != b.height || a.channels != b.channels || a.width <= 0 ||
        a.data.size() != b.data.size())
        return d;
    const size_t n = size_t(a.width) * a.height;
    size_t over = 0;
    double sum = 0;
    for (size_t i = 0; i < n; ++i) {
        int worst = 0;
        for (int c = 0; c < a.channels; ++c) {
            const int diff = std::abs(int(a.data[i * a.channels + c]) - int(b.data[i * a.channels + c]));
            worst = diff > worst ? diff : worst;
            sum += diff;
        }
        over += worst > threshold;
    }
    d.fractionOver = double(over) / double(n);
    d.meanAbs = sum / double(n * a.channels);
    return d;
}

} // namespace crowd::render
