#include "streams/streams.hpp"

#include "streams/codecs.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sys/mman.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace lnt::streams {
namespace {

// A warning of some kind ("alpha", "decoder") about an image, for stream_options::warn.
using warn_fn = std::function<void(const char* kind, const std::string& message)>;

// What the decoding libraries print on stderr while one image is decoded (libpng's "libpng
// error: Read Error", libjpeg's and libtiff's warnings) is captured instead, so that lnt-sim's
// own line can say it: the process's stderr (fd 2) points at an anonymous file meanwhile.
// lnt-sim decodes on one thread and nothing else of it writes to stderr during a decode.
class captured_stderr {
  public:
    captured_stderr() {
        static const int file = memfd_create("lnt-sim-decoder-messages", MFD_CLOEXEC);
        // Empty, and written from its start (the offset is shared with the fd 2 it becomes).
        if (file < 0 || ftruncate(file, 0) != 0 || lseek(file, 0, SEEK_SET) != 0)
            return; // then the messages go through
        std::fflush(stderr);
        saved_ = dup(STDERR_FILENO);
        if (saved_ < 0 || dup2(file, STDERR_FILENO) < 0) {
            if (saved_ >= 0) close(saved_);
            saved_ = -1;
            return;
        }
        file_ = file;
    }
    ~captured_stderr() { restore(); }
    captured_stderr(const captured_stderr&) = delete;
    captured_stderr& operator=(const captured_stderr&) = delete;

    // Ends the capture: the first line the libraries printed, "" when none.
    std::string first_line() {
        restore();
        if (file_ < 0) return "";
        char buf[1024];
        const ssize_t n = pread(file_, buf, sizeof buf, 0);
        std::string text(buf, n > 0 ? std::size_t(n) : 0);
        std::size_t b = text.find_first_not_of(" \t\r\n");
        if (b == std::string::npos) return "";
        text = text.substr(b, text.find_first_of("\r\n", b) - b);
        return text.substr(0, text.find_last_not_of(" \t") + 1);
    }

  private:
    void restore() {
        if (saved_ < 0) return;
        std::fflush(stderr);
        dup2(saved_, STDERR_FILENO);
        close(saved_);
        saved_ = -1;
    }
    int file_ = -1;
    int saved_ = -1;
};

std::string lower_extension(const fs::path& p) {
    std::string e = p.extension().string();
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
    return e;
}
bool is_image_name(const fs::path& p) {
    static const char* exts[] = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".ppm", ".webp"};
    const std::string e = lower_extension(p);
    return std::any_of(std::begin(exts), std::end(exts), [&](const char* x) { return e == x; });
}
bool is_video_name(const fs::path& p) {
    static const char* exts[] = {".avi", ".mp4", ".mkv", ".mov", ".webm", ".mpg", ".mpeg", ".m4v"};
    const std::string e = lower_extension(p);
    return std::any_of(std::begin(exts), std::end(exts), [&](const char* x) { return e == x; });
}

// Centre-crop to the target aspect ratio, then area-resize; or insist on the exact size. A
// crop smaller than the frame is enlarged, with a warning: a 3x3 icon or a 4000x10 strip makes
// a frame of a few blurred pixels, which LNT runs on as on any other.
cv::Mat fit(const cv::Mat& img, int width, int height, bool resize, const std::string& name,
            const warn_fn& warn = {}) {
    if (img.cols == width && img.rows == height) return img;
    if (!resize)
        throw stream_error(name + ": frame is " + std::to_string(img.cols) + "x" +
                           std::to_string(img.rows) + ", expected " + std::to_string(width) + "x" +
                           std::to_string(height) + " (use --resize to crop and resize)");
    cv::Rect crop(0, 0, img.cols, img.rows);
    if (int64_t(img.cols) * height > int64_t(img.rows) * width) {
        crop.width = int(int64_t(img.rows) * width / height);
        crop.x = (img.cols - crop.width) / 2;
    } else {
        crop.height = int(int64_t(img.cols) * height / width);
        crop.y = (img.rows - crop.height) / 2;
    }
    if (crop.width < 1 || crop.height < 1) throw stream_error(name + ": image too small to resize");
    if (crop.width < width && warn) {
        char scale[32];
        std::snprintf(scale, sizeof scale, "%.1f", double(width) / crop.width);
        warn("enlarged", name + ": --resize enlarges it " + scale + "x (" +
                             std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                             ", centre crop " + std::to_string(crop.width) + "x" +
                             std::to_string(crop.height) + ", to " + std::to_string(width) + "x" +
                             std::to_string(height) + ")");
    }
    cv::Mat out;
    cv::resize(img(crop), out, cv::Size(width, height), 0, 0, cv::INTER_AREA);
    return out;
}

