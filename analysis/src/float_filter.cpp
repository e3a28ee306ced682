// The floating-point filter (see float_filter.hpp): a dense full-tableau simplex with Bland's
// rule. Variables are shifted to x >= 0 (w = lo + x, or w = hi - x, or a free w = x+ - x-); the
// slack t is written t = 1 - tau with tau >= 0, and tau is minimized.
#include "float_filter.hpp"

#include <cmath>

namespace mmca::analysis::detail {

FilterResult float_slack_lp(int n, const std::vector<FloatBound>& box,
                            const std::vector<FloatRow>& rows) {
  constexpr double kEps = 1e-9;
  // columns: per variable one or two x columns, then tau
  struct Col {
    int var;
    double sign;
  };
  std::vector<Col> cols;
  std::vector<double> shift(static_cast<std::size_t>(n), 0.0);
  for (int j = 0; j < n; ++j) {
    const FloatBound& b = box[static_cast<std::size_t>(j)];
    if (b.has_lo) {
      shift[static_cast<std::size_t>(j)] = b.lo;
      cols.push_back({j, 1.0});
    } else if (b.has_hi) {
      shift[static_cast<std::size_t>(j)] = b.hi;
      cols.push_back({j, -1.0});
    } else {
      cols.push_back({j, 1.0});
      cols.push_back({j, -1.0});
    }
  }
  const int nx = static_cast<int>(cols.size());
  const int tau = nx;
  const int ns = nx + 1;  // structural columns
  // rows: the constraints, then the finite bounds (w - hi <= 0, lo - w <= 0), all with t
  int m = static_cast<int>(rows.size());
  for (const FloatBound& b : box) m += static_cast<int>(b.has_hi) + static_cast<int>(b.has_lo);
  if (m == 0) return {};
  const int general = static_cast<int>(rows.size());
  const int width = ns + m + 1;  // structural, slacks, rhs
  // the tableau is a per-thread buffer (no allocation once warm)
  thread_local std::vector<double> T;
  T.assign(static_cast<std::size_t>((m + 1) * width), 0.0);
  auto at = [&](int i, int j) -> double& { return T[static_cast<std::size_t>(i * width + j)]; };
  std::vector<int> basis(static_cast<std::size_t>(m));
  int row = 0;
  // a.w <= b with w = shift + sum sign * x and t = 1 - tau:  a'.x - tau + slack = b - a.shift - 1
  auto add_row = [&](auto&& coeff, double b) {
    double s = b;
    for (int c = 0; c < nx; ++c) {
      const int j = cols[static_cast<std::size_t>(c)].var;
      at(row, c) = coeff(j) * cols[static_cast<std::size_t>(c)].sign;
    }
    for (int j = 0; j < n; ++j) s -= coeff(j) * shift[static_cast<std::size_t>(j)];
    at(row, tau) = -1.0;
    at(row, ns + row) = 1.0;
    at(row, width - 1) = s - 1.0;
    basis[static_cast<std::size_t>(row)] = ns + row;
    ++row;
  };
  for (const FloatRow& r : rows)
    add_row([&](int j) { return r.a[static_cast<std::size_t>(j)]; }, r.b);
  for (int j = 0; j < n; ++j) {
    const FloatBound& b = box[static_cast<std::size_t>(j)];
    if (b.has_hi) add_row([j](int i) { return i == j ? 1.0 : 0.0; }, b.hi);
    if (b.has_lo) add_row([j](int i) { return i == j ? -1.0 : 0.0; }, -b.lo);
  }
  // objective row for max -tau: reduced costs -c, so +1 under tau
  at(m, tau) = 1.0;

  auto pivot = [&](int r, int c) {
    const double p = at(r, c);
    for (int j = 0; j < width; ++j) at(r, j) /= p;
    for (int i = 0; i <= m; ++i) {
      if (i == r) continue;
      const double f = at(i, c);
      if (f == 0.0) continue;
      for (int j = 0; j < width; ++j) at(i, j) -= f * at(r, j);
    }
    basis[static_cast<std::size_t>(r)] = c;
  };

  // Chvatal's start: tau enters in the row of the most negative right-hand side.
  int worst = -1;
  for (int i = 0; i < m; ++i)
    if (at(i, width - 1) < 0 && (worst < 0 || at(i, width - 1) < at(worst, width - 1))) worst = i;
  if (worst >= 0) pivot(worst, tau);

  for (int iter = 0; iter < 1000; ++iter) {
    int enter = -1;
    for (int j = 0; j < ns + m; ++j)
      if (at(m, j) < -kEps) {
        enter = j;
        break;
      }
    if (enter < 0) break;
    int leave = -1;
    double best = 0;
    for (int i = 0; i < m; ++i) {
      if (at(i, enter) <= kEps) continue;
      const double ratio = at(i, width - 1) / at(i, enter);
      if (leave < 0 || ratio < best - 1e-12 ||
          (ratio <= best + 1e-12 &&
           basis[static_cast<std::size_t>(i)] < basis[static_cast<std::size_t>(leave)])) {
        leave = i;
        best = ratio;
      }
    }
    if (leave < 0) return {};  // unbounded: impossible for min tau >= 0; numerical trouble
    pivot(leave, enter);
    if (iter == 999) return {};
  }
  // values
  std::vector<double> v(static_cast<std::size_t>(ns + m), 0.0);
  for (int i = 0; i < m; ++i)
    v[static_cast<std::size_t>(basis[static_cast<std::size_t>(i)])] = at(i, width - 1);
  const double t = 1.0 - v[static_cast<std::size_t>(tau)];
  FilterResult r;
  if (t > 1e-7) {
    r.kind = FilterResult::Kind::Point;
    r.w = shift;
    for (int c = 0; c < nx; ++c)
      r.w[static_cast<std::size_t>(cols[static_cast<std::size_t>(c)].var)] +=
          cols[static_cast<std::size_t>(c)].sign * v[static_cast<std::size_t>(c)];
    return r;
  }
  if (t < -1e-7) {
    r.kind = FilterResult::Kind::Certificate;
    r.y.resize(static_cast<std::size_t>(general));
    for (int i = 0; i < general; ++i)
      r.y[static_cast<std::size_t>(i)] = std::max(0.0, at(m, ns + i));
    return r;
  }
  return r;
}

}  // namespace mmca::analysis::detail
