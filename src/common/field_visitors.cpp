#include "twip/common/field_visitors.hpp"

#include <algorithm>

#include "twip/common/text.hpp"

namespace twip::common {

std::string FieldLister::Num(const FieldInfo& f, double v) {
  if (f.infinity_is_none && v == std::numeric_limits<double>::infinity()) return "";
  return FormatTomlFloat(v);
}

std::vector<ListedField> FieldLister::Unique() const {
  std::vector<ListedField> out;
  for (const ListedField& f : fields_) {
    const auto same = [&](const ListedField& g) {
      return g.section == f.section && g.info.key == f.info.key;
    };
    const auto it = std::find_if(out.begin(), out.end(), same);
    if (it == out.end()) {
      out.push_back(f);
    } else if (!it->condition.empty() && it->condition != f.condition) {
      it->condition = f.condition.empty() ? std::string() : it->condition + " or " + f.condition;
    }
  }
  return out;
}

std::vector<std::string_view> FieldLister::Keys(std::string_view section) const {
  std::vector<std::string_view> out;
  for (const ListedField& f : fields_) {
    if (f.section != section) continue;
    if (std::find(out.begin(), out.end(), f.info.key) == out.end()) out.push_back(f.info.key);
  }
  return out;
}

}  // namespace twip::common
