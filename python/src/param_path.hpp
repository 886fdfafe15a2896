// Key-path access to a parameter struct through its Serialize() visitor (STYLE.md
// section 2: one visitor lists each field once, with its preset key, bound and doc).
// The Python objects of presets read and write fields by the keys `railvib preset dump`
// prints ("bogie_types[0].primary_stiffness_N_per_m"), so no field is named twice: the
// visitor below walks Serialize() to the key and hands the field, its bound and its
// accepted values to an action. A key that the visitor does not list under the current
// values (e.g. contact.hertz_coefficient_N_per_m1p5 while contact.model is
// "hertz_jenkins") does not exist, exactly as in a preset file.
#pragma once

#include <algorithm>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "railvib/core/archive.hpp"
#include "railvib/core/error.hpp"

namespace railvib::python {

/// One segment of a key path: "bogie_types[2]" is {"bogie_types", 2}.
struct Segment {
  std::string name;
  long index = -1;  ///< -1: no index
};

/// "a.b[2].c" -> {a}, {b, 2}, {c}; "" -> {}. @throws ConfigError on a malformed path.
std::vector<Segment> ParsePath(std::string_view path);
/// The inverse of ParsePath.
std::string JoinPath(const std::vector<Segment>& segments);

/// What a key path names.
enum class NodeKind { kDouble, kInt, kBool, kText, kChoice, kValues, kTable, kArray };

/// One child key of a table: its name and kind (and, for a table array, its length).
struct ChildInfo {
  std::string name;
  NodeKind kind{};
  std::size_t size = 0;  ///< kArray: number of elements
  std::string doc;
};

/// Lists the immediate children of a table (no descent).
class ChildLister {
 public:
  void Value(std::string_view key, const double&, const Bound&, std::string_view doc) { Add(key, NodeKind::kDouble, doc); }
  void Value(std::string_view key, const int&, const Bound&, std::string_view doc) { Add(key, NodeKind::kInt, doc); }
  void Value(std::string_view key, const bool&, std::string_view doc) { Add(key, NodeKind::kBool, doc); }
  void Text(std::string_view key, const std::string&, std::string_view doc) { Add(key, NodeKind::kText, doc); }
  void Choice(std::string_view key, const std::string&, const std::vector<std::string>&, std::string_view doc) {
    Add(key, NodeKind::kChoice, doc);
  }
  void Values(std::string_view key, const std::vector<double>&, const Bound&, std::string_view doc) {
    Add(key, NodeKind::kValues, doc);
  }
  void OptionalValue(std::string_view key, const double&, const Bound&, std::string_view doc, double) {
    Add(key, NodeKind::kDouble, doc);
  }
  template <class T>
  void Table(std::string_view key, T&, std::string_view doc) {
    Add(key, NodeKind::kTable, doc);
  }
  template <class T>
  void TableArray(std::string_view key, std::vector<T>& subs, std::string_view doc) {
    Add(key, NodeKind::kArray, doc);
    children.back().size = subs.size();
  }
  std::vector<ChildInfo> children;

 private:
  void Add(std::string_view key, NodeKind kind, std::string_view doc) {
    children.push_back({std::string(key), kind, 0, std::string(doc)});
  }
};

/// Walks Serialize() to the node a key path names and calls the action on it:
///   action.Leaf(full_key, field, bound, doc)             for double and int fields
///   action.Bool(full_key, field, doc), action.Text(full_key, field, doc)
///   action.Choice(full_key, field, allowed, doc), action.Values(full_key, field, bound, doc)
///   action.Table(full_key, sub)   a table, an element of a table array, or the root
///   action.Array(full_key, subs)  a table array
/// found() says whether the path named a node; if not, missing_at() is the number of
/// leading segments that did match (the next one is unknown, or its index is out of
/// range: bad_index()).
template <class Action>
class PathVisitor {
 public:
  PathVisitor(const std::vector<Segment>& path, Action& action) : path_(path), action_(action) {}

  template <class T>
  void Root(T& root) {
    if (path_.empty()) {
      found_ = true;
      action_.Table(std::string(), root);
      return;
    }
    Serialize(*this, root);
  }

  void Value(std::string_view key, double& v, const Bound& b, std::string_view doc) {
    if (AtLeaf(key)) action_.Leaf(Key(), v, b, doc);
  }
  void Value(std::string_view key, int& v, const Bound& b, std::string_view doc) {
    if (AtLeaf(key)) action_.Leaf(Key(), v, b, doc);
  }
  void Value(std::string_view key, bool& v, std::string_view doc) {
    if (AtLeaf(key)) action_.Bool(Key(), v, doc);
  }
  void Text(std::string_view key, std::string& v, std::string_view doc) {
    if (AtLeaf(key)) action_.Text(Key(), v, doc);
  }
  void Choice(std::string_view key, std::string& v, const std::vector<std::string>& allowed, std::string_view doc) {
    if (AtLeaf(key)) action_.Choice(Key(), v, allowed, doc);
  }
  void Values(std::string_view key, std::vector<double>& v, const Bound& b, std::string_view doc) {
    if (AtLeaf(key)) action_.Values(Key(), v, b, doc);
  }
  void OptionalValue(std::string_view key, double& v, const Bound& b, std::string_view doc, double) {
    if (AtLeaf(key)) action_.Leaf(Key(), v, b, doc);
  }
  template <class T>
  void Table(std::string_view key, T& sub, std::string_view /*doc*/) {
    if (found_ || depth_ >= path_.size() || path_[depth_].name != key || path_[depth_].index >= 0) return;
    Descend(sub);
  }
  template <class T>
  void TableArray(std::string_view key, std::vector<T>& subs, std::string_view /*doc*/) {
    if (found_ || depth_ >= path_.size() || path_[depth_].name != key) return;
    const Segment& s = path_[depth_];
    if (s.index < 0) {
      if (depth_ + 1 == path_.size()) {
        found_ = true;
        action_.Array(Key(), subs);
      } else {
        matched_ = depth_ + 1;  // "bogie_types.x": the array needs an index first
      }
      return;
    }
    if (static_cast<std::size_t>(s.index) >= subs.size()) {
      matched_ = std::max(matched_, depth_);
      bad_index_ = true;
      array_size_ = subs.size();
      return;
    }
    Descend(subs[static_cast<std::size_t>(s.index)]);
  }

  bool found() const { return found_; }
  std::size_t missing_at() const { return matched_; }
  bool bad_index() const { return bad_index_; }
  std::size_t array_size() const { return array_size_; }

 private:
  bool AtLeaf(std::string_view key) {
    if (found_ || depth_ + 1 != path_.size() || path_[depth_].name != key || path_[depth_].index >= 0) return false;
    found_ = true;
    return true;
  }
  template <class T>
  void Descend(T& sub) {
    if (depth_ + 1 == path_.size()) {
      found_ = true;
      action_.Table(Key(), sub);
      return;
    }
    matched_ = std::max(matched_, depth_ + 1);
    ++depth_;
    Serialize(*this, sub);
    --depth_;
  }
  std::string Key() const {
    return JoinPath(std::vector<Segment>(path_.begin(), path_.begin() + static_cast<long>(depth_) + 1));
  }

  const std::vector<Segment>& path_;
  Action& action_;
  std::size_t depth_ = 0;
  std::size_t matched_ = 0;
  bool found_ = false;
  bool bad_index_ = false;
  std::size_t array_size_ = 0;
};

}  // namespace railvib::python
