#include "lnt/float_ref.hpp"

#include "lnt/kernels.hpp"

#include <cmath>
#include <stdexcept>

namespace lnt {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// Gaussian pyramid step in double, no rounding.
std::vector<Vector3d> decimate_double(const rgb_image& f) {
    static const double w[5] = {1, 4, 6, 4, 1};
    const int dw = f.width / 2, dh = f.height / 2;
    std::vector<double> vsum(std::size_t(f.width) * 3);
    std::vector<Vector3d> out(std::size_t(dw) * dh);
    for (int i = 0; i < dh; ++i) {
        std::fill(vsum.begin(), vsum.end(), 0.0);
        for (int a = -2; a <= 2; ++a) {
            const uint8_t* row = f.row(clamp101(2 * i + a, f.height));
            for (std::size_t e = 0; e < vsum.size(); ++e) vsum[e] += w[a + 2] * row[e];
        }
        for (int j = 0; j < dw; ++j) {
            Vector3d s = Vector3d::Zero();
            for (int b = -2; b <= 2; ++b) {
                const int x = clamp101(2 * j + b, f.width);
                for (int c = 0; c < 3; ++c) s[c] += w[b + 2] * vsum[std::size_t(x) * 3 + c];
            }
            out[std::size_t(i) * dw + j] = s / 256.0;
        }
    }
    return out;
}

double l1(const Vector3d& a, const Vector3d& b) {
    return (a - b).cwiseAbs().sum();
}

} // namespace

float_model::float_model(const lnt_params& p) : p_(p), lut_(std::size_t(p.n)) {
    validate(p_);
}

void float_model::update_lut(const std::vector<model>& training) {
    std::vector<std::size_t> aside;
    for (std::size_t ti = 0; ti < training.size(); ++ti) {
        const model& t = training[ti];
        bool placed = false;
        for (model& l : lut_) {
            if (!l.used) continue;
            const Vector3d d = l.mu - t.mu;
            const Matrix3d s = l.cms / l.w + t.cms / t.w;
            if (d.dot(s.inverse() * d) > double(p_.th_match)) continue;
            l.mu = (l.mu * l.w + t.mu * t.w) / (l.w + t.w);
            l.cms += t.cms;
            l.w += t.w;
            while (l.w > double(p_.w_cap)) {
                l.w /= 2;
                l.cms /= 2;
            }
            placed = true;
            break;
        }
        if (placed) continue;
        for (model& l : lut_)
            if (!l.used) {
                l = t;
                placed = true;
                break;
            }
        if (!placed) aside.push_back(ti);
    }
    while (!aside.empty()) {
        std::size_t heaviest = 0, lightest = 0;
        for (std::size_t i = 1; i < aside.size(); ++i)
            if (training[aside[i]].w > training[aside[heaviest]].w) heaviest = i;
        for (std::size_t s = 1; s < lut_.size(); ++s)
            if (lut_[s].w < lut_[lightest].w) lightest = s;
        if (lut_[lightest].w >= training[aside[heaviest]].w) break;
        lut_[lightest] = training[aside[heaviest]];
        aside.erase(aside.begin() + std::ptrdiff_t(heaviest));
    }
}