rgb_image to_rgb(const cv::Mat& bgr) {
    rgb_image f(bgr.cols, bgr.rows);
    cv::Mat rgb(bgr.rows, bgr.cols, CV_8UC3, f.px.data());
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    return f;
}

// 8-bit colour or a clear error; BGRA loses its alpha, with a warning.
cv::Mat check_colour(const cv::Mat& img, const std::string& name, const warn_fn& warn = {}) {
    if (img.depth() != CV_8U)
        throw stream_error(name + ": " + (img.depth() == CV_16U ? "16-bit" : "non-8-bit") +
                           " image; lnt-sim takes 8-bit RGB");
    if (img.channels() == 1 || img.channels() == 2)
        throw stream_error(name + ": grayscale image; lnt-sim takes 8-bit RGB");
    if (img.channels() == 4) {
        if (warn) warn("alpha", name + ": RGBA image: its alpha channel is ignored");
        cv::Mat bgr;
        cv::cvtColor(img, bgr, cv::COLOR_BGRA2BGR);
        return bgr;
    }
    if (img.channels() != 3) throw stream_error(name + ": unsupported channel count");
    return img;
}

// libjpeg decodes a truncated JPEG with a warning and grey where data is missing; a complete
// one ends with the end-of-image marker FF D9 (possibly followed by a little padding).
bool jpeg_is_truncated(std::ifstream& in) {
    unsigned char head[2] = {0, 0};
    in.read(reinterpret_cast<char*>(head), 2);
    if (!in || head[0] != 0xFF || head[1] != 0xD8) return false; // not a JPEG
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    const std::streamoff tail = std::min<std::streamoff>(size, 1024);
    std::vector<unsigned char> end(static_cast<std::size_t>(tail));
    in.seekg(size - tail);
    in.read(reinterpret_cast<char*>(end.data()), tail);
    for (std::size_t i = 0; i + 1 < end.size(); ++i)
        if (end[i] == 0xFF && end[i + 1] == 0xD9) return false;
    return true;
}

// A JPEG's frame size from its SOF marker, found before decoding the way libjpeg reads markers
// (stray bytes and stuffed zeros between segments skipped, a length under 2 taken as an empty
// segment: each a way the fuzzer hid a frame size from a stricter reading). None when the file
// is not a JPEG or has no SOF before its first scan (the decoder then judges it).
struct jpeg_size {
    uint32_t width = 0, height = 0;
};
std::optional<jpeg_size> jpeg_frame_size(std::ifstream& in) {
    in.clear();
    in.seekg(0);
    auto byte = [&in]() -> int { return in.get(); }; // EOF: -1
    if (byte() != 0xFF || byte() != 0xD8) return std::nullopt;
    for (;;) {
        int b = 0;
        do { // to the next marker as libjpeg finds it
            b = byte();
            while (b >= 0 && b != 0xFF) b = byte(); // stray bytes
            while (b == 0xFF) b = byte();           // fill bytes
        } while (b == 0x00);                        // FF 00 is a stuffed zero, not a marker
        if (b < 0 || b == 0xD9 || b == 0xDA) return std::nullopt; // EOI or a scan first
        if (b == 0x01 || (b >= 0xD0 && b <= 0xD8)) continue;      // markers without a length
        const int hi = byte(), lo = byte();
        if (hi < 0 || lo < 0) return std::nullopt;
        const int length = hi << 8 | lo;
        const bool sof = b >= 0xC0 && b <= 0xCF && b != 0xC4 && b != 0xC8 && b != 0xCC;
        if (sof) {
            int v[5];
            for (int& x : v) x = byte(); // precision, height (2), width (2)
            if (v[4] < 0) return std::nullopt;
            return jpeg_size{uint32_t(v[3] << 8 | v[4]), uint32_t(v[1] << 8 | v[2])};
        }
        if (length > 2) in.seekg(length - 2, std::ios::cur);
        if (!in) return std::nullopt;
    }
}

