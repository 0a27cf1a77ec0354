#include "twip/sweep/sampler.hpp"

#include <stdexcept>

namespace twip::sweep {

std::vector<double> Linspace(double lo, double hi, int n) {
  std::vector<double> v;
  if (n <= 0) return v;
  if (n == 1) return {lo};
  v.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / (n - 1);
    v.push_back(k == n - 1 ? hi : lo + (hi - lo) * t);
  }
  return v;
}

Value Draw(const Parameter& p, common::CounterStream& rng) {
  switch (*p.distribution) {
    case Distribution::kUniform:
      return Value::Float(p.low + (p.high - p.low) * rng.Uniform01());
    case Distribution::kNormal: {
      for (long attempt = 0; attempt < 100'000'000L; ++attempt) {
        const double v = p.mean + p.std * rng.Normal();
        if ((!p.has_low || v >= p.low) && (!p.has_high || v <= p.high)) return Value::Float(v);
      }
      throw std::runtime_error(p.key + ": no normal draw inside the truncation bounds");
    }
    case Distribution::kIntegerUniform:
      return Value::Integer(rng.Integer(p.int_low, p.int_high));
    case Distribution::kChoice: {
      const auto last = static_cast<std::int64_t>(p.values.size()) - 1;
      return p.values[static_cast<std::size_t>(rng.Integer(0, last))];
    }
  }
  return {};
}

std::vector<Value> SampleRun(const SweepSpec& spec, std::int64_t index) {
  std::vector<Value> out(spec.parameters.size());
  if (spec.mode == Mode::kGrid) {
    // Mixed radix, last parameter fastest.
    std::int64_t rest = index;
    for (std::size_t j = spec.parameters.size(); j-- > 0;) {
      const auto n = static_cast<std::int64_t>(spec.parameters[j].values.size());
      out[j] = spec.parameters[j].values[static_cast<std::size_t>(rest % n)];
      rest /= n;
    }
    return out;
  }
  for (std::size_t j = 0; j < spec.parameters.size(); ++j) {
    common::CounterStream rng(spec.seed, static_cast<std::uint64_t>(index), j);
    out[j] = Draw(spec.parameters[j], rng);
  }
  return out;
}

}  // namespace twip::sweep
