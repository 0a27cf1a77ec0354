#include "twip/sweep/record.hpp"

#include <cstring>
#include <stdexcept>

namespace twip::sweep {

std::string_view OutcomeName(Outcome o) {
  switch (o) {
    case Outcome::kOk:
      return "ok";
    case Outcome::kFell:
      return "fell";
    case Outcome::kError:
      return "error";
  }
  return "error";
}

namespace {

template <class T>
void Put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

void PutString(std::string& out, const std::string& s) {
  Put(out, static_cast<std::uint64_t>(s.size()));
  out += s;
}

struct Reader {
  std::string_view in;
  template <class T>
  T Get() {
    if (in.size() < sizeof(T)) throw std::runtime_error("truncated run record");
    T v;
    std::memcpy(&v, in.data(), sizeof v);
    in.remove_prefix(sizeof v);
    return v;
  }
  std::string GetString() {
    const auto n = Get<std::uint64_t>();
    if (in.size() < n) throw std::runtime_error("truncated run record");
    std::string s(in.substr(0, n));
    in.remove_prefix(n);
    return s;
  }
};

}  // namespace

std::string Serialize(const RunRecord& r) {
  std::string out;
  Put(out, r.index);
  Put(out, static_cast<std::int32_t>(r.outcome));
  Put(out, r.fall_time);
  Put(out, static_cast<std::uint64_t>(r.metrics.size()));
  for (const auto& m : r.metrics) {
    Put(out, static_cast<std::uint8_t>(m.has_value()));
    Put(out, m.value_or(0.0));
  }
  Put(out, static_cast<std::uint8_t>(r.in_lanes));
  Put(out, r.steps);
  PutString(out, r.message);
  PutString(out, r.row);
  return out;
}

RunRecord Deserialize(std::string_view bytes) {
  Reader rd{bytes};
  RunRecord r;
  r.index = rd.Get<std::int64_t>();
  r.outcome = static_cast<Outcome>(rd.Get<std::int32_t>());
  r.fall_time = rd.Get<double>();
  const auto n = rd.Get<std::uint64_t>();
  r.metrics.resize(n);
  for (auto& m : r.metrics) {
    const bool has = rd.Get<std::uint8_t>() != 0;
    const double v = rd.Get<double>();
    if (has) m = v;
  }
  r.in_lanes = rd.Get<std::uint8_t>() != 0;
  r.steps = rd.Get<std::int64_t>();
  r.message = rd.GetString();
  r.row = rd.GetString();
  return r;
}

}  // namespace twip::sweep
