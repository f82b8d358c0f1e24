// Standardisation and the one-vs-rest linear SVM (liblinear), grouped cross-validation.
#include <linear.h>

#include <cmath>
#include <cstdlib>

#include "lidarwx/train/training.hpp"

namespace lidarwx::train {
namespace {

void quiet(const char* /*text*/) {}

void standardisation(const std::vector<Frame>& frames, FloatModel* model) {
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    double sum = 0.0, max_abs = 0.0;
    std::size_t n = 0;
    for (const Frame& frame : frames) {
      if (frame.features.valid(static_cast<Feature>(f))) {
        sum += frame.features.value[f];
        max_abs = std::fmax(max_abs, std::fabs(frame.features.value[f]));
        ++n;
      }
    }
    const double mean = n == 0 ? 0.0 : sum / static_cast<double>(n);
    double squares = 0.0;  // invalid features take the mean: they add nothing
    for (const Frame& frame : frames) {
      if (frame.features.valid(static_cast<Feature>(f))) {
        const double d = frame.features.value[f] - mean;
        squares += d * d;
      }
    }
    const double sd = std::sqrt(squares / static_cast<double>(frames.size()));
    model->mean[f] = mean;
    model->inv_std[f] = sd > 1e-12 * std::fmax(1.0, std::fabs(mean)) ? 1.0 / sd : 0.0;
    model->max_abs[f] = max_abs;
  }
}

}  // namespace

double z_value(const FloatModel& model, const FeatureVector& x, std::size_t f) {
  return x.valid(static_cast<Feature>(f)) ? (x.value[f] - model.mean[f]) * model.inv_std[f] : 0.0;
}

FloatModel standardisation_of(const std::vector<Frame>& frames) {
  FloatModel model;
  standardisation(frames, &model);
  return model;
}

const char* to_string(FeatureSet set) {
  switch (set) {
    case FeatureSet::isolated_returns: return "isolated";
    case FeatureSet::robust: return "robust";
    case FeatureSet::paper_isolated: return "paper-isolated";
    case FeatureSet::all: return "all";
    case FeatureSet::intensity_free: return "intensity-free";
  }
  return "?";
}

bool uses(FeatureSet set, std::size_t feature) {
  switch (set) {
    case FeatureSet::isolated_returns:
      return feature >= kPaperFeatureCount && feature < kFirstRobustFeature;
    case FeatureSet::robust: return feature >= kFirstRobustFeature && feature < kFeatureCount;
    case FeatureSet::paper_isolated: return feature < kFirstRobustFeature;
    case FeatureSet::all: return feature < kFeatureCount;
    case FeatureSet::intensity_free:
      return feature >= kFirstRobustFeature &&
             feature < static_cast<std::size_t>(Feature::rel_intensity) &&
             feature != static_cast<std::size_t>(Feature::empty_band3);
  }
  return false;
}

