#pragma once
// JSON on stdout: text that is not UTF-8 (a file name, an option's value, a string from the
// wire) is written with U+FFFD in its place instead of making the dump throw, so a command's
// --json answer is always one object.

#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

namespace fg::cli {

/// The error handler of every dump: `j.dump(-1, ' ', false, kReplaceInvalidUtf8)`.
inline constexpr nlohmann::json::error_handler_t kReplaceInvalidUtf8 = nlohmann::json::error_handler_t::replace;

/// A command's failure without more to say: with --json its one object {status, message} on
/// stdout, else "`who`: message" on stderr.
inline void PrintFailure(bool json, const std::string& status, const std::string& message, const std::string& who) {
  if (json) {
    std::cout << nlohmann::json{{"status", status}, {"message", message}}.dump(-1, ' ', false, kReplaceInvalidUtf8)
              << "\n";
  } else {
    std::cerr << who << ": " << message << "\n";
  }
}

}  // namespace fg::cli
