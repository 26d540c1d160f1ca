#include "bench/results.h"

#include <algorithm>
#include <cstdio>

#include "core/error.h"

namespace iris {

namespace {
std::string results_path;
}

Spread spread(std::vector<double> values) {
    Spread s;
    if (values.empty()) return s;
    std::sort(values.begin(), values.end());
    size_t n = values.size();
    s.median = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
    s.low = values.front();
    s.high = values.back();
    s.count = int(n);
    return s;
}

nlohmann::json to_json(const Spread& s) { return {{"median", s.median}, {"min", s.low}, {"max", s.high}, {"n", s.count}}; }

void set_results_file(const std::string& path) {
    if (!path.empty()) {
        // Fail now, before minutes of measuring, if the file cannot be written.
        std::FILE* f = std::fopen(path.c_str(), "a");
        if (!f) throw Error("--json: cannot write '" + path + "'");
        std::fclose(f);
    }
    results_path = path;
}

void write_result(const nlohmann::json& record) {
    if (results_path.empty()) return;
    std::FILE* f = std::fopen(results_path.c_str(), "a");
    if (!f) throw Error("--json: cannot write '" + results_path + "'");
    std::string line = record.dump() + "\n";
    std::fwrite(line.data(), 1, line.size(), f);
    std::fclose(f);
}

}  // namespace iris
