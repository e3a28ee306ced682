// GMP's pooled allocation (analysis/src/gmp_pool.cpp), installed whenever the analysis library
// is linked: numbers built through it against published values, blocks that grow past the
// pooled sizes and shrink back, and two threads whose blocks cross between their free lists.
#include <catch2/catch.hpp>

#include <gmpxx.h>

#include <string>
#include <thread>
#include <vector>

#include "mmca/analysis/linear.hpp"

namespace {

// H_n = sum_{k=1..n} 1/k, exactly.
mpq_class harmonic(int n) {
  mpq_class h = 0;
  for (int k = 1; k <= n; ++k) h += mpq_class(1, k);
  return h;
}

}  // namespace

TEST_CASE("GMP through the pool: published values", "[gmp_pool]") {
  mpz_class n = 1;
  for (int k = 2; k <= 30; ++k) n *= k;
  CHECK(n.get_str() == "265252859812191058636308480000000");  // 30! (OEIS A000142)
  CHECK(harmonic(10) == mpq_class(7381, 2520));               // H_10 (OEIS A001008/A002805)
  // 2^1000 passes through every size class and beyond (16 limbs), then back to 1.
  mpz_class big = 1;
  for (int k = 0; k < 1000; ++k) big *= 2;
  CHECK(mpz_sizeinbase(big.get_mpz_t(), 2) == 1001);
  for (int k = 0; k < 1000; ++k) big /= 2;
  CHECK(big == 1);
  // A rational of the analyses' kind: a double converted exactly.
  CHECK(mmca::analysis::to_rational(0.1) == mpq_class(3602879701896397, 36028797018963968));
}

TEST_CASE("GMP through the pool: two threads exchange numbers", "[gmp_pool]") {
  // Numbers made on one thread are destroyed on another: their blocks join the other thread's
  // free lists, and both threads' results stay exact.
  std::vector<mpq_class> made;
  std::thread producer([&] {
    for (int n = 1; n <= 60; ++n) made.push_back(harmonic(n));
  });
  producer.join();
  mpq_class sum_here = 0;
  std::thread consumer([&] {
    for (auto& q : made) sum_here += q;
    made.clear();  // frees the producer's blocks on this thread
    for (int n = 1; n <= 60; ++n) sum_here -= harmonic(n);
  });
  consumer.join();
  CHECK(sum_here == 0);
}
