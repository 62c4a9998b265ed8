#include "util/process.h"

#include "util/error.h"
#include "util/interrupt.h"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace hamilton {

namespace {

// The children runProgram is waiting for, in slots a signal handler may read
// (0: free), as util/atomic_file.cpp keeps its live temporaries.
constexpr int kMaxChildren = 16;
std::atomic<pid_t> gChildren[kMaxChildren];
static_assert(std::atomic<pid_t>::is_always_lock_free, "a signal handler may only touch lock-free atomics");

/// Registers `pid` while it lives (a slot is not needed for correctness, only for
/// stopAllChildren: when all are taken, the child goes unregistered).
class RegisteredChild {
public:
    explicit RegisteredChild(pid_t pid)
    {
        for (auto& slot : gChildren) {
            pid_t expected = 0;
            if (slot.compare_exchange_strong(expected, pid)) {
                mSlot = &slot;
                return;
            }
        }
    }
    ~RegisteredChild()
    {
        if (mSlot) mSlot->store(0);
    }
    RegisteredChild(const RegisteredChild&) = delete;
    RegisteredChild& operator=(const RegisteredChild&) = delete;

private:
    std::atomic<pid_t>* mSlot = nullptr;
};

/// Waits for `pid` and returns its waitpid status.
int waitFor(pid_t pid)
{
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    return status;
}

/// Stops `pid`: SIGTERM, then SIGKILL when it has not ended 2 s later; waits for it.
void stopChild(pid_t pid)
{
    ::kill(pid, SIGTERM);
    int status = 0;
    for (int i = 0; i < 200; ++i) {
        if (waitpid(pid, &status, WNOHANG) == pid) return;
        ::usleep(10000);
    }
    ::kill(pid, SIGKILL);
    waitFor(pid);
}

/// runProgram, and runStoppableProgram with an interrupter.
ProgramResult run(const std::vector<std::string>& args, const Interrupter* interrupter)
{
    if (args.empty()) throw ValueError("runProgram: no program to run");
    int outPipe[2], errPipe[2];
    if (pipe(outPipe) != 0) throw IoError(std::string("pipe: ") + std::strerror(errno));
    if (pipe(errPipe) != 0) {
        const int error = errno;
        close(outPipe[0]);
        close(outPipe[1]);
        throw IoError(std::string("pipe: ") + std::strerror(error));
    }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_adddup2(&actions, outPipe[1], 1);
    posix_spawn_file_actions_adddup2(&actions, errPipe[1], 2);
    for (int fd : {outPipe[0], outPipe[1], errPipe[0], errPipe[1]}) posix_spawn_file_actions_addclose(&actions, fd);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    pid_t pid = 0;
    const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(outPipe[1]);
    close(errPipe[1]);
    if (rc != 0) {
        close(outPipe[0]);
        close(errPipe[0]);
        throw IoError("cannot run " + args[0] + ": " + std::strerror(rc));
    }
    const RegisteredChild registered(pid);
    // Read both pipes until both close, so that neither fills and blocks the child;
    // between reads (and at least every 50 ms) ask the interrupter.
    ProgramResult result;
    pollfd fds[2] = {{outPipe[0], POLLIN, 0}, {errPipe[0], POLLIN, 0}};
    std::string* sinks[2] = {&result.out, &result.err};
    const auto closePipes = [&fds] {
        for (pollfd& p : fds)
            if (p.fd >= 0) close(p.fd);
    };
    int open = 2;
    while (open > 0) {
        if (interrupter && interrupter->wasInterrupted()) {
            stopChild(pid);
            closePipes();
            throw Interrupted(interrupter->signal());
        }
        if (poll(fds, 2, interrupter ? 50 : -1) < 0) {
            if (errno == EINTR) continue;
            break;
        }
        for (int i = 0; i < 2; ++i) {
            if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
            char buffer[4096];
            const ssize_t n = read(fds[i].fd, buffer, sizeof buffer);
            if (n > 0) {
                sinks[i]->append(buffer, std::size_t(n));
            } else if (n == 0 || errno != EINTR) {
                close(fds[i].fd);
                fds[i].fd = -1;
                --open;
            }
        }
    }
    closePipes();
    // A child may close its streams before it ends: the wait is asked too.
    int status = 0;
    if (interrupter) {
        for (;;) {
            const pid_t done = waitpid(pid, &status, WNOHANG);
            if (done == pid || (done < 0 && errno != EINTR)) break;
            if (interrupter->wasInterrupted()) {
                stopChild(pid);
                throw Interrupted(interrupter->signal());
            }
            ::usleep(10000);
        }
    } else {
        status = waitFor(pid);
    }
    checkInterrupt(interrupter);
    result.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return result;
}

} // namespace

ProgramResult runProgram(const std::vector<std::string>& args) { return run(args, nullptr); }

ProgramResult runStoppableProgram(const std::vector<std::string>& args, const Interrupter& interrupter)
{
    return run(args, &interrupter);
}

void stopAllChildren() noexcept
{
    for (auto& slot : gChildren)
        if (const pid_t pid = slot.load(); pid > 0) ::kill(pid, SIGKILL);
}

std::string selfExecutable()
{
    std::error_code ec;
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) throw IoError("cannot find the running executable (/proc/self/exe): " + ec.message());
    return self.string();
}

std::string commandExecutable()
{
    const std::filesystem::path self = selfExecutable();
    if (self.filename() != "hamilton-engine") return self.string();
    const std::filesystem::path front = self.parent_path() / "hamilton";
    return ::access(front.c_str(), X_OK) == 0 ? front.string() : self.string();
}

void keepUntilExit(std::shared_ptr<const void> memory)
{
    // Never destroyed: neither the list nor what it holds is freed at exit.
    static std::mutex* const mutex = new std::mutex;
    static auto* const kept = new std::vector<std::shared_ptr<const void>>;
    const std::lock_guard<std::mutex> lock(*mutex);
    kept->push_back(std::move(memory));
}

} // namespace hamilton