// libjpeg decodes whatever data is missing as grey, so 281 bytes declaring a 42560 x 23472 frame
// (found by the fuzzer) took 3 GB and half a minute before the frame-size check refused it. A
// uniform colour, the most compressible frame, comes to about 60 pixels a byte (170 progressive):
// far more than that is a truncated or crafted file.
constexpr uint64_t max_jpeg_pixels_per_byte = 4096;

// Decodes `path`; the decoder's own messages are in the error, or a warning when it decoded.
cv::Mat read_image(const std::string& path, const warn_fn& warn = {}) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw stream_error(path + ": no such file");
    if (!fs::is_regular_file(path, ec)) throw stream_error(path + ": not a regular file");
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw stream_error(path + ": cannot be read");
    if (jpeg_is_truncated(probe))
        throw stream_error(path + ": truncated JPEG (no end-of-image marker)");
    if (const std::optional<jpeg_size> jpeg = jpeg_frame_size(probe)) {
        const uint64_t bytes = fs::file_size(path, ec);
        if (!ec && uint64_t(jpeg->width) * jpeg->height > max_jpeg_pixels_per_byte * bytes)
            throw stream_error(path + ": truncated JPEG (a " + std::to_string(jpeg->width) + "x" +
                               std::to_string(jpeg->height) + " frame in " + std::to_string(bytes) +
                               " bytes)");
    }
    cv::Mat img;
    std::string said;
    {
        captured_stderr decoder;
        try {
            img = codecs::read_image(path);
        } catch (const codecs::error& e) {
            throw stream_error(path + ": " + e.what());
        }
        said = decoder.first_line();
    }
    if (img.empty())
        throw stream_error(path + ": not an image (or a corrupt one)" +
                           (said.empty() ? "" : ": " + said));
    if (!said.empty() && warn) warn("decoder", path + ": the decoder warns: " + said);
    return img;
}

rgb_image load_frame(const std::string& path, const stream_options& opts, const warn_fn& warn) {
    return to_rgb(fit(check_colour(read_image(path, warn), path, warn), opts.width, opts.height,
                      opts.resize, path, warn));
}

// The mask name `pattern` ([IMAGE=]MASK, checked by open_stream) gives for an image named
// `stem`, or empty when the image does not match the pattern's image side.
std::string truth_file_name(const std::string& pattern, const std::string& stem) {
    const std::size_t eq = pattern.find('=');
    const std::string image = eq == std::string::npos ? "*" : pattern.substr(0, eq);
    const std::string mask = eq == std::string::npos ? pattern : pattern.substr(eq + 1);
    const std::size_t star = image.find('*');
    const std::string before = image.substr(0, star), after = image.substr(star + 1);
    if (stem.size() < before.size() + after.size() || stem.compare(0, before.size(), before) ||
        stem.compare(stem.size() - after.size(), after.size(), after))
        return {};
    const std::string part = stem.substr(before.size(), stem.size() - before.size() - after.size());
    const std::size_t at = mask.find('*');
    return mask.substr(0, at) + part + mask.substr(at + 1);
}

