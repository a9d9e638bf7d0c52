#include "carenav/core/validation.hpp"

namespace carenav {

void throw_if_invalid(const Validator& v, const std::string& source) {
  if (v.ok()) return;
  std::ostringstream os;
  for (const auto& i : v.issues()) {
    os << source << ": " << i.key << " = " << i.value << ": " << i.rule << '\n';
  }
  std::string msg = os.str();
  msg.pop_back();
  throw ConfigError(msg);
}

}  // namespace carenav
