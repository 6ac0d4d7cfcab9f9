#pragma once
/// @file
/// Hints to the compiler for the hot paths (the control step, the IK step): full unrolling of
/// loops with short trip counts known at compile time, the expected side of a branch, and code
/// kept out of line because it runs only in configurations or steps that are rare. They change
/// the layout of the machine code, never a result.
///
/// Why: the IK and control steps run back to back every control period, and their machine code
/// together is what has to stay in the processor's decoded-instruction cache. Left to itself,
/// GCC vectorises the whole-system kernel's short loops (n ≤ 6) as loops, with prologues and
/// epilogues, and inlines rarely taken branches (a full gain matrix, the feed-forward's
/// kinematics, the damped factorisation) into the loops that run every step. The measurements
/// are in bench/README.md ("Code size").

#if defined(__GNUC__)  // GCC and Clang
/// Unroll the following loop completely (its trip count is a compile-time constant ≤ 8).
#define UVMS_UNROLL _Pragma("GCC unroll 8")
/// The branch condition is expected true / false.
#define UVMS_LIKELY(x) __builtin_expect(!!(x), 1)
#define UVMS_UNLIKELY(x) __builtin_expect(!!(x), 0)
/// A function called only on a rare path: never inlined, laid out with the cold code.
#define UVMS_COLD [[gnu::noinline, gnu::cold]]
/// A function kept out of line (a path that is hot in some configurations, rare in others).
#define UVMS_NOINLINE [[gnu::noinline]]
#else
#define UVMS_UNROLL
#define UVMS_LIKELY(x) (x)
#define UVMS_UNLIKELY(x) (x)
#define UVMS_COLD
#define UVMS_NOINLINE
#endif
