#include "util/progress.h"

#include <cmath>
#include <cstdio>
#include <unistd.h>

namespace hamilton {

std::string formatDuration(double seconds)
{
    if (!(seconds >= 0) || !std::isfinite(seconds)) seconds = 0;
    const long long total = static_cast<long long>(std::llround(seconds));
    const long long h = total / 3600, m = (total / 60) % 60, s = total % 60;
    char buffer[48];
    if (h > 0) std::snprintf(buffer, sizeof buffer, "%lld:%02lld:%02lld", h, m, s);
    else std::snprintf(buffer, sizeof buffer, "%lld:%02lld", m, s);
    return buffer;
}

Progress::Progress(int total, std::ostream& os, bool interactive) : mTotal(total), mOs(os), mInteractive(interactive)
{
}

bool Progress::isStderrTerminal() { return ::isatty(STDERR_FILENO) == 1; }

double Progress::etaSeconds() const
{
    if (mTimed == 0) return 0;
    return mTimedSeconds / mTimed * (mTotal - mDone);
}

void Progress::draw(const std::string& text)
{
    if (mInteractive) {
        mOs << "\r" << text << "\x1b[K" << std::flush;
        mLineOpen = true;
    } else {
        mOs << text << "\n" << std::flush;
    }
}

void Progress::beginFrame(int frame)
{
    mFrame = frame;
    if (mInteractive) update(0, "start");
}

void Progress::update(double fraction, const char* stage)
{
    if (!mInteractive) return;
    char buffer[160];
    std::snprintf(buffer, sizeof buffer, "frame %d (%d of %d) %s %3.0f%%  ETA %s", mFrame, mDone + 1, mTotal, stage,
                  100.0 * fraction, formatDuration(etaSeconds()).c_str());
    draw(buffer);
}

void Progress::endFrame(double seconds, const std::string& note)
{
    ++mDone;
    if (note.empty()) {
        ++mTimed;
        mTimedSeconds += seconds;
    }
    char buffer[200];
    if (note.empty())
        std::snprintf(buffer, sizeof buffer, "frame %d (%d of %d) %.2f s  ETA %s", mFrame, mDone, mTotal, seconds,
                      formatDuration(etaSeconds()).c_str());
    else
        std::snprintf(buffer, sizeof buffer, "frame %d (%d of %d) %s", mFrame, mDone, mTotal, note.c_str());
    draw(buffer);
}

void Progress::finish()
{
    if (mInteractive && mLineOpen) mOs << "\n" << std::flush;
    mLineOpen = false;
}

} // namespace hamilton
