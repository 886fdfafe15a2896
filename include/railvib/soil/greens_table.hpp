// Tabulated surface Green's function G(r, f_k) for the screening ([Kouroussis2015]
// section 2.4: the ground response is a sum of G over sleeper-receiver distances).
//
// Grid. Frequencies f_k = k df, k = 0 .. num_freqs-1 (the screening's uniform grid).
// Every frequency_stride-th f_k (and the last) is integrated; the others are filled by
// 4-point Lagrange interpolation in frequency of A(r) (below), which has the Rayleigh
// propagation phase removed, so it varies slowly in f: the residual P-wave beat changes
// by 2 pi r (1/c_R - 1/c_P) stride df = 0.3 rad between integrated frequencies at
// r = 150 m, df = 0.05 Hz, stride 2. The stride is reduced (to 1 if need be) so that this
// phase stays <= 0.3 rad at r_max; layered soils always use stride 1. At each f_k the
// distances are uniform,
// r_i = r_min + i dr_k, i = 0 .. n_k-1, r_{n_k-1} >= r_max, with
// dr_k = min(max_spacing, lambda_R(f_k) / points_per_wavelength) (lambda_R of the slowest
// material; doubled density for a layered soil's full G, whose trapped modes do not run
// at the reference wavenumber; not for its remainder, which holds no modes). The table stores A(r) = r G(r) e^{+i Re(k_R) r}, which is smooth in r
// (the 1/r near field and the Rayleigh phase are removed), and G is recovered by 4-point
// (cubic) Lagrange interpolation of A. With the defaults the interpolation error is below
// about 1e-4 |G| (tested in test_greens_table.cpp).
//
// Parts and reach. The table holds G itself (part kFull), or the remainder G_h of the
// closed-form split (kRemainder, greens_split.hpp: G = GreensSplit::RealSpace + G_h),
// which is what the ground transfer sums over the sleepers. G_h extends over about a
// shear wavelength and then decays like the surface body waves (r^-2), so its rows can
// reach reach_wavelengths lambda_S(f) (beyond r_max at low frequency); tables with a
// reach or a remainder integrate every frequency (stride 1). G_h is bounded at r -> 0, so
// a remainder table stores A(r) = G_h(r) itself (no factor r, and no Rayleigh phase to
// take out: its far field is the body waves at k_S and k_P). A remainder table's row at
// f = 0 is zero: exact for a half-space (Boussinesq is all in the split), and not
// tabulated for a layered soil (its static limit is ill-conditioned, layered_kernel.hpp,
// and the ground transfer never asks for it: a steady velocity has no mean).
//
// Build and caching. Frequencies are computed in parallel on `num_threads` std::threads
// (an atomic counter hands out frequency indices; every entry depends only on its own
// frequency, so the result is bitwise independent of the thread count). A built table is
// kept in the caller's memory cache, if it gives one (GreensTableCache: owned by whoever
// runs the studies, e.g. a Screening, an uncertainty study or the Python module; nothing
// here is process-global), and saved to the program's store of reusable tables
// (core/blob_store.hpp; the format is greens_cache.hpp's), keyed by a hash of the soil
// parameters, the grid and the method tolerances; a matching table in memory, or else a
// matching blob in the store, is taken instead of rebuilding.
//
// Hot path. operator() and Evaluate() do no allocation; out-of-range distances throw.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "railvib/core/blob_store.hpp"
#include "railvib/core/progress.hpp"
#include "railvib/core/types.hpp"
#include "railvib/soil/greens_function.hpp"
#include "railvib/soil/soil_params.hpp"

