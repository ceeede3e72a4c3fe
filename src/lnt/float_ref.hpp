// Floating-point reference (double, Eigen): the same steps as the golden model without the
// integer shortcuts (true mean and variance, continuous shifted values, float centroids,
// (CM_L + CM_T)^-1 and CM^-1 by matrix inverse). It keeps its own LUT, so comparing its masks
// with the golden ones measures what the integer data path costs in quality.
#pragma once

#include "lnt/params.hpp"
#include "lnt/types.hpp"

#include <Eigen/Dense>

#include <optional>
#include <vector>

namespace lnt {

struct float_result {
    Eigen::Vector3d mu, var; // 8-bit units
    int horizon = 0;
    mask_image mask;
    uint64_t navigable = 0;
    int kmeans_iters = 0;
};

class float_model {
  public:
    explicit float_model(const lnt_params& p);
    float_result process(const rgb_image& frame, bool roi_valid = true);

  private:
    struct model {
        bool used = false;
        Eigen::Vector3d mu = Eigen::Vector3d::Zero();
        Eigen::Matrix3d cms = Eigen::Matrix3d::Zero();
        double w = 0;
    };
    void update_lut(const std::vector<model>& training);

    lnt_params p_;
    std::vector<model> lut_;
    std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> last_valid_stats_;
};

// Fraction of pixels where two masks differ.
double mask_difference(const mask_image& a, const mask_image& b);
// Intersection over union of the navigable (nonzero) pixels; 1 when both are empty.
double mask_iou(const mask_image& a, const mask_image& b);

} // namespace lnt
