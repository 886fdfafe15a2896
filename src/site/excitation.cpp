#include "railvib/site/excitation.hpp"

#include "railvib/core/error.hpp"

namespace railvib::site {

const char* ExcitationName(Excitation e) {
  switch (e) {
    case Excitation::kAxleLoads: return "axle-loads";
    case Excitation::kSmooth: return "smooth";
    case Excitation::kFull: return "full";
  }
  return "?";
}

Excitation ParseExcitation(const std::string& name) {
  if (name == "axle-loads") return Excitation::kAxleLoads;
  if (name == "smooth") return Excitation::kSmooth;
  if (name == "full") return Excitation::kFull;
  throw ConfigError("excitation '" + name + "' is not one of the accepted values: axle-loads, smooth, full");
}

}  // namespace railvib::site
