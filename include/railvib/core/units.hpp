// Units. Everything in code, presets and data files is SI; the only non-SI
// quantities (km/h, mm/s, um, dB) appear in printed reports, converted here.
#pragma once

#include <cmath>
#include <numbers>

namespace railvib::units {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;
/// Standard gravity [m/s^2].
inline constexpr double kGravity = 9.80665;

inline constexpr double KmhToMps(double kmh) { return kmh / 3.6; }
inline constexpr double MpsToKmh(double mps) { return mps * 3.6; }
inline constexpr double HzToRadPerS(double freq) { return kTwoPi * freq; }
inline constexpr double RadPerSToHz(double omega) { return omega / kTwoPi; }
inline constexpr double MpsToMmps(double v) { return v * 1e3; }
inline constexpr double MToMm(double x) { return x * 1e3; }
inline constexpr double MToUm(double x) { return x * 1e6; }

/// Level in dB re ref: 20 log10(value / ref).
inline double Decibel(double value, double ref) { return 20.0 * std::log10(value / ref); }

/// Velocity reference of ISO 1683 [m/s].
inline constexpr double kVelocityRefIso1683 = 1e-9;
/// Velocity reference of FTA VdB, 1 micro-inch per second [m/s].
inline constexpr double kVelocityRefVdB = 2.54e-8;

}  // namespace railvib::units
