// Content hashes and encodings for the LLM records: SHA-256 names requests, replies and
// images (llm.jsonl, the image folder, the cache); base64 carries PNGs in data URLs.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace crowd::llm {

/// SHA-256 of `data` as 64 lowercase hex digits (FIPS 180-4).
std::string sha256Hex(std::string_view data);
/// Standard base64 (RFC 4648, with padding).
std::string base64(std::string_view data);

} // namespace crowd::llm