namespace railvib::soil {

/// The angular frequency of bin k of a grid of step df [rad/s]: 2 pi (k df). Every
/// consumer of a bin's closed-form split computes it so (the Green's table's rows and the
/// ground transfer's splits): the split's trapped poles come from a search that need not
/// give the same set at two frequencies an ulp apart, and the table's remainder is
/// consistent with the ground transfer's closed form only for the same set.
inline double BinAngularFrequency(std::size_t k, double df) {
  return 2.0 * std::numbers::pi * (static_cast<double>(k) * df);
}

/// Distance and frequency grid of a GreensTable.
struct GreensGridSpec {
  double df = 0.05;                  ///< df, frequency step [Hz] > 0
  std::size_t num_freqs = 2001;      ///< K + 1, number of frequencies f_k = k df [-] >= 1
  double r_min = 0.5;                ///< smallest tabulated distance [m] > 0
  double r_max = 150.0;              ///< largest tabulated distance [m] > r_min
  double points_per_wavelength = 6;  ///< distance samples per Rayleigh wavelength [-] >= 4
  double max_spacing = 1.0;          ///< largest distance step [m] > 0
  /// Integrate every `frequency_stride`-th frequency (and the last one); the others are
  /// 4-point Lagrange interpolated in frequency of the phase-removed A(r) [-] >= 1.
  std::size_t frequency_stride = 2;
  /// The part of G tabulated: all of it, or the remainder G_h of the closed-form split
  /// (greens_split.hpp), whose reach grows with the wavelength.
  GreensPart part = GreensPart::kFull;
  /// Row k extends to r_max(f_k) = min(r_cap, max(r_max, reach_wavelengths lambda_S(f_k))),
  /// lambda_S = c_S / f of the stiffest material; 0: r_max at every frequency [-] >= 0.
  double reach_wavelengths = 0.0;
  double r_cap = 20000.0;            ///< largest tabulated distance at any frequency [m]
  /// Added to every row's reach above (the ground transfer's sleepers around a receiver
  /// this far from the track lie within its reach plus this) [m] >= 0.
  double r_extra = 0.0;

  double frequency(std::size_t k) const { return static_cast<double>(k) * df; }
  double omega(std::size_t k) const { return BinAngularFrequency(k, df); }  ///< [rad/s]
};

class GreensTableCache;

/// How a table is built and cached.
struct GreensTableSettings {
  unsigned num_threads = 0;      ///< threads for the build; 0 = std::thread::hardware_concurrency()
  /// Tables kept in memory for later constructions with the same key; nullptr: none.
  std::shared_ptr<GreensTableCache> memory{};
  bool use_disk_cache = true;    ///< read/write the store of reusable tables (core/blob_store.hpp)
  std::shared_ptr<const BlobStore> store{};  ///< that store; nullptr: the program's DefaultBlobStore()
  ProgressFn progress{};         ///< called with the fraction of a build's frequencies done
  /// A build evaluates with this GreensFunction, which must be of the table's soil and
  /// method (nullptr: a new one). Changes no value: it shares the function's memo per
  /// frequency (a layered soil's remainder interpolants, greens_function.hpp) with its
  /// other users, e.g. the ground transfer's moving-load integrals at the same frequencies.
  std::shared_ptr<const GreensFunction> function{};
};

/// Where a table came from (for reports and benchmarks): built, found in the memory or
/// disk cache, or a view of a similar soil's table (GreensSimilarity).
enum class GreensTableSource { kBuilt, kMemoryCache, kDiskCache, kSimilarSoil };

/// The similarity of homogeneous soils. The surface Green's function of a homogeneous
/// viscoelastic half-space is G(r, omega) = F(omega r / c*_S, nu) / (mu* r), with the
/// complex shear modulus mu* = mu (1 + i omega beta) (viscous) or mu (1 + 2 i xi)
/// (hysteretic) and c*_S = sqrt(mu*/rho). Two half-spaces with the same nu and damping
/// constants, shear moduli mu, mu0 and shear speeds c_S = s c_S0, therefore have, at the
/// same frequency,
///   G(r, omega) = mu0 / (mu s) G0(r / s, omega)
/// (distances scaled, the frequency kept: exact for the frequency-dependent viscous
/// damping too, whose factor 1 + i omega beta is the same at the same omega). The
/// closed-form split (greens_split.hpp) is built from k_S, k_P, mu* and the Rayleigh pole,
/// which all follow this scaling, so the remainder G_h obeys it too.
///
/// A memory cache with a similarity set (GreensTableCache::SetSimilarity) serves a
/// remainder table for such a soil with 0 < min_scale <= s <= max_scale as a view of one
/// table of the reference soil on a grid that covers every s in the range (distances and
/// reach over min_scale, the smallest distance and largest step under max_scale). The
/// view reports the requested grid's reach at each frequency, so a ground transfer's
/// sums are the same as with its own table but for the table's interpolation: the
/// reference is sampled as densely per wavelength of its soil, at other points. For
/// studies over many soils (an uncertainty study): one table for all of them.
struct GreensSimilarity {
  SoilParams reference;    ///< homogeneous (no layers)
  double min_scale = 0.5;  ///< smallest c_S / c_S0 served [-] > 0
  double max_scale = 2.0;  ///< largest [-] >= min_scale
  /// Where the reference table is read and kept (it serves later studies too): the
  /// program's store of reusable tables, or `store` if given; false: built in memory only.
  bool use_disk_cache = true;
  std::shared_ptr<const BlobStore> store{};
};

/// s = c_S / c_S0 if `soil` is similar to the reference (homogeneous, same damping model,
/// nu and damping constants) and s is in the range; else 0.
double SimilarScale(const GreensSimilarity& similarity, const SoilParams& soil);

class GreensTable {
 public:
  /// Builds the table, or takes it from the memory or disk cache.
  /// @throws ConfigError on invalid soil or grid (message names the field and range).
  GreensTable(const SoilParams& soil, const GreensGridSpec& grid, const GreensSettings& method = {},
              const GreensTableSettings& options = {});

