// A sweep's definition (sweep.hpp): the grids and distributions parsed from the command line,
// the points as overrides, the draws, sweep.json both ways, and the check of every point before
// anything runs.

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <thread>

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "cadapt/experiment/sweep.hpp"
#include "cadapt/io/json.hpp"

namespace cadapt {
namespace {

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

// "KEY=REST" -> {KEY, REST}; ConfigError if there is no '=' or no key.
std::pair<std::string, std::string> key_value(const std::string& text, const char* option) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || trim(text.substr(0, eq)).empty()) {
    throw ConfigError("", fmt::format("{} '{}': expected KEY=...", option, text));
  }
  return {trim(text.substr(0, eq)), text.substr(eq + 1)};
}

// Splits at the commas outside brackets, braces and quotes.
std::vector<std::string> split_top_level(const std::string& s) {
  std::vector<std::string> out;
  std::string item;
  int depth = 0;
  char quote = 0;
  for (const char c : s) {
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      --depth;
    } else if (c == ',' && depth == 0) {
      out.push_back(trim(item));
      item.clear();
      continue;
    }
    item += c;
  }
  out.push_back(trim(item));
  return out;
}

double parse_number(const std::string& key, const std::string& text, const std::string& whole) {
  std::size_t used = 0;
  double v = std::numeric_limits<double>::quiet_NaN();
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v)) {
    throw ConfigError(key, fmt::format("--random {}: '{}' is not a finite number", whole, text));
  }
  return v;
}

// A double in (0, 1) from 53 bits of the generator (mt19937_64's output is fixed by the
// standard; its distributions are not, hence these transforms).
double unit(std::mt19937_64& g) { return (static_cast<double>(g() >> 11) + 0.5) * 0x1p-53; }

double draw(const SweepRandom& r, std::mt19937_64& g) {
  if (r.distribution == "uniform") return r.a + (r.b - r.a) * unit(g);
  if (r.distribution == "log_uniform") {
    return std::exp(std::log(r.a) + (std::log(r.b) - std::log(r.a)) * unit(g));
  }
  const double u1 = unit(g), u2 = unit(g);  // normal: Box–Muller
  return r.a + r.b * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

std::string seed_value(int seed) { return std::to_string(seed); }

// FNV-1a, 64 bits (the same on every build): sweep.json's check of its configuration's text.
std::string text_hash(const std::string& text) {
  std::uint64_t h = 14695981039346656037ULL;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return fmt::format("{:016x}", h);
}

// The first line where two texts differ, for a message.
std::string first_difference(const std::string& was, const std::string& now) {
  std::size_t a = 0, line = 1;
  while (a < was.size() && a < now.size() && was[a] == now[a]) line += was[a++] == '\n';
  const auto line_at = [a](const std::string& s) {
    const std::size_t b = s.rfind('\n', a == 0 ? 0 : a - 1);
    const std::size_t from = (b == std::string::npos || a == 0) ? 0 : b + 1;
    return trim(s.substr(from, s.find('\n', from) - from));
  };
  return fmt::format("line {}: was '{}', now '{}'", line, line_at(was), line_at(now));
}

}  // namespace

SweepGrid parse_sweep_grid(const std::string& text) {
  auto [key, list] = key_value(text, "--grid");
  SweepGrid g{key, {}};
  if (trim(list).empty()) throw ConfigError(key, fmt::format("--grid {}: an empty list", key));
  for (auto& item : split_top_level(list)) {
    if (item.empty()) {
      throw ConfigError(key, fmt::format("--grid {}: an empty item in '{}'", key, list));
    }
    g.values.push_back(item);
  }
  return g;
}

