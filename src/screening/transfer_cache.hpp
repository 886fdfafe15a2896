// Private to the screening: the on-disk cache of its site- and speed-dependent transfers
// (moving_load_transfer.hpp), so that a new process (a `screen`, a `tune`, a Python
// what-if) starts from the tables an earlier one built instead of rebuilding them; issue
// 18. Blobs of the program's store beside the Green's tables (core/blob_store.hpp).
//
// One file per track transfer (site, speed, record length) and per receiver transfer
// (site, speed, record length, distance, dynamic section). Each file holds the canonical
// text of everything its numbers depend on (the site's parameters, the screening's
// numerical settings, the format version), and a checksum of its body; a file whose text
// or checksum differs is ignored and rebuilt. The numbers are stored bit for bit, so a
// run from the cache is identical to the run that built it.
//
// kTransferCacheVersion must change with any change to the numerics of the track or
// ground transfer (the cache cannot see code).
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "moving_load_transfer.hpp"
#include "railvib/core/blob_store.hpp"
#include "railvib/screening/screening.hpp"
#include "railvib/site/site_params.hpp"

namespace railvib::screening::internal {

/// 4: a half-space's moving-load remainder at both rail seats in one pass over the q nodes
/// (GroundTransfer::Floquet), as a layered soil's; the Floquet bay's written-out solve.
inline constexpr int kTransferCacheVersion = 4;

class TransferCache {
 public:
  /// Disabled (every Load misses, Save does nothing) when settings.use_disk_cache is false
  /// or there is no store (settings.store, else the program's DefaultBlobStore()).
  TransferCache(const site::SiteParams& site, const ScreeningSettings& settings);

  bool enabled() const { return store_ != nullptr; }
  /// Fills s's track samples (zones, phi_static_*) from the cache; s.speed, num_samples
  /// and num_bins must be set. @return whether it did.
  bool LoadSpeed(SpeedTransfer& s) const;
  void SaveSpeed(const SpeedTransfer& s) const;
  /// The receiver at r.distance with r.section (both set in r) from the cache: psi_static,
  /// and the dynamic lines if the file has them. @return whether it did.
  bool LoadReceiver(const SpeedTransfer& s, ReceiverTransfer& r) const;
  void SaveReceiver(const SpeedTransfer& s, const ReceiverTransfer& r) const;

  /// The track's receptance table under two wheels `wheelbase` apart (n values,
  /// step_hz apart; the screening's contact table). @return whether it did.
  bool LoadContact(double wheelbase, double step_hz, std::size_t n, std::vector<Eigen::Matrix2cd>& values) const;
  void SaveContact(double wheelbase, double step_hz, const std::vector<Eigen::Matrix2cd>& values) const;

  /// Files loaded and saved by this object (tests, cache_stats).
  int loads() const { return loads_; }
  int saves() const { return saves_; }

 private:
  std::string SpeedKey(const SpeedTransfer& s) const;
  std::string ReceiverKey(const SpeedTransfer& s, const ReceiverTransfer& r) const;
  std::shared_ptr<const BlobStore> store_;
  std::string site_key_;
  mutable std::atomic<int> loads_{0}, saves_{0};  // LoadReceiver runs on several threads
};

}  // namespace railvib::screening::internal
