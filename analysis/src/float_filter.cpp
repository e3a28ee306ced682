// The floating-point filter (see float_filter.hpp): a dense full-tableau simplex with Bland's
// rule. Variables are shifted to x >= 0 (w = lo + x, or w = hi - x, or a free w = x+ - x-); the
// slack t is written t = 1 - tau with tau >= 0, and tau is minimized.
#include "float_filter.hpp"

#include <algorithm>
#include <cmath>

namespace mmca::analysis::detail {

namespace {

constexpr double kEps = 1e-9;

// One x column: w_var = shift_var + sign * x.
struct Col {
  int var;
  double sign;
};

// The tableau of  a'.x - tau + slack = b - a.shift - 1  per row, then the objective row (max
// -tau: reduced costs -c, so +1 under tau). Columns: structural (x, then tau), slacks, rhs. The
// storage is per-thread (Buffers): one solve at a time per thread, never re-entered.
class Tableau {
 public:
  Tableau(int n, const std::vector<FloatBound>& box, int rows)
      : n_(n),
        T_(buffers().T),
        box_(box),
        cols_(buffers().cols),
        shift_(buffers().shift),
        basis_(buffers().basis) {
    cols_.clear();
    shift_.assign(static_cast<std::size_t>(n), 0.0);
    for (int j = 0; j < n; ++j) {
      const FloatBound& b = box[static_cast<std::size_t>(j)];
      if (b.has_lo) {
        shift_[static_cast<std::size_t>(j)] = b.lo;
        cols_.push_back({j, 1.0});
      } else if (b.has_hi) {
        shift_[static_cast<std::size_t>(j)] = b.hi;
        cols_.push_back({j, -1.0});
      } else {
        cols_.push_back({j, 1.0});
        cols_.push_back({j, -1.0});
      }
    }
    nx_ = static_cast<int>(cols_.size());
    tau_ = nx_;
    ns_ = nx_ + 1;
    // the constraints, then the finite bounds (w - hi <= 0, lo - w <= 0)
    m_ = rows;
    for (const FloatBound& b : box) m_ += static_cast<int>(b.has_hi) + static_cast<int>(b.has_lo);
    width_ = ns_ + m_ + 1;
    T_.assign(static_cast<std::size_t>(m_ + 1) * static_cast<std::size_t>(width_), 0.0);
    basis_.assign(static_cast<std::size_t>(m_), 0);
    if (m_ > 0) at(m_, tau_) = 1.0;
  }

  int rows() const { return m_; }

  // a.w <= b, a given by coefficient(j)
  template <class Coeff>
  void add_row(Coeff&& coeff, double b) {
    double s = b;
    for (int c = 0; c < nx_; ++c) {
      const int j = cols_[static_cast<std::size_t>(c)].var;
      at(row_, c) = coeff(j) * cols_[static_cast<std::size_t>(c)].sign;
    }
    for (int j = 0; j < n_; ++j) s -= coeff(j) * shift_[static_cast<std::size_t>(j)];
    at(row_, tau_) = -1.0;
    at(row_, ns_ + row_) = 1.0;
    at(row_, width_ - 1) = s - 1.0;
    basis_[static_cast<std::size_t>(row_)] = ns_ + row_;
    ++row_;
  }

  void add_bounds() {
    for (int j = 0; j < n_; ++j) {
      const FloatBound& b = box_[static_cast<std::size_t>(j)];
      if (b.has_hi) add_row([j](int i) { return i == j ? 1.0 : 0.0; }, b.hi);
      if (b.has_lo) add_row([j](int i) { return i == j ? -1.0 : 0.0; }, -b.lo);
    }
  }

  // Chvatal's start (tau enters in the row of the most negative right-hand side), then Bland's
  // rule. False on numerical trouble (no leaving row, or no convergence).
  bool solve() {
    int worst = -1;
    for (int i = 0; i < m_; ++i)
      if (rhs(i) < 0 && (worst < 0 || rhs(i) < rhs(worst))) worst = i;
    if (worst >= 0) pivot(worst, tau_);
    for (int iter = 0; iter < 1000; ++iter) {
      int enter = -1;
      for (int j = 0; j < ns_ + m_; ++j)
        if (at(m_, j) < -kEps) {
          enter = j;
          break;
        }
      if (enter < 0) return true;
      const int leave = leaving_row(enter);
      if (leave < 0) return false;  // unbounded: impossible for min tau >= 0
      pivot(leave, enter);
      if (iter == 999) return false;
    }
    return true;
  }

