#pragma once

// An MPFR number as a value type, for the few places that need more bits
// than __float128: a node too near a double's rounding midpoint for it
// (kernel/node_geometry.cpp), and the checker's floor (check/floor.cpp).
// Every operation rounds to nearest at the precision of the thread's
// current MpPrecision scope (256 bits outside any), so one template written
// for long double or __float128 runs unchanged at any precision.

#include <mpfr.h>

#include <cstdint>

#include "tiled_ecm/src/geometry.h"

namespace tecm {

class Mp {
 public:
  Mp() { init(); }
  Mp(int v) { init(); mpfr_set_si(v_, v, MPFR_RNDN); }             // NOLINT(google-explicit-constructor)
  Mp(long v) { init(); mpfr_set_si(v_, v, MPFR_RNDN); }            // NOLINT(google-explicit-constructor)
  Mp(long long v) { init(); mpfr_set_si(v_, static_cast<long>(v), MPFR_RNDN); }  // NOLINT
  explicit Mp(double v) { init(); mpfr_set_d(v_, v, MPFR_RNDN); }
  explicit Mp(long double v) { init(); mpfr_set_ld(v_, v, MPFR_RNDN); }
  /// Exact at 128 bits or more.
  explicit Mp(Int128 v) {
    init();
    const bool negative = v < 0;
    const UInt128 m = negative ? -static_cast<UInt128>(v) : static_cast<UInt128>(v);
    mpfr_set_ui(v_, static_cast<unsigned long>(m >> 64), MPFR_RNDN);
    mpfr_mul_2ui(v_, v_, 64, MPFR_RNDN);
    mpfr_add_ui(v_, v_, static_cast<unsigned long>(m & ~0ull), MPFR_RNDN);
    if (negative) mpfr_neg(v_, v_, MPFR_RNDN);
  }
  /// Exact at 113 bits or more: the sum of its long double head and tail.
  explicit Mp(__float128 v) {
    init();
    const long double head = static_cast<long double>(v);
    const long double tail = static_cast<long double>(v - static_cast<__float128>(head));
    mpfr_set_ld(v_, head, MPFR_RNDN);
    mpfr_t t;
    mpfr_init2(t, 64);
    mpfr_set_ld(t, tail, MPFR_RNDN);
    mpfr_add(v_, v_, t, MPFR_RNDN);
    mpfr_clear(t);
  }
  Mp(const Mp& o) {
    mpfr_init2(v_, mpfr_get_prec(o.v_));
    mpfr_set(v_, o.v_, MPFR_RNDN);
  }
  Mp& operator=(const Mp& o) {
    if (this != &o) {
      if (mpfr_get_prec(v_) != mpfr_get_prec(o.v_)) mpfr_set_prec(v_, mpfr_get_prec(o.v_));
      mpfr_set(v_, o.v_, MPFR_RNDN);
    }
    return *this;
  }
  ~Mp() { mpfr_clear(v_); }

  friend Mp operator+(const Mp& a, const Mp& b) { return op(mpfr_add, a, b); }
  friend Mp operator-(const Mp& a, const Mp& b) { return op(mpfr_sub, a, b); }
  friend Mp operator*(const Mp& a, const Mp& b) { return op(mpfr_mul, a, b); }
  friend Mp operator/(const Mp& a, const Mp& b) { return op(mpfr_div, a, b); }
  friend Mp operator-(const Mp& a) {
    Mp r;
    mpfr_neg(r.v_, a.v_, MPFR_RNDN);
    return r;
  }
  friend bool operator<(const Mp& a, const Mp& b) { return mpfr_less_p(a.v_, b.v_) != 0; }
  friend bool operator>(const Mp& a, const Mp& b) { return mpfr_greater_p(a.v_, b.v_) != 0; }
  friend bool operator<=(const Mp& a, const Mp& b) { return mpfr_lessequal_p(a.v_, b.v_) != 0; }
  friend bool operator>=(const Mp& a, const Mp& b) { return mpfr_greaterequal_p(a.v_, b.v_) != 0; }
  friend bool operator==(const Mp& a, const Mp& b) { return mpfr_equal_p(a.v_, b.v_) != 0; }
  friend bool operator!=(const Mp& a, const Mp& b) { return !(a == b); }
  friend Mp sqrt(const Mp& a) {
    Mp r;
    mpfr_sqrt(r.v_, a.v_, MPFR_RNDN);
    return r;
  }
  friend Mp fabs(const Mp& a) {
    Mp r;
    mpfr_abs(r.v_, a.v_, MPFR_RNDN);
    return r;
  }
  /// 2^e, at the current precision.
  static Mp pow2(long e) {
    Mp r;
    mpfr_set_si_2exp(r.v_, 1, e, MPFR_RNDN);
    return r;
  }

  explicit operator long double() const { return mpfr_get_ld(v_, MPFR_RNDN); }
  /// The double nearest this.
  double nearest() const { return mpfr_get_d(v_, MPFR_RNDN); }
  bool zero() const { return mpfr_zero_p(v_) != 0; }
  /// Negative, zero or positive as this is below, at or above d.
  int compare(double d) const { return mpfr_cmp_d(v_, d); }

  /// The precision, in bits, of the numbers made on this thread.
  static long bits() { return current_bits(); }

 private:
  friend class MpPrecision;
  static long& current_bits() {
    thread_local long bits = 256;
    return bits;
  }
  void init() {
    mpfr_init2(v_, static_cast<mpfr_prec_t>(current_bits()));
    mpfr_set_zero(v_, 1);
  }
  template <typename F>
  static Mp op(F f, const Mp& a, const Mp& b) {
    Mp r;
    f(r.v_, a.v_, b.v_, MPFR_RNDN);
    return r;
  }
  mpfr_t v_;
};

/// The precision of the Mp numbers this thread makes while it lives.
class MpPrecision {
 public:
  explicit MpPrecision(long bits) : saved_(Mp::current_bits()) { Mp::current_bits() = bits; }
  ~MpPrecision() { Mp::current_bits() = saved_; }
  MpPrecision(const MpPrecision&) = delete;
  MpPrecision& operator=(const MpPrecision&) = delete;

 private:
  long saved_;
};

}  // namespace tecm
