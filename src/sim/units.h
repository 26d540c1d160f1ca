// Physical constants (SI, CODATA 2018) and the simulation's internal units.
//
// Inside the code the speed of light, the electron charge and mass and ε0 are 1: lengths are in
// units of the x cell size L = dx, times in L/c, momenta are u = γβ, fields are in E_ref =
// m_e c²/(e L) and B_ref = E_ref/c, densities in n_ref = ε0 m_e c²/(e² L²). Then Maxwell's
// equations read dB/dt = -curl E, dE/dt = curl B - J, the Lorentz force du/dt = (q/m)(E + β×B)
// with q/m in e/m_e, and a species' plasma frequency is ω_p² = (n/n_ref) q²/m. Every field value
// is O(1) for the physics of interest, which keeps single precision well away from its limits.
#pragma once

#include <cmath>

namespace iris::sim {

constexpr double kSpeedOfLight = 299792458.0;          // m/s
constexpr double kElementaryCharge = 1.602176634e-19;  // C
constexpr double kElectronMass = 9.1093837015e-31;     // kg
constexpr double kProtonMass = 1.67262192369e-27;      // kg
constexpr double kEpsilon0 = 8.8541878128e-12;         // F/m
constexpr double kPi = 3.14159265358979323846;
constexpr double kElectronRestEnergyKeV = 510.99895;

// Conversions between SI and internal units for one cell size.
struct Units {
    double length = 1;   // m per internal length unit (the x cell size)
    double time = 1;     // s per internal time unit (length / c)
    double efield = 1;   // V/m
    double bfield = 1;   // T
    double density = 1;  // m⁻³
    double charge_density = 1;  // C/m³
    double current_density = 1; // A/m²
    double energy_density = 1;  // J/m³

    static Units for_cell(double dx) {
        Units u;
        u.length = dx;
        u.time = dx / kSpeedOfLight;
        u.efield = kElectronMass * kSpeedOfLight * kSpeedOfLight / (kElementaryCharge * dx);
        u.bfield = u.efield / kSpeedOfLight;
        u.density = kEpsilon0 * u.efield / (kElementaryCharge * dx);
        u.charge_density = kElementaryCharge * u.density;
        u.current_density = u.charge_density * kSpeedOfLight;
        u.energy_density = u.density * kElectronMass * kSpeedOfLight * kSpeedOfLight;
        return u;
    }
};

// The electron plasma frequency (rad/s) of a density in m⁻³.
inline double plasma_frequency(double density) {
    return std::sqrt(density * kElementaryCharge * kElementaryCharge / (kEpsilon0 * kElectronMass));
}

}  // namespace iris::sim
