#pragma once
/// \file lanes.h
/// The one lane type of the project's SIMD loops (issue 26: a loop is written once,
/// its width chosen per instruction set, as Embree's vfloat<K>): Vec<T, N> is N
/// values of T that every arithmetic operator, compare, select, min/max, conversion
/// and load/store acts on lane by lane, and Mask<sizeof(T), N> is what a compare of
/// two Vec gives. The operators are GCC's vector extensions (clang has them too), not
/// intrinsics, so a loop written once over Vec<T, N> compiles to the registers of the
/// function it is inlined into: SSE in a baseline function, ymm in an AVX2 one, zmm
/// in an AVX-512 one; at N = 1 it is plain scalar code (T itself and bool). Each
/// operator is one IEEE operation per lane, in the order written, so a lane's result
/// is bitwise what the scalar text computes, as long as the file is compiled without
/// FMA contraction (-ffp-contract=off, or no FMA in the target).
///
/// Everything is always_inline, so no out-of-line copy (compiled for one instruction
/// set) is ever shared between translation units of different ones. The only
/// intrinsics are the movemasks (SSE's everywhere: <xmmintrin.h>) and the AVX2
/// gathers and 8-lane movemask, compiled in only where __AVX2__ is defined (a translation unit built with
/// -mavx2, src/render/brick_march_avx2.cpp, which alone includes <immintrin.h> this
/// way); elsewhere a gather is a loop of lane loads (what SSE offers anyway).

#include <cstdint>
#include <cstring>
#include <type_traits>

#if defined(__AVX2__)
#include <immintrin.h>
#elif defined(__SSE__)
#include <xmmintrin.h>
#endif

#define HAMILTON_LANE inline __attribute__((always_inline))
/// For lambdas inside lane code (GCC: `[&](...) HAMILTON_LANE_LAMBDA { ... }`).
#define HAMILTON_LANE_LAMBDA __attribute__((always_inline))

