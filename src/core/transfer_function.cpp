// Transfer-function documents (docs/SCENE.md, "Transfer functions") parsed, checked and baked into
// one table.
#include "core/transfer_function.h"

#include <algorithm>
#include <array>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "core/colormaps.h"
#include "core/error.h"

namespace iris {
namespace {

using json = nlohmann::json;

// Thesis eq. 6.1 with the values of docs/SCENE.md's example ("An example"): a soft step centred at
// v = 0.5.
constexpr double kDefaultSlope = 5, kDefaultOffsetX = 0.5, kDefaultOffsetY = 0.5;

// Bounds the work one document can ask for; ParaView presets carry at most a few hundred points.
constexpr size_t kMaxPoints = 4096;

using ColorPoints = std::vector<std::array<float, 4>>;    // x, r, g, b
using OpacityPoints = std::vector<std::array<float, 2>>;  // x, a

[[noreturn]] void fail(const std::string& path, const std::string& why) {
    throw Error((path.empty() ? std::string("transfer_function") : path) + ": " + why);
}

std::string child(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
}

std::string element(const std::string& path, size_t i) { return path + "[" + std::to_string(i) + "]"; }

std::string shown(double v) {
    char text[32];
    return std::string(text, std::to_chars(text, text + sizeof text, v).ptr);
}

void check_keys(const json& object, std::initializer_list<const char*> allowed, const std::string& path) {
    for (auto it = object.begin(); it != object.end(); ++it) {
        bool known = std::any_of(allowed.begin(), allowed.end(), [&](const char* k) { return it.key() == k; });
        if (!known) throw Error("transfer function: unknown key '" + child(path, it.key()) + "'");
    }
}

// Single precision is what the table holds, so a number beyond it counts as non-finite.
double finite_number(const json& j, const std::string& path) {
    if (!j.is_number()) fail(path, "must be a finite number");
    double v = j.get<double>();
    if (!std::isfinite(v) || std::fabs(v) > FLT_MAX) fail(path, "must be a finite number");
    return v;
}

float unit_number(const json& j, const std::string& path) {
    double v = finite_number(j, path);
    if (v < 0 || v > 1) fail(path, "must be in [0, 1] (got " + shown(v) + ")");
    return float(v);
}

const json& array_of_size(const json& j, size_t lo, size_t hi, const std::string& path, const std::string& what) {
    if (!j.is_array() || j.size() < lo || j.size() > hi) fail(path, "must be " + what);
    return j;
}

// Points [[x, c...], ...]: x in [0, 1] and non-decreasing, every c in [0, 1].
template <size_t N>
std::vector<std::array<float, N>> parse_points(const json& j, const std::string& path) {
    std::string shape = N == 4 ? "[x, r, g, b]" : "[x, a]";
    array_of_size(j, 2, kMaxPoints, path, "an array of 2 to 4096 points " + shape);
    std::vector<std::array<float, N>> points;
    for (size_t i = 0; i < j.size(); ++i) {
        std::string at = element(path, i);
        array_of_size(j[i], N, N, at, "a point " + shape);
        std::array<float, N> p;
        for (size_t c = 0; c < N; ++c) p[c] = unit_number(j[i][c], element(at, c));
        if (i > 0 && p[0] < points.back()[0])
            fail(element(at, 0), "x must not decrease (previous point has " + shown(points.back()[0]) + ")");
        points.push_back(p);
    }
    return points;
}

// Piecewise-linear value of points (x non-decreasing) at v; constant beyond the ends.
// Equal x give a step: the later point wins from that x on.
template <typename T, size_t N>
std::array<T, N> interpolate(const std::vector<std::array<T, N>>& points, double v) {
    if (v <= points.front()[0]) return points.front();
    for (size_t i = 0; i + 1 < points.size(); ++i) {
        const auto &a = points[i], &b = points[i + 1];
        if (v < b[0]) {
            double t = (v - a[0]) / (b[0] - a[0]);
            std::array<T, N> p;
            for (size_t c = 0; c < N; ++c) p[c] = T(a[c] + (b[c] - a[c]) * t);
            return p;
        }
    }
    return points.back();
}

double table_x(int i) { return double(i) / (kTransferTableSize - 1); }

// Opacity over v for each table entry.
std::vector<float> parse_opacity(const json& j, const std::string& path) {
    std::vector<float> alpha(kTransferTableSize);
    if (j.is_number()) {
        std::fill(alpha.begin(), alpha.end(), unit_number(j, path));
        return alpha;
    }
    if (!j.is_object()) fail(path, "must be a number in [0, 1], {\"erf\": {...}} or {\"points\": [...]}");
    check_keys(j, {"erf", "points"}, path);
    if (j.size() != 1) fail(path, "must hold exactly one of 'erf' or 'points'");
    if (j.contains("points")) {
        OpacityPoints points = parse_points<2>(j["points"], child(path, "points"));
        for (int i = 0; i < kTransferTableSize; ++i) alpha[i] = interpolate(points, table_x(i))[1];
        return alpha;
    }
    std::string erf_path = child(path, "erf");
    const json& erf = j["erf"];
    if (!erf.is_object()) fail(erf_path, "must be an object {\"slope\", \"offset_x\", \"offset_y\"}");
    check_keys(erf, {"slope", "offset_x", "offset_y"}, erf_path);
    auto param = [&](const char* key, double fallback) {
        return erf.contains(key) ? finite_number(erf[key], child(erf_path, key)) : fallback;
    };
    double slope = param("slope", kDefaultSlope);
    double offset_x = param("offset_x", kDefaultOffsetX);
    double offset_y = param("offset_y", kDefaultOffsetY);
    for (int i = 0; i < kTransferTableSize; ++i) {
        double a = std::erf(slope * (table_x(i) - offset_x)) * offset_y + offset_y;
        alpha[i] = float(std::clamp(a, 0.0, 1.0));
    }
    return alpha;
}

std::vector<float> default_opacity() { return parse_opacity(json::object({{"erf", json::object()}}), ""); }

std::string colormap_list() {
    std::string list;
    for (const std::string& name : colormap_names()) list += (list.empty() ? "" : ", ") + name;
    return list;
}

// ParaView preset JSON: "RGBPoints" [x, r, g, b, ...] and optional "Points" [x, a, midpoint,
// sharpness, ...], x in data units, rescaled to [0, 1] by the first and last RGBPoints x. Other
// preset keys (Name, ColorSpace, NanColor, ...) are ignored: colours are interpolated linearly in
// RGB, opacity linearly (midpoint and sharpness are checked, not used). Returns the colour points;
// `alpha` gets the baked opacity when the preset has Points.
ColorPoints parse_paraview(const json& j, const std::string& path, std::vector<float>& alpha) {
    const json* preset = &j;
    std::string preset_path = path;
    if (j.is_array()) {
        if (j.empty()) fail(path, "must be a ParaView preset object or a non-empty array of them");
        preset = &j[0];
        preset_path = element(path, 0);
    }
    if (!preset->is_object()) fail(preset_path, "must be a ParaView preset object");
    auto flat_points = [&](const char* key, const std::string& shape) {
        std::string at = child(preset_path, key);
        const json& flat = (*preset)[key];
        if (!flat.is_array() || flat.size() % 4 != 0 || flat.size() < 8 || flat.size() > 4 * kMaxPoints)
            fail(at, "must be a flat array " + shape + " of 2 to 4096 points");
        std::vector<std::array<double, 4>> points;
        for (size_t i = 0; i < flat.size(); i += 4) {
            std::array<double, 4> p;
            p[0] = finite_number(flat[i], element(at, i));
            if (!points.empty() && p[0] < points.back()[0]) fail(element(at, i), "x must not decrease");
            for (size_t c = 1; c < 4; ++c) p[c] = finite_number(flat[i + c], element(at, i + c));
            points.push_back(p);
        }
        return points;
    };
    std::string rgb_path = child(preset_path, "RGBPoints");
    if (!preset->contains("RGBPoints")) fail(rgb_path, "is required (a colormap preset)");
    auto rgb = flat_points("RGBPoints", "[x, r, g, b, ...]");
    double lo = rgb.front()[0], hi = rgb.back()[0];
    if (!(hi > lo)) fail(rgb_path, "first and last x must differ");
    ColorPoints colors;
    for (size_t i = 0; i < rgb.size(); ++i) {
        std::array<float, 4> p;
        p[0] = float(std::clamp((rgb[i][0] - lo) / (hi - lo), 0.0, 1.0));
        for (size_t c = 1; c < 4; ++c) p[c] = unit_number(rgb[i][c], element(rgb_path, 4 * i + c));
        colors.push_back(p);
    }
    if (preset->contains("Points")) {
        std::string points_path = child(preset_path, "Points");
        auto points = flat_points("Points", "[x, opacity, midpoint, sharpness, ...]");
        std::vector<std::array<double, 2>> opacity;
        for (size_t i = 0; i < points.size(); ++i)
            opacity.push_back({points[i][0], unit_number(points[i][1], element(points_path, 4 * i + 1))});
        // Evaluated in data units: Points may reach beyond the colour range, where their ends hold.
        alpha.resize(kTransferTableSize);
        for (int i = 0; i < kTransferTableSize; ++i)
            alpha[i] = float(interpolate(opacity, lo + table_x(i) * (hi - lo))[1]);
    }
    return colors;
}

// {"table": [[r, g, b, a], ...]}, entries evenly spaced over [0, 1]. Integer positions keep an
// entry that falls on a baked one exact.
std::vector<Vec4> bake_table(const json& j, const std::string& path) {
    array_of_size(j, 2, kTransferTableSize, path, "an array of 2 to 4096 entries [r, g, b, a]");
    std::vector<Vec4> entries;
    for (size_t i = 0; i < j.size(); ++i) {
        std::string at = element(path, i);
        array_of_size(j[i], 4, 4, at, "an entry [r, g, b, a]");
        entries.push_back({unit_number(j[i][0], element(at, 0)), unit_number(j[i][1], element(at, 1)),
                           unit_number(j[i][2], element(at, 2)), unit_number(j[i][3], element(at, 3))});
    }
    const int64_t segments = int64_t(entries.size()) - 1, last = kTransferTableSize - 1;
    std::vector<Vec4> table(kTransferTableSize);
    for (int64_t i = 0; i < kTransferTableSize; ++i) {
        int64_t scaled = i * segments;
        int64_t k = scaled / last, remainder = scaled % last;
        table[i] = remainder == 0 ? entries[k] : lerp(entries[k], entries[k + 1], float(double(remainder) / last));
    }
    return table;
}

}  // namespace

TransferFunction parse_transfer_function(const std::string& json_text, const std::string& key) {
    json doc;
    try {
        doc = json::parse(json_text);
    } catch (const json::exception& e) {
        std::string reason = e.what();
        size_t bracket = reason.find("] ");
        if (reason.rfind("[json.exception.", 0) == 0 && bracket != std::string::npos) reason = reason.substr(bracket + 2);
        std::replace(reason.begin(), reason.end(), '\n', ' ');
        fail(key, "invalid JSON: " + reason);
    }
    if (!doc.is_object()) fail(key, "must be an object");
    check_keys(doc, {"colormap", "points", "table", "paraview", "opacity", "reverse"}, key);
    int forms = int(doc.contains("colormap")) + int(doc.contains("points")) + int(doc.contains("table")) +
                int(doc.contains("paraview"));
    if (forms != 1) fail(key, "must hold exactly one of 'colormap', 'points', 'table' or 'paraview'");

    TransferFunction tf;
    tf.spec_json = doc.dump();
    if (doc.contains("table")) {
        for (const char* other : {"opacity", "reverse"})
            if (doc.contains(other)) fail(child(key, other), "does not apply to a table (its entries carry opacity)");
        tf.table = bake_table(doc["table"], child(key, "table"));
        return tf;
    }

    ColorPoints colors;
    std::vector<float> alpha;  // baked opacity, from "opacity", a preset's Points or the default
    if (doc.contains("colormap")) {
        const json& name = doc["colormap"];
        if (!name.is_string()) fail(child(key, "colormap"), "must be one of " + colormap_list());
        if (!colormap_lookup(name.get<std::string>(), colors))
            fail(child(key, "colormap"), "must be one of " + colormap_list() + " (got \"" + name.get<std::string>() + "\")");
    } else if (doc.contains("points")) {
        colors = parse_points<4>(doc["points"], child(key, "points"));
    } else {
        colors = parse_paraview(doc["paraview"], child(key, "paraview"), alpha);
    }

    bool reverse = false;
    if (doc.contains("reverse")) {
        if (!doc["reverse"].is_boolean()) fail(child(key, "reverse"), "must be true or false");
        reverse = doc["reverse"].get<bool>();
    }

    // An explicit "opacity" wins over a preset's own Points.
    if (doc.contains("opacity")) alpha = parse_opacity(doc["opacity"], child(key, "opacity"));
    if (alpha.empty()) alpha = default_opacity();

    tf.table.resize(kTransferTableSize);
    for (int i = 0; i < kTransferTableSize; ++i) {
        // "reverse" flips the colours only: the opacity curve is about which values matter.
        std::array<float, 4> c = interpolate(colors, table_x(reverse ? kTransferTableSize - 1 - i : i));
        tf.table[i] = {c[1], c[2], c[3], alpha[i]};
    }
    return tf;
}

TransferFunction default_transfer_function() {
    static const TransferFunction tf =
        parse_transfer_function(R"({"colormap":"grayscale","opacity":{"points":[[0,0],[1,1]]}})", "default");
    return tf;
}

Vec4 sample_transfer_function(const TransferFunction& tf, float v) {
    if (tf.table.empty()) return {};
    if (tf.table.size() == 1) return tf.table[0];
    const int last = int(tf.table.size()) - 1;
    float position = clampf(v, 0, 1) * last;  // clampf takes NaN to 0
    int i = std::min(int(position), last - 1);
    return lerp(tf.table[i], tf.table[i + 1], position - i);
}

}  // namespace iris
