#include "gazecast/types.hpp"
#include "gazecast/enum_names.hpp"
#include "gazecast/status.hpp"

#include <algorithm>
#include <cctype>

namespace gazecast {

bool isId(std::string_view id) {
  return !id.empty() && id.size() <= kMaxIdBytes && std::all_of(id.begin(), id.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 ||
           kIdPunctuation.find(c) != std::string_view::npos;
  });
}

// The names are enum_names.hpp's tables, each written once.
std::string_view toString(Source s) { return enumName(s); }
std::string_view toString(LookClass c) { return enumName(c); }
std::string_view toString(Phase p) { return enumName(p); }
std::string_view toString(TargetKind k) { return enumName(k); }
std::string_view toString(CharacterPart p) { return enumName(p); }
std::string_view toString(Glance g) { return enumName(g); }
std::string_view toString(EventKind k) { return enumName(k); }
std::string_view toString(Reason r) { return enumName(r); }
std::string_view toString(StatusCode code) { return enumName(code, "UNKNOWN"); }

}  // namespace gazecast
