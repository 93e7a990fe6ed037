#include "fg/models/error.h"

#include <cstdio>
#include <cstdlib>

namespace fg::internal {

void DemandFailed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "fluentgrasp: internal error: FG_DEMAND(%s) failed at %s:%d\n", condition,
               file, line);
  std::abort();
}

}  // namespace fg::internal
