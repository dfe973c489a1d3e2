#include "llm/untrusted.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

#include <nlohmann/json.hpp>

namespace crowd::llm {

namespace {

// Length of the well-formed UTF-8 character at s[i], or 0 when the bytes there are not one;
// `bad` is then the length of the maximal ill-formed subpart to replace by one U+FFFD.
size_t charAt(std::string_view s, size_t i, size_t* bad) {
    const auto b = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
    const unsigned char c = b(i);
    *bad = 1;
    if (c < 0x80) return 1;
    size_t n;
    unsigned char lo = 0x80, hi = 0xBF; // allowed range of the second byte
    if (c >= 0xC2 && c <= 0xDF) n = 2;
    else if (c >= 0xE0 && c <= 0xEF) {
        n = 3;
        if (c == 0xE0) lo = 0xA0;      // overlong
        else if (c == 0xED) hi = 0x9F; // surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
        n = 4;
        if (c == 0xF0) lo = 0x90;      // overlong
        else if (c == 0xF4) hi = 0x8F; // past U+10FFFF
    } else {
        return 0;
    }
    for (size_t k = 1; k < n; ++k) {
        if (i + k >= s.size()) return 0;
        const unsigned char x = b(i + k);
        if (k == 1 ? (x < lo || x > hi) : (x < 0x80 || x > 0xBF)) return 0;
        *bad = k + 1;
    }
    return n;
}

} // namespace

bool utf8Valid(std::string_view s) {
    size_t bad = 0;
    for (size_t i = 0; i < s.size();) {
        const size_t n = charAt(s, i, &bad);
        if (!n) return false;
        i += n;
    }
    return true;
}

std::string utf8Sanitize(std::string_view s) {
    if (utf8Valid(s)) return std::string(s);
    std::string out;
    out.reserve(s.size() + 16);
    size_t bad = 0;
    for (size_t i = 0; i < s.size();) {
        const size_t n = charAt(s, i, &bad);
        if (n) {
            out.append(s.substr(i, n));
            i += n;
        } else {
            out += "\xEF\xBF\xBD";
            i += bad; // a lead byte and the continuation bytes it allowed are one subpart
        }
    }
    return out;
}

std::string utf8Cut(std::string_view s, size_t maxBytes) {
    if (s.size() <= maxBytes) return std::string(s);
    size_t end = maxBytes;
    // Step back over continuation bytes to the start of the character that straddles the cut.
    while (end > 0 && (static_cast<unsigned char>(s[end]) & 0xC0) == 0x80 && maxBytes - end < 4) --end;
    return std::string(s.substr(0, end)) + "...";
}

bool jsonNestingWithin(std::string_view text, int maxDepth) {
    int depth = 0;
    bool inString = false, escaped = false;
    for (char c : text) {
        if (inString) {
            if (escaped) escaped = false;
            else if (c == '\\') escaped = true;
            else if (c == '"') inString = false;
            continue;
        }
        if (c == '"') inString = true;
        else if (c == '[' || c == '{') {
            if (++depth > maxDepth) return false;
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
    return true;
}

std::string tameNumbers(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    bool inString = false, escaped = false;
    for (size_t i = 0; i < text.size();) {
        const char c = text[i];
        if (inString) {
            if (escaped) escaped = false;
            else if (c == '\\') escaped = true;
            else if (c == '"') inString = false;
            out += c, ++i;
            continue;
        }
        if (c == '"') {
            inString = true;
            out += c, ++i;
            continue;
        }
        if (c != '-' && (c < '0' || c > '9')) {
            out += c, ++i;
            continue;
        }
        size_t j = i + 1;
        while (j < text.size() && (std::isdigit(static_cast<unsigned char>(text[j])) || text[j] == '.' || text[j] == 'e' ||
                                   text[j] == 'E' || text[j] == '+' || text[j] == '-'))
            ++j;
        const std::string token(text.substr(i, j - i));
        const double v = std::strtod(token.c_str(), nullptr);
        if (std::isinf(v)) {
            out += v < 0 ? "-1e308" : "1e308";
        } else {
            out += token;
        }
        i = j;
    }
    return out;
}

nlohmann::ordered_json parseUntrusted(std::string_view text) {
    if (!jsonNestingWithin(text)) return nlohmann::ordered_json(nlohmann::ordered_json::value_t::discarded);
    // A constrained decoder may write 4E687249426, valid JSON that overflows a double, which
    // nlohmann refuses: such a number becomes the largest finite one (then clamped).
    return nlohmann::ordered_json::parse(tameNumbers(utf8Valid(text) ? std::string(text) : utf8Sanitize(text)), nullptr, false);
}

namespace {

struct UrlParts {
    size_t userBegin = 0, userEnd = 0; ///< The user-info before '@', empty range if none.
    size_t hostBegin = 0, authorityEnd = 0;
    size_t query = std::string_view::npos; ///< Index of '?', npos if none.
    size_t fragment = std::string_view::npos;
};

UrlParts split(std::string_view url) {
    UrlParts p;
    const size_t scheme = url.find("://");
    const size_t authority = scheme == std::string_view::npos ? 0 : scheme + 3;
    const size_t authorityEnd = std::min(url.find_first_of("/?#", authority), url.size());
    const size_t at = url.substr(0, authorityEnd).rfind('@');
    if (at != std::string_view::npos && at >= authority) p.userBegin = authority, p.userEnd = at;
    p.hostBegin = p.userEnd > p.userBegin ? p.userEnd + 1 : authority;
    p.authorityEnd = authorityEnd;
    p.fragment = url.find('#', authorityEnd);
    p.query = url.substr(0, std::min(p.fragment, url.size())).find('?', authorityEnd);
    return p;
}

} // namespace

std::string joinUrl(std::string_view base, std::string_view path) {
    const size_t q = base.find_first_of("?#");
    if (q == std::string_view::npos) return std::string(base) + std::string(path);
    return std::string(base.substr(0, q)) + std::string(path) + std::string(base.substr(q));
}

std::string urlHost(std::string_view url) {
    const UrlParts p = split(url);
    std::string host(url.substr(p.hostBegin, p.authorityEnd - p.hostBegin));
    // A port follows the last ':', unless that is inside an IPv6 literal ("[::1]").
    if (const size_t colon = host.rfind(':'); colon != std::string::npos && host.find(']', colon) == std::string::npos)
        host.resize(colon);
    for (char& c : host) c = char(std::tolower(static_cast<unsigned char>(c)));
    return host;
}

std::string redactUrl(std::string_view url) {
    const UrlParts p = split(url);
    std::string out;
    out.append(url.substr(0, p.userBegin));
    if (p.userEnd > p.userBegin) out += "[redacted]";
    const size_t pathEnd = std::min({p.query, p.fragment, url.size()});
    out.append(url.substr(p.userEnd, pathEnd - p.userEnd));
    if (p.query != std::string_view::npos) {
        const size_t end = std::min(p.fragment, url.size());
        size_t i = p.query + 1;
        out += '?';
        while (i <= end) {
            size_t amp = url.find('&', i);
            if (amp == std::string_view::npos || amp > end) amp = end;
            const std::string_view param = url.substr(i, amp - i);
            const size_t eq = param.find('=');
            out.append(param.substr(0, eq));
            if (eq != std::string_view::npos) out += "=[redacted]";
            if (amp < end) out += '&';
            i = amp + 1;
        }
    }
    // A fragment never reaches the server but may be pasted with secrets too.
    if (p.fragment != std::string_view::npos) out += "#[redacted]";
    return out;
}

std::vector<std::string> urlSecrets(std::string_view url) {
    std::vector<std::string> s;
    const UrlParts p = split(url);
    if (p.userEnd > p.userBegin) {
        const std::string_view info = url.substr(p.userBegin, p.userEnd - p.userBegin);
        s.emplace_back(info);
        const size_t colon = info.find(':');
        if (colon != std::string_view::npos) s.emplace_back(info.substr(colon + 1)), s.emplace_back(info.substr(0, colon));
    }
    if (p.query != std::string_view::npos) {
        const size_t end = std::min(p.fragment, url.size());
        for (size_t i = p.query + 1; i < end;) {
            size_t amp = url.find('&', i);
            if (amp == std::string_view::npos || amp > end) amp = end;
            const std::string_view param = url.substr(i, amp - i);
            const size_t eq = param.find('=');
            if (eq != std::string_view::npos) s.emplace_back(param.substr(eq + 1));
            i = amp + 1;
        }
    }
    if (p.fragment != std::string_view::npos) s.emplace_back(url.substr(p.fragment + 1));
    return s;
}

void scrubSecrets(std::string& text, const std::vector<std::string>& secrets) {
    for (const std::string& key : secrets) {
        if (key.size() < 4) continue;
        for (size_t p = text.find(key); p != std::string::npos; p = text.find(key, p)) text.replace(p, key.size(), "[redacted]");
    }
}

} // namespace crowd::llm