float_result float_model::process(const rgb_image& frame, bool roi_valid) {
    if (frame.width != p_.width || frame.height != p_.height)
        throw std::invalid_argument("float_model: frame size differs from the parameters");
    const double scale = std::ldexp(1.0, -p_.shift);
    const std::vector<Vector3d> dec = decimate_double(frame);
    const int dw = p_.dec_width(), dh = p_.dec_height();
    float_result r;
    r.mu.setZero();
    r.var.setZero();

    if (roi_valid) {
        std::vector<Vector3d> roi;
        roi.reserve(std::size_t(p_.roi_pixels()));
        for (int y = 0; y < p_.roi_rows(); ++y)
            for (int x = 0; x < p_.roi_cols(); ++x)
                roi.push_back(dec[std::size_t(p_.roi_row + y) * dw + p_.roi_col + x]);
        const double n = double(roi.size());
        for (const Vector3d& z : roi) r.mu += z;
        r.mu /= n;
        for (const Vector3d& z : roi) r.var += (z - r.mu).cwiseAbs2();
        r.var /= n;
        last_valid_stats_ = std::make_pair(Vector3d(r.mu * scale), Vector3d(r.var * scale));

        // K-means on the shifted ROI values, L1 assignment, float centroids.
        std::vector<Vector3d> c(std::size_t(p_.k));
        const double top = double(p_.levels() - 1);
        for (int k = 0; k < p_.k; ++k) c[std::size_t(k)].setConstant(top * k / (p_.k - 1));
        const Vector3d mu_s = r.mu * scale;
        std::size_t nearest = 0;
        for (std::size_t k = 1; k < c.size(); ++k)
            if (l1(c[k], mu_s) < l1(c[nearest], mu_s)) nearest = k;
        c[nearest] = mu_s;
        std::vector<std::size_t> assign(roi.size());
        std::vector<double> wsum(c.size());
        for (int it = 0; it < p_.kmeans_max_iters; ++it) {
            ++r.kmeans_iters;
            std::vector<Vector3d> sums(c.size(), Vector3d::Zero());
            std::fill(wsum.begin(), wsum.end(), 0.0);
            for (std::size_t i = 0; i < roi.size(); ++i) {
                const Vector3d t = roi[i] * scale;
                std::size_t best = 0;
                for (std::size_t k = 1; k < c.size(); ++k)
                    if (l1(t, c[k]) < l1(t, c[best])) best = k;
                assign[i] = best;
                sums[best] += t;
                wsum[best] += 1;
            }
            double moved = 0;
            for (std::size_t k = 0; k < c.size(); ++k) {
                if (wsum[k] == 0) continue;
                const Vector3d next = sums[k] / wsum[k];
                moved = std::max(moved, (next - c[k]).cwiseAbs().maxCoeff());
                c[k] = next;
            }
            if (moved < 1e-9) break;
        }
        std::vector<model> training;
        for (std::size_t k = 0; k < c.size(); ++k) {
            if (wsum[k] == 0) continue;
            model t;
            t.used = true;
            t.mu = c[k];
            t.w = wsum[k];
            for (std::size_t i = 0; i < roi.size(); ++i)
                if (assign[i] == k) {
                    const Vector3d d = roi[i] * scale - c[k];
                    t.cms += d * d.transpose();
                }
            t.cms += Matrix3d::Identity() * t.w; // the same regularisation as the integer path
            training.push_back(t);
        }
        update_lut(training);
    }

    if (last_valid_stats_) {
        const Vector3d& mu_s = last_valid_stats_->first;
        const Vector3d& var_s = last_valid_stats_->second;
        std::vector<int> sums(std::size_t(dh), 0);
        for (int y = 0; y < dh; ++y)
            for (int x = 0; x < dw; ++x) {
                const Vector3d d = dec[std::size_t(y) * dw + x] * scale - mu_s;
                sums[std::size_t(y)] += (d.cwiseAbs2().array() <= var_s.array()).all() ? 0 : 1;
            }
        int best_d = 0;
        for (int y = 1; y < dh; ++y)
            if (sums[std::size_t(y) - 1] - sums[std::size_t(y)] > best_d)
                best_d = sums[std::size_t(y) - 1] - sums[std::size_t(y)], r.horizon = y;
    }

    struct scorer {
        Vector3d mu;
        Matrix3d icm;
    };
    std::vector<scorer> scorers;
    for (const model& l : lut_)
        if (l.used) scorers.push_back({l.mu, (l.cms / l.w).inverse()});
    r.mask = mask_image(p_.width, p_.height);
    for (int y = std::min(2 * r.horizon, p_.height); y < p_.height && !scorers.empty(); ++y) {
        const uint8_t* px = frame.row(y);
        for (int x = 0; x < p_.width; ++x, px += 3) {
            const Vector3d p(px[0] * scale, px[1] * scale, px[2] * scale);
            for (const scorer& s : scorers) {
                const Vector3d d = p - s.mu;
                if (d.dot(s.icm * d) <= double(p_.th_score)) {
                    r.mask.px[std::size_t(y) * p_.width + x] = 255;
                    ++r.navigable;
                    break;
                }
            }
        }
    }
    return r;
}

double mask_difference(const mask_image& a, const mask_image& b) {
    if (a.px.size() != b.px.size() || a.px.empty())
        throw std::invalid_argument("mask_difference: masks of different sizes");
    std::size_t diff = 0;
    for (std::size_t i = 0; i < a.px.size(); ++i) diff += (a.px[i] != 0) != (b.px[i] != 0);
    return double(diff) / double(a.px.size());
}

double mask_iou(const mask_image& a, const mask_image& b) {
    if (a.px.size() != b.px.size())
        throw std::invalid_argument("mask_iou: masks of different sizes");
    std::size_t inter = 0, uni = 0;
    for (std::size_t i = 0; i < a.px.size(); ++i) {
        const bool x = a.px[i] != 0, y = b.px[i] != 0;
        inter += x && y;
        uni += x || y;
    }
    return uni == 0 ? 1.0 : double(inter) / double(uni);
}

} // namespace lnt