  /// G(r, f_k) [m/N] (or its remainder, grid().part). @pre r_min <= r <= r_max(k),
  /// k < num_freqs (else ConfigError).
  Complex operator()(double r, std::size_t freq_index) const;

  /// out[i] = G(r[i], f_k) for all i; no allocation. @pre out.size() == r.size().
  void Evaluate(std::size_t freq_index, std::span<const double> r, std::span<Complex> out) const;

  std::size_t num_freqs() const;
  /// Largest tabulated distance at frequency index k [m].
  double r_max(std::size_t k) const;
  double frequency(std::size_t k) const;
  const GreensGridSpec& grid() const;
  /// 64-bit key of (soil, grid, method tolerances, format version) used by the caches.
  std::uint64_t key() const;
  GreensTableSource source() const { return source_; }
  /// Number of stored complex samples [-].
  std::size_t num_samples() const;

  struct Data;

 private:
  // The view of a similar soil's table (GreensSimilarity) if options.memory has a
  // similarity that serves this request; nullptr otherwise.
  static std::shared_ptr<const Data> SimilarView(const SoilParams& soil, const GreensGridSpec& grid,
                                                 const GreensSettings& method, const GreensTableSettings& options,
                                                 const std::string& key_text);
  std::shared_ptr<const Data> data_;  // shared: the memory cache hands out the same table
  GreensTableSource source_ = GreensTableSource::kBuilt;
};

/// Tables in memory, for reuse by later GreensTable constructions with the same key (the
/// same soil, grid and method) in the same program: owned by the caller and shared by
/// pointer (GreensTableSettings::memory). Thread-safe. It holds at most max_bytes of table
/// samples: beyond, the least recently used tables are dropped (a table in use stays alive
/// with its users; it is only no longer found here).
class GreensTableCache {
 public:
  static constexpr std::size_t kDefaultMaxBytes = std::size_t{2} << 30;  ///< 2 GiB
  explicit GreensTableCache(std::size_t max_bytes = kDefaultMaxBytes);
  ~GreensTableCache();
  GreensTableCache(const GreensTableCache&) = delete;
  GreensTableCache& operator=(const GreensTableCache&) = delete;

  /// Serve similar soils' remainder tables as views of a reference's (GreensSimilarity);
  /// nullopt: none (the default). @throws ConfigError if the reference has layers or the
  /// range is not 0 < min_scale <= max_scale.
  void SetSimilarity(std::optional<GreensSimilarity> similarity);
  /// The similarity set, if any (a transfer built with a view is not the one built with
  /// the soil's own table: caches of such transfers key on it).
  std::optional<GreensSimilarity> similarity() const;

  std::size_t size() const;       ///< number of tables held [-]
  std::size_t bytes() const;      ///< their samples' memory [B]
  std::size_t max_bytes() const;  ///< [B]
  void Clear();

 private:
  friend class GreensTable;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace railvib::soil