// Why `pattern` is not a valid --truth-name, or empty.
std::string truth_name_error(const std::string& pattern) {
    const std::size_t eq = pattern.find('=');
    if (eq != std::string::npos && pattern.find('=', eq + 1) != std::string::npos)
        return "one '=' at most";
    for (const std::string& side :
         {eq == std::string::npos ? std::string("*") : pattern.substr(0, eq),
          eq == std::string::npos ? pattern : pattern.substr(eq + 1)}) {
        const std::size_t star = side.find('*');
        if (star == std::string::npos || side.find('*', star + 1) != std::string::npos)
            return "each side needs one * (the part of the name they share)";
        if (side.find_first_of("/\\") != std::string::npos)
            return "names in the --truth directory, not paths";
    }
    return {};
}

class image_list_stream : public frame_stream {
  public:
    image_list_stream(std::string description, std::vector<fs::path> files, const stream_options& o,
                      std::string truth_dir)
        : frame_stream(std::move(description)), files_(std::move(files)), opts_(o),
          truth_dir_(std::move(truth_dir)) {}

  protected:
    bool read(frame& f) override {
        if (next_ >= files_.size()) return false;
        const fs::path& p = files_[next_++];
        f.source = p.filename().string();
        f.image = load_frame(p.string(), opts_, warn_once_);
        f.truth.reset();
        if (!truth_dir_.empty()) f.truth = load_truth_for(p);
        return true;
    }

  private:
    mask_image load_truth_for(const fs::path& image) const {
        const std::string stem = image.stem().string();
        const std::string named = truth_file_name(opts_.truth_name, stem);
        // The pattern's name first, then the image's own.
        for (const std::string& want : {named, stem})
            for (const auto& entry : fs::directory_iterator(truth_dir_))
                if (!want.empty() && entry.path().stem() == want && is_image_name(entry.path()))
                    return load_truth_file(entry.path().string(), opts_.width, opts_.height,
                                           opts_.resize, opts_.truth_invert);
        const std::string tried = named.empty() || named == stem ? stem : named + " or " + stem;
        throw stream_error(truth_dir_ + ": no ground-truth mask named " + tried + " for " +
                           image.filename().string());
    }

    std::vector<fs::path> files_;
    std::size_t next_ = 0;
    stream_options opts_;
    std::string truth_dir_;
    // Each kind of warning for the first frame it concerns, not for every frame of a stream.
    std::set<std::string> warned_;
    const warn_fn warn_once_ = [this](const char* kind, const std::string& message) {
        if (opts_.warn && warned_.insert(kind).second)
            opts_.warn(message + " (said for the first such frame only)");
    };
};

class video_stream : public frame_stream {
  public:
    video_stream(const std::string& path, const stream_options& o)
        : frame_stream("video " + path), path_(path), opts_(o) {
        std::error_code ec;
        if (!fs::exists(path, ec)) throw stream_error(path + ": no such file");
        // FFmpeg's own log ("moov atom not found", a corrupt packet's warnings) is off: the
        // error line is lnt-sim's. OpenCV reads this when its FFmpeg backend starts; a user's
        // own setting wins.
        setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0); // AV_LOG_QUIET
        try {
            cap_ = std::make_unique<codecs::video>(path);
        } catch (const codecs::error& e) {
            throw stream_error(path + ": " + e.what());
        }
        if (!cap_->opened()) throw stream_error(path + ": cannot be opened as a video");
        const double n = cap_->frame_count();
        declared_frames_ = n > 0 ? int64_t(n) : -1;
    }

  protected:
    bool read(frame& f) override {
        cv::Mat img;
        if (!cap_->read(img)) {
            if (declared_frames_ > 0 && read_ < declared_frames_)
                throw stream_error(path_ + ": truncated video: decoded " + std::to_string(read_) +
                                   " of " + std::to_string(declared_frames_) + " frames");
            if (read_ == 0) throw stream_error(path_ + ": video has no decodable frame");
            return false;
        }
        const std::string name = path_ + "#" + std::to_string(read_);
        f.source = fs::path(path_).filename().string() + "#" + std::to_string(read_);
        ++read_;
        f.image =
            to_rgb(fit(check_colour(img, name), opts_.width, opts_.height, opts_.resize, name));
        f.truth.reset();
        return true;
    }

  private:
    std::string path_;
    stream_options opts_;
    std::unique_ptr<codecs::video> cap_;
    int64_t declared_frames_ = -1;
    int64_t read_ = 0;
};