FloatModel fit(const std::vector<Frame>& frames, double cost, FeatureSet set) {
  FloatModel model;
  standardisation(frames, &model);
  const std::size_t row = kFeatureCount + 2;  // features, bias, terminator
  std::vector<feature_node> nodes(frames.size() * row);
  std::vector<feature_node*> x(frames.size());
  std::vector<double> y(frames.size());
  std::array<double, kClassCount> frequency{};
  for (std::size_t i = 0; i < frames.size(); ++i) {
    feature_node* node = &nodes[i * row];
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      // A feature outside the set is 0 everywhere: its weight stays exactly 0.
      const double z = uses(set, f) ? z_value(model, frames[i].features, f) : 0.0;
      node[f] = {static_cast<int>(f + 1), z};
    }
    node[kFeatureCount] = {static_cast<int>(kFeatureCount + 1), 1.0};
    node[kFeatureCount + 1] = {-1, 0.0};
    x[i] = node;
    y[i] = static_cast<double>(frames[i].cls);
    frequency[static_cast<std::size_t>(frames[i].cls)] += 1.0;
  }
  problem prob{};
  prob.l = static_cast<int>(frames.size());
  prob.n = static_cast<int>(kFeatureCount + 1);
  prob.y = y.data();
  prob.x = x.data();
  prob.bias = 1.0;
  std::array<int, kClassCount> labels{0, 1, 2};
  std::array<double, kClassCount> weights{};
  for (std::size_t c = 0; c < kClassCount; ++c) {  // inversely proportional to frequency
    weights[c] = frequency[c] > 0.0
                     ? static_cast<double>(frames.size()) / (kClassCount * frequency[c]) : 1.0;
  }
  parameter param{};
  param.solver_type = L2R_L2LOSS_SVC;  // primal trust-region Newton: no random numbers
  param.eps = 0.001;
  param.C = cost;
  param.nr_weight = static_cast<int>(kClassCount);
  param.weight_label = labels.data();
  param.weight = weights.data();
  param.p = 0.1;
  set_print_string_function(quiet);
  std::srand(1);
  struct model* trained = ::train(&prob, &param);
  for (std::size_t c = 0; c < kClassCount; ++c) {
    model.bias[c] = -1e6;  // a class absent from the training frames is never chosen
  }
  for (int k = 0; k < trained->nr_class; ++k) {
    const auto c = static_cast<std::size_t>(trained->label[k]);
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      model.weight[c][f] = get_decfun_coef(trained, static_cast<int>(f + 1), k);
    }
    model.bias[c] = get_decfun_bias(trained, k);
  }
  free_and_destroy_model(&trained);
  return model;
}

std::array<double, kClassCount> margins(const FloatModel& model, const FeatureVector& x) {
  std::array<double, kClassCount> m{};
  for (std::size_t c = 0; c < kClassCount; ++c) {
    m[c] = model.bias[c];
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      m[c] += model.weight[c][f] * z_value(model, x, f);
    }
  }
  return m;
}

WeatherClass predict(const FloatModel& model, const FeatureVector& x) {
  const std::array<double, kClassCount> m = margins(model, x);
  std::size_t best = 0;
  for (std::size_t c = 1; c < kClassCount; ++c) {
    best = m[c] > m[best] ? c : best;
  }
  return static_cast<WeatherClass>(best);
}

std::vector<Fold> source_folds(const std::vector<Frame>& frames) {
  std::vector<Fold> folds;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    bool seen = false;
    for (const Fold& fold : folds) {
      seen = seen || fold.source == frames[i].source;
    }
    if (!seen) {
      folds.push_back(Fold{frames[i].source, {}, {}});
    }
  }
  for (Fold& fold : folds) {
    for (std::size_t i = 0; i < frames.size(); ++i) {
      (frames[i].source == fold.source ? fold.validation : fold.train).push_back(i);
    }
  }
  return folds;
}

const char* to_string(Classifier classifier) {
  switch (classifier) {
    case Classifier::svm: return "svm";
    case Classifier::softmax: return "softmax";
    case Classifier::best: return "best";
  }
  return "?";
}

std::size_t choose_model(const std::vector<CvScore>& cv) {
  // The one-standard-error rule (Hastie, Tibshirani, Friedman, The Elements of Statistical
  // Learning, 7.10), with the standard error of the best score from the jackknife over
  // sources. The family: softmax regression unless the SVM's best score beats softmax's best
  // by more than that error (softmax's probabilities are its own maximum-likelihood fit, not
  // a temperature laid over hinge-loss margins). In the family, the simplest entry whose
  // score is within one standard error of the family's best: a difference smaller than the
  // error is noise of the few dozen validation sources, and the simpler model carries better
  // to scenes unlike the training ones. Simpler is fewer features first (the isolated-return
  // counts do not depend on the scene), then the smaller C (stronger regularisation).
  auto family_best = [&cv](Classifier family) {
    const CvScore* b = nullptr;
    for (const CvScore& s : cv) {
      b = s.classifier == family && (b == nullptr || s.mean_iou > b->mean_iou) ? &s : b;
    }
    return b;  // null when the family was not trained
  };
  const CvScore* svm_best = family_best(Classifier::svm);
  const CvScore* softmax_best = family_best(Classifier::softmax);
  const Classifier family =
      softmax_best != nullptr &&
              !(svm_best != nullptr &&
                svm_best->mean_iou > softmax_best->mean_iou + softmax_best->standard_error)
          ? Classifier::softmax
          : Classifier::svm;
  const CvScore& best = *(family == Classifier::svm ? svm_best : softmax_best);
  const double threshold = best.mean_iou - best.standard_error;
  std::size_t chosen = cv.size();
  for (std::size_t i = 0; i < cv.size(); ++i) {
    if (cv[i].classifier != family || cv[i].mean_iou < threshold) {
      continue;
    }
    const bool simpler =
        chosen == cv.size() || cv[i].features < cv[chosen].features ||
        (cv[i].features == cv[chosen].features && cv[i].cost < cv[chosen].cost);
    chosen = simpler ? i : chosen;
  }
  return chosen;  // the family's best itself always qualifies
}

