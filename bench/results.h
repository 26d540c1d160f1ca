// Machine-readable results: every benchmark row is also one JSON object on one line of the file
// given by `iris-bench --json FILE` (appended), from which bench/report.py writes the report.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace iris {

// Median, min and max of repeated measurements.
struct Spread {
    double median = 0, low = 0, high = 0;
    int count = 0;
};
Spread spread(std::vector<double> values);
// {"median": .., "min": .., "max": .., "n": ..}
nlohmann::json to_json(const Spread& s);

// Where write_result appends ("": nowhere). Throws iris::Error if the file cannot be opened.
void set_results_file(const std::string& path);
// One line; every record carries its "part" (render, strong, composite, pic, ceilings).
void write_result(const nlohmann::json& record);

}  // namespace iris
