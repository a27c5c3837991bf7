// JSON string literals for the outputs still written by hand; reading goes through io/json_io.h.
#pragma once

#include <string>
#include <string_view>

namespace ps {

/// `s` as a JSON string literal, quotes included (control characters and non-ASCII bytes escaped as
/// \u00XX byte by byte, so any file name prints as valid JSON).
std::string json_string(std::string_view s);

}  // namespace ps