TrainResult train_model(const std::vector<Frame>& frames, Classifier classifier,
                        const std::vector<FeatureSet>& sets, bool regression_on_class_features) {
  TrainResult result;
  const std::vector<Fold> folds = source_folds(frames);
  // Out-of-fold margins of every (feature set, family, C): the calibration is fitted on
  // frames of sources the fold's model has not seen, like the test frames.
  std::vector<std::vector<std::array<double, kClassCount>>> oof_margins;
  std::vector<std::vector<WeatherClass>> oof_truth;
  std::vector<Classifier> families;
  if (classifier != Classifier::softmax) families.push_back(Classifier::svm);
  if (classifier != Classifier::svm) families.push_back(Classifier::softmax);
  auto fit_family = [](Classifier family, const std::vector<Frame>& subset, double cost,
                       FeatureSet set) {
    return family == Classifier::svm ? fit(subset, cost, set) : fit_softmax(subset, cost, set);
  };
  const std::vector<FeatureSet> feature_sets =
      sets.empty() ? std::vector<FeatureSet>(kFeatureSets.begin(), kFeatureSets.end()) : sets;
  struct Config {
    FeatureSet set;
    Classifier family;
    double cost;
  };
  std::vector<Config> configs;
  for (const FeatureSet set : feature_sets) {
    for (const Classifier family : families) {
      for (const double cost : kCostGrid) {
        configs.push_back(Config{set, family, cost});
      }
    }
  }
  for (const Config& config : configs) {
    std::vector<Confusion> per_fold;
    std::vector<std::array<double, kClassCount>> oof;
    std::vector<WeatherClass> truth;
    for (const Fold& fold : folds) {
      if (fold.train.empty()) {
        continue;
      }
      std::vector<Frame> subset;
      for (const std::size_t i : fold.train) {
        subset.push_back(frames[i]);
      }
      const FloatModel m = fit_family(config.family, subset, config.cost, config.set);
      Confusion this_fold;
      for (const std::size_t i : fold.validation) {
        this_fold.add(frames[i].cls, predict(m, frames[i].features));
        oof.push_back(margins(m, frames[i].features));
        truth.push_back(frames[i].cls);
      }
      per_fold.push_back(this_fold);
    }
    Confusion pooled;  // over all validation folds
    for (const Confusion& fold : per_fold) {
      pooled += fold;
    }
    result.cv.push_back(CvScore{config.family, config.cost, pooled.mean_iou(),
                                jackknife_standard_error(per_fold), config.set});
    oof_margins.push_back(std::move(oof));
    oof_truth.push_back(std::move(truth));
  }
  const std::size_t chosen = choose_model(result.cv);
  result.classifier = result.cv[chosen].classifier;
  result.features = result.cv[chosen].features;
  result.cost = result.cv[chosen].cost;
  result.float_model = fit_family(result.classifier, frames, result.cost, result.features);
  result.float_model.temperature = fit_temperature(oof_margins[chosen], oof_truth[chosen]);
  const FeatureSet heads = regression_on_class_features ? result.features : FeatureSet::all;
  fit_regression(frames, &result.float_model, heads);
  fit_intervals(frames, &result.float_model, &result.mor_coverage, &result.rain_coverage, heads);
  result.device = to_device(result.float_model, &result.clipped);
  result.novelty = fit_novelty(frames, &result.device);
  return result;
}

}  // namespace lidarwx::train
