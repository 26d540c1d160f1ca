#include "sim/laser.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "sim/launch.h"

namespace iris::sim {

LaserSource make_laser(const SimConfig& config, const Units& u) {
    const LaserConfig& c = config.laser;
    const double* cell = config.cell;
    const Int3 global_cells = config.cells;
    LaserSource l;
    l.enabled = c.enabled;
    if (!c.enabled) return l;
    if (c.plane < 0 || c.plane >= global_cells.y) throw Error("--laser.plane: cell " + std::to_string(c.plane) + " is outside the grid");
    l.plane = c.plane;
    double omega_si = 2 * kPi * kSpeedOfLight / c.wavelength;
    l.omega = float(omega_si * u.time);
    l.amplitude = float(c.a0) * l.omega;
    l.waist = float(c.waist / u.length);
    l.rayleigh = float(kPi * c.waist * c.waist / c.wavelength / u.length);
    // J_x and J_z of the sheet sit on the node layer y = plane (E_x at (i+½, j, k)).
    l.focus_distance = float((laser_plane_y(config) - c.focus) / u.length);
    l.sigma_t = float(std::sqrt(2.0) * c.duration / u.time);
    l.t_peak = float(laser_peak_time(c) / u.time);  // 4 σ: the pulse starts at 3.4e-4 of its peak field
    l.centre_x = float(0.5 * global_cells.x * cell[0] / u.length);
    l.centre_z = float(0.5 * global_cells.z * cell[2] / u.length);
    l.dy = float(cell[1] / u.length);
    l.dz = float(cell[2] / u.length);
    l.polarization = c.polarization;
    // A plane wave leaving a one-layer current sheet of the Yee scheme has E = -J dy / (2 cos(k dy/2))
    // with k the numerical wave number along y: sin(k dy/2) = dy/(c dt) · sin(ω dt/2).
    const double dt = config.dt;
    double half_k_dy = std::asin(std::min(1.0, cell[1] / (kSpeedOfLight * dt) * std::sin(0.5 * omega_si * dt)));
    l.sheet_gain = float(std::cos(half_k_dy));
    return l;
}

void add_laser_current(Fields& f, const LaserSource& laser, float t, int window_offset_y) {
    if (!laser.enabled) return;
    const Layout l = f.layout;
    // The sheet stays in the lab frame: a moved window sees it further back (finish_config lets the
    // window move only once the pulse has left it, so it is never cut off).
    int local_y = laser.plane - window_offset_y - l.lo.y;
    if (local_y < 0 || local_y >= l.cells.y) return;
    float envelope_arg = (t - laser.t_peak) / laser.sigma_t;
    if (fabsf(envelope_arg) > 4.0f) return;  // from and to 3.4e-4 of the peak (config.h: laser_end_time)
    const float envelope = laser.amplitude * expf(-0.5f * envelope_arg * envelope_arg);
    const LaserSource s = laser;
    VectorField J = f.view(f.j);
    const int64_t count = int64_t(l.cells.x) * l.cells.z;
    // Paraxial Gaussian beam at distance d from focus: radius w(d), wavefront radius R(d), Gouy phase.
    const float d = s.focus_distance;
    const float ratio = d / s.rayleigh;
    const float radius = s.waist * sqrtf(1.0f + ratio * ratio);
    const float inv_r = d == 0.0f ? 0.0f : d / (d * d + s.rayleigh * s.rayleigh);  // 1/R(d)
    const float gouy = atanf(ratio);
    const float peak = envelope * s.waist / radius;
    const float phase0 = s.omega * (t - s.t_peak) + gouy;
    // A sheet of surface current K radiates E = -K/2 to both sides (c = ε0 = 1): J = -2E/dy.
    const float to_current = -2.0f * s.sheet_gain / s.dy;
    launch(f.backend(), "laser source", count, [=] IRIS_CPU_GPU(int64_t n) {
        int i = int(n % l.cells.x), k = int(n / l.cells.x);
        int64_t cell = l.index(i + l.guard, local_y + l.guard, k + l.guard);
        float gx = float(i + l.lo.x), gz = float(k + l.lo.z);
        auto field = [&](float x, float z, float phase_offset) {
            float r2 = (x - s.centre_x) * (x - s.centre_x) + (z - s.centre_z) * (z - s.centre_z);
            float phase = phase0 - 0.5f * s.omega * r2 * inv_r + phase_offset;
            return peak * expf(-r2 / (radius * radius)) * cosf(phase);
        };
        // E_x sits at (i+½, j, k), E_z at (i, j, k+½).
        float xe = (gx + 0.5f), ze = gz * s.dz;
        float xz = gx, zz = (gz + 0.5f) * s.dz;
        if (s.polarization == Polarization::linear_x) {
            J.c[0][cell] += to_current * field(xe, ze, 0.0f);
        } else if (s.polarization == Polarization::linear_z) {
            J.c[2][cell] += to_current * field(xz, zz, 0.0f);
        } else {
            const float h = 0.70710678f;  // each component a0/√2: the same intensity as linear
            J.c[0][cell] += h * to_current * field(xe, ze, 0.0f);
            J.c[2][cell] += h * to_current * field(xz, zz, -1.57079633f);
        }
    });
}

}  // namespace iris::sim
