#include "commands.h"

namespace hamilton::cli {

int runCheck(int, char**) { return notYetBuilt("check"); }

} // namespace hamilton::cli
