// GMP's pooled allocation (analysis/src/gmp_pool.cpp), installed whenever the analysis library
// is linked: numbers built through it against published values, blocks that grow past the
// pooled sizes and shrink back, and two threads whose blocks cross between their free lists.
// The byte budget of the pools (block_pool.hpp): after more than the budget is freed at once,
// the free lists hold at most the budget.
#include <catch2/catch.hpp>

#include <gmpxx.h>

#include <memory>

#include <string>
#include <thread>
#include <vector>

#include "guard_automaton.hpp"
#include "mmca/analysis/guards.hpp"
#include "mmca/analysis/linear.hpp"
#include "mmca/analysis/model.hpp"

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

TEST_CASE("the pools keep at most their byte budget of free blocks", "[gmp_pool]") {
  using namespace mmca;
  using analysis::pool_free_bytes;
  using analysis::PoolBytes;
  // What a thread freed of the pooled sizes from `a` to `b`: what its lists gained plus what they
  // gave back to the allocator over the budget; and what the lists held at `b`.
  struct Freed {
    std::size_t limbs = 0, terms = 0, kept_limbs = 0, kept_terms = 0;
  };
  const auto freed = [](const PoolBytes& a, const PoolBytes& b) {
    return Freed{b.gmp + b.gmp_returned - a.gmp - a.gmp_returned,
                 b.terms + b.terms_returned - a.terms - a.terms_returned, b.gmp, b.terms};
  };
  const std::size_t budget = pool_free_bytes().budget;
  Freed forms_freed, checks_freed;
  bool found = false;
  // A fresh thread (its lists start empty); the assertions are made here, after it ends.
  std::thread worker([&] {
    {
      // 1. The limbs of about 2 budgets' worth of rationals and the term arrays of 2 budgets'
      //    worth of one-term forms, freed at once.
      std::vector<mpq_class> q(2 * budget / (2 * sizeof(mp_limb_t)) + 1);
      for (std::size_t k = 0; k < q.size(); ++k)
        q[k] = mpq_class(static_cast<long>(k % 999 + 1), 3);
      std::vector<analysis::LinExpr> forms(2 * budget / sizeof(analysis::LinTerm) + 1);
      for (std::size_t k = 0; k < forms.size(); ++k) forms[k] = analysis::lin_var(k % 5);
      const PoolBytes before = pool_free_bytes();
      q = {};
      forms = {};
      forms_freed = freed(before, pool_free_bytes());
    }
    // 2. Two large guard checks (bench_guards's 1,000-node automaton) whose models are freed
    //    together.
    const ir::Program program = bench::guard_automaton(1000, 42);
    analysis::AnalysisOptions options;
    auto check = [&] {
      auto model =
          std::make_unique<analysis::ProgramModel>(analysis::build_model(program, options.model));
      const analysis::AnalysisContext ctx{program, *model, options};
      found = !analysis::GuardPass().run(ctx).findings.empty();
      return model;
    };
    auto first = check();
    auto second = check();
    const PoolBytes start = pool_free_bytes();
    first.reset();
    second.reset();
    checks_freed = freed(start, pool_free_bytes());
  });
  worker.join();
  REQUIRE(budget > 0);
  for (const Freed& f : {forms_freed, checks_freed}) {
    INFO("freed " << f.limbs << " B of limbs and " << f.terms << " B of terms; kept "
                  << f.kept_limbs << " B and " << f.kept_terms << " B (budget " << budget
                  << " B each)");
    CHECK(f.limbs > budget);  // more than the budget was freed at once...
    CHECK(f.terms > budget);
    CHECK(f.kept_limbs <= budget);  // ...and the lists kept at most the budget
    CHECK(f.kept_terms <= budget);
    // they still cache: filled up to within one block of the budget
    CHECK(f.kept_limbs + 8 * sizeof(mp_limb_t) > budget);
    CHECK(f.kept_terms + 8 * sizeof(analysis::LinTerm) > budget);
  }
  CHECK(forms_freed.limbs > 2 * budget);
  CHECK(forms_freed.terms > 2 * budget);
  CHECK(found);
}
