// Text from outside — server replies, model output, URLs a user typed — is hostile input
// (DESIGN §16): any bytes, any size, any nesting. These helpers make it safe to cut, log,
// parse and show. Pure functions, no allocation beyond their results.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace crowd::llm {

/// Deepest JSON nesting (objects and arrays) read from a server. Our answers nest 4 deep; a
/// chat-completion envelope adds 4.
inline constexpr int kMaxJsonDepth = 64;

/// True when `s` is well-formed UTF-8 (no overlong forms, surrogates or code points past U+10FFFF).
bool utf8Valid(std::string_view s);
/// `s` with every ill-formed UTF-8 sequence replaced by U+FFFD (the maximal-subpart rule of
/// Unicode §3.9), so it can go into JSON, a log or the screen.
std::string utf8Sanitize(std::string_view s);
/// At most `maxBytes` of `s`, never ending inside a UTF-8 character; "..." is appended when
/// something was cut (the result is then at most maxBytes + 3 bytes).
std::string utf8Cut(std::string_view s, size_t maxBytes);

/// True when no JSON array or object in `text` nests deeper than `maxDepth` (brackets inside
/// strings do not count). A cheap scan that runs before the recursive parser sees the text.
bool jsonNestingWithin(std::string_view text, int maxDepth = kMaxJsonDepth);
/// `text` with every JSON number outside strings that overflows a double (valid JSON, e.g.
/// 4E687249426, which constrained decoders write) replaced by -1e308 or 1e308.
std::string tameNumbers(std::string_view text);
/// Parses server text: UTF-8 sanitised first, huge numbers tamed, refused (discarded) when nested deeper than
/// kMaxJsonDepth or not JSON. Never throws.
nlohmann::ordered_json parseUntrusted(std::string_view text);

/// `base` + `path` with the path placed before any query string ("https://h/v1?api-key=k" and
/// "/models" give "https://h/v1/models?api-key=k"), as Azure-style keyed URLs need.
std::string joinUrl(std::string_view base, std::string_view path);
/// The host of `url`, lower-case, without user-info or port ("https://k@API.x.com:443/v1" -> "api.x.com").
std::string urlHost(std::string_view url);
/// `url` with its credentials hidden: the user and password before '@' and the value of every
/// query parameter become "[redacted]" ("http://u:k@h/v1?api-key=x" -> "http://[redacted]@h/v1?api-key=[redacted]").
std::string redactUrl(std::string_view url);
/// The secrets inside `url` that redactUrl hides (the user-info, its password, every query
/// value), so that text quoting them elsewhere (a server's echo, curl's error) can be scrubbed.
std::vector<std::string> urlSecrets(std::string_view url);
/// Replaces every occurrence in `text` of each secret of at least 4 bytes by "[redacted]".
void scrubSecrets(std::string& text, const std::vector<std::string>& secrets);

} // namespace crowd::llm
