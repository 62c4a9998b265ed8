#include "arguments.h"

#include <iostream>

namespace hamilton::cli {

std::optional<int> parseArguments(CLI::App& app, int argc, char** argv, const std::string& name,
                                  int errorCode, const std::function<void()>& validate)
{
    try {
        app.parse(argc, argv);
        if (validate) validate();
    } catch (const CLI::CallForHelp&) {
        std::cout << app.help();
        return 0;
    } catch (const CLI::ParseError& e) {
        std::cerr << "hamilton: " << name << ": " << e.what() << " (see 'hamilton " << name
                  << " --help')\n";
        return errorCode;
    }
    return std::nullopt;
}

} // namespace hamilton::cli
