// The embedded default stream: procedural terrain seen from a rover, with ground truth.
//
// Every frame: a sky gradient; a horizon that drifts and tilts; textured ground (two noise
// octaves and grain) whose terrain type changes every few frames, with a slow colour drift
// inside each type; rocks (not navigable) that grow as the rover approaches; and a shadow band
// (navigable) sweeping across. Terrain changes every 5 frames so the LUT, N = 6 slots, fills
// by addition, keeps updating within a terrain, and must replace or discard once full.
// Rocks are dark and bluish, unlike every terrain, so no learned ground model claims them.
#include "streams/streams.hpp"

#include <algorithm>
#include <cmath>

namespace lnt::streams {
namespace {

uint64_t mix64(uint64_t x) {
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}
// Uniform in [0, 1) from a few integers.
double unit(uint64_t a, uint64_t b, uint64_t c = 0, uint64_t d = 0) {
    return double(mix64(mix64(mix64(a * 0x100000001b3ull + b) + c) ^ d) >> 11) * 0x1.0p-53;
}

// Bilinear value noise on a lattice of `cell` pixels; deterministic in (seed, salt).
class value_noise {
  public:
    value_noise(uint64_t seed, uint64_t salt, int width, int height, int cell)
        : cell_(cell), cols_(width / cell + 2), rows_(height / cell + 2),
          grid_(std::size_t(cols_) * rows_) {
        for (int r = 0; r < rows_; ++r)
            for (int c = 0; c < cols_; ++c)
                grid_[std::size_t(r) * cols_ + c] = unit(seed, salt, r, c);
    }
    double at(int x, int y) const {
        const double fx = double(x) / cell_, fy = double(y) / cell_;
        const int cx = int(fx), cy = int(fy);
        const double tx = fx - cx, ty = fy - cy;
        const double* g0 = &grid_[std::size_t(cy) * cols_ + cx];
        const double* g1 = g0 + cols_;
        return (g0[0] * (1 - tx) + g0[1] * tx) * (1 - ty) + (g1[0] * (1 - tx) + g1[1] * tx) * ty;
    }

