// Reading JSON text with error collection: the syntax pass (line and column, duplicate
// keys), the Reader's typed reads that report each wrong value at its JSON pointer, and the
// messages they write ("did you mean ...?").
#include "sim/scenario/scenario_internal.h"

#include <nlohmann/json.hpp>

#include <charconv>
#include <cmath>
#include <set>

namespace crowd::sim::detail {

// ---------------------------------------------------------------------------------------
// Formatting helpers.

namespace {

std::string escapeToken(std::string_view token) {
    std::string out;
    for (char c : token) {
        if (c == '~')
            out += "~0";
        else if (c == '/')
            out += "~1";
        else
            out += c;
    }
    return out;
}

/// Shortest text that reads back as the same double; plain decimals where they are short.
std::string formatNumber(double v) {
    char buf[64];
    const double a = std::fabs(v);
    const bool fixed = v == 0.0 || (a >= 1e-6 && a < 1e16);
    auto r = fixed ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed)
                   : std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

/// Same for a stored float: 0.1f prints as 0.1, not as its double expansion.
std::string formatFloat(float v) {
    char buf[64];
    const float a = std::fabs(v);
    const bool fixed = v == 0.0f || (a >= 1e-6f && a < 1e16f);
    auto r = fixed ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed)
                   : std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

} // namespace

std::string at(const std::string& pointer, std::string_view key) {
    return pointer + "/" + escapeToken(key);
}

std::string at(const std::string& pointer, size_t index) {
    return pointer + "/" + std::to_string(index);
}

std::string formatVec2(Vec2 v) {
    // append() rather than a chain of operator+: GCC 12 warns falsely (-Wrestrict, bug 105329)
    // on the latter now that the function is not inlined into callers in its own file.
    std::string out = "[";
    out.append(formatFloat(v.x)).append(", ").append(formatFloat(v.y)).append("]");
    return out;
}

std::string formatRect(const Rect& r) {
    return formatVec2(r.min) + ".." + formatVec2(r.max);
}

std::string quote(std::string_view s) {
    return Json(std::string(s)).dump(-1, ' ', false, Json::error_handler_t::replace);
}

std::string describe(const Json& v, bool markFloat) {
    switch (v.type()) {
    case Json::value_t::null:
        return "null";
    case Json::value_t::boolean:
        return v.get<bool>() ? "true" : "false";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
        return v.dump();
    case Json::value_t::number_float: {
        std::string text = formatNumber(v.get<double>());
        if (markFloat && text.find_first_of(".e") == std::string::npos)
            text += ".0";
        return text;
    }
    case Json::value_t::string: {
        std::string s = v.get<std::string>();
        constexpr size_t kMax = 40;
        if (s.size() <= kMax)
            return quote(s);
        size_t cut = kMax;
        while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80)
            --cut; // whole UTF-8 chars
        return quote(s.substr(0, cut) + "...");
    }
    case Json::value_t::array:
        if (v.empty())
            return "an empty array";
        return "an array of " + std::to_string(v.size()) +
               (v.size() == 1 ? " element" : " elements");
    case Json::value_t::object:
        return "an object";
    default:
        return "an unsupported value";
    }
}

size_t editDistance(std::string_view a, std::string_view b) {
    auto lower = [](char c) {
        return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
    };
    const size_t n = a.size(), m = b.size();
    std::vector<std::vector<size_t>> d(n + 1, std::vector<size_t>(m + 1));
    for (size_t i = 0; i <= n; ++i)
        d[i][0] = i;
    for (size_t j = 0; j <= m; ++j)
        d[0][j] = j;
    for (size_t i = 1; i <= n; ++i) {
        for (size_t j = 1; j <= m; ++j) {
            const size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
            d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
            if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) &&
                lower(a[i - 2]) == lower(b[j - 1]))
                d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
        }
    }
    return d[n][m];
}

// ---------------------------------------------------------------------------------------
// Reading with error collection.

bool Limit::contains(double v) const {
    return std::isfinite(v) && (loOpen ? v > lo : v >= lo) && v <= hi;
}

std::string Limit::text() const {
    const bool hasLo = lo > -kInf, hasHi = hi < kInf;
    if (hasLo && hasHi && !loOpen)
        return " in " + formatNumber(lo) + ".." + formatNumber(hi);
    if (hasLo && hasHi)
        return " > " + formatNumber(lo) + " and <= " + formatNumber(hi);
    if (hasLo)
        return (loOpen ? " > " : " >= ") + formatNumber(lo);
    if (hasHi)
        return " <= " + formatNumber(hi);
    return "";
}

