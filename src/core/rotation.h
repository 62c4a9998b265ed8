#pragma once
/// \file rotation.h
/// Rotations as quaternions, 3×3 and 4×4 matrices, axis–angle and Euler angles.
///
/// Conventions (docs/DESIGN.md §3.2): a unit quaternion q rotates v to q v q*; matrices act
/// on column vectors, v' = M v, stored row-major (m[row][col]); angles are radians.
/// Axis–angle (θ about unit u) is q = cos(θ/2) + sin(θ/2) u.
///
/// Euler angles always name their axis order and whether the axes are intrinsic
/// (each rotation about the axes as already rotated: "xyz" = x, then the new y, then
/// the newer z, q = qx(a0) qy(a1) qz(a2)) or extrinsic (about the fixed world axes:
/// "xyz" = world x, then world y, then world z, q = qz(a2) qy(a1) qx(a0)). Angle k
/// always belongs to the k-th named axis. Intrinsic "xyz" (a, b, c) equals extrinsic
/// "zyx" (c, b, a).
///
/// Bad input throws hamilton::ValueError with these exact messages:
///     "quatFromAxisAngle: zero axis"
///     "quatFromAxisAngle: non-finite axis V"          V as Vec3's operator<< prints it
///     "quatFromAxisAngle: non-finite angle A"
///     "quatFromEuler: non-finite angles V"
///     "quatFromMatrix: non-finite matrix"
///     "quatFromMatrix: not a rotation matrix (|MᵀM − I| = E, det = D)"  (E > tolerance or D <= 0)
///     "OP: zero quaternion", "OP: non-finite quaternion Q"   for OP toMatrix3, toMatrix4,
///                                     toAxisAngle, toEuler, angleBetween (see quat.h)
///     "unknown Euler order 'S' (expected one of xyz, xzy, yxz, yzx, zxy, zyx, xyx, xzx,
///      yxy, yzy, zxz, zyz)"          (one line)
///     "unknown Euler frame 'S' (expected intrinsic or extrinsic)"

#include "core/quat.h"
#include "core/vec3.h"

#include <array>
#include <ostream>
#include <string>
#include <string_view>

namespace hamilton {

/// A 3×3 matrix acting on column vectors, row-major storage.
template <typename T>
struct Mat3 {
    T m[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

    /// The identity matrix.
    static constexpr Mat3 identity() { return {}; }
    /// Entry (row, col).
    constexpr T operator()(int row, int col) const { return m[row][col]; }
    /// Mutable entry (row, col).
    constexpr T& operator()(int row, int col) { return m[row][col]; }

    /// The matrix–vector product M v.
    constexpr Vec3<T> operator*(const Vec3<T>& v) const
    {
        return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
                m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
                m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
    }
    /// The matrix product (this) b: apply b first, then this.
    constexpr Mat3 operator*(const Mat3& b) const
    {
        Mat3 r;
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) {
                r.m[i][j] = m[i][0] * b.m[0][j] + m[i][1] * b.m[1][j] + m[i][2] * b.m[2][j];
            }
        }
        return r;
    }
    /// The transpose (the inverse of a rotation matrix).
    constexpr Mat3 transposed() const
    {
        Mat3 r;
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) r.m[i][j] = m[j][i];
        }
        return r;
    }
    /// The determinant (+1 for a rotation).
    constexpr T determinant() const
    {
        return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
               m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
               m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    }
    /// Exact entry-wise equality.
    constexpr bool operator==(const Mat3& b) const
    {
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) {
                if (m[i][j] != b.m[i][j]) return false;
            }
        }
        return true;
    }
};

/// A 4×4 homogeneous matrix acting on column vectors (translation in the last
/// column), row-major storage.
template <typename T>
struct Mat4 {
    T m[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};

