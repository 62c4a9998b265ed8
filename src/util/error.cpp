#include "util/error.h"

#include "util/printable.h"

namespace hamilton {

std::string SourceLocation::str() const
{
    if (line <= 0) return printable(file);
    return printable(file) + ":" + std::to_string(line) + ":" + std::to_string(column);
}

namespace {
std::string withLocation(const SourceLocation& where, const std::string& message)
{
    return where.isKnown() ? where.str() + ": " + message : message;
}
} // namespace

SceneError::SceneError(SourceLocation where, const std::string& message)
    : Error(withLocation(where, message)), mWhere(std::move(where)), mMessage(message)
{
}

} // namespace hamilton