bool Reader::object(const Json& v, const std::string& pointer,
                    const std::vector<std::string_view>& allowed) {
    if (!v.is_object()) {
        error(pointer, "expected an object, got " + describe(v));
        return false;
    }
    for (auto it = v.begin(); it != v.end(); ++it) {
        const std::string& key = it.key();
        if (std::find(allowed.begin(), allowed.end(), key) != allowed.end())
            continue;
        if (auto guess = closest(key, allowed))
            error(at(pointer, key), "unknown key; did you mean " + quote(*guess) + "?");
        else
            error(at(pointer, key), "unknown key; allowed keys are " + quotedList(allowed));
    }
    return true;
}

bool Reader::array(const Json& v, const std::string& pointer, std::string_view what) {
    if (v.is_array())
        return true;
    error(pointer, "expected " + std::string(what) + ", got " + describe(v));
    return false;
}

const Json* Reader::find(const Json& obj, std::string_view key) {
    auto it = obj.find(std::string(key));
    return it == obj.end() ? nullptr : &*it;
}

const Json* Reader::require(const Json& obj, const std::string& pointer, std::string_view key) {
    const Json* v = find(obj, key);
    if (!v)
        error(pointer, "missing required key " + quote(key));
    return v;
}

std::optional<int64_t> Reader::integer(const Json& v, const std::string& pointer, int64_t lo,
                                       int64_t hi, std::string_view what) {
    const std::string expected =
        std::string(what) + " in " + std::to_string(lo) + ".." + std::to_string(hi);
    if (v.is_number_unsigned()) {
        const uint64_t u = v.get<uint64_t>();
        // hi >= 0 for every caller; an unsigned value is >= 0 >= lo when lo <= 0.
        if (u <= static_cast<uint64_t>(hi) && (lo <= 0 || u >= static_cast<uint64_t>(lo)))
            return static_cast<int64_t>(u);
    } else if (v.is_number_integer()) {
        const int64_t i = v.get<int64_t>();
        if (i >= lo && i <= hi)
            return i;
    }
    error(pointer, "expected " + expected + ", got " + describe(v, true));
    return std::nullopt;
}

std::optional<double> Reader::number(const Json& v, const std::string& pointer, Limit limit) {
    if (v.is_number()) {
        const double d = v.get<double>();
        if (limit.contains(d))
            return d;
    }
    error(pointer, "expected a number" + limit.text() + ", got " + describe(v));
    return std::nullopt;
}

std::optional<std::string> Reader::string(const Json& v, const std::string& pointer,
                                          bool nonEmpty) {
    if (v.is_string() && !(nonEmpty && v.get_ref<const std::string&>().empty()))
        return v.get<std::string>();
    error(pointer, std::string(nonEmpty ? "expected a non-empty string" : "expected a string") +
                       ", got " + describe(v));
    return std::nullopt;
}

std::optional<bool> Reader::boolean(const Json& v, const std::string& pointer) {
    if (v.is_boolean())
        return v.get<bool>();
    error(pointer, "expected true or false, got " + describe(v));
    return std::nullopt;
}

std::optional<Vec2> Reader::vec2(const Json& v, const std::string& pointer, Limit limit) {
    if (!v.is_array() || v.size() != 2) {
        error(pointer, "expected [x, y], an array of 2 numbers, got " + describe(v));
        return std::nullopt;
    }
    auto x = number(v[0], at(pointer, 0), limit);
    auto y = number(v[1], at(pointer, 1), limit);
    if (!x || !y)
        return std::nullopt;
    return Vec2{static_cast<float>(*x), static_cast<float>(*y)};
}

std::optional<Rect> Reader::rect(const Json& v, const std::string& pointer) {
    if (!object(v, pointer, {"min", "max"}))
        return std::nullopt;
    const Json* jmin = require(v, pointer, "min");
    const Json* jmax = require(v, pointer, "max");
    std::optional<Vec2> lo, hi;
    if (jmin)
        lo = vec2(*jmin, at(pointer, "min"));
    if (jmax)
        hi = vec2(*jmax, at(pointer, "max"));
    if (!lo || !hi)
        return std::nullopt;
    // Compared as stored (float), so a file we write reads back the same.
    if (!(hi->x > lo->x && hi->y > lo->y)) {
        error(pointer, "expected max > min on both axes, got min " + formatVec2(*lo) +
                           ", max " + formatVec2(*hi));
        return std::nullopt;
    }
    return Rect{*lo, *hi};
}

