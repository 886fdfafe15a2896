// Presets in Python: railvib.Vehicle and railvib.Site hold a VehicleParams or SiteParams
// and give access to it by the preset keys of `railvib preset dump`, through the same
// Serialize() visitors (param_path.hpp):
//
//   veh = railvib.load_vehicle("thalys", overrides={"bogie_types[0].wheelset_mass_kg": 2100})
//   veh.bogie_types[0].primary_stiffness_N_per_m = 1.5e6     # attribute access
//   veh["bogie_types[0].primary_damping_N_s_per_m"] = 3e4    # key path access
//   veh.validate()                                           # the cross-field checks
//
// Setting a key checks its bound at once (the message of the preset's validation: a
// railvib.PresetError); the cross-field checks (bogie order, types that exist, ...) run
// in validate() and before every computation that takes the preset.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>

#include "param_path.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/io/toml_archive.hpp"

namespace railvib::python {

namespace py = pybind11;

/// A vehicle or site preset held by Python (railvib.Preset, the base of Vehicle and Site).
class Preset : public std::enable_shared_from_this<Preset> {
 public:
  virtual ~Preset() = default;
  virtual io::PresetKind kind() const = 0;
  /// The value at `path` (a float, int, bool, str or list) or a view of the table or
  /// table array there (Node, NodeList). @throws py::key_error / py::index_error.
  virtual py::object Get(const std::vector<Segment>& path) = 0;
  /// Sets the key at `path`, checking the value's type and bound (PresetErrorEx).
  virtual void Set(const std::vector<Segment>& path, py::handle value) = 0;
  /// What `path` names. @throws py::key_error / py::index_error if nothing.
  virtual NodeKind KindAt(const std::vector<Segment>& path) = 0;
  /// The children of the table at `path`.
  virtual std::vector<ChildInfo> Children(const std::vector<Segment>& path) = 0;
  /// Number of elements of the table array at `path`.
  virtual std::size_t ArraySize(const std::vector<Segment>& path) = 0;
  /// The table at `path` as nested dicts and lists.
  virtual py::dict ToDict(const std::vector<Segment>& path) = 0;
  /// `railvib preset dump` rows.
  virtual std::vector<io::KeyInfo> Dump() = 0;
  virtual std::string ToToml(const std::string& header) const = 0;
  /// The preset's Validate() (bounds and cross-field checks); the message is prefixed with
  /// source(), as when the preset is loaded. @throws ConfigError.
  virtual void Validate() const = 0;
  virtual std::shared_ptr<Preset> Clone() const = 0;
  /// The name key ("thalys", "mevergnies").
  virtual std::string name() const = 0;

  /// Where the preset came from (PresetSource::display).
  std::string source;
};

template <class Params>
class PresetOf : public Preset {
 public:
  PresetOf(Params p, std::string src) : params(std::move(p)) { source = std::move(src); }
  io::PresetKind kind() const override;
  py::object Get(const std::vector<Segment>& path) override;
  void Set(const std::vector<Segment>& path, py::handle value) override;
  NodeKind KindAt(const std::vector<Segment>& path) override;
  std::vector<ChildInfo> Children(const std::vector<Segment>& path) override;
  std::size_t ArraySize(const std::vector<Segment>& path) override;
  py::dict ToDict(const std::vector<Segment>& path) override;
  std::vector<io::KeyInfo> Dump() override;
  std::string ToToml(const std::string& header) const override { return io::ToToml(params, header); }
  void Validate() const override;
  std::shared_ptr<Preset> Clone() const override { return std::make_shared<PresetOf>(params, source); }
  std::string name() const override { return params.name; }

  Params params;
};

using VehiclePreset = PresetOf<vehicle::VehicleParams>;
using SitePreset = PresetOf<site::SiteParams>;

/// A table of a preset (railvib.PresetTable): a view, not a copy; changes go to the preset.
struct Node {
  std::shared_ptr<Preset> root;
  std::vector<Segment> path;
};
/// A table array of a preset (railvib.PresetTableArray), e.g. veh.bogie_types.
struct NodeList {
  std::shared_ptr<Preset> root;
  std::vector<Segment> path;
};

/// A vehicle argument: a railvib.Vehicle, or a built-in name or path (loaded). The
/// result is validated (railvib.PresetError otherwise) and a copy, so a computation that
/// releases the GIL does not see the Python object change under it.
vehicle::VehicleParams VehicleArg(py::handle v);
site::SiteParams SiteArg(py::handle s);
/// The loaded or held preset's object (for results that name it).
std::shared_ptr<VehiclePreset> VehicleObject(py::handle v);
std::shared_ptr<SitePreset> SiteObject(py::handle s);

/// overrides: a dict {key: value} or an iterable of "key=value" strings, as the CLI's
/// --set-vehicle/--set-site take them.
std::vector<std::string> OverrideAssignments(py::handle overrides);

void RegisterPresets(py::module_& m);

}  // namespace railvib::python
