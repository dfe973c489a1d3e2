#include "app/csv.h"

#include <charconv>
#include <cmath>
#include <istream>

namespace crowd::app {

void appendCsvField(std::string& out, std::string_view field) {
    if (field.find_first_of(",\"\r\n") == std::string_view::npos) {
        out.append(field);
        return;
    }
    out += '"';
    for (char c : field) {
        if (c == '"') out += '"';
        out += c;
    }
    out += '"';
}

void appendFixed(std::string& out, double v, int decimals) {
    // Fixed notation of a double with up to 17 decimals needs at most 309 + 1 + 17 + sign
    // characters; anything larger falls back to nothing less than the whole text.
    char buffer[400];
    const auto r = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::fixed, decimals);
    out.append(buffer, r.ptr);
}

void appendFixed4(std::string& out, float f) {
    const double scaled = double(f) * 10000.0; // exact: 24 + 14 bits fit in 53
    if (!(std::fabs(scaled) < 9e18)) return appendFixed(out, double(f), 4); // inf, nan, huge
    const long long r = (long long)std::nearbyint(scaled); // ties to even, as printf
    // printf keeps the sign of a negative value that rounds to zero ("-0.0000").
    if (std::signbit(f)) out += '-';
    const unsigned long long a = r < 0 ? 0ull - (unsigned long long)r : (unsigned long long)r;
    char digits[24];
    const auto end = std::to_chars(digits, digits + sizeof digits, a).ptr;
    const size_t n = size_t(end - digits);
    if (n <= 4) {
        out += "0.";
        out.append(4 - n, '0');
        out.append(digits, n);
    } else {
        out.append(digits, n - 4);
        out += '.';
        out.append(end - 4, 4);
    }
}

void appendInt(std::string& out, long long v) {
    char buffer[24];
    const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
    out.append(buffer, r.ptr);
}

bool CsvReader::next(std::vector<std::string>& fields) {
    fields.clear();
    std::streambuf& in = *mIn.rdbuf();
    using Traits = std::streambuf::traits_type;
    if (!mError.empty() || Traits::eq_int_type(in.sgetc(), Traits::eof())) return false;
    mRecordLine = mLine;
    auto fail = [&](const char* what) {
        mError = "line " + std::to_string(mRecordLine) + ": " + what;
        return false;
    };
    fields.emplace_back();
    for (;;) {
        std::string& field = fields.back();
        int c = in.sbumpc();
        if (c == '"' && field.empty()) {
            // A quoted field: up to the quote not followed by another one.
            for (;;) {
                c = in.sbumpc();
                if (Traits::eq_int_type(c, Traits::eof())) return fail("a quoted field is not closed");
                if (c == '\n') ++mLine;
                if (c != '"') {
                    field += char(c);
                    continue;
                }
                if (in.sgetc() != '"') break;
                field += char(in.sbumpc());
            }
            c = in.sbumpc();
            if (c != ',' && c != '\n' && c != '\r' && !Traits::eq_int_type(c, Traits::eof()))
                return fail("text after a closing quote (a quote in a field must be doubled)");
        } else {
            while (c != ',' && c != '\n' && c != '\r' && !Traits::eq_int_type(c, Traits::eof())) {
                if (c == '"') return fail("a quote inside an unquoted field");
                field += char(c);
                c = in.sbumpc();
            }
        }
        if (c == ',') {
            fields.emplace_back();
            continue;
        }
        if (c == '\r') {
            if (in.sgetc() != '\n') return fail("a CR that does not end a line");
            in.sbumpc();
        }
        if (c == '\r' || c == '\n') ++mLine;
        return true;
    }
}

} // namespace crowd::app
