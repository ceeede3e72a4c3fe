// The embedded default stream: procedural terrain seen from a rover, with ground truth.
//
// Every frame: a sky gradient; a horizon that drifts and tilts; textured ground (two noise
// octaves and grain) whose terrain type changes every few frames, with a slow colour drift
// inside each type; rocks (not navigable) that grow as the rover approaches; and a shadow band
// (navigable) sweeping across. Terrain changes every 5 frames so the LUT, N = 6 slots, fills
// by addition, keeps updating within a terrain, and must replace or discard once full.
// Rocks are dark and bluish, unlike every terrain, so no learned ground model claims them.
// With `depth=N` a texture of exactly N histogram keys covers the ROI (paint_depth_texture).
#include "streams/streams.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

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
    // One row of the noise: at(x) is the bilinear value at (x, y). The lattice coordinates of
    // each column are worked out once per image, so a row costs the blend only.
    class row {
      public:
        row(const value_noise& n, int y) : n_(n) {
            const double fy = double(y) / n.cell_;
            const int cy = int(fy);
            ty_ = fy - cy;
            g0_ = &n.grid_[std::size_t(cy) * n.cols_];
            g1_ = g0_ + n.cols_;
        }
        double at(int x) const {
            const int cx = n_.cx_[std::size_t(x)];
            const double tx = n_.tx_[std::size_t(x)];
            return (g0_[cx] * (1 - tx) + g0_[cx + 1] * tx) * (1 - ty_) +
                   (g1_[cx] * (1 - tx) + g1_[cx + 1] * tx) * ty_;
        }

      private:
        const value_noise& n_;
        double ty_;
        const double *g0_, *g1_;
    };

    value_noise(uint64_t seed, uint64_t salt, int width, int height, int cell)
        : cell_(cell), cols_(width / cell + 2), rows_(height / cell + 2),
          grid_(std::size_t(cols_) * rows_), cx_(std::size_t(width)), tx_(std::size_t(width)) {
        for (int r = 0; r < rows_; ++r)
            for (int c = 0; c < cols_; ++c)
                grid_[std::size_t(r) * cols_ + c] = unit(seed, salt, r, c);
        for (int x = 0; x < width; ++x) {
            const double fx = double(x) / cell_;
            cx_[std::size_t(x)] = int(fx);
            tx_[std::size_t(x)] = fx - cx_[std::size_t(x)];
        }
    }

  private:
    int cell_, cols_, rows_;
    std::vector<double> grid_;
    std::vector<int> cx_;
    std::vector<double> tx_;
};

