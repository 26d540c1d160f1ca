// A Gaussian laser pulse entering from y-min along +y (PIConGPU's convention), injected as a soft
// source: a current sheet in one cell layer radiates the wanted field forward and its mirror
// image backwards into the y-min absorber, so reflected light leaves through the plane freely.
#pragma once

#include "sim/config.h"
#include "sim/fields.h"
#include "sim/units.h"

namespace iris::sim {

// The pulse in internal units (lengths in x cells, times in dx/c).
struct LaserSource {
    bool enabled = false;
    int plane = 0;           // lab-frame y cell (node layer) of the sheet
    float amplitude = 0;     // peak field E0 = a0·ω (internal units)
    float omega = 0;         // = k
    float waist = 0;         // w0
    float rayleigh = 0;      // z_R = π w0² / λ
    float focus_distance = 0;  // plane - focus (negative: the focus lies ahead)
    float t_peak = 0;        // when the envelope peaks at the plane
    float sigma_t = 0;       // σ of the field envelope (√2 × the intensity σ)
    float centre_x = 0, centre_z = 0;  // beam axis (internal lengths)
    float dy = 1, dz = 1;    // cell size along y, z (internal)
    float sheet_gain = 1;    // the Yee sheet radiates J·dy / (2 cos(k dy/2)): this undoes the cosine
    Polarization polarization = Polarization::linear_x;
};

// The source of config.laser (placed by finish_config) in internal units.
LaserSource make_laser(const SimConfig& config, const Units& u);

// Adds the sheet current of time t (internal units) to f.j on the owned cells of the plane, whose
// lab-frame layer lies `window_offset_y` cells further back in a moved window.
void add_laser_current(Fields& f, const LaserSource& laser, float t, int window_offset_y);

}  // namespace iris::sim
