// SPDX-License-Identifier: MIT
#include "editor_tools/lib/train/svm_training.h"

#include <libsvm/svm.h>

#include <algorithm>
#include <cstdlib>
#include <limits>

namespace flinch::tools {
namespace {

// libsvm prints its progress on stdout unless told otherwise.
void quiet(const char*) {}

}  // namespace

FeatureScaling fit_scaling(std::span<const std::vector<double>> rows) {
  FeatureScaling s;
  if (rows.empty()) return s;
  const size_t d = rows.front().size();
  s.lo.assign(d, std::numeric_limits<double>::infinity());
  s.hi.assign(d, -std::numeric_limits<double>::infinity());
  for (const auto& row : rows) {
    for (size_t f = 0; f < d; ++f) {
      s.lo[f] = std::min(s.lo[f], row[f]);
      s.hi[f] = std::max(s.hi[f], row[f]);
    }
  }
  return s;
}

struct SvmModel::Data {
  std::vector<svm_node> nodes;  // every row's nodes, each row ended by index -1
  std::vector<svm_node*> rows;
  std::vector<double> labels;
  svm_problem problem{};
  svm_parameter param{};
  svm_model* model = nullptr;
  size_t width = 0;
  ~Data() {
    if (model != nullptr) svm_free_and_destroy_model(&model);
  }
};

SvmModel::SvmModel(SvmModel&&) noexcept = default;
SvmModel& SvmModel::operator=(SvmModel&&) noexcept = default;
SvmModel::~SvmModel() = default;

Result<SvmModel> SvmModel::train(std::span<const std::vector<double>> rows,
                                 std::span<const int32_t> labels, const SvmParams& params) {
  if (rows.empty() || rows.size() != labels.size()) {
    return Error{ErrorCode::kInvalidArgument, "svm: no training rows, or labels do not match them"};
  }
  const size_t d = rows.front().size();
  SvmModel m;
  m.data_ = std::make_unique<Data>();
  Data& data = *m.data_;
  data.width = d;
  data.nodes.reserve(rows.size() * (d + 1));
  for (const auto& row : rows) {
    if (row.size() != d)
      return Error{ErrorCode::kInvalidArgument, "svm: training rows differ in width"};
    for (size_t f = 0; f < d; ++f) data.nodes.push_back(svm_node{static_cast<int>(f) + 1, row[f]});
    data.nodes.push_back(svm_node{-1, 0.0});
  }
  for (size_t r = 0; r < rows.size(); ++r) data.rows.push_back(&data.nodes[r * (d + 1)]);
  for (int32_t y : labels) data.labels.push_back(static_cast<double>(y));
  data.problem.l = static_cast<int>(rows.size());
  data.problem.y = data.labels.data();
  data.problem.x = data.rows.data();
  svm_parameter& p = data.param;
  p.svm_type = C_SVC;
  p.kernel_type = POLY;
  p.degree = params.kernel.degree;
  p.gamma = params.kernel.gamma;
  p.coef0 = params.kernel.coef0;
  p.cache_size = params.cache_mb;
  p.eps = params.eps;
  p.C = params.c;
  p.shrinking = 1;
  p.probability = 0;
  if (const char* why = svm_check_parameter(&data.problem, &p); why != nullptr) {
    return Error{ErrorCode::kInvalidArgument, std::string("svm: ") + why};
  }
  svm_set_print_string_function(quiet);
  data.model = svm_train(&data.problem, &p);
  return m;
}

int32_t SvmModel::predict(std::span<const double> scaled_row) const {
  // Reused per thread, so that a benchmark of svm_predict does not time our allocation.
  thread_local std::vector<svm_node> x;
  x.clear();
  for (size_t f = 0; f < scaled_row.size(); ++f) {
    x.push_back(svm_node{static_cast<int>(f) + 1, scaled_row[f]});
  }
  x.push_back(svm_node{-1, 0.0});
  return static_cast<int32_t>(svm_predict(data_->model, x.data()));
}

namespace {

// libsvm frees a model's arrays with free(): they must come from malloc.
template <typename T>
T* malloc_copy(std::span<const T> values) {
  T* out = static_cast<T*>(std::calloc(std::max<size_t>(values.size(), 1), sizeof(T)));
  std::copy(values.begin(), values.end(), out);
  return out;
}

}  // namespace

Result<SvmModel> SvmModel::from_def(const ClassifierDef& def) {
  if (Status s = def.validate(); !s.ok()) return s.error();
  const size_t d = def.feature_names.size();
  const size_t l = def.support_vectors.size() / d;
  const int k = static_cast<int>(def.labels.size());
  SvmModel m;
  m.data_ = std::make_unique<Data>();
  Data& data = *m.data_;
  data.width = d;
  data.nodes.reserve(l * (d + 1));
  for (size_t i = 0; i < l; ++i) {
    for (size_t f = 0; f < d; ++f) {
      data.nodes.push_back(svm_node{static_cast<int>(f) + 1, def.support_vectors[i * d + f]});
    }
    data.nodes.push_back(svm_node{-1, 0.0});
  }
  auto* model = static_cast<svm_model*>(std::calloc(1, sizeof(svm_model)));
  model->param.svm_type = C_SVC;
  model->param.kernel_type = POLY;
  model->param.degree = def.kernel.degree;
  model->param.gamma = def.kernel.gamma;
  model->param.coef0 = def.kernel.coef0;
  model->nr_class = k;
  model->l = static_cast<int>(l);
  model->SV = static_cast<svm_node**>(std::calloc(std::max<size_t>(l, 1), sizeof(svm_node*)));
  for (size_t i = 0; i < l; ++i) model->SV[i] = &data.nodes[i * (d + 1)];
  model->sv_coef = static_cast<double**>(std::calloc(static_cast<size_t>(k - 1), sizeof(double*)));
  for (int c = 0; c < k - 1; ++c) {
    model->sv_coef[c] = malloc_copy(
        std::span<const double>(def.coefficients).subspan(static_cast<size_t>(c) * l, l));
  }
  model->rho = malloc_copy(std::span<const double>(def.rho));
  std::vector<int> labels(def.labels.begin(), def.labels.end());
  model->label = malloc_copy(std::span<const int>(labels));
  std::vector<int> counts(def.class_sv_counts.begin(), def.class_sv_counts.end());
  model->nSV = malloc_copy(std::span<const int>(counts));
  model->free_sv = 0;  // the nodes belong to Data
  data.model = model;
  return m;
}

ClassifierDef SvmModel::to_def(std::vector<std::string> feature_names,
                               FeatureScaling scaling) const {
  const svm_model* model = data_->model;
  const size_t d = data_->width;
  const int k = svm_get_nr_class(model);
  ClassifierDef def;
  def.feature_names = std::move(feature_names);
  def.scaling = std::move(scaling);
  def.kernel = PolyKernel{model->param.gamma, model->param.coef0, model->param.degree};
  std::vector<int> labels(static_cast<size_t>(k));
  svm_get_labels(model, labels.data());
  def.labels.assign(labels.begin(), labels.end());
  def.class_sv_counts.assign(model->nSV, model->nSV + k);
  const int l = model->l;
  def.support_vectors.assign(static_cast<size_t>(l) * d, 0.0);
  for (int i = 0; i < l; ++i) {
    for (const svm_node* n = model->SV[i]; n->index != -1; ++n) {
      def.support_vectors[static_cast<size_t>(i) * d + static_cast<size_t>(n->index - 1)] =
          n->value;
    }
  }
  for (int c = 0; c < k - 1; ++c) {
    def.coefficients.insert(def.coefficients.end(), model->sv_coef[c], model->sv_coef[c] + l);
  }
  def.rho.assign(model->rho, model->rho + k * (k - 1) / 2);
  return def;
}

}  // namespace flinch::tools