void Reader::intField(const Json& obj, const std::string& pointer, std::string_view key, int64_t lo,
                      int64_t hi, int& out) {
    if (const Json* v = find(obj, key))
        if (auto r = integer(*v, at(pointer, key), lo, hi))
            out = static_cast<int>(*r);
}

void Reader::floatField(const Json& obj, const std::string& pointer, std::string_view key,
                        Limit limit, float& out) {
    if (const Json* v = find(obj, key))
        if (auto r = number(*v, at(pointer, key), limit))
            out = static_cast<float>(*r);
}

void Reader::boolField(const Json& obj, const std::string& pointer, std::string_view key,
                       bool& out) {
    if (const Json* v = find(obj, key))
        if (auto r = boolean(*v, at(pointer, key)))
            out = *r;
}

void Reader::stringField(const Json& obj, const std::string& pointer, std::string_view key,
                         std::string& out) {
    if (const Json* v = find(obj, key))
        if (auto r = string(*v, at(pointer, key)))
            out = std::move(*r);
}

// ---------------------------------------------------------------------------------------
// Parsing JSON text.

namespace {

std::pair<size_t, size_t> lineColumn(const std::string& text, size_t offset) {
    offset = std::min(offset, text.size());
    size_t line = 1, column = 1;
    for (size_t i = 0; i < offset; ++i) {
        if (text[i] == '\n') {
            ++line;
            column = 1;
        } else if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) { // count UTF-8 characters
            ++column;
        }
    }
    return {line, column};
}

/// First pass over the text: syntax errors with line and column, and duplicate keys (which
/// the DOM parser would silently merge). SAX, because nlohmann's callback parser is slow on
/// large arrays.
class SyntaxChecker {
  public:
    SyntaxChecker(const std::string& text, Reader& rd) : mText(text), mRd(rd) {}

    bool null() { return element(); }
    bool boolean(bool) { return element(); }
    bool number_integer(Json::number_integer_t) { return element(); }
    bool number_unsigned(Json::number_unsigned_t) { return element(); }
    bool number_float(Json::number_float_t, const std::string&) { return element(); }
    bool string(std::string&) { return element(); }
    bool binary(Json::binary_t&) { return element(); }
    bool start_object(std::size_t) { return open(false); }
    bool start_array(std::size_t) { return open(true); }
    bool end_object() { return close(); }
    bool end_array() { return close(); }
    bool key(std::string& key) {
        Frame& f = mStack.back();
        f.token = escapeToken(key);
        if (!f.keys.insert(key).second)
            mRd.error(pointer(), "duplicate key; each key may appear only once in an object");
        return true;
    }
    bool parse_error(std::size_t position, const std::string&,
                     const nlohmann::detail::exception& e) {
        // what() is "[json.exception.parse_error.101] parse error at line 1, column 2: syntax error
        // while parsing value - <detail>" or "[json.exception.out_of_range.406] <detail>"; keep
        // the detail and compute the position ourselves. position counts the characters read.
        std::string detail = e.what();
        if (auto c = detail.find(" - "); c != std::string::npos)
            detail = detail.substr(c + 3);
        else if (auto d = detail.find("] "); d != std::string::npos)
            detail = detail.substr(d + 2);
        auto [line, column] = lineColumn(mText, position > 0 ? position - 1 : 0);
        mRd.error("", std::string(e.id == 406 ? "invalid number" : "syntax error") + " at line " +
                          std::to_string(line) + ", column " + std::to_string(column) + ": " +
                          detail);
        return false;
    }

  private:
    struct Frame {
        bool isArray = false;
        size_t next = 0;
        std::string token;
        std::set<std::string> keys;
    };

    bool element() {
        if (!mStack.empty() && mStack.back().isArray)
            mStack.back().token = std::to_string(mStack.back().next++);
        return true;
    }
    bool open(bool isArray) {
        element();
        mStack.push_back({isArray, 0, {}, {}});
        return true;
    }
    bool close() {
        mStack.pop_back();
        return true;
    }
    std::string pointer() const {
        std::string p;
        for (const Frame& f : mStack)
            p += "/" + f.token;
        return p;
    }

    const std::string& mText;
    Reader& mRd;
    std::vector<Frame> mStack;
};

} // namespace

std::optional<Json> parseJson(const std::string& text, Reader& rd) {
    SyntaxChecker checker(text, rd);
    if (!Json::sax_parse(text, &checker, Json::input_format_t::json, true, false))
        return std::nullopt;
    try {
        return Json::parse(text);
    } catch (const Json::exception& e) {
        rd.error("",
                 std::string("invalid JSON: ") + e.what()); // the SAX pass should have caught it
        return std::nullopt;
    }
}

} // namespace crowd::sim::detail
