// CSV as RFC 4180 has it, for the run folder's tables: a field that holds a comma, a double
// quote, CR or LF is enclosed in double quotes with its quotes doubled; any other field is
// written as it is, so plain names and numbers read the same to any reader.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

namespace crowd::app {

/// Appends `field` to `out`, quoted when it needs to be (see above).
void appendCsvField(std::string& out, std::string_view field);

/// Appends `v` with exactly `decimals` digits after the point, as printf's "%.Nf" writes it
/// (correctly rounded, "-0.0000" for a small negative), but several times faster: the run
/// folder's tables write a few hundred numbers a frame on the sim thread. [decimals: 0-17]
void appendFixed(std::string& out, double v, int decimals);
/// Appends a float with exactly 4 decimals, the same text as appendFixed(out, f, 4) (and
/// printf's "%.4f"), in integer arithmetic: a float times 10^4 is exact in a double, so
/// rounding it half to even is rounding the exact value as printf does. The trajectories'
/// four numbers per agent and frame go through this. [|f| < 9e14]
void appendFixed4(std::string& out, float f);
/// Appends `v` in decimal, as printf's "%lld".
void appendInt(std::string& out, long long v);

/// Reads RFC 4180 records one by one. Records end with LF or CRLF (the last may end the
/// input instead); a quoted field may hold commas, doubled quotes and line breaks.
class CsvReader {
public:
    explicit CsvReader(std::istream& in) : mIn(in) {}
    /// The next record's fields; false at the end of the input or on a malformed record
    /// (error() then says what and where).
    bool next(std::vector<std::string>& fields);
    /// What was wrong with the input, with the line its record starts on; empty at a clean end.
    const std::string& error() const { return mError; }
    /// Line on which the record last returned started (1-based).
    int64_t recordLine() const { return mRecordLine; }

private:
    std::istream& mIn;
    int64_t mLine = 1, mRecordLine = 0;
    std::string mError;
};

} // namespace crowd::app