SweepRandom parse_sweep_random(const std::string& text) {
  auto [key, dist] = key_value(text, "--random");
  const std::string d = trim(dist);
  const auto open = d.find('(');
  if (open == std::string::npos || d.back() != ')') {
    throw ConfigError(key, fmt::format("--random {}: '{}': expected uniform(a,b), normal(mean,"
                                       "stddev) or log_uniform(a,b)",
                                       key, d));
  }
  SweepRandom r;
  r.key = key;
  r.distribution = trim(d.substr(0, open));
  const auto args = split_top_level(d.substr(open + 1, d.size() - open - 2));
  if (r.distribution != "uniform" && r.distribution != "normal" &&
      r.distribution != "log_uniform") {
    throw ConfigError(key, fmt::format("--random {}: unknown distribution '{}' (uniform, normal, "
                                       "log_uniform)",
                                       key, r.distribution));
  }
  if (args.size() != 2) {
    throw ConfigError(key, fmt::format("--random {}: {} takes two numbers", key, r.distribution));
  }
  r.a = parse_number(key, args[0], text);
  r.b = parse_number(key, args[1], text);
  if (r.distribution == "normal" && !(r.b > 0.0)) {
    throw ConfigError(key, fmt::format("--random {}: normal's standard deviation must be > 0, "
                                       "got {}",
                                       key, args[1]));
  }
  if (r.distribution != "normal" && !(r.a < r.b)) {
    throw ConfigError(key, fmt::format("--random {}: {}'s bounds must be a < b, got {} and {}", key,
                                       r.distribution, args[0], args[1]));
  }
  if (r.distribution == "log_uniform" && !(r.a > 0.0)) {
    throw ConfigError(
        key, fmt::format("--random {}: log_uniform's bounds must be > 0, got {}", key, args[0]));
  }
  return r;
}

std::size_t sweep_points(const SweepDefinition& def) {
  std::size_t n = 1;
  const auto times = [&n](std::size_t k) {
    const std::size_t f = std::max<std::size_t>(k, 1);
    n = n > std::numeric_limits<std::size_t>::max() / f ? std::numeric_limits<std::size_t>::max()
                                                        : n * f;
  };
  for (const auto& g : def.grids) times(g.values.size());
  times(static_cast<std::size_t>(std::max(def.samples, 0)));
  times(static_cast<std::size_t>(std::max(def.seeds, 0)));
  times(def.controllers.size());
  return n;
}

std::vector<std::string> point_overrides(const SweepDefinition& def, std::size_t index) {
  // Mixed radix, the controller fastest.
  std::vector<std::string> sets;
  std::size_t rest = index;
  const std::size_t nc = std::max<std::size_t>(def.controllers.size(), 1);
  const std::size_t ns = static_cast<std::size_t>(std::max(def.seeds, 1));
  const std::size_t nr = static_cast<std::size_t>(std::max(def.samples, 1));
  const std::size_t c = rest % nc;
  rest /= nc;
  const std::size_t s = rest % ns;
  rest /= ns;
  const std::size_t r = rest % nr;
  rest /= nr;
  std::vector<std::size_t> g(def.grids.size());
  for (std::size_t k = def.grids.size(); k-- > 0;) {
    g[k] = rest % def.grids[k].values.size();
    rest /= def.grids[k].values.size();
  }
  for (std::size_t k = 0; k < def.grids.size(); ++k) {
    sets.push_back(def.grids[k].key + "=" + def.grids[k].values[g[k]]);
  }
  for (std::size_t k = 0; k < def.randoms.size(); ++k) {
    sets.push_back(def.randoms[k].key + "=" + def.draws[r][k]);
  }
  if (def.seeds > 0) sets.push_back(def.seed_key + "=" + seed_value(static_cast<int>(s) + 1));
  if (!def.controllers.empty()) {
    const std::string& name = def.controllers[c];
    const auto plus = name.find('+');
    sets.push_back("controller.type=" + name.substr(0, plus));
    if (plus != std::string::npos) sets.push_back("controller.adaptation=" + name.substr(plus + 1));
  }
  return sets;
}

