#pragma once
/// \file progress.h
/// The progress line of a batch on stderr: frame i of n, the last frame's time and
/// the estimated time left. On a terminal one line is redrawn in place (with the
/// fraction of the current frame); otherwise one line is printed per frame, for logs.

#include <chrono>
#include <ostream>
#include <string>

namespace hamilton {

/// Wall-clock seconds since `start`, on the steady clock.
inline double secondsSince(std::chrono::steady_clock::time_point start)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// "1:05" for 65 s, "1:02:03" for 3723 s, "0:00" for negative or non-finite input.
std::string formatDuration(double seconds);

class Progress {
public:
    /// `total`: frames to do; `interactive`: redraw in place (a terminal).
    Progress(int total, std::ostream& os, bool interactive);

    /// True when stderr is a terminal.
    static bool isStderrTerminal();

    /// A frame starts (`frame`: its number, for the line).
    void beginFrame(int frame);
    /// Within the current frame: `fraction` of it done (0..1). Interactive only.
    void update(double fraction, const char* stage);
    /// The current frame is done after `seconds` (wall clock); `note` ("skipped") is shown.
    void endFrame(double seconds, const std::string& note = {});
    /// Ends the line (interactive mode).
    void finish();

    /// Seconds left at the mean time per finished frame (0 before the first).
    double etaSeconds() const;

private:
    void draw(const std::string& text);

    int mTotal;
    int mDone = 0;
    int mTimed = 0;          ///< frames that were rendered (skipped ones do not count for the ETA)
    double mTimedSeconds = 0;
    int mFrame = 0;
    std::ostream& mOs;
    bool mInteractive;
    bool mLineOpen = false;
};

} // namespace hamilton
