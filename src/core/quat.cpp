/// \file quat.cpp
/// The cold error paths of quat.h, kept out of line so the inline algebra stays small.

#include "core/quat.h"

#include "util/error.h"

#include <sstream>

namespace hamilton::detail {

void throwZeroQuat(const char* op)
{
    throw ValueError(std::string(op) + ": zero quaternion");
}

template <typename T>
void throwNonFiniteQuat(const char* op, const Quat<T>& q)
{
    std::ostringstream os;
    os << op << ": non-finite quaternion " << q;
    throw ValueError(os.str());
}

template <typename T>
void throwOverflowQuat(const char* op, const Quat<T>& q)
{
    std::ostringstream os;
    os << op << ": result overflows for " << q;
    throw ValueError(os.str());
}

template <typename T>
void throwBadPow(T p)
{
    std::ostringstream os;
    if (std::isfinite(p)) {
        os << "quatPow: zero quaternion to the power " << p;
    } else {
        os << "quatPow: non-finite power " << p;
    }
    throw ValueError(os.str());
}

template void throwNonFiniteQuat<float>(const char*, const Quat<float>&);
template void throwNonFiniteQuat<double>(const char*, const Quat<double>&);
template void throwOverflowQuat<float>(const char*, const Quat<float>&);
template void throwOverflowQuat<double>(const char*, const Quat<double>&);
template void throwBadPow<float>(float);
template void throwBadPow<double>(double);

} // namespace hamilton::detail
