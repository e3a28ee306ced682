// Sweep axes and their sample points: grid, Latin hypercube, Sobol.
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "mmca/simulation/setup.hpp"
#include "mmca/simulation/sweep.hpp"

namespace mmca::simulation {

namespace {
double to_number(const std::string& s, const std::string& what) {
  return parse_assignment(what + "=" + s).second;
}

// Joe & Kuo (2008), new-joe-kuo-6.21201: degree s, coefficient bits a, initial m_1..m_s for
// dimensions 2..10 (dimension 1 is the van der Corput sequence).
struct Direction {
  int s, a;
  int m[5];
};
constexpr Direction kJoeKuo[] = {
    {1, 0, {1}},
    {2, 1, {1, 3}},
    {3, 1, {1, 3, 1}},
    {3, 2, {1, 1, 1}},
    {4, 1, {1, 1, 3, 3}},
    {4, 4, {1, 3, 5, 13}},
    {5, 2, {1, 1, 5, 5, 17}},
    {5, 4, {1, 1, 5, 5, 5}},
    {5, 7, {1, 1, 7, 11, 19}},
};
constexpr int kBits = 32;

// A uniform double in [0, 1) from 53 random bits (the same on every platform).
double unit(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}
}  // namespace

Axis parse_axis(const ir::Program& p, const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument("--axis '" + text + "': expected NAME=lo:hi:n");
  Axis a;
  a.name = text.substr(0, eq);
  const std::string spec = text.substr(eq + 1);
  const auto c1 = spec.find(':');
  const auto c2 = c1 == std::string::npos ? c1 : spec.find(':', c1 + 1);
  if (c2 == std::string::npos)
    throw std::invalid_argument("--axis '" + text + "': expected lo:hi:n after '='");
  a.lo = to_number(spec.substr(0, c1), a.name + " lo");
  a.hi = to_number(spec.substr(c1 + 1, c2 - c1 - 1), a.name + " hi");
  const double n = to_number(spec.substr(c2 + 1), a.name + " n");
  if (n < 1 || n > 100000 || std::nearbyint(n) != n)
    throw std::invalid_argument("--axis '" + text + "': n must be an integer in [1, 100000]");
  a.steps = static_cast<int>(n);
  if (a.lo > a.hi) throw std::invalid_argument("--axis '" + text + "': lo > hi");
  if (a.name.find('.') != std::string::npos) {
    check_param(p, a.name, a.lo);
    const auto o = check_param(p, a.name, a.hi);
    a.node = o.node;
    a.param = o.param;
  } else {
    const auto v = p.find_variable(a.name);
    if (!v)
      throw std::invalid_argument("--axis '" + text + "': no model variable '" + a.name + "'");
    a.var = *v;
  }
  return a;
}

std::vector<Axis> spec_axes(const ir::Program& p, int init_steps) {
  std::vector<Axis> out;
  if (!p.verify) return out;
  std::vector<bool> swept(p.variables.size(), false);
  for (const auto& s : p.verify->sweeps) {
    Axis a;
    a.lo = s.range.lo;
    a.hi = s.range.hi;
    a.steps = s.steps;
    if (s.var >= 0) {
      a.var = s.var;
      a.name = p.variables[static_cast<std::size_t>(s.var)].name;
      swept[static_cast<std::size_t>(s.var)] = true;
    } else {
      a.node = p.node_name(s.node);
      a.param = s.param;
      a.name = a.node + "." + a.param;
    }
    out.push_back(a);
  }
  for (const auto& init : p.verify->init) {
    if (!(init.range.lo < init.range.hi) || swept[static_cast<std::size_t>(init.var)]) continue;
    Axis a;
    a.var = init.var;
    a.name = p.variables[static_cast<std::size_t>(init.var)].name;
    a.lo = init.range.lo;
    a.hi = init.range.hi;
    a.steps = init_steps;
    out.push_back(a);
  }
  return out;
}

std::vector<std::vector<double>> sobol_points(int n, int d) {
  if (d < 1 || d > 10) throw std::invalid_argument("sobol: 1 to 10 axes");
  std::vector<std::vector<std::uint32_t>> v(static_cast<std::size_t>(d),
                                            std::vector<std::uint32_t>(kBits + 1, 0));
  for (int j = 0; j < d; ++j) {
    auto& vj = v[static_cast<std::size_t>(j)];
    if (j == 0) {
      for (int i = 1; i <= kBits; ++i) vj[static_cast<std::size_t>(i)] = 1u << (kBits - i);
      continue;
    }
    const Direction& dir = kJoeKuo[j - 1];
    for (int i = 1; i <= dir.s; ++i)
      vj[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(dir.m[i - 1]) << (kBits - i);
    for (int i = dir.s + 1; i <= kBits; ++i) {
      const auto is = static_cast<std::size_t>(i);
      std::uint32_t x = vj[is - static_cast<std::size_t>(dir.s)] ^
                        (vj[is - static_cast<std::size_t>(dir.s)] >> dir.s);
      for (int k = 1; k < dir.s; ++k)
        if ((dir.a >> (dir.s - 1 - k)) & 1) x ^= vj[is - static_cast<std::size_t>(k)];
      vj[is] = x;
    }
  }
  std::vector<std::vector<double>> out;
  std::vector<std::uint32_t> x(static_cast<std::size_t>(d), 0);
  for (int i = 0; i < n; ++i) {
    std::vector<double> row(static_cast<std::size_t>(d));
    for (int j = 0; j < d; ++j)
      row[static_cast<std::size_t>(j)] =
          static_cast<double>(x[static_cast<std::size_t>(j)]) * 0x1.0p-32;
    out.push_back(std::move(row));
    // Gray code: flip the direction of the lowest zero bit of i.
    int c = 1;
    for (auto b = static_cast<unsigned>(i); b & 1u; b >>= 1) ++c;
    for (int j = 0; j < d; ++j)
      x[static_cast<std::size_t>(j)] ^= v[static_cast<std::size_t>(j)][static_cast<std::size_t>(c)];
  }
  return out;
}

double grid_point(double lo, double hi, std::size_t i, std::size_t n) {
  if (i == 0 || n <= 1) return lo;
  if (i + 1 == n) return hi;
  return lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n - 1);
}

std::vector<std::vector<double>> sample(const std::vector<Axis>& axes, Sampling method, int samples,
                                        std::uint64_t seed) {
  std::vector<std::vector<double>> pts;
  const std::size_t d = axes.size();
  if (d == 0) return {std::vector<double>{}};
  auto scale = [&](std::size_t a, double u) { return axes[a].lo + u * (axes[a].hi - axes[a].lo); };
  if (method == Sampling::Grid) {
    std::size_t total = 1;
    for (const auto& a : axes) {
      total *= static_cast<std::size_t>(a.steps);
      if (total > 10000000) throw std::invalid_argument("grid of more than 10^7 points");
    }
    for (std::size_t k = 0; k < total; ++k) {
      std::vector<double> row(d);
      std::size_t rest = k;
      for (std::size_t a = d; a-- > 0;) {
        const auto n = static_cast<std::size_t>(axes[a].steps);
        const std::size_t i = rest % n;
        rest /= n;
        row[a] = grid_point(axes[a].lo, axes[a].hi, i, n);
      }
      pts.push_back(std::move(row));
    }
    return pts;
  }
  if (samples < 1 || samples > 10000000)
    throw std::invalid_argument("--samples must be in [1, 10^7]");
  if (method == Sampling::Sobol) {
    for (auto& u : sobol_points(samples, static_cast<int>(d))) {
      for (std::size_t a = 0; a < d; ++a) u[a] = scale(a, u[a]);
      pts.push_back(std::move(u));
    }
    return pts;
  }
  // Latin hypercube: axis a takes stratum perm_a[k] of n for sample k, uniform inside it.
  std::mt19937_64 rng(seed);
  const auto n = static_cast<std::size_t>(samples);
  pts.assign(n, std::vector<double>(d));
  std::vector<std::size_t> perm(n);
  for (std::size_t a = 0; a < d; ++a) {
    for (std::size_t k = 0; k < n; ++k) perm[k] = k;
    for (std::size_t k = n; k-- > 1;) std::swap(perm[k], perm[rng() % (k + 1)]);
    for (std::size_t k = 0; k < n; ++k)
      pts[k][a] = scale(a, (static_cast<double>(perm[k]) + unit(rng)) / static_cast<double>(n));
  }
  return pts;
}

const char* sampling_name(Sampling s) {
  return s == Sampling::Grid ? "grid" : s == Sampling::Lhs ? "lhs" : "sobol";
}

}  // namespace mmca::simulation