class synthetic_stream : public frame_stream {
  public:
    synthetic_stream(const synthetic_spec& spec, const stream_options& o)
        : frame_stream(synthetic_source_name(spec)), spec_(spec), opts_(o) {}

  protected:
    bool read(frame& f) override {
        const int limit = opts_.max_frames >= 0 ? opts_.max_frames : synthetic_default_frames;
        if (index_ >= limit) return false;
        synthetic_frame s = render_synthetic(spec_.seed, index_, opts_.width, opts_.height);
        if (spec_.depth) paint_depth_texture(s, spec_.seed, index_, spec_.depth, opts_.roi);
        f.source = description() + "#" + std::to_string(index_);
        f.image = std::move(s.image);
        f.truth = std::move(s.truth);
        ++index_;
        return true;
    }

  private:
    synthetic_spec spec_;
    stream_options opts_;
    int index_ = 0;
};

// A depth the texture cannot give this ROI exactly is refused, naming the source.
void check_depth(const std::string& source, const synthetic_spec& spec, const stream_options& o) {
    if (!spec.depth) return;
    const roi_geometry& roi = o.roi;
    const int rows = 1 << roi.rows_log2, cols = 1 << roi.cols_log2;
    if (roi.row < 0 || roi.col < 0 || 2 * (roi.row + rows) > o.height ||
        2 * (roi.col + cols) > o.width)
        throw stream_error(
            source + ": the ROI (" + std::to_string(rows) + "x" + std::to_string(cols) + " at " +
            std::to_string(roi.row) + "," + std::to_string(roi.col) + ") lies outside the " +
            std::to_string(o.width / 2) + "x" + std::to_string(o.height / 2) + " decimated frame");
    const int max = synthetic_max_depth(roi);
    if (!max)
        throw stream_error(source + ": depth=N needs lnt.shift >= 3 (it is " +
                           std::to_string(roi.shift) +
                           "): a narrower key bin does not survive S1's blending");
    if (spec.depth > max)
        throw stream_error(source + ": the depth must be 1.." + std::to_string(max) + " for a " +
                           std::to_string(rows) + "x" + std::to_string(cols) +
                           " ROI at lnt.shift " + std::to_string(roi.shift) + ", got " +
                           std::to_string(spec.depth));
}

} // namespace

bool frame_stream::next(frame& f) {
    if (max_frames_ >= 0 && produced_ >= max_frames_) return false;
    if (!read(f)) return false;
    f.index = produced_;
    f.roi_valid = true;
    if (!roi_valid_file_.empty()) {
        if (std::size_t(produced_) >= roi_valid_.size())
            throw stream_error(roi_valid_file_ + ": no ROI verdict for frame " +
                               std::to_string(produced_) + " (the file has " +
                               std::to_string(roi_valid_.size()) + ")");
        f.roi_valid = roi_valid_[std::size_t(produced_)];
    }
    ++produced_;
    return true;
}

rgb_image load_frame_file(const std::string& path, const stream_options& opts) {
    return load_frame(path, opts, [&opts](const char*, const std::string& message) {
        if (opts.warn) opts.warn(message);
    });
}

