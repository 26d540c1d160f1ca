#include "io/synthetic.h"

#include <cmath>
#include <random>

#include "core/error.h"
#include "exec/parallel_for.h"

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

constexpr int kBlobs = 12;

struct Blobs {
    float x[kBlobs], y[kBlobs], z[kBlobs], inverse_width2[kBlobs], height[kBlobs];
};

enum class WakeField { E, J, density };

// Coordinates in [-1, 1] with the laser along +y; the bubble centred at y = 0.1, radius 0.35.
IRIS_CPU_GPU inline void wake_value(WakeField field, float x, float y, float z, float* out) {
    const float bubble_y = 0.1f, radius = 0.35f, shell = 0.06f, pulse_y = 0.5f;
    float r2 = x * x + z * z;
    float dy = y - bubble_y, rho = sqrtf(r2 + dy * dy);
    float shell_weight = expf(-(rho - radius) * (rho - radius) / (shell * shell));
    float behind = bubble_y - radius - y;
    float tail = y < bubble_y ? expf(-r2 / 0.002f) * expf(-behind * behind / 0.01f) : 0.0f;
    if (field == WakeField::density) {
        out[0] = fmaxf(0.0f, 1.0f - expf(-rho * rho / (radius * radius)) * 0.9f + 2.5f * shell_weight + 4.0f * tail);
    } else if (field == WakeField::E) {
        // The laser's transverse field (along x) and the bubble's radial wakefield.
        float pulse = expf(-(y - pulse_y) * (y - pulse_y) / 0.004f) * expf(-r2 / 0.03f);
        float radial = rho < radius ? rho / radius : expf(-(rho - radius) / 0.05f);
        float inverse = rho > 0 ? 0.8f * radial / rho : 0.0f;
        out[0] = pulse * cosf(60.0f * y) * 3.0f + inverse * x;
        out[1] = inverse * dy;
        out[2] = inverse * z;
    } else {
        // Current of the shell electrons streaming backwards and of the injected bunch.
        out[0] = 0.2f * shell_weight * x;
        out[1] = -shell_weight - 3.0f * tail;
        out[2] = 0.2f * shell_weight * z;
    }
}

}  // namespace

void fill_example(Backend backend, const std::string& example, const std::string& field, Int3 cells, Int3 lo,
                  Int3 extent, float* out, unsigned seed) {
    if (cells.x < 1 || cells.y < 1 || cells.z < 1) throw Error("example: dimensions must be positive");
    long long count = (long long)extent.x * extent.y * extent.z;
    if (example == "blobs") {
        if (field != "density") throw Error("example blobs: no field '" + field + "' (it has density)");
        std::mt19937 random(seed);
        std::uniform_real_distribution<float> unit(0.0f, 1.0f);
        Blobs b;
        for (int i = 0; i < kBlobs; ++i) {
            float width = 0.08f + 0.17f * unit(random);
            b.x[i] = unit(random);
            b.y[i] = unit(random);
            b.z[i] = unit(random);
            b.inverse_width2[i] = 1.0f / (width * width);
            b.height[i] = 0.3f + 0.7f * unit(random);
        }
        parallel_for(backend, "fill_example_blobs", count, [=] IRIS_CPU_GPU(long long c) {
            int i = lo.x + int(c % extent.x), j = lo.y + int((c / extent.x) % extent.y),
                k = lo.z + int(c / ((long long)extent.x * extent.y));
            float x = (i + 0.5f) / cells.x, y = (j + 0.5f) / cells.y, z = (k + 0.5f) / cells.z, s = 0;
            for (int n = 0; n < kBlobs; ++n) {
                float d2 = (x - b.x[n]) * (x - b.x[n]) + (y - b.y[n]) * (y - b.y[n]) + (z - b.z[n]) * (z - b.z[n]);
                s += b.height[n] * expf(-d2 * b.inverse_width2[n]);
            }
            out[c] = s;
        });
    } else if (example == "wake") {
        WakeField which;
        if (field == "E") which = WakeField::E;
        else if (field == "J") which = WakeField::J;
        else if (field == "density") which = WakeField::density;
        else throw Error("example wake: no field '" + field + "' (it has E, J, density)");
        int components = which == WakeField::density ? 1 : 3;
        parallel_for(backend, "fill_example_wake", count, [=] IRIS_CPU_GPU(long long c) {
            int i = lo.x + int(c % extent.x), j = lo.y + int((c / extent.x) % extent.y),
                k = lo.z + int(c / ((long long)extent.x * extent.y));
            float v[3];
            wake_value(which, 2 * (i + 0.5f) / cells.x - 1, 2 * (j + 0.5f) / cells.y - 1, 2 * (k + 0.5f) / cells.z - 1, v);
            for (int n = 0; n < components; ++n) out[c * components + n] = v[n];
        });
    } else {
        throw Error("example '" + example + "': expected wake or blobs");
    }
    synchronize(backend);
}

std::vector<float> make_example(const std::string& example, const std::string& field, Int3 cells, unsigned seed) {
    std::vector<float> values(size_t(cells.x) * cells.y * cells.z * example_components(example, field));
    fill_example(Backend::cpu, example, field, cells, {0, 0, 0}, cells, values.data(), seed);
    return values;
}

}  // namespace iris