void prepare_sweep(SweepDefinition& def, bool force, const std::atomic<bool>* stop,
                   bool every_point) {
  force = force || def.force;
  def.force = force;
  std::set<std::string> swept;
  const auto once = [&swept](const std::string& key, const char* what) {
    if (!swept.insert(key).second) {
      throw ConfigError(key, fmt::format("{}: the key {} is swept twice", what, key));
    }
  };
  for (const auto& g : def.grids) {
    if (g.values.empty()) throw ConfigError(g.key, "--grid " + g.key + ": an empty list");
    once(g.key, "--grid");
  }
  for (const auto& r : def.randoms) once(r.key, "--random");
  if (def.seeds < 0) throw ConfigError("seeds", "--seeds: must be >= 0");
  if (def.seeds > 0) once(def.seed_key, "--seed-key");
  if (!def.controllers.empty()) once("controller.type", "--controllers");
  if (def.randoms.empty()) {
    if (def.samples > 0) throw ConfigError("samples", "--samples: given without --random");
  } else if (def.samples < 1) {
    throw ConfigError("samples", "--samples: must be >= 1 with --random");
  }
  const std::size_t n = sweep_points(def);
  if (n == std::numeric_limits<std::size_t>::max()) {
    throw ConfigError("points", "the study has more than 2^64 points, even --force cannot run it");
  }
  if (n > kSweepMaxPoints && !force) {
    throw ConfigError("points", fmt::format("the study has {} points, more than {}: give --force "
                                            "to run it anyway",
                                            n, kSweepMaxPoints));
  }
  if (def.draws.empty() && !def.randoms.empty()) {
    std::mt19937_64 gen(def.random_seed);
    def.draws.assign(static_cast<std::size_t>(def.samples), {});
    for (auto& sample : def.draws) {
      for (const auto& r : def.randoms) sample.push_back(fmt::format("{}", draw(r, gen)));
    }
  }
  // Draws read back (sweep.json): one per sample, one value per random key.
  if (def.draws.size() != (def.randoms.empty() ? 0 : static_cast<std::size_t>(def.samples))) {
    throw ConfigError("sweep.json", "sweep.json: draws do not match samples");
  }
  for (const auto& s : def.draws) {
    if (s.size() != def.randoms.size()) {
      throw ConfigError("sweep.json", "sweep.json: a draw does not match the random keys");
    }
  }
  if (!every_point) return;
  // The configuration the points start from: recorded, or what the study was made with.
  const std::string text = to_yaml(load_config(def.config_paths, def.overrides));
  if (def.config_text.empty()) {
    def.config_text = text;
  } else if (def.config_text != text) {
    throw ConfigError("sweep.json",
                      fmt::format("sweep.json: the configuration files no longer give the study's "
                                  "configuration ({}); restore them or start a new study",
                                  first_difference(def.config_text, text)));
  }
  // Every point's configuration, before anything runs (on all cores: a URDF arm's takes ms).
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  std::atomic<std::size_t> next{0};
  std::vector<std::exception_ptr> errors(cores);
  std::vector<std::size_t> where(cores, n);
  auto work = [&](unsigned w) {
    for (std::size_t i; (i = next.fetch_add(1)) < n;) {
      if (stop && stop->load()) return;
      std::vector<std::string> sets = def.overrides;
      for (auto& s : point_overrides(def, i)) sets.push_back(std::move(s));
      try {
        (void)build_scenario(load_config(def.config_paths, sets));  // what the run builds
      } catch (...) {
        errors[w] = std::current_exception();
        where[w] = i;
        next.store(n);
        return;
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned w = 1; w < std::min<std::size_t>(cores, n); ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& t : pool) t.join();
  const auto first = std::min_element(where.begin(), where.end());
  if (*first < n) {
    const auto w = static_cast<std::size_t>(first - where.begin());
    std::string sets;
    for (const auto& s : point_overrides(def, *first)) sets += " --set " + s;
    try {
      std::rethrow_exception(errors[w]);
    } catch (const ConfigError& e) {
      throw ConfigError(e.key(), fmt::format("point {} ({}): {}", *first, trim(sets), e.what()));
    } catch (const std::exception& e) {  // build_scenario's std::invalid_argument
      throw ConfigError("", fmt::format("point {} ({}): {}", *first, trim(sets), e.what()));
    }
  }
}

std::string sweep_json(const SweepDefinition& def) {
  std::string s = "{\n  \"format\": \"cadapt-sweep-1\",\n";
  s += "  \"config_paths\": " + json_array(def.config_paths) + ",\n";
  s += "  \"overrides\": " + json_array(def.overrides) + ",\n";
  s += "  \"grids\": [";
  for (std::size_t k = 0; k < def.grids.size(); ++k) {
    s += fmt::format("{}\n    {{\"key\": {}, \"values\": {}}}", k ? "," : "",
                     json_string(def.grids[k].key), json_array(def.grids[k].values));
  }
  s += def.grids.empty() ? "],\n" : "\n  ],\n";
  s += "  \"randoms\": [";
  for (std::size_t k = 0; k < def.randoms.size(); ++k) {
    const auto& r = def.randoms[k];
    s += fmt::format("{}\n    {{\"key\": {}, \"distribution\": {}, \"a\": {}, \"b\": {}}}",
                     k ? "," : "", json_string(r.key), json_string(r.distribution),
                     json_number(r.a), json_number(r.b));
  }
  s += def.randoms.empty() ? "],\n" : "\n  ],\n";
  s += fmt::format("  \"samples\": {},\n  \"random_seed\": {},\n", def.samples, def.random_seed);
  s += "  \"draws\": [";
  for (std::size_t k = 0; k < def.draws.size(); ++k) {
    s += (k ? ", " : "") + json_array(def.draws[k]);
  }
  s += "],\n";
  s += fmt::format("  \"seeds\": {},\n  \"seed_key\": {},\n", def.seeds, json_string(def.seed_key));
  s += "  \"controllers\": " + json_array(def.controllers) + ",\n";
  s += fmt::format("  \"keep_runs\": {},\n", def.keep_runs ? "true" : "false");
  s += fmt::format("  \"force\": {},\n", def.force ? "true" : "false");
  s += "  \"config\": " + json_string(def.config_text) + ",\n";
  s += "  \"config_hash\": " + json_string(text_hash(def.config_text)) + ",\n";
  s += fmt::format("  \"points\": {}\n}}\n", sweep_points(def));
  return s;
}

SweepDefinition parse_sweep_json(const std::string& text) {
  SweepDefinition d;
  try {
    const YAML::Node j = YAML::Load(text);
    if (!j.IsMap() || j["format"].as<std::string>("") != "cadapt-sweep-1") {
      throw ConfigError("sweep.json", "sweep.json: not a cadapt sweep definition");
    }
    const auto strings = [](const YAML::Node& n) {
      std::vector<std::string> v;
      for (const auto& e : n) v.push_back(e.as<std::string>());
      return v;
    };
    d.config_paths = strings(j["config_paths"]);
    d.overrides = strings(j["overrides"]);
    for (const auto& g : j["grids"]) {
      d.grids.push_back({g["key"].as<std::string>(), strings(g["values"])});
    }
    for (const auto& r : j["randoms"]) {
      d.randoms.push_back({r["key"].as<std::string>(), r["distribution"].as<std::string>(),
                           r["a"].as<double>(), r["b"].as<double>()});
    }
    d.samples = j["samples"].as<int>();
    d.random_seed = j["random_seed"].as<std::uint64_t>();
    for (const auto& s : j["draws"]) d.draws.push_back(strings(s));
    d.seeds = j["seeds"].as<int>();
    d.seed_key = j["seed_key"].as<std::string>();
    d.controllers = strings(j["controllers"]);
    d.keep_runs = j["keep_runs"].as<bool>();
    d.force = j["force"].as<bool>(false);
    d.config_text = j["config"].as<std::string>("");
    if (j["config_hash"] && j["config_hash"].as<std::string>() != text_hash(d.config_text)) {
      throw ConfigError("sweep.json", "sweep.json: its configuration does not match its hash");
    }
    if (d.draws.size() != static_cast<std::size_t>(std::max(d.samples, 0))) {
      throw ConfigError("sweep.json", "sweep.json: draws do not match samples");
    }
    for (const auto& s : d.draws) {
      if (s.size() != d.randoms.size()) {
        throw ConfigError("sweep.json", "sweep.json: a draw does not match the random keys");
      }
    }
    for (const auto& g : d.grids) {
      if (g.values.empty()) throw ConfigError("sweep.json", "sweep.json: an empty grid");
    }
  } catch (const YAML::Exception& e) {
    throw ConfigError("sweep.json", std::string("sweep.json: malformed: ") + e.what());
  }
  return d;
}

SweepDefinition read_sweep_json(const std::string& text, bool every_point,
                                const std::atomic<bool>* stop) {
  SweepDefinition d = parse_sweep_json(text);
  prepare_sweep(d, d.force, stop, every_point);
  return d;
}

}  // namespace cadapt
