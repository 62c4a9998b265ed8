#pragma once
/// \file error.h
/// The few typed exceptions of Hamilton. Every tool's `main` catches them and
/// prints `hamilton: message` (with `file:line:col: ` in front when a location is
/// known) to stderr and exits non-zero.

#include <stdexcept>
#include <string>

namespace hamilton {

/// A position in a text file (1-based line and column; 0 when unknown).
struct SourceLocation {
    std::string file;
    int line = 0;
    int column = 0;

    bool isKnown() const { return !file.empty(); }
    /// "file:line:col" (or "file" when line is unknown).
    std::string str() const;
};

/// Base of Hamilton's exceptions.
class Error : public std::runtime_error {
public:
    explicit Error(const std::string& message) : std::runtime_error(message) {}
};

/// An invalid value: out of range, non-finite, degenerate (zero axis, zero quaternion...).
class ValueError : public Error {
public:
    explicit ValueError(const std::string& message) : Error(message) {}
};

/// A problem in a scene file or command line override, with its location.
class SceneError : public Error {
public:
    SceneError(SourceLocation where, const std::string& message);
    const SourceLocation& where() const { return mWhere; }
    /// The message without the location prefix.
    const std::string& message() const { return mMessage; }

private:
    SourceLocation mWhere;
    std::string mMessage;
};

/// A file could not be read or written.
class IoError : public Error {
public:
    explicit IoError(const std::string& message) : Error(message) {}
};

/// The requested work would exceed a resource limit (memory guard).
class ResourceError : public Error {
public:
    explicit ResourceError(const std::string& message) : Error(message) {}
};

} // namespace hamilton
