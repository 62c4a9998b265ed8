#include "commands.h"

namespace hamilton::cli {

int runRender(int, char**) { return notYetBuilt("render"); }

} // namespace hamilton::cli
