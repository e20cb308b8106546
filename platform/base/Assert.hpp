#pragma once
// Invariant checks for flight code. A failed assertion is a software fault: it reports the
// condition, the values it was given, file and line on stderr and aborts (on the rover the process
// supervisor restarts the flight program). Assertions stay on in release builds: they guard
// invariants, not debugging conveniences.
//
//   SLIPNAV_ASSERT(cond)          slipnav: assertion failed: cond at file:line
//   SLIPNAV_ASSERT(cond, a)       ... cond [a = 7] at file:line
//   SLIPNAV_ASSERT(cond, a, b)    ... cond [a = 7, b = 3] at file:line
// The values are the ones the condition is about (an index and its bound), printed as integers,
// floating-point numbers, booleans or pointers; they are evaluated only when the check fails.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <type_traits>

namespace slipnav {

// One value of a failed assertion, kept by kind so that it prints as what it is.
struct AssertValue {
  enum class Kind : std::uint8_t { Signed, Unsigned, Floating, Boolean, Pointer };
  Kind kind = Kind::Signed;
  std::int64_t s = 0;
  std::uint64_t u = 0;
  double d = 0;
  const void* p = nullptr;

  template <typename T>
  static AssertValue of(const T& v) {
    AssertValue out;
    if constexpr (std::is_same_v<T, bool>) {
      out.kind = Kind::Boolean;
      out.u = v ? 1 : 0;
    } else if constexpr (std::is_enum_v<T> || (std::is_integral_v<T> && std::is_signed_v<T>)) {
      out.kind = Kind::Signed;
      out.s = static_cast<std::int64_t>(v);
    } else if constexpr (std::is_floating_point_v<T>) {
      out.kind = Kind::Floating;
      out.d = static_cast<double>(v);
    } else if constexpr (std::is_integral_v<T>) {
      out.kind = Kind::Unsigned;
      out.u = static_cast<std::uint64_t>(v);
    } else {
      static_assert(std::is_pointer_v<T>, "SLIPNAV_ASSERT prints numbers, booleans, enums and pointers");
      out.kind = Kind::Pointer;
      out.p = static_cast<const void*>(v);
    }
    return out;
  }
};

inline void print_assert_value(const char* name, const AssertValue& v) {
  switch (v.kind) {
    case AssertValue::Kind::Signed: std::fprintf(stderr, "%s = %lld", name, static_cast<long long>(v.s)); break;
    case AssertValue::Kind::Unsigned:
      std::fprintf(stderr, "%s = %llu", name, static_cast<unsigned long long>(v.u));
      break;
    case AssertValue::Kind::Floating: std::fprintf(stderr, "%s = %.17g", name, v.d); break;
    case AssertValue::Kind::Boolean: std::fprintf(stderr, "%s = %s", name, v.u != 0 ? "true" : "false"); break;
    case AssertValue::Kind::Pointer: std::fprintf(stderr, "%s = %p", name, v.p); break;
  }
}

[[noreturn]] inline void assertion_failed(const char* expr, const char* file, int line, const char* name_a = nullptr,
                                          const AssertValue* a = nullptr, const char* name_b = nullptr,
                                          const AssertValue* b = nullptr) {
  std::fprintf(stderr, "slipnav: assertion failed: %s", expr);
  if (a != nullptr) {
    std::fprintf(stderr, " [");
    print_assert_value(name_a, *a);
    if (b != nullptr) {
      std::fprintf(stderr, ", ");
      print_assert_value(name_b, *b);
    }
    std::fprintf(stderr, "]");
  }
  std::fprintf(stderr, " at %s:%d\n", file, line);
  std::abort();
}

// Out of line from the macros so that the values are only evaluated on failure.
template <typename A>
[[noreturn]] void assertion_failed_with(const char* expr, const char* file, int line, const char* name_a,
                                        const A& a) {
  const AssertValue va = AssertValue::of(a);
  assertion_failed(expr, file, line, name_a, &va);
}
template <typename A, typename B>
[[noreturn]] void assertion_failed_with(const char* expr, const char* file, int line, const char* name_a,
                                        const A& a, const char* name_b, const B& b) {
  const AssertValue va = AssertValue::of(a);
  const AssertValue vb = AssertValue::of(b);
  assertion_failed(expr, file, line, name_a, &va, name_b, &vb);
}

}  // namespace slipnav

#define SLIPNAV_ASSERT_1(cond) \
  ((cond) ? static_cast<void>(0) : ::slipnav::assertion_failed(#cond, __FILE__, __LINE__))
#define SLIPNAV_ASSERT_2(cond, a) \
  ((cond) ? static_cast<void>(0) : ::slipnav::assertion_failed_with(#cond, __FILE__, __LINE__, #a, (a)))
#define SLIPNAV_ASSERT_3(cond, a, b) \
  ((cond) ? static_cast<void>(0)     \
          : ::slipnav::assertion_failed_with(#cond, __FILE__, __LINE__, #a, (a), #b, (b)))
#define SLIPNAV_ASSERT_PICK(_1, _2, _3, name, ...) name
// SLIPNAV_ASSERT(cond [, a [, b]]): see the top of this file.
#define SLIPNAV_ASSERT(...) \
  SLIPNAV_ASSERT_PICK(__VA_ARGS__, SLIPNAV_ASSERT_3, SLIPNAV_ASSERT_2, SLIPNAV_ASSERT_1, unused)(__VA_ARGS__)