namespace hamilton::simd {

/// The raw GCC vector of N values of T (T itself for N = 1).
template <typename T, int N>
struct RawOf {
    typedef T type __attribute__((vector_size(sizeof(T) * N)));
};
template <typename T>
struct RawOf<T, 1> {
    using type = T;
};

/// The signed integer of `Bytes` bytes: the lane of a mask of such values.
template <int Bytes>
using MaskLane = std::conditional_t<Bytes == 8, std::int64_t, std::int32_t>;

/// Which of N lanes of Bytes-sized values are on: all ones (−1) or 0 per lane, as a
/// vector compare gives; bool for N = 1.
template <int Bytes, int N>
struct Mask {
    using Raw = std::conditional_t<N == 1, bool, typename RawOf<MaskLane<Bytes>, N>::type>;
    Raw m;
    Mask() = default;
    HAMILTON_LANE explicit Mask(const Raw& r) : m(r) {}
    /// Every lane `on`.
    HAMILTON_LANE static Mask all(bool on)
    {
        Mask r;
        if constexpr (N == 1) r.m = on;
        else
            for (int i = 0; i < N; ++i) r.m[i] = on ? -1 : 0;
        return r;
    }
    /// Lanes p[0 … N−1], each −1 (on) or 0 (off).
    HAMILTON_LANE static Mask load(const MaskLane<Bytes>* p)
    {
        Mask r;
        if constexpr (N == 1) r.m = *p != 0;
        else std::memcpy(&r.m, p, sizeof(Raw));
        return r;
    }
    /// Stores the lanes as −1 (on) or 0 (off) to p[0 … N−1].
    HAMILTON_LANE void store(MaskLane<Bytes>* p) const
    {
        if constexpr (N == 1) *p = m ? -1 : 0;
        else std::memcpy(p, &m, sizeof(Raw));
    }
    /// The lanes whose bit is set in `bits` (bit i: lane i).
    HAMILTON_LANE static Mask fromBits(unsigned bits)
    {
        Mask r;
        if constexpr (N == 1) r.m = (bits & 1u) != 0;
        else
            for (int i = 0; i < N; ++i) r.m[i] = ((bits >> i) & 1u) ? -1 : 0;
        return r;
    }
    HAMILTON_LANE bool operator[](int i) const
    {
        if constexpr (N == 1) return (void)i, m;
        else return m[i] != 0;
    }
};

template <int B, int N>
HAMILTON_LANE Mask<B, N> operator&(const Mask<B, N>& a, const Mask<B, N>& b)
{
    if constexpr (N == 1) return Mask<B, N>(a.m && b.m);
    else return Mask<B, N>(a.m & b.m);
}
template <int B, int N>
HAMILTON_LANE Mask<B, N> operator|(const Mask<B, N>& a, const Mask<B, N>& b)
{
    if constexpr (N == 1) return Mask<B, N>(a.m || b.m);
    else return Mask<B, N>(a.m | b.m);
}
template <int B, int N>
HAMILTON_LANE Mask<B, N> operator~(const Mask<B, N>& a)
{
    if constexpr (N == 1) return Mask<B, N>(!a.m);
    else return Mask<B, N>(~a.m);
}
/// a and not b.
template <int B, int N>
HAMILTON_LANE Mask<B, N> andNot(const Mask<B, N>& a, const Mask<B, N>& b)
{
    return a & ~b;
}

/// The lanes of `a` as bits (bit i: lane i), as movemask gives them.
template <int B, int N>
HAMILTON_LANE unsigned bits(const Mask<B, N>& a)
{
    if constexpr (N == 1) {
        return a.m ? 1u : 0u;
    } else {
#if defined(__AVX2__)
        if constexpr (B == 4 && N == 8) return unsigned(_mm256_movemask_ps(reinterpret_cast<__m256>(a.m)));
#endif
#if defined(__SSE__)
        if constexpr (B == 4 && N == 4) return unsigned(_mm_movemask_ps(reinterpret_cast<__m128>(a.m)));
#endif
        unsigned r = 0;
        for (int i = 0; i < N; ++i) r |= unsigned(a.m[i] != 0) << i;
        return r;
    }
}
/// True when some lane is on.
template <int B, int N>
HAMILTON_LANE bool any(const Mask<B, N>& a)
{
    if constexpr (N == 1) return a.m;
    else return bits(a) != 0;
}
/// The number of lanes on.
template <int B, int N>
HAMILTON_LANE int count(const Mask<B, N>& a)
{
    return __builtin_popcount(bits(a));
}

/// N values of T as one number (see the file comment).
template <typename T, int N>
struct Vec {
    using Raw = typename RawOf<T, N>::type;
    using MaskType = Mask<int(sizeof(T)), N>;
    static constexpr int size = N;
    Raw v;
    Vec() = default;
    /// Every lane s (a loop, not 0 + s, which would turn −0 into +0).
    HAMILTON_LANE Vec(T s)
    {
        if constexpr (N == 1) v = s;
        else
            for (int i = 0; i < N; ++i) v[i] = s;
    }
    // By reference: a vector argument by value would change the ABI of a function
    // compiled without AVX (clang's -Wpsabi), though every use is inlined.
    HAMILTON_LANE explicit Vec(const Raw& r, int /*raw*/) : v(r) {}
    HAMILTON_LANE static Vec raw(const Raw& r) { return Vec(r, 0); }
    /// Lanes p[0 … N−1] (any alignment).
    HAMILTON_LANE static Vec load(const T* p)
    {
        Vec r;
        std::memcpy(&r.v, p, sizeof(Raw));
        return r;
    }
    /// Lanes p[0 … N−1] of another type, each converted as T(p[i]) does.
    template <typename U>
    HAMILTON_LANE static Vec loadConverted(const U* p)
    {
        if constexpr (std::is_same_v<T, U>) {
            return load(p);
        } else if constexpr (N == 1) {
            return Vec(T(*p));
        } else {
            typename RawOf<U, N>::type u;
            std::memcpy(&u, p, sizeof(u));
            return raw(__builtin_convertvector(u, Raw));
        }
    }
    HAMILTON_LANE void store(T* p) const { std::memcpy(p, &v, sizeof(Raw)); }
    HAMILTON_LANE T operator[](int i) const
    {
        if constexpr (N == 1) return (void)i, v;
        else return v[i];
    }
    HAMILTON_LANE void set(int i, T x)
    {
        if constexpr (N == 1) (void)i, v = x;
        else v[i] = x;
    }
};

#define HAMILTON_LANE_BINARY(op)                                                  \
    template <typename T, int N>                                                  \
    HAMILTON_LANE Vec<T, N> operator op(const Vec<T, N>& a, const Vec<T, N>& b)   \
    {                                                                             \
        return Vec<T, N>::raw(a.v op b.v);                                        \
    }
HAMILTON_LANE_BINARY(+)
HAMILTON_LANE_BINARY(-)
HAMILTON_LANE_BINARY(*)
HAMILTON_LANE_BINARY(/)
HAMILTON_LANE_BINARY(&)
HAMILTON_LANE_BINARY(|)
HAMILTON_LANE_BINARY(>>)
HAMILTON_LANE_BINARY(<<)
#undef HAMILTON_LANE_BINARY

#define HAMILTON_LANE_COMPARE(op)                                                                    \
    template <typename T, int N>                                                                     \
    HAMILTON_LANE typename Vec<T, N>::MaskType operator op(const Vec<T, N>& a, const Vec<T, N>& b)   \
    {                                                                                                \
        return typename Vec<T, N>::MaskType(a.v op b.v);                                             \
    }
HAMILTON_LANE_COMPARE(<)
HAMILTON_LANE_COMPARE(<=)
HAMILTON_LANE_COMPARE(>)
HAMILTON_LANE_COMPARE(>=)
HAMILTON_LANE_COMPARE(==)
HAMILTON_LANE_COMPARE(!=)
#undef HAMILTON_LANE_COMPARE

/// Per lane: m ? a : b.
template <typename T, int N>
HAMILTON_LANE Vec<T, N> select(const typename Vec<T, N>::MaskType& m, const Vec<T, N>& a, const Vec<T, N>& b)
{
    return Vec<T, N>::raw(m.m ? a.v : b.v);
}
/// Per lane std::max(a, b): a < b ? b : a (the same lane as std::max for NaN too).
template <typename T, int N>
HAMILTON_LANE Vec<T, N> max(const Vec<T, N>& a, const Vec<T, N>& b)
{
    return select(a < b, b, a);
}
/// Per lane std::min(a, b): b < a ? b : a (for integers a < b ? a : b, the same
/// lane, which GCC recognises as pminsd).
template <typename T, int N>
HAMILTON_LANE Vec<T, N> min(const Vec<T, N>& a, const Vec<T, N>& b)
{
    if constexpr (std::is_integral_v<T>) return Vec<T, N>::raw(a.v < b.v ? a.v : b.v);
    else return select(b < a, b, a);
}

/// Per lane std::fabs(x) (the sign bit cleared: −0 gives +0, NaN stays NaN).
template <int N>
HAMILTON_LANE Vec<float, N> abs(const Vec<float, N>& x)
{
    if constexpr (N == 1) {
        return Vec<float, 1>(__builtin_fabsf(x.v));
    } else {
        using I = typename Vec<std::int32_t, N>::Raw;
        return Vec<float, N>::raw(
            reinterpret_cast<typename Vec<float, N>::Raw>(reinterpret_cast<I>(x.v) & (I{} + 0x7fffffff)));
    }
}

/// Per lane int(x): truncation towards zero (cvttps2dq).
template <int N>
HAMILTON_LANE Vec<std::int32_t, N> truncToInt(const Vec<float, N>& x)
{
    if constexpr (N == 1) return Vec<std::int32_t, 1>(std::int32_t(x.v));
    else return Vec<std::int32_t, N>::raw(__builtin_convertvector(x.v, typename Vec<std::int32_t, N>::Raw));
}
/// Per lane float(i).
template <int N>
HAMILTON_LANE Vec<float, N> toFloat(const Vec<std::int32_t, N>& i)
{
    if constexpr (N == 1) return Vec<float, 1>(float(i.v));
    else return Vec<float, N>::raw(__builtin_convertvector(i.v, typename Vec<float, N>::Raw));
}

/// Per lane: m ? base[index] : 0 (lanes off read nothing). 4-byte values.
template <typename T, int N>
HAMILTON_LANE Vec<T, N> gather(const T* base, const Vec<std::int32_t, N>& index, const Mask<4, N>& m)
{
    static_assert(sizeof(T) == 4, "gathers of 4-byte lanes");
    if constexpr (N == 1) {
        T x = T(0);
        if (m.m) std::memcpy(&x, base + index.v, sizeof(T)); // may alias (a memcpy, not a load of T)
        return Vec<T, 1>(x);
    } else {
#if defined(__AVX2__)
        if constexpr (N == 8 && std::is_same_v<T, float>)
            return Vec<T, N>::raw(reinterpret_cast<typename Vec<T, N>::Raw>(_mm256_mask_i32gather_ps(
                _mm256_setzero_ps(), base, reinterpret_cast<__m256i>(index.v), reinterpret_cast<__m256>(m.m), 4)));
        if constexpr (N == 8 && std::is_integral_v<T>)
            return Vec<T, N>::raw(reinterpret_cast<typename Vec<T, N>::Raw>(
                _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), reinterpret_cast<const int*>(base),
                                            reinterpret_cast<__m256i>(index.v), reinterpret_cast<__m256i>(m.m), 4)));
#endif
        Vec<T, N> r(T(0));
        for (int i = 0; i < N; ++i)
            if (m.m[i]) {
                T x;
                std::memcpy(&x, base + index.v[i], sizeof(T)); // may alias (a memcpy, not a load of T)
                r.v[i] = x;
            }
        return r;
    }
}

} // namespace hamilton::simd
