#include "io/synthetic.h"

#include <cmath>
#include <random>

#include "core/error.h"

namespace iris {

std::vector<std::string> example_names() { return {"wake", "blobs"}; }

std::vector<std::string> example_fields(const std::string& example) {
    if (example == "wake") return {"E", "J", "density"};
    if (example == "blobs") return {"density"};
    throw Error("example '" + example + "': expected wake or blobs");
}

int example_components(const std::string& example, const std::string& field) {
    example_fields(example);
    return (example == "wake" && (field == "E" || field == "J")) ? 3 : 1;
}

namespace {

std::vector<float> blobs(Int3 n, unsigned seed) {
    std::mt19937 random(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    struct Blob {
        float x, y, z, inverse_width2, height;
    };
    std::vector<Blob> list(12);
    for (auto& b : list) {
        float width = 0.08f + 0.17f * unit(random);
        b = {unit(random), unit(random), unit(random), 1.0f / (width * width), 0.3f + 0.7f * unit(random)};
    }
    std::vector<float> v(size_t(n.x) * n.y * n.z);
    for (int k = 0; k < n.z; ++k)
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
                float x = (i + 0.5f) / n.x, y = (j + 0.5f) / n.y, z = (k + 0.5f) / n.z, s = 0;
                for (auto& b : list) {
                    float d2 = (x - b.x) * (x - b.x) + (y - b.y) * (y - b.y) + (z - b.z) * (z - b.z);
                    s += b.height * std::exp(-d2 * b.inverse_width2);
                }
                v[i + size_t(n.x) * (j + size_t(n.y) * k)] = s;
            }
    return v;
}

// Coordinates in [-1, 1] with the laser along +y; the bubble centred at y = 0.1, radius 0.35.
std::vector<float> wake(Int3 n, const std::string& field) {
    int c = field == "density" ? 1 : 3;
    std::vector<float> v(size_t(n.x) * n.y * n.z * c);
    const float bubble_y = 0.1f, radius = 0.35f, shell = 0.06f, pulse_y = 0.5f;
    for (int k = 0; k < n.z; ++k)
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
                float x = 2 * (i + 0.5f) / n.x - 1, y = 2 * (j + 0.5f) / n.y - 1, z = 2 * (k + 0.5f) / n.z - 1;
                float r2 = x * x + z * z;
                float dy = y - bubble_y, rho = std::sqrt(r2 + dy * dy);
                float shell_weight = std::exp(-(rho - radius) * (rho - radius) / (shell * shell));
                float pulse = std::exp(-(y - pulse_y) * (y - pulse_y) / 0.004f) * std::exp(-r2 / 0.03f);
                float carrier = std::cos(60.0f * y);
                float tail = y < bubble_y ? std::exp(-(r2) / 0.002f) * std::exp(-(bubble_y - radius - y) *
                                                                                    (bubble_y - radius - y) / 0.01f)
                                          : 0.0f;
                size_t at = (i + size_t(n.x) * (j + size_t(n.y) * k)) * c;
                if (field == "density") {
                    v[at] = std::fmax(0.0f, 1.0f - std::exp(-rho * rho / (radius * radius)) * 0.9f + 2.5f * shell_weight +
                                                4.0f * tail);
                } else if (field == "E") {
                    // Laser field (transverse, along x) and the bubble's radial wakefield.
                    float radial = rho < radius ? rho / radius : std::exp(-(rho - radius) / 0.05f);
                    float ex = pulse * carrier * 3.0f + 0.8f * radial * (rho > 0 ? x / rho : 0);
                    float ey = 0.8f * radial * (rho > 0 ? dy / rho : 0);
                    float ez = 0.8f * radial * (rho > 0 ? z / rho : 0);
                    v[at] = ex;
                    v[at + 1] = ey;
                    v[at + 2] = ez;
                } else {
                    // Current of the shell electrons streaming backwards and of the injected bunch.
                    v[at] = 0.2f * shell_weight * x;
                    v[at + 1] = -shell_weight - 3.0f * tail;
                    v[at + 2] = 0.2f * shell_weight * z;
                }
            }
    return v;
}

}  // namespace

std::vector<float> make_example(const std::string& example, const std::string& field, Int3 cells, unsigned seed) {
    if (cells.x < 1 || cells.y < 1 || cells.z < 1) throw Error("example: dimensions must be positive");
    if (example == "blobs") {
        if (field != "density") throw Error("example blobs: no field '" + field + "' (it has density)");
        return blobs(cells, seed);
    }
    if (example == "wake") {
        if (field != "E" && field != "J" && field != "density")
            throw Error("example wake: no field '" + field + "' (it has E, J, density)");
        return wake(cells, field);
    }
    throw Error("example '" + example + "': expected wake or blobs");
}

}  // namespace iris
