// Nelder–Mead downhill simplex minimisation (Nelder & Mead, "A simplex method
// for function minimization", Computer Journal 7, 1965), the derivative-free
// optimiser of Slam-O-matic (paper §II: "Nelder and Mead is a derivative-free
// optimization algorithm"). Fixed dimension, no allocation, deterministic.
#ifndef CARTOMATIC_SHARED_MAPPING_NELDER_MEAD_H_
#define CARTOMATIC_SHARED_MAPPING_NELDER_MEAD_H_

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

namespace cartomatic::mapping {

struct NelderMeadOptions {
  double reflection = 1.0;   // alpha: reflect the worst vertex through the centroid.
  double expansion = 2.0;    // gamma: go further when the reflection is the new best.
  double contraction = 0.5;  // rho: pull the worst vertex towards the centroid.
  double shrink = 0.5;       // sigma: shrink everything towards the best vertex.
  int max_iterations = 60;   // Cap on simplex transformations.
  // Converged when the spread of values over the simplex is below this...
  double value_tolerance = 1e-6;
  // ...and every vertex is within these of the best one (per dimension, same units as step).
  double size_tolerance_ratio = 0.02;  // Fraction of the initial step per dimension.
};

template <int N>
struct NelderMeadResult {
  Eigen::Matrix<double, N, 1> x;  // Best vertex.
  double value = 0.0;             // Objective at x.
  int iterations = 0;             // Simplex transformations done.
  int evaluations = 0;            // Objective evaluations.
  bool converged = false;         // Tolerances met before the iteration cap.
};

// Minimises f from x0 with an initial simplex of x0 plus step(k) along each axis.
// f: double(const Eigen::Matrix<double, N, 1>&). REQUIRES: step > 0.
template <int N, typename F>
NelderMeadResult<N> MinimizeNelderMead(F&& f, const Eigen::Matrix<double, N, 1>& x0,
                                       const Eigen::Matrix<double, N, 1>& step,
                                       const NelderMeadOptions& options = {}) {
  using Vec = Eigen::Matrix<double, N, 1>;
  std::array<Vec, N + 1> x;
  std::array<double, N + 1> v;
  NelderMeadResult<N> result;
  auto eval = [&](const Vec& p) {
    ++result.evaluations;
    return f(p);
  };
  x[0] = x0;
  v[0] = eval(x0);
  for (int k = 0; k < N; ++k) {
    x[k + 1] = x0;
    x[k + 1][k] += step[k];
    v[k + 1] = eval(x[k + 1]);
  }
  std::array<int, N + 1> order;
  for (int k = 0; k <= N; ++k) order[k] = k;
  const Vec size_tol = step * options.size_tolerance_ratio;

  for (; result.iterations < options.max_iterations; ++result.iterations) {
    std::sort(order.begin(), order.end(), [&](int a, int b) { return v[a] < v[b]; });
    const int best = order[0], worst = order[N], second_worst = order[N - 1];
    // Convergence: values flat and simplex small.
    bool small = true;
    for (int k = 1; k <= N && small; ++k) {
      small = ((x[order[k]] - x[best]).cwiseAbs().array() <= size_tol.array()).all();
    }
    if (small && v[worst] - v[best] <= options.value_tolerance) {
      result.converged = true;
      break;
    }
    Vec centroid = Vec::Zero();
    for (int k = 0; k < N; ++k) centroid += x[order[k]];
    centroid /= N;

    const Vec xr = centroid + options.reflection * (centroid - x[worst]);
    const double vr = eval(xr);
    if (vr < v[best]) {
      const Vec xe = centroid + options.expansion * (xr - centroid);
      const double ve = eval(xe);
      if (ve < vr) {
        x[worst] = xe, v[worst] = ve;
      } else {
        x[worst] = xr, v[worst] = vr;
      }
      continue;
    }
    if (vr < v[second_worst]) {
      x[worst] = xr, v[worst] = vr;
      continue;
    }
    // Contraction: outside if the reflection improved on the worst, else inside.
    const bool outside = vr < v[worst];
    const Vec xc = outside ? Vec(centroid + options.contraction * (xr - centroid))
                           : Vec(centroid + options.contraction * (x[worst] - centroid));
    const double vc = eval(xc);
    if (vc < (outside ? vr : v[worst])) {
      x[worst] = xc, v[worst] = vc;
      continue;
    }
    for (int k = 1; k <= N; ++k) {
      const int i = order[k];
      x[i] = x[best] + options.shrink * (x[i] - x[best]);
      v[i] = eval(x[i]);
    }
  }
  const int best = static_cast<int>(std::min_element(v.begin(), v.end()) - v.begin());
  result.x = x[best];
  result.value = v[best];
  return result;
}

}  // namespace cartomatic::mapping

#endif  // CARTOMATIC_SHARED_MAPPING_NELDER_MEAD_H_
