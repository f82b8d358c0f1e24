// Multinomial logistic (softmax) regression on the standardised features: the same linear
// scores as the SVM on the device, trained on the cross-entropy of all three classes at once
// instead of three one-vs-rest hinge losses. Newton's method with backtracking: 51
// parameters, so the Hessian is small; deterministic, no random numbers.
#include <Eigen/Dense>
#include <cmath>

#include "lidarwx/train/training.hpp"

namespace lidarwx::train {
namespace {

constexpr Eigen::Index kD = static_cast<Eigen::Index>(kFeatureCount + 1);  // + bias
constexpr Eigen::Index kK = static_cast<Eigen::Index>(kClassCount);
constexpr Eigen::Index kP = kD * kK;
/// The bias is not regularised; this keeps the Hessian invertible along the direction that
/// shifts every class's bias equally (softmax is invariant to it).
constexpr double kBiasRidge = 1e-9;

struct Problem {
  Eigen::MatrixXd z;       // n x kD, last column 1
  Eigen::VectorXi y;       // class per row
  Eigen::VectorXd weight;  // class balance
  double inv_cost = 1.0;   // 1 / C
};

/// Objective sum_i weight_i * cross-entropy_i + ||W||^2 / (2C), with its gradient and Hessian
/// when asked. theta is class-major: theta[c * kD + f].
double objective(const Problem& p, const Eigen::VectorXd& theta, Eigen::VectorXd* grad,
                 Eigen::MatrixXd* hess) {
  const Eigen::Index n = p.z.rows();
  const Eigen::Map<const Eigen::MatrixXd> w(theta.data(), kD, kK);  // column c = class c
  const Eigen::MatrixXd scores = p.z * w;                            // n x kK
  double value = 0.0;
  if (grad != nullptr) grad->setZero(kP);
  if (hess != nullptr) hess->setZero(kP, kP);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double top = scores.row(i).maxCoeff();
    Eigen::Matrix<double, 1, Eigen::Dynamic> e = (scores.row(i).array() - top).exp();
    const double sum = e.sum();
    const Eigen::Matrix<double, 1, Eigen::Dynamic> prob = e / sum;
    value += p.weight(i) * (std::log(sum) + top - scores(i, p.y(i)));
    if (grad != nullptr) {
      for (Eigen::Index c = 0; c < kK; ++c) {
        const double r = prob(c) - (c == p.y(i) ? 1.0 : 0.0);
        grad->segment(c * kD, kD) += p.weight(i) * r * p.z.row(i).transpose();
      }
    }
    if (hess != nullptr) {
      const Eigen::MatrixXd outer = p.z.row(i).transpose() * p.z.row(i);
      for (Eigen::Index a = 0; a < kK; ++a) {
        for (Eigen::Index b = 0; b < kK; ++b) {
          const double h = prob(a) * ((a == b ? 1.0 : 0.0) - prob(b));
          hess->block(a * kD, b * kD, kD, kD) += p.weight(i) * h * outer;
        }
      }
    }
  }
  for (Eigen::Index c = 0; c < kK; ++c) {
    for (Eigen::Index f = 0; f < kD; ++f) {
      const double lambda = f + 1 == kD ? kBiasRidge : p.inv_cost;
      const double t = theta(c * kD + f);
      value += 0.5 * lambda * t * t;
      if (grad != nullptr) (*grad)(c * kD + f) += lambda * t;
      if (hess != nullptr) (*hess)(c * kD + f, c * kD + f) += lambda;
    }
  }
  return value;
}

}  // namespace

FloatModel fit_softmax(const std::vector<Frame>& frames, double cost, FeatureSet set) {
  FloatModel model = standardisation_of(frames);
  Problem p;
  const auto n = static_cast<Eigen::Index>(frames.size());
  p.z.resize(n, kD);
  p.y.resize(n);
  p.weight.resize(n);
  p.inv_cost = 1.0 / cost;
  std::array<double, kClassCount> frequency{};
  for (const Frame& f : frames) {
    frequency[static_cast<std::size_t>(f.cls)] += 1.0;
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const Frame& frame = frames[static_cast<std::size_t>(i)];
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      // A feature outside the set is 0 everywhere: its weight stays exactly 0.
      p.z(i, static_cast<Eigen::Index>(f)) =
          uses(set, f) ? z_value(model, frame.features, f) : 0.0;
    }
    p.z(i, kD - 1) = 1.0;
    const auto c = static_cast<std::size_t>(frame.cls);
    p.y(i) = static_cast<int>(c);
    p.weight(i) = static_cast<double>(frames.size()) / (kClassCount * frequency[c]);
  }
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(kP);
  Eigen::VectorXd grad;
  Eigen::MatrixXd hess;
  double value = objective(p, theta, &grad, &hess);
  for (int iteration = 0; iteration < 200 && grad.norm() > 1e-8 * static_cast<double>(n); ++iteration) {
    const Eigen::VectorXd step = hess.ldlt().solve(-grad);
    double t = 1.0;  // backtracking (Armijo)
    Eigen::VectorXd next = theta + step;
    double next_value = objective(p, next, nullptr, nullptr);
    while (next_value > value + 1e-4 * t * grad.dot(step) && t > 1e-10) {
      t *= 0.5;
      next = theta + t * step;
      next_value = objective(p, next, nullptr, nullptr);
    }
    theta = next;
    value = objective(p, theta, &grad, &hess);
  }
  for (std::size_t c = 0; c < kClassCount; ++c) {
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      model.weight[c][f] = theta(static_cast<Eigen::Index>(c) * kD + static_cast<Eigen::Index>(f));
    }
    model.bias[c] = theta(static_cast<Eigen::Index>(c) * kD + kD - 1);
  }
  return model;
}

}  // namespace lidarwx::train
