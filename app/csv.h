// CSV as RFC 4180 has it, for the run folder's tables: a field that holds a comma, a double
// quote, CR or LF is enclosed in double quotes with its quotes doubled; any other field is
// written as it is, so plain names and numbers read the same to any reader.
#pragma once

#include <string>
#include <string_view>

namespace crowd::app {

/// Appends `field` to `out`, quoted when it needs to be (see above).
void appendCsvField(std::string& out, std::string_view field);

} // namespace crowd::app