  private:
    int cell_, cols_, rows_;
    std::vector<double> grid_;
};

struct terrain_type {
    double base[3];   // mean colour
    double second[3]; // the second tone the noise blends towards
    double grain;     // per-pixel noise amplitude
};
// Sand, dry grass, grey gravel, red soil, dark loam, pale dust: distinct in the 5-bit space.
constexpr terrain_type terrains[] = {
    {{176, 138, 96}, {150, 112, 78}, 10},   {{112, 128, 62}, {88, 104, 50}, 12},
    {{152, 146, 136}, {126, 120, 112}, 12}, {{160, 84, 60}, {132, 66, 48}, 10},
    {{84, 66, 50}, {64, 50, 40}, 8},        {{204, 190, 168}, {180, 166, 146}, 9},
};
constexpr int terrain_frames = 5;

struct rock {
    double cx, cy, rx, ry;
    double colour[3];
};

} // namespace

synthetic_frame render_synthetic(uint32_t seed, int index, int width, int height) {
    synthetic_frame out{rgb_image(width, height), mask_image(width, height)};
    const double w = width, h = height, f = index;
    const double pi = 3.14159265358979323846;

    // Horizon: y = base + tilt * (x - W/2), both drifting with the frame index.
    const double phase = unit(seed, 1) * 2 * pi;
    const double horizon_mid = h * (0.36 + 0.07 * std::sin(2 * pi * f / 23 + phase));
    const double tilt = 0.035 * std::sin(2 * pi * f / 17 + phase * 0.5);

    const int type_count = int(sizeof(terrains) / sizeof(terrains[0]));
    const terrain_type& t =
        terrains[(index / terrain_frames + int(seed % type_count)) % type_count];
    // Slow drift inside a terrain period: the learned models keep updating.
    const double drift = 6.0 * std::sin(2 * pi * f / 7 + phase);
    const double sun = 1.0 + 0.05 * std::sin(2 * pi * f / 11);

    const value_noise coarse(seed, 100 + uint64_t(index / terrain_frames), width, height, 48);
    const value_noise fine(seed, 200 + uint64_t(index), width, height, 8);
    const value_noise clouds(seed, 300 + uint64_t(index / 4), width, height, 64);

    // Rocks: fixed per terrain period, moving down and growing as the rover advances.
    std::vector<rock> rocks;
    const int period = index / terrain_frames, step = index % terrain_frames;
    const int rock_count = 4 + int(unit(seed, 400, uint64_t(period)) * 5);
    for (int i = 0; i < rock_count; ++i) {
        const double u = unit(seed, 401, uint64_t(period), uint64_t(i));
        const double v = unit(seed, 402, uint64_t(period), uint64_t(i));
        const double cy = horizon_mid + (h - horizon_mid) * (0.15 + 0.75 * v) + step * 9.0;
        const double depth = (cy - horizon_mid) / (h - horizon_mid);
        const double size = 6 + 30 * depth * (0.5 + unit(seed, 403, uint64_t(period), uint64_t(i)));
        const double grey = 40 + 40 * unit(seed, 404, uint64_t(period), uint64_t(i));
        rocks.push_back({w * u, cy, size * 1.5, size, {grey * 0.9, grey * 0.95, grey * 1.15}});
    }

    // Shadow band: a slanted stripe sweeping across the ground.
    const double shadow_x = std::fmod(f * 53.0 + unit(seed, 500) * w, w * 1.6) - w * 0.3;
    const double shadow_half = 25 + 20 * unit(seed, 501, uint64_t(index / 3));

    for (int y = 0; y < height; ++y) {
        uint8_t* px = out.image.row(y);
        uint8_t* truth = out.truth.px.data() + std::size_t(y) * width;
        for (int x = 0; x < width; ++x, px += 3) {
            const double hy = horizon_mid + tilt * (x - w / 2);
            const double grain =
                (unit(seed, uint64_t(index) * 7919 + 11, uint64_t(y), uint64_t(x)) - 0.5);
            double c[3];
            bool navigable = false;
            if (y < hy) {
                const double s = double(y) / std::max(hy, 1.0);
                const double cl = std::max(0.0, clouds.at(x, y) - 0.55) * 2.2;
                const double sky[3] = {110 + 60 * s, 150 + 45 * s, 215 + 25 * s};
                for (int k = 0; k < 3; ++k) c[k] = sky[k] * (1 - cl) + 235 * cl + grain * 4;
            } else {
                const double blend =
                    std::clamp(coarse.at(x, y) * 0.7 + fine.at(x, y) * 0.3, 0.0, 1.0);
                for (int k = 0; k < 3; ++k)
                    c[k] = (t.base[k] * (1 - blend) + t.second[k] * blend + drift) * sun +
                           grain * 2 * t.grain;
                navigable = true;
                for (const rock& r : rocks) {
                    const double dx = (x - r.cx) / r.rx, dy = (y - r.cy) / r.ry;
                    const double d2 = dx * dx + dy * dy;
                    if (d2 > 1) continue;
                    const double shade = 1.15 - 0.45 * (dy + 1) / 2 - 0.1 * dx;
                    for (int k = 0; k < 3; ++k) c[k] = r.colour[k] * shade + grain * 10;
                    navigable = false;
                    break;
                }
                const double sx = x - (shadow_x + 0.6 * (y - h));
                if (std::abs(sx) < shadow_half)
                    for (double& v : c) v *= 0.7;
            }
            for (int k = 0; k < 3; ++k) px[k] = uint8_t(std::clamp(std::lround(c[k]), 0l, 255l));
            truth[x] = navigable ? 255 : 0;
        }
    }
    return out;
}

} // namespace lnt::streams