    /// The identity matrix.
    static constexpr Mat4 identity() { return {}; }
    /// Entry (row, col).
    constexpr T operator()(int row, int col) const { return m[row][col]; }
    /// Mutable entry (row, col).
    constexpr T& operator()(int row, int col) { return m[row][col]; }
    /// Transforms a point (w = 1) and divides by the resulting w.
    constexpr Vec3<T> transformPoint(const Vec3<T>& p) const
    {
        const T x = m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3];
        const T y = m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3];
        const T z = m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3];
        const T w = m[3][0] * p.x + m[3][1] * p.y + m[3][2] * p.z + m[3][3];
        return {x / w, y / w, z / w};
    }
};

/// Prints "[[a, b, c], [d, e, f], [g, h, i]]" (rows).
template <typename T>
std::ostream& operator<<(std::ostream& os, const Mat3<T>& m);
/// Prints the four rows like Mat3.
template <typename T>
std::ostream& operator<<(std::ostream& os, const Mat4<T>& m);

using Mat3f = Mat3<float>;
using Mat3d = Mat3<double>;
using Mat4f = Mat4<float>;
using Mat4d = Mat4<double>;

/// Degrees to radians.
template <typename T>
constexpr T radians(T degrees) { return degrees * (detail::pi<T>() / T(180)); }
/// Radians to degrees.
template <typename T>
constexpr T degrees(T radians) { return radians * (T(180) / detail::pi<T>()); }

// ---------------------------------------------------------------------------------
// Quaternion <-> matrix

/// The rotation matrix of q / |q| (any non-zero q): v' = M v equals rotate(q/|q|, v).
/// Throws ValueError ("toMatrix3: zero quaternion", "toMatrix3: non-finite quaternion Q").
template <typename T>
Mat3<T> toMatrix3(const Quat<T>& q);

/// The 4×4 homogeneous form of toMatrix3 (no translation). Throws as toMatrix3 with OP
/// "toMatrix4".
template <typename T>
Mat4<T> toMatrix4(const Quat<T>& q);

/// The unit quaternion of a rotation matrix, with w >= 0, by Shepperd's method (1978):
/// it takes the square root of the largest of 1 + trace and 1 + 2 m_ii − trace, so it
/// is accurate at every rotation angle (no division by a small number). Throws
/// ValueError unless M is finite, |MᵀM − I| (max entry) <= tolerance and det M > 0.
/// The default tolerance is 1e-3 for float, 1e-6 for double.
template <typename T>
Quat<T> quatFromMatrix(const Mat3<T>& m, T tolerance = T(sizeof(T) == 4 ? 1e-3 : 1e-6));

// ---------------------------------------------------------------------------------
// Axis–angle

/// A rotation by `angle` radians about the unit vector `axis` (right-hand rule).
template <typename T>
struct AxisAngle {
    Vec3<T> axis{1, 0, 0};
    T angle = 0;
};

/// Prints "AxisAngle([x, y, z], angle)".
template <typename T>
std::ostream& operator<<(std::ostream& os, const AxisAngle<T>& a);

/// cos(θ/2) + sin(θ/2) axis/|axis|: the rotation by θ radians about `axis` (normalised
/// here). Throws ValueError for a zero or non-finite axis or a non-finite angle.
template <typename T>
Quat<T> quatFromAxisAngle(const Vec3<T>& axis, T angle);

/// The axis and angle of the rotation of q / |q|, with angle in [0, π] (q and −q give
/// the same answer); the identity gives axis (1, 0, 0), angle 0. Accurate at every
/// angle (atan2, not acos). Throws ValueError for a zero or non-finite q.
template <typename T>
AxisAngle<T> toAxisAngle(const Quat<T>& q);

// ---------------------------------------------------------------------------------
// Euler angles

/// The 12 Euler axis orders: six Tait–Bryan (three different axes) and six proper
/// Euler (first and third axis the same).
enum class EulerOrder { XYZ, XZY, YXZ, YZX, ZXY, ZYX, XYX, XZX, YXY, YZY, ZXZ, ZYZ };