  // t* > 0: a point; t* < 0: the multipliers of the first `general` rows; else unsure.
  FilterResult result(int general) const {
    std::vector<double>& v = buffers().values;
    v.assign(static_cast<std::size_t>(ns_) + static_cast<std::size_t>(m_), 0.0);
    for (int i = 0; i < m_; ++i)
      v[static_cast<std::size_t>(basis_[static_cast<std::size_t>(i)])] = rhs(i);
    const double t = 1.0 - v[static_cast<std::size_t>(tau_)];
    FilterResult r;
    if (t > 1e-7) {
      r.kind = FilterResult::Kind::Point;
      r.w = shift_;
      for (int c = 0; c < nx_; ++c)
        r.w[static_cast<std::size_t>(cols_[static_cast<std::size_t>(c)].var)] +=
            cols_[static_cast<std::size_t>(c)].sign * v[static_cast<std::size_t>(c)];
    } else if (t < -1e-7) {
      r.kind = FilterResult::Kind::Certificate;
      r.y.resize(static_cast<std::size_t>(general));
      for (int i = 0; i < general; ++i)
        r.y[static_cast<std::size_t>(i)] = std::max(0.0, at(m_, ns_ + i));
    }
    return r;
  }

 private:
  // Per-thread storage of every array of a solve (no allocation once warm).
  struct Buffers {
    std::vector<double> T, shift, values;
    std::vector<Col> cols;
    std::vector<int> basis, nz;
  };
  static Buffers& buffers() {
    thread_local Buffers b;
    return b;
  }
  static std::vector<int>& nonzeros() { return buffers().nz; }
  // row-major tableau cell (i, j), in size_t so the product cannot overflow int
  std::size_t index(int i, int j) const {
    return static_cast<std::size_t>(i) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(j);
  }
  double& at(int i, int j) { return T_[index(i, j)]; }
  double at(int i, int j) const { return T_[index(i, j)]; }
  double rhs(int i) const { return at(i, width_ - 1); }

  int leaving_row(int enter) const {
    int leave = -1;
    double best = 0;
    for (int i = 0; i < m_; ++i) {
      if (at(i, enter) <= kEps) continue;
      const double ratio = rhs(i) / at(i, enter);
      if (leave < 0 || ratio < best - 1e-12 ||
          (ratio <= best + 1e-12 &&
           basis_[static_cast<std::size_t>(i)] < basis_[static_cast<std::size_t>(leave)])) {
        leave = i;
        best = ratio;
      }
    }
    return leave;
  }

  // The elimination runs over the pivot row's nonzero columns only: most of a row is the slack
  // identity's zeros (a 5-variable system with 10 bound rows has ~8 nonzeros in 24 columns).
  void pivot(int r, int c) {
    const double p = at(r, c);
    std::vector<int>& nz = nonzeros();
    nz.clear();
    for (int j = 0; j < width_; ++j)
      if (at(r, j) != 0.0) {
        at(r, j) /= p;
        nz.push_back(j);
      }
    for (int i = 0; i <= m_; ++i) {
      if (i == r) continue;
      const double f = at(i, c);
      if (f == 0.0) continue;
      for (const int j : nz) at(i, j) -= f * at(r, j);
    }
    basis_[static_cast<std::size_t>(r)] = c;
  }

  int n_;
  std::vector<double>& T_;
  const std::vector<FloatBound>& box_;
  std::vector<Col>& cols_;
  std::vector<double>& shift_;
  std::vector<int>& basis_;
  int nx_ = 0, tau_ = 0, ns_ = 0, m_ = 0, width_ = 0, row_ = 0;
};

}  // namespace

FilterResult float_slack_lp(int n, const std::vector<FloatBound>& box,
                            std::span<const FloatRow> rows) {
  Tableau t(n, box, static_cast<int>(rows.size()));
  if (t.rows() == 0) return {};
  for (const FloatRow& r : rows)
    t.add_row([&](int j) { return r.a[static_cast<std::size_t>(j)]; }, r.b);
  t.add_bounds();
  if (!t.solve()) return {};
  return t.result(static_cast<int>(rows.size()));
}

}  // namespace mmca::analysis::detail
