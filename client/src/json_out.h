#pragma once
// JSON on stdout: text that is not UTF-8 (a file name, an option's value, a string from the
// wire) is written with U+FFFD in its place instead of making the dump throw, so a command's
// --json answer is always one object.

#include <nlohmann/json.hpp>

namespace fg::cli {

/// The error handler of every dump: `j.dump(-1, ' ', false, kReplaceInvalidUtf8)`.
inline constexpr nlohmann::json::error_handler_t kReplaceInvalidUtf8 = nlohmann::json::error_handler_t::replace;

}  // namespace fg::cli
