#include "arguments.h"

#include "core/scene.h"
#include "util/error.h"
#include "util/frames.h"
#include "util/printable.h"
#include "util/spelling.h"

#include <cctype>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <iostream>
#include <sys/stat.h>
#include <unistd.h>

namespace hamilton::cli {

namespace {

/// `app` and the subcommands given on its command line, outermost first.
std::vector<CLI::App*> parsedApps(CLI::App& app)
{
    std::vector<CLI::App*> apps = {&app};
    for (size_t i = 0; i < apps.size(); ++i)
        for (CLI::App* sub : apps[i]->get_subcommands()) apps.push_back(sub);
    return apps;
}

/// The long option names of `app` with their dashes ("--frames").
std::vector<std::string> optionNames(const CLI::App& app)
{
    std::vector<std::string> names;
    for (const CLI::Option* o : app.get_options())
        for (const std::string& n : o->get_lnames()) names.push_back("--" + n);
    return names;
}

std::vector<std::string> subcommandNames(const CLI::App& app)
{
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
        names.push_back(sub->get_name());
    return names;
}

/// "--name" or "-n…" followed by a letter: an option, not a negative number.
bool looksLikeOption(const std::string& arg)
{
    if (arg.size() >= 3 && arg[0] == '-' && arg[1] == '-') return std::isalpha((unsigned char)arg[2]);
    return arg.size() >= 2 && arg[0] == '-' && std::isalpha((unsigned char)arg[1]);
}

/// The unknown-argument message of the first app (innermost subcommand last)
/// with one, or "".
std::string unknownArgument(CLI::App& app)
{
    for (CLI::App* a : parsedApps(app)) {
        const bool subcommandMissing = a->get_require_subcommand_min() > 0 && a->get_subcommands().empty();
        const std::string message = unknownArgumentMessage(
            a->remaining(), optionNames(*a), subcommandMissing ? subcommandNames(*a) : std::vector<std::string>{});
        if (!message.empty()) return message;
    }
    return "";
}

void checkScenes(CLI::App& app)
{
    for (CLI::App* a : parsedApps(app)) {
        const CLI::Option* scene = a->get_option_no_throw("SCENE");
        if (scene && scene->count() > 0)
            for (const std::string& path : scene->results()) checkSceneReadable(path);
    }
}

} // namespace

std::string unknownArgumentMessage(const std::vector<std::string>& remaining,
                                   const std::vector<std::string>& options,
                                   const std::vector<std::string>& subcommands)
{
    for (const std::string& arg : remaining) {
        if (looksLikeOption(arg)) {
            const std::string option = arg.substr(0, arg.find('='));
            // Compare without the dashes, so that they do not count towards the length.
            std::vector<std::string> bare;
            for (const std::string& o : options) bare.push_back(o.substr(o.find_first_not_of('-')));
            const std::string hint = nearestName(option.substr(option.find_first_not_of('-')), bare);
            return "unknown option '" + option + "'" + (hint.empty() ? "" : "; did you mean '--" + hint + "'?");
        }
        if (!subcommands.empty()) {
            const std::string hint = nearestName(arg, subcommands);
            return "unknown subcommand '" + arg + "'" + (hint.empty() ? "" : "; did you mean '" + hint + "'?");
        }
    }
    return "";
}

void checkSceneReadable(const std::string& path)
{
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    int error = fd < 0 ? errno : 0;
    if (fd >= 0) {
        struct stat st {};
        if (::fstat(fd, &st) != 0) error = errno;
        else if (S_ISDIR(st.st_mode)) error = EISDIR;
        ::close(fd);
    }
    if (error != 0) throw IoError("cannot read scene " + quotedName(path) + ": " + std::strerror(error));
}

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
        // A misspelled option also leaves a required one unset: report the cause.
        const std::string unknown = unknownArgument(app);
        std::cerr << "hamilton: " << name << ": " << (unknown.empty() ? std::string(e.what()) : unknown)
                  << " (see 'hamilton " << name << " --help')\n";
        return errorCode;
    }
    checkScenes(app);
    return std::nullopt;
}

std::string framesOutsideRangeWarning(const Scene& scene, const std::string& list, const std::vector<int>& frames)
{
    const Animation& animation = scene.animation;
    if (!animation.isAnimated) return "";
    size_t outside = 0;
    for (int f : frames) outside += f < animation.firstFrame || f > animation.lastFrame;
    if (outside == 0) return "";
    const std::string range = std::to_string(animation.firstFrame) + "-" + std::to_string(animation.lastFrame);
    return "warning: --frames " + list + ": " + std::to_string(outside) + " of " + std::to_string(frames.size()) +
           (frames.size() == 1 ? " frame" : " frames") + " outside the scene's animation range " + range +
           " (its tracks hold their end values there)";
}

std::vector<int> framesToRender(const Scene& scene, const std::string& frameList)
{
    if (frameList.empty()) return defaultFrames(scene);
    std::vector<int> frames = parseFrameList(frameList);
    const std::string warning = framesOutsideRangeWarning(scene, frameList, frames);
    if (!warning.empty()) std::cerr << "hamilton: " << warning << "\n";
    return frames;
}

std::string shellQuote(const std::string& s)
{
    if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=:,+@%") ==
                          std::string::npos)
        return s;
    if (printable(s) != s) {
        // Control characters: bash's $'...' words, so that the printed command stays
        // one line with nothing raw for the terminal, and still runs as it was given.
        std::string out = "$'";
        for (char c : s)
            out += c == '\'' ? std::string("\\'") : c == '\\' ? std::string("\\\\") : printable(std::string(1, c));
        return out + "'";
    }
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

std::string commandLine(int argc, char** argv)
{
    std::string command = "hamilton";
    for (int i = 0; i < argc; ++i) command += " " + shellQuote(argv[i]);
    return command;
}

std::string resumeCommand(int argc, char** argv)
{
    for (int i = 0; i < argc; ++i)
        if (std::string(argv[i]) == "--resume") return commandLine(argc, argv);
    return commandLine(argc, argv) + " --resume";
}

} // namespace hamilton::cli
