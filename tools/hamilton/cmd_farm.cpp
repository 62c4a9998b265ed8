#include "commands.h"

namespace hamilton::cli {

int runFarm(int, char**) { return notYetBuilt("farm"); }

} // namespace hamilton::cli