// clamp(lround(c), 0, 255) without the library call: for 0 < c < 255 lround rounds half away
// from zero, i.e. up, and c - long(c) is exact.
uint8_t to_byte(double c) {
    if (!(c > 0)) return 0;
    if (c >= 255) return 255;
    const long whole = long(c);
    return uint8_t(whole + (c - double(whole) >= 0.5));
}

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

    // Per row: the noise rows, and the rocks the row crosses with their dy (a rock whose
    // |dy| > 1 cannot hold a pixel of the row, as d2 >= dy * dy > 1).
    std::vector<std::pair<const rock*, double>> row_rocks;
    for (int y = 0; y < height; ++y) {
        uint8_t* px = out.image.row(y);
        uint8_t* truth = out.truth.px.data() + std::size_t(y) * width;
        const value_noise::row coarse_row(coarse, y), fine_row(fine, y), clouds_row(clouds, y);
        row_rocks.clear();
        for (const rock& r : rocks) {
            const double dy = (y - r.cy) / r.ry;
            if (dy * dy <= 1) row_rocks.emplace_back(&r, dy);
        }
        for (int x = 0; x < width; ++x, px += 3) {
            const double hy = horizon_mid + tilt * (x - w / 2);
            const double grain =
                (unit(seed, uint64_t(index) * 7919 + 11, uint64_t(y), uint64_t(x)) - 0.5);
            double c[3];
            bool navigable = false;
            if (y < hy) {
                const double s = double(y) / std::max(hy, 1.0);
                const double cl = std::max(0.0, clouds_row.at(x) - 0.55) * 2.2;
                const double sky[3] = {110 + 60 * s, 150 + 45 * s, 215 + 25 * s};
                for (int k = 0; k < 3; ++k) c[k] = sky[k] * (1 - cl) + 235 * cl + grain * 4;
            } else {
                const double blend =
                    std::clamp(coarse_row.at(x) * 0.7 + fine_row.at(x) * 0.3, 0.0, 1.0);
                for (int k = 0; k < 3; ++k)
                    c[k] = (t.base[k] * (1 - blend) + t.second[k] * blend + drift) * sun +
                           grain * 2 * t.grain;
                navigable = true;
                for (const auto& [rp, dy] : row_rocks) {
                    const rock& r = *rp;
                    const double dx = (x - r.cx) / r.rx;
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
            for (int k = 0; k < 3; ++k) px[k] = to_byte(c[k]);
            truth[x] = navigable ? 255 : 0;
        }
    }
    return out;
}

// ---- the depth texture -----------------------------------------------------------------------
//
// A decimated pixel is S1's 5-tap blend of the source block around it: with each 2x2 source
// block one colour, pixel (i, j) takes 10/16 of its own block's row, 5/16 of the row above and
// 1/16 of the row below (the same across columns). Every channel sits at the middle of its key
// bin and varies along one axis of the ROI only, by at most one bin between neighbouring blocks,
// so the blend moves it at most (5 + 1)/16 of a bin from the middle and it stays in its bin.
// Row i's keys are its row code (one channel, one bin a row) and its column codes 0..K_i (the
// other two channels: a zigzag through the bins, then the next bin of the third channel and
// back), the columns after K_i repeating code K_i. With R row codes of q or q + 1 column codes
// each, the first r rows the longer ones, the ROI has R*q + r = N keys. The one place a channel
// varies along both axes is where K_i steps from q to q - 1: there the blend moves it at most
// 91/256 of a bin (README "The synthetic source" works through the corner).
namespace {

struct depth_layout {
    int levels = 0;    // bins a channel: 256 >> shift
    int row_codes = 0; // R: rows with their own code; the rows after repeat the last
    int codes = 0;     // q: column codes of a row
    int longer = 0;    // r: the first r rows have q + 1
};

depth_layout layout_for(int depth, const roi_geometry& roi) {
    depth_layout l;
    l.levels = 256 >> roi.shift;
    const int per_row = std::min(1 << roi.cols_log2, l.levels * l.levels);
    l.row_codes = (depth + per_row - 1) / per_row;
    l.codes = depth / l.row_codes;
    l.longer = depth % l.row_codes;
    return l;
}

} // namespace

int synthetic_max_depth(const roi_geometry& roi) {
    if (roi.shift < 3 || roi.shift > 7) return 0;
    const int levels = 256 >> roi.shift;
    return std::min(1 << roi.rows_log2, levels) * std::min(1 << roi.cols_log2, levels * levels);
}

void paint_depth_texture(synthetic_frame& frame, uint32_t seed, int index, int depth,
                         const roi_geometry& roi) {
    const depth_layout l = layout_for(depth, roi);
    const int rows = 1 << roi.rows_log2, cols = 1 << roi.cols_log2;
    const int longest = l.codes + (l.longer > 0);
    const int steps = (longest + l.levels - 1) / l.levels; // bins the third channel uses
    // The frame's colours: which channel carries the row code, the zigzag and its steps, and
    // where in the bins they start.
    static constexpr std::array<std::array<int, 3>, 6> roles = {
        {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
    const uint64_t f = uint64_t(index);
    const std::array<int, 3>& role = roles[std::size_t(unit(seed, 600, f) * 6)];
    const int row_base = int(unit(seed, 601, f) * (l.levels - l.row_codes + 1));
    const int step_base = int(unit(seed, 602, f) * (l.levels - steps + 1));
    const bool row_down = unit(seed, 603, f) < 0.5, zig_down = unit(seed, 604, f) < 0.5;
    const int bin = 1 << roi.shift;

    auto colour = [&](int i, int j, uint8_t* rgb) {
        const int g = std::min(i, l.row_codes - 1);
        const int k = std::min(j, (g < l.longer ? l.codes + 1 : l.codes) - 1);
        const int step = k / l.levels, pos = k % l.levels;
        const int zig = step % 2 == 0 ? pos : l.levels - 1 - pos;
        const int bins[3] = {row_base + (row_down ? l.row_codes - 1 - g : g),
                             zig_down ? l.levels - 1 - zig : zig, step_base + step};
        for (int c = 0; c < 3; ++c) rgb[role[std::size_t(c)]] = uint8_t(bins[c] * bin + bin / 2);
    };
    // The ROI's blocks and the ring of blocks S1 reads around them (edge codes repeated).
    const int width = frame.image.width, height = frame.image.height;
    for (int bi = std::max(roi.row - 1, 0); bi <= roi.row + rows && 2 * bi < height; ++bi)
        for (int bj = std::max(roi.col - 1, 0); bj <= roi.col + cols && 2 * bj < width; ++bj) {
            uint8_t rgb[3];
            colour(std::clamp(bi - roi.row, 0, rows - 1), std::clamp(bj - roi.col, 0, cols - 1),
                   rgb);
            for (int y = 2 * bi; y < std::min(2 * bi + 2, height); ++y)
                for (int x = 2 * bj; x < std::min(2 * bj + 2, width); ++x) {
                    std::copy(rgb, rgb + 3, frame.image.row(y) + 3 * std::size_t(x));
                    frame.truth.px[std::size_t(y) * width + x] = 255;
                }
        }
}

bool is_synthetic_source(const std::string& source) {
    return source == "synthetic" || source.rfind("synthetic:", 0) == 0;
}

synthetic_spec parse_synthetic_source(const std::string& source) {
    synthetic_spec spec;
    if (source == "synthetic") return spec;
    // The fields after "synthetic:": an optional seed, then an optional depth=N.
    std::vector<std::string> fields;
    for (std::size_t start = std::string("synthetic:").size();;) {
        const std::size_t colon = source.find(':', start);
        fields.push_back(source.substr(start, colon - start));
        if (colon == std::string::npos) break;
        start = colon + 1;
    }
    auto decimal = [](const std::string& s, std::size_t max_digits) {
        return !s.empty() && s.size() <= max_digits &&
               std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
    };
    const std::string depth_key = "depth=";
    std::size_t at = 0;
    if (fields[0].rfind(depth_key, 0) != 0) {
        if (!decimal(fields[0], 9))
            throw stream_error(source + ": the seed must be a decimal number (synthetic:SEED)");
        spec.seed = uint32_t(std::stoul(fields[0]));
        ++at;
    }
    if (at < fields.size()) {
        const std::string& d = fields[at];
        if (d.rfind(depth_key, 0) != 0)
            throw stream_error(source + ": expected depth=N after the seed, got '" + d +
                               "' (synthetic[:SEED][:depth=N])");
        const std::string digits = d.substr(depth_key.size());
        if (!decimal(digits, 9) || std::stoul(digits) == 0)
            throw stream_error(source + ": the depth must be a whole number >= 1, got '" + digits +
                               "' (synthetic[:SEED][:depth=N])");
        spec.depth = int(std::stoul(digits));
        ++at;
    }
    if (at < fields.size())
        throw stream_error(source + ": unexpected '" + fields[at] +
                           "' (synthetic[:SEED][:depth=N])");
    return spec;
}

std::string synthetic_source_name(const synthetic_spec& spec) {
    return "synthetic:" + std::to_string(spec.seed) +
           (spec.depth ? ":depth=" + std::to_string(spec.depth) : std::string());
}

} // namespace lnt::streams
