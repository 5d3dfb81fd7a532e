#include "app/args.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/errors.h"

namespace lt {

Args::Args(const std::vector<std::string>& argv, const std::set<std::string>& options,
           const std::set<std::string>& flags) {
    for (std::size_t i = 0; i < argv.size(); ++i) {
        const std::string& a = argv[i];
        if (a.rfind("--", 0) != 0) throw UsageError("unexpected argument '" + a + "'");
        std::string key = a.substr(2), value;
        const auto eq = key.find('=');
        const bool inline_value = eq != std::string::npos;
        if (inline_value) {
            value = key.substr(eq + 1);
            key = key.substr(0, eq);
        }
        if (flags.count(key)) {
            if (inline_value) throw UsageError("option --" + key + " takes no value");
            values_[key] = "1";
        } else if (options.count(key)) {
            if (!inline_value) {
                if (i + 1 >= argv.size()) throw UsageError("option --" + key + " needs a value");
                value = argv[++i];
            }
            values_[key] = value;
        } else {
            throw UsageError("unknown option --" + key);
        }
    }
}

bool Args::has(const std::string& key) const { return values_.count(key) != 0; }

std::string Args::str(const std::string& key) const {
    auto it = values_.find(key);
    if (it == values_.end()) throw UsageError("missing required option --" + key);
    return it->second;
}

std::string Args::str_or(const std::string& key, const std::string& fallback) const {
    auto it = values_.find(key);
    return it == values_.end() ? fallback : it->second;
}

static double parse_number(const std::string& key, const std::string& s) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
        throw UsageError("option --" + key + ": '" + s + "' is not a finite number");
    return v;
}

double Args::number_or(const std::string& key, double fallback, double min, double max) const {
    if (!has(key)) return fallback;
    const double v = parse_number(key, str(key));
    if (v < min || v > max) {
        std::ostringstream m;
        m << "option --" << key << ": " << v << " is outside [" << min << ", " << max << "]";
        throw UsageError(m.str());
    }
    return v;
}

int Args::int_or(const std::string& key, int fallback, int min, int max) const {
    if (!has(key)) return fallback;
    const double v = number_or(key, fallback, min, max);
    if (v != std::floor(v)) throw UsageError("option --" + key + ": expected an integer");
    return int(v);
}

bool Args::on_off_or(const std::string& key, bool fallback) const {
    if (!has(key)) return fallback;
    const std::string v = str(key);
    if (v != "on" && v != "off") throw UsageError("option --" + key + ": '" + v + "' (expected on or off)");
    return v == "on";
}

std::vector<double> Args::numbers(const std::string& key, std::size_t count) const {
    std::vector<double> out;
    std::stringstream ss(str(key));
    std::string part;
    while (std::getline(ss, part, ',')) out.push_back(parse_number(key, part));
    if (out.size() != count)
        throw UsageError("option --" + key + ": expected " + std::to_string(count) + " comma-separated numbers");
    return out;
}

RectI Args::rect_or_empty(const std::string& key) const {
    if (!has(key)) return RectI{};
    const auto v = numbers(key, 4);
    for (double x : v)
        if (x != std::floor(x)) throw UsageError("option --" + key + ": expected integers x,y,w,h");
    RectI r{int(v[0]), int(v[1]), int(v[2]), int(v[3])};
    if (r.w <= 0 || r.h <= 0) throw UsageError("option --" + key + ": width and height must be positive");
    return r;
}

}  // namespace lt