mask_image load_truth_file(const std::string& path, int width, int height, bool resize,
                           bool invert) {
    cv::Mat img = read_image(path);
    if (img.depth() != CV_8U) throw stream_error(path + ": ground-truth mask must be 8-bit");
    if (img.channels() == 3 || img.channels() == 4) {
        cv::Mat grey;
        cv::cvtColor(img, grey, img.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
        img = grey;
    }
    img = fit(img, width, height, resize, path);
    mask_image m(width, height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            m.px[std::size_t(y) * width + x] = (img.at<uint8_t>(y, x) >= 128) != invert ? 255 : 0;
    return m;
}

std::vector<bool> read_roi_validity(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw stream_error(path + ": cannot open the ROI-validity file");
    std::vector<bool> v;
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
        ++number;
        if (const auto h = line.find('#'); h != std::string::npos) line.erase(h);
        line.erase(0, line.find_first_not_of(" \t\r"));
        line.erase(line.find_last_not_of(" \t\r") + 1);
        if (line.empty()) continue;
        if (line == "1" || line == "valid")
            v.push_back(true);
        else if (line == "0" || line == "invalid")
            v.push_back(false);
        else
            throw stream_error(path + ":" + std::to_string(number) + ": expected 1/0 or " +
                               "valid/invalid, got '" + line + "'");
    }
    if (v.empty()) throw stream_error(path + ": the ROI-validity file lists no frame");
    return v;
}

// The ground-truth option given, for the error of a stream that takes none.
std::string truth_option(const stream_options& opts) {
    return !opts.truth_dir.empty() ? "--truth"
           : opts.truth_invert     ? "--truth-invert"
                                   : "--truth-name";
}

std::unique_ptr<frame_stream> open_stream(const std::string& source, const stream_options& opts) {
    std::unique_ptr<frame_stream> s;
    std::error_code ec;
    if (const std::string why = truth_name_error(opts.truth_name); !why.empty())
        throw stream_error("--truth-name '" + opts.truth_name + "': " + why +
                           " (e.g. img_*=mask_* or mask_*)");
    if (is_synthetic_source(source)) {
        const synthetic_spec spec = parse_synthetic_source(source);
        check_depth(source, spec, opts);
        if (!opts.truth_dir.empty() || opts.truth_name != "*" || opts.truth_invert)
            throw stream_error(truth_option(opts) +
                               ": the synthetic stream brings its own ground truth");
        s = std::make_unique<synthetic_stream>(spec, opts);
    } else if (fs::is_directory(source, ec)) {
        std::vector<fs::path> files;
        for (const auto& entry : fs::directory_iterator(source, ec))
            if (entry.is_regular_file() && is_image_name(entry.path()))
                files.push_back(entry.path());
        if (ec) throw stream_error(source + ": cannot list the directory");
        if (files.empty()) throw stream_error(source + ": directory holds no image");
        std::sort(files.begin(), files.end(),
                  [](const fs::path& a, const fs::path& b) { return a.filename() < b.filename(); });
        std::string truth = opts.truth_dir;
        const fs::path dir = fs::path(source).lexically_normal();
        const fs::path base = dir.filename().empty() ? dir.parent_path() : dir;
        if (truth.empty() && base.filename() == "input" &&
            fs::is_directory(base.parent_path() / "truth", ec))
            truth = (base.parent_path() / "truth").string();
        if (!truth.empty() && !fs::is_directory(truth, ec))
            throw stream_error(truth + ": ground-truth directory does not exist");
        if (truth.empty() && (opts.truth_name != "*" || opts.truth_invert))
            throw stream_error(std::string(opts.truth_invert ? "--truth-invert" : "--truth-name") +
                               ": no ground truth to read (give --truth DIR)");
        s = std::make_unique<image_list_stream>("directory " + source, std::move(files), opts,
                                                truth);
    } else if (is_video_name(source)) {
        if (!opts.truth_dir.empty() || opts.truth_name != "*" || opts.truth_invert)
            throw stream_error(truth_option(opts) + ": only directory and image streams take it");
        s = std::make_unique<video_stream>(source, opts);
    } else {
        read_image(source); // fail early, naming the file
        const std::string truth = opts.truth_dir;
        if (truth.empty() && (opts.truth_name != "*" || opts.truth_invert))
            throw stream_error(std::string(opts.truth_invert ? "--truth-invert" : "--truth-name") +
                               ": no ground truth to read (give --truth DIR)");
        s = std::make_unique<image_list_stream>(
            "image " + source, std::vector<fs::path>{fs::path(source)}, opts, truth);
    }
    s->max_frames_ = opts.max_frames;
    if (!opts.roi_valid_file.empty()) {
        s->roi_valid_ = read_roi_validity(opts.roi_valid_file);
        s->roi_valid_file_ = opts.roi_valid_file;
    }
    return s;
}

} // namespace lnt::streams
