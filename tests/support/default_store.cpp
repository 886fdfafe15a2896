// Test binaries that link io use the program's default store as the CLI does: their
// tables go to the cache directory ($RAILVIB_CACHE_DIR, ...), so that a ctest case (each
// its own process) reads the tables that an earlier case built. Installed before main.
#include "railvib/io/directory_store.hpp"

namespace {
const bool kDefaultStoreInstalled = (railvib::io::InstallDefaultStore(), true);
}  // namespace
