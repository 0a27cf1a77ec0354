#include "claims.hpp"

#include <toml++/toml.h>

#include <charconv>

namespace twip::reproduce {

Table ClaimsTable(std::string title, const std::vector<Claim>& claims) {
  Table t{std::move(title), {"claim", "paper", "measured (twip)", "verdict", "explanation"}, {}, 3};
  for (const Claim& c : claims)
    t.rows.push_back({c.claim, c.paper, c.measured, c.verdict, c.explanation});
  return t;
}

const char* Verdict(bool holds, const char* otherwise) { return holds ? kReproduced : otherwise; }

std::array<int, 3> CountVerdicts(const Page& page) {
  std::array<int, 3> counts{};
  for (const Experiment& e : page.experiments)
    for (const Block& b : e.blocks)
      for (const Table& t : b.tables) {
        if (t.verdict_column < 0) continue;
        for (const auto& row : t.rows) {
          const std::string& v = row[t.verdict_column];
          counts[v == kReproduced ? 0 : v == kDiffers ? 1 : 2]++;
        }
      }
  return counts;
}

std::string G(double v, int digits) { return Significant(v, digits); }

std::string Pct(double fraction, int digits) { return G(100 * fraction, digits) + " %"; }

double PrintedNumber(std::string_view text) {
  std::string s(text);
  const std::string minus = "\u2212";
  if (s.starts_with(minus)) s.replace(0, minus.size(), "-");
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size())
    throw ReportError("'" + std::string(text) + "' is not a printed number");
  return v;
}

struct PaperData::Impl {
  std::string file;
  toml::table table;

  toml::node_view<const toml::node> At(std::string_view path) const {
    const auto node = table.at_path(path);
    if (!node) throw ReportError(file + ": no key '" + std::string(path) + "'");
    return node;
  }
  [[noreturn]] void Fail(std::string_view path, const char* expected) const {
    throw ReportError(file + ": '" + std::string(path) + "' is not " + expected);
  }
};

PaperData::PaperData(std::string_view toml, std::string file) : impl_(std::make_unique<Impl>()) {
  impl_->file = std::move(file);
  try {
    impl_->table = toml::parse(toml, impl_->file);
  } catch (const toml::parse_error& e) {
    throw ReportError(impl_->file + ": " + std::string(e.description()));
  }
}

PaperData::~PaperData() = default;

double PaperData::Number(std::string_view path) const {
  const auto node = impl_->At(path);
  if (const auto* f = node.as_floating_point()) return f->get();
  if (const auto* i = node.as_integer()) return static_cast<double>(i->get());
  impl_->Fail(path, "a number");
}

std::string PaperData::Text(std::string_view path) const {
  const auto node = impl_->At(path);
  if (const auto* s = node.as_string()) return s->get();
  impl_->Fail(path, "a string");
}

std::vector<std::string> PaperData::Texts(std::string_view path) const {
  const auto* a = impl_->At(path).as_array();
  if (!a) impl_->Fail(path, "an array of strings");
  std::vector<std::string> v;
  for (const toml::node& n : *a) {
    if (!n.is_string()) impl_->Fail(path, "an array of strings");
    v.push_back(n.as_string()->get());
  }
  return v;
}

std::size_t PaperData::Size(std::string_view path) const {
  const auto* a = impl_->At(path).as_array();
  if (!a) impl_->Fail(path, "an array");
  return a->size();
}

double PaperData::Tolerance(std::string_view key, std::string_view name) const {
  return Number("claims." + std::string(key) + "." + std::string(name));
}

Claim PaperData::Judged(std::string_view key, std::string measured, const char* verdict,
                        std::string why) const {
  const std::string k = "claims." + std::string(key);
  return {Text(k + ".claim"), Text(k + ".paper"), std::move(measured), verdict, std::move(why)};
}

Page PaperData::NewPage(std::string id) const {
  Page page;
  page.command = "twip reproduce " + id;
  page.id = std::move(id);
  page.title = Text("page.title");
  page.source = Text("page.source");
  page.text = Text("page.text");
  return page;
}

}  // namespace twip::reproduce