/// Whether Euler rotations are about the moving (intrinsic) or fixed (extrinsic) axes.
enum class EulerFrame { Intrinsic, Extrinsic };

/// An order and its name; one table serves parsing, printing and messages.
struct EulerOrderName {
    EulerOrder order;
    const char* name;
};
/// All 12 orders with their lowercase names ("xyz", ..., "zyz"), in enum order.
inline constexpr std::array<EulerOrderName, 12> kEulerOrderNames{{
    {EulerOrder::XYZ, "xyz"}, {EulerOrder::XZY, "xzy"}, {EulerOrder::YXZ, "yxz"},
    {EulerOrder::YZX, "yzx"}, {EulerOrder::ZXY, "zxy"}, {EulerOrder::ZYX, "zyx"},
    {EulerOrder::XYX, "xyx"}, {EulerOrder::XZX, "xzx"}, {EulerOrder::YXY, "yxy"},
    {EulerOrder::YZY, "yzy"}, {EulerOrder::ZXZ, "zxz"}, {EulerOrder::ZYZ, "zyz"},
}};

/// The lowercase name of an order, e.g. "xyz".
const char* eulerOrderName(EulerOrder order);
/// The order named `name` (exactly as in kEulerOrderNames, lowercase). Throws
/// ValueError("unknown Euler order 'S' (expected one of xyz, ..., zyz)").
EulerOrder parseEulerOrder(std::string_view name);
/// "intrinsic" or "extrinsic".
const char* eulerFrameName(EulerFrame frame);
/// Parses "intrinsic" or "extrinsic". Throws
/// ValueError("unknown Euler frame 'S' (expected intrinsic or extrinsic)").
EulerFrame parseEulerFrame(std::string_view name);
/// The three axis indices (0 = x, 1 = y, 2 = z) of an order, in the order named.
std::array<int, 3> eulerAxes(EulerOrder order);
/// True for the six proper Euler orders (xyx, ..., zyz).
bool isProperEuler(EulerOrder order);
/// Prints the order's name.
std::ostream& operator<<(std::ostream& os, EulerOrder order);
/// Prints "intrinsic" or "extrinsic".
std::ostream& operator<<(std::ostream& os, EulerFrame frame);

/// The rotation by angles (a0, a1, a2) radians about the axes named by `order`, in that
/// order, intrinsic or extrinsic (see the file comment). Throws ValueError for
/// non-finite angles.
template <typename T>
Quat<T> quatFromEuler(const Vec3<T>& angles, EulerOrder order, EulerFrame frame);

/// Euler angles (a0, a1, a2) of the rotation q / |q| such that quatFromEuler gives ±q
/// back. Ranges: a0, a2 in [−π, π]; a1 in [0, π] for proper orders and
/// [−π/2, π/2] for Tait–Bryan orders. At gimbal lock (a1 = 0 or π for proper,
/// ±π/2 for Tait–Bryan) only a0 ± a2 is defined; then the third angle a2 is set to 0.
/// Method: Bernardes & Viollet 2022, "Quaternion to Euler angles conversion: a direct,
/// general and computationally efficient method" (PLoS ONE 17(11)), which works on the
/// quaternion directly with atan2 and is accurate right up to the singularities.
/// Throws ValueError for a zero or non-finite q.
template <typename T>
Vec3<T> toEuler(const Quat<T>& q, EulerOrder order, EulerFrame frame);

// ---------------------------------------------------------------------------------
// Comparing orientations

/// The angle in [0, π] radians of the rotation that takes orientation a to b
/// (q and −q are the same orientation). Computed as 4 atan2(|a − b|, |a + b|) on the
/// normalised, same-hemisphere inputs, which is accurate for tiny and large angles
/// alike. Throws ValueError for a zero or non-finite input (OP "angleBetween").
template <typename T>
T angleBetween(const Quat<T>& a, const Quat<T>& b);

} // namespace hamilton
