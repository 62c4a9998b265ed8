#include "commands.h"

namespace hamilton::cli {

int runVolume(int, char**) { return notYetBuilt("volume"); }

} // namespace hamilton::cli
