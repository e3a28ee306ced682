// bench_spin [ITERATIONS]: the CPU-bound control of scaling.sh. A dependent chain of integer
// multiply-adds and floating-point square roots on registers only (no memory traffic beyond the
// stack): what two of them at once lose against one alone is what the machine's two vCPUs lose,
// whatever our code does. Prints the result so the loop is not optimised away.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  const long n = argc > 1 ? std::atol(argv[1]) : 400000000L;
  std::uint64_t s = 88172645463325252ULL;
  double x = 1.5;
  for (long i = 0; i < n; ++i) {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;  // Knuth's LCG
    x = std::sqrt(x + static_cast<double>(s >> 40) * 1e-9);
  }
  std::printf("%llu %.17g\n", static_cast<unsigned long long>(s), x);
  return 0;
}
