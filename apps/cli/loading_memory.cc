// The programs' allocator policy, next to main()'s mallopt settings: see command.h.
#include <malloc.h>

#include "apps/cli/process.h"

namespace monolss::apps {

void ReleaseLoadingMemory() { malloc_trim(0); }

}  // namespace monolss::apps
