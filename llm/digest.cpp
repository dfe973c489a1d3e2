#include "llm/digest.h"

#include <algorithm>
#include <climits>
#include <stdexcept>

#include <openssl/evp.h>

namespace crowd::llm {

std::string sha256Hex(std::string_view data) {
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int size = 0;
    // EVP_Digest fails only when libcrypto cannot allocate or has no SHA-256 provider; a
    // wrong hash would silently break the cache and the replay records, so stop instead.
    if (EVP_Digest(data.data(), data.size(), md, &size, EVP_sha256(), nullptr) != 1 || size != 32)
        throw std::runtime_error("libcrypto could not compute a SHA-256 digest");
    static const char* kHex = "0123456789abcdef";
    std::string out(2 * size_t(size), '0');
    for (size_t i = 0; i < size; ++i) {
        out[2 * i] = kHex[md[i] >> 4];
        out[2 * i + 1] = kHex[md[i] & 0xf];
    }
    return out;
}

std::string base64(std::string_view data) {
    std::string out((data.size() + 2) / 3 * 4, '\0');
    const auto* in = reinterpret_cast<const unsigned char*>(data.data());
    auto* dst = reinterpret_cast<unsigned char*>(out.data());
    // EVP_EncodeBlock takes an int length; whole 3-byte groups per call keep the padding
    // at the very end only.
    constexpr size_t kChunk = size_t(INT_MAX) / 4 * 3;
    size_t done = 0, written = 0;
    while (done < data.size()) {
        const size_t n = std::min(kChunk, data.size() - done);
        // Writes 4 * ceil(n / 3) characters and a terminating NUL, which lands on the next
        // chunk's first byte or on std::string's own terminator.
        written += size_t(EVP_EncodeBlock(dst + written, in + done, int(n)));
        done += n;
    }
    out.resize(written);
    return out;
}

} // namespace crowd::llm
