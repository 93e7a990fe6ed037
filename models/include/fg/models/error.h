#pragma once
/// @file
/// The project's first two error channels (STYLE.md "Errors"):
///  - FG_DEMAND(cond): a broken invariant, i.e. a bug. Aborts with the condition text.
///  - FG_THROW_UNLESS(cond, msg...): bad input from a caller, a file or the wire. Throws
///    fg::InputError whose message names the value and the limit.
/// Expected outcomes (no IK solution, timeout, ...) are statuses in results, not exceptions.

#include <sstream>
#include <stdexcept>
#include <string>

namespace fg {

/// Thrown for bad input: a malformed file, an out-of-range option, a mismatched vector size.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

/// Why `path` cannot be read as an input file, or "" if it can: "it does not exist", "it is a
/// directory", "it is not a regular file (a FIFO, socket or device)" (a FIFO blocks its
/// reader, a device may never end), or "it cannot be opened". Symbolic links are followed.
std::string UnreadableFileReason(const std::string& path);

namespace internal {
[[noreturn]] void DemandFailed(const char* condition, const char* file, int line);

template <typename... Args>
std::string Concat(const Args&... args) {
  std::ostringstream out;
  (out << ... << args);
  return out.str();
}
}  // namespace internal

}  // namespace fg

#define FG_DEMAND(condition)                                          \
  do {                                                                \
    if (!(condition)) {                                               \
      ::fg::internal::DemandFailed(#condition, __FILE__, __LINE__);   \
    }                                                                 \
  } while (false)

#define FG_THROW_UNLESS(condition, ...)                                   \
  do {                                                                    \
    if (!(condition)) {                                                   \
      throw ::fg::InputError(::fg::internal::Concat(__VA_ARGS__));        \
    }                                                                     \
  } while (false)
