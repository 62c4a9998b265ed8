#include "commands.h"

namespace hamilton::cli {

int runDiff(int, char**) { return notYetBuilt("diff"); }

} // namespace hamilton::cli
