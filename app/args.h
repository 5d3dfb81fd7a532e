// A strict --key value command-line parser: unknown options are errors, every value is
// validated where it is read, and flags take no value.
#pragma once
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/image.h"

namespace lt {

class Args {
public:
    // argv excludes the program and subcommand names. `flags` take no value, `options` take one.
    Args(const std::vector<std::string>& argv, const std::set<std::string>& options,
         const std::set<std::string>& flags = {});

    bool has(const std::string& key) const;
    bool flag(const std::string& key) const { return has(key); }
    std::string str(const std::string& key) const;  // UsageError when missing
    std::string str_or(const std::string& key, const std::string& fallback) const;
    double number_or(const std::string& key, double fallback, double min, double max) const;
    int int_or(const std::string& key, int fallback, int min, int max) const;
    bool on_off_or(const std::string& key, bool fallback) const;  // "on" or "off"; UsageError otherwise
    // "a,b,c,d" (x,y,w,h); empty rect when absent.
    RectI rect_or_empty(const std::string& key) const;
    std::vector<double> numbers(const std::string& key, std::size_t count) const;

private:
    std::map<std::string, std::string> values_;
};

}  // namespace lt
