#include "report/report.hpp"

#include "lnt/fnv1a.hpp"
#include "report/png.hpp"

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

namespace fs = std::filesystem;

namespace lnt::report {

std::string mask_hash(const mask_image& m) {
    const uint64_t h = fnv1a(m.px.data(), m.px.size());
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

nlohmann::json lut_json(const std::vector<learned_model>& lut) {
    nlohmann::json slots = nlohmann::json::array();
    for (const learned_model& l : lut) {
        if (!l.used) {
            slots.push_back(nullptr);
            continue;
        }
        slots.push_back({{"mu", {l.mu[0], l.mu[1], l.mu[2]}},
                         {"w", l.w},
                         {"cms", l.cms.e},
                         {"dcms", to_decimal(l.dcms)}});
    }
    return slots;
}

nlohmann::json lut_actions_json(const lut_actions& a) {
    return {{"update", a.updates},
            {"addition", a.additions},
            {"replacement", a.replacements},
            {"discard", a.discards},
            {"halving", a.halvings}};
}

nlohmann::json frame_record(const frame_result& r, const std::string& source,
                            const std::optional<frame_quality>& q) {
    auto vec = [](const rgb3& v) { return nlohmann::json{v[0], v[1], v[2]}; };
    nlohmann::json centroids = nlohmann::json::array();
    for (const rgb3& c : r.kmeans.centroids) centroids.push_back(vec(c));
    nlohmann::json j = {
        {"frame", r.frame},
        {"source", source},
        {"roi_valid", r.roi_valid},
        {"horizon", r.horizon},
        {"roi_mean", vec(r.mu)},
        {"roi_var", vec(r.var)},
        {"roi_mean_shifted", vec(r.mu_shifted)},
        {"roi_var_shifted", vec(r.var_shifted)},
        {"hist_depth", r.work.hist_depth},
        {"hist_probes", r.work.hist_probes},
        {"kmeans_iters", r.work.kmeans_iters},
        {"centroids", centroids},
        {"navigable", r.navigable},
        {"pixels_scored", r.work.pixels_scored},
        {"model_tests", r.work.model_tests},
        {"lut_actions", lut_actions_json(r.work.lut)},
        {"lut", lut_json(r.lut)},
        {"mask_hash", mask_hash(r.mask)},
    };
    if (q) {
        j["quality"] = {{"float_diff", q->float_diff}};
        if (q->iou) j["quality"]["iou"] = *q->iou;
        if (q->iou_float) j["quality"]["iou_float"] = *q->iou_float;
    }
    return j;
}

rgb_image overlay(const rgb_image& frame, const mask_image& mask, int horizon) {
    rgb_image out = frame;
    for (std::size_t i = 0; i < mask.px.size(); ++i) {
        if (!mask.px[i]) continue;
        uint8_t* p = &out.px[i * 3];
        p[0] = uint8_t(p[0] / 2);
        p[1] = uint8_t(p[1] / 2 + 127);
        p[2] = uint8_t(p[2] / 2);
    }
    const int y = std::min(2 * horizon, out.height - 1);
    for (int dy = 0; dy < 2 && y + dy < out.height; ++dy)
        for (int x = 0; x < out.width; ++x) {
            uint8_t* p = out.row(y + dy) + std::size_t(x) * 3;
            p[0] = 255, p[1] = 0, p[2] = 0;
        }
    return out;
}

namespace {

// " (the system's reason)" for an error code, as strerror words it.
std::string reason(const std::error_code& ec) {
    return ec ? " (" + ec.message() + ")" : "";
}
std::string reason_errno() {
    return errno ? " (" + std::string(std::strerror(errno)) + ")" : "";
}

// Writes the PNG of `pixels` to `path`, or throws naming the file, `what` it holds and the
// system's reason.
void write_png(const std::string& path, int width, int height, int channels, const uint8_t* pixels,
               const char* what) {
    const std::string png = encode_png(width, height, channels, pixels);
    errno = 0;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (out) out.write(png.data(), std::streamsize(png.size()));
    if (out) out.close();
    if (!out) throw std::runtime_error(path + ": cannot write the " + what + reason_errno());
}

} // namespace

void write_mask_png(const std::string& path, const mask_image& m) {
    write_png(path, m.width, m.height, 1, m.px.data(), "mask");
}

void write_rgb_png(const std::string& path, const rgb_image& f) {
    write_png(path, f.width, f.height, 3, f.px.data(), "image");
}

staged_dir::staged_dir(const std::string& out_dir, const std::string& name) : out_dir_(out_dir) {
    std::error_code ec;
    created_out_dir_ = !fs::exists(out_dir, ec);
    if (!created_out_dir_ && !fs::is_directory(out_dir, ec))
        throw std::runtime_error(out_dir + ": cannot create the output directory (" +
                                 "it exists and is not a directory)");
    fs::create_directories(out_dir, ec);
    if (ec || !fs::is_directory(out_dir))
        throw std::runtime_error(out_dir + ": cannot create the output directory" + reason(ec));
    final_ = (fs::path(out_dir) / name).string();
    const std::string prefix = "." + name + ".partial-";
    staging_ = (fs::path(out_dir) / (prefix + std::to_string(getpid()))).string();
    // Staging directories of runs that were killed: their process is gone.
    for (const auto& entry : fs::directory_iterator(out_dir, ec)) {
        const std::string file = entry.path().filename().string();
        if (file.rfind(prefix, 0) != 0) continue;
        const long pid = std::strtol(file.c_str() + prefix.size(), nullptr, 10);
        if (pid > 0 && kill(pid_t(pid), 0) != 0 && errno == ESRCH) fs::remove_all(entry.path(), ec);
    }
    fs::remove_all(staging_, ec);
    if (!fs::create_directory(staging_, ec) || ec)
        throw std::runtime_error(out_dir + ": output directory is not writable" + reason(ec));
}

staged_dir::~staged_dir() {
    if (committed_) return;
    std::error_code ec;
    fs::remove_all(staging_, ec);
    // A failed run leaves nothing behind, not even the output directory it created.
    if (created_out_dir_ && fs::is_empty(out_dir_, ec)) fs::remove(out_dir_, ec);
}

std::string staged_dir::path(const std::string& relative) const {
    return (fs::path(staging_) / relative).string();
}

void staged_dir::make_subdir(const std::string& relative) const {
    std::error_code ec;
    fs::create_directories(path(relative), ec);
    if (ec) throw std::runtime_error(path(relative) + ": cannot create directory" + reason(ec));
}

void staged_dir::commit() {
    move_into_place(staging_, final_);
    committed_ = true;
}

void move_into_place(const std::string& built, const std::string& final_path) {
    std::error_code ec;
    const std::string old = final_path + ".old-" + std::to_string(getpid());
    if (fs::exists(final_path, ec)) fs::rename(final_path, old, ec);
    if (ec)
        throw std::runtime_error(final_path + ": cannot replace the previous output" + reason(ec));
    fs::rename(built, final_path, ec);
    if (ec) {
        std::error_code restore;
        if (fs::exists(old, restore)) fs::rename(old, final_path, restore); // keep the previous
        throw std::runtime_error(final_path + ": cannot move the output into place" + reason(ec));
    }
    fs::remove_all(old, ec);
}

void write_text_atomic(const std::string& path, const std::string& text) {
    const std::string tmp = path + ".tmp-" + std::to_string(getpid());
    {
        errno = 0;
        std::ofstream out(tmp, std::ios::binary);
        out << text;
        out.flush();
        if (!out) {
            const std::string why = reason_errno(); // what the failing open or write set
            std::remove(tmp.c_str());
            throw std::runtime_error(path + ": cannot write" + why);
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        const std::string why = reason_errno();
        std::remove(tmp.c_str());
        throw std::runtime_error(path + ": cannot write" + why);
    }
}

} // namespace lnt::report
