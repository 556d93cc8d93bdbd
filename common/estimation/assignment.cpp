#include "common/estimation/assignment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/estimation/errors.hpp"

namespace nextview::estimation {

std::optional<std::vector<int>> SolveAssignment(const Eigen::MatrixXd& cost) {
  const auto n = static_cast<int>(cost.rows());
  const auto m = static_cast<int>(cost.cols());
  if (n > m) throw InvalidInput(InvalidInputKind::kInvalidArgument, "assignment needs rows <= cols");
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) {
      const double c = cost(i, j);
      if (std::isnan(c) || c == -std::numeric_limits<double>::infinity()) {
        throw InvalidInput(InvalidInputKind::kNonFinite, "assignment cost is NaN or -infinity");
      }
    }
  }
  if (n == 0) return std::vector<int>{};

  // 1-based with column 0 as the virtual start: u, v are the dual potentials, row_of[j] the
  // row matched to column j, way[j] the previous column on the augmenting path.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0);
  std::vector<double> v(m + 1, 0.0);
  std::vector<int> row_of(m + 1, 0);
  std::vector<int> way(m + 1, 0);
  std::vector<double> min_slack(m + 1);
  std::vector<char> used(m + 1);
  for (int i = 1; i <= n; ++i) {
    row_of[0] = i;
    int j0 = 0;
    std::fill(min_slack.begin(), min_slack.end(), inf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[j0] = 1;
      const int i0 = row_of[j0];
      double delta = inf;
      int j1 = -1;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double c = cost(i0 - 1, j - 1);
        if (c < inf) {
          const double slack = c - u[i0] - v[j];
          if (slack < min_slack[j]) {
            min_slack[j] = slack;
            way[j] = j0;
          }
        }
        if (min_slack[j] < delta) {
          delta = min_slack[j];
          j1 = j;
        }
      }
      if (j1 < 0) return std::nullopt;  // no finite edge leaves the alternating tree
      for (int j = 0; j <= m; ++j) {
        if (used[j]) {
          u[row_of[j]] += delta;
          v[j] -= delta;
        } else if (min_slack[j] < inf) {
          min_slack[j] -= delta;
        }
      }
      j0 = j1;
    } while (row_of[j0] != 0);
    do {
      const int j1 = way[j0];
      row_of[j0] = row_of[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> column_of_row(n, -1);
  for (int j = 1; j <= m; ++j) {
    if (row_of[j] != 0) column_of_row[row_of[j] - 1] = j - 1;
  }
  return column_of_row;
}

}  // namespace nextview::estimation
