// Golden regression values: outputs of the code as it was when they were recorded, kept as small
// readable JSON files in tests/data/golden/ and compared exactly. They are not truth (the other
// tests check against independent truth); they catch any change of behaviour during a refactor.
//
// A golden that fails prints a per-field diff. When a change is intended (a renamed field, a
// fixed bug), re-record with MOGRAPH_UPDATE_GOLDEN=1 (the test then writes the file into the
// source tree and passes) and say in the commit which fields changed and why.
#pragma once
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "mograph/hash.hpp"
#include "test_support.hpp"

namespace mograph::test::golden {

// FNV-1a 64 of raw bytes (mograph/hash.hpp), 16 hex digits.
inline std::string fnv1a(std::string_view bytes) { return Hasher().bytes(bytes.data(), bytes.size()).hex(); }

inline nlohmann::json bytes_digest(std::string_view bytes) {
    return {{"size", bytes.size()}, {"fnv1a", fnv1a(bytes)}};
}

// The one place that says which fields may differ between two runs of the same code: wall-clock
// timings and counters that depend on them. Dropped wherever they appear:
//   uptime_seconds (/api/health), stage_seconds (graph build report), seconds / run_seconds /
//   steps_per_second (experiment metrics and summary), requests (/api/health: how often a job was
//   polled).
// And one value normalised: a job's "state" while it is not finished ("queued" or "running",
// depending on when the worker thread picked it up) becomes "pending".
inline nlohmann::json without_varying_fields(nlohmann::json j) {
    static const std::set<std::string> drop = {"uptime_seconds", "stage_seconds", "seconds",
                                               "run_seconds",    "steps_per_second", "requests"};
    if (j.is_object()) {
        nlohmann::json out = nlohmann::json::object();
        for (auto it = j.begin(); it != j.end(); ++it) {
            if (drop.count(it.key())) continue;
            if (it.key() == "state" && it->is_string() && (*it == "queued" || *it == "running"))
                out[it.key()] = "pending";
            else
                out[it.key()] = without_varying_fields(*it);
        }
        return out;
    }
    if (j.is_array())
        for (auto& v : j) v = without_varying_fields(v);
    return j;
}

namespace detail {
// Item fields as dotted paths ("align.theta"); arrays inside an item stay one value.
inline void flatten(const nlohmann::json& v, const std::string& path, nlohmann::json& out) {
    if (v.is_object() && !v.empty()) {
        for (auto it = v.begin(); it != v.end(); ++it) flatten(*it, path.empty() ? it.key() : path + "." + it.key(), out);
        return;
    }
    out[path.empty() ? "." : path] = v;
}
}  // namespace detail

// Arrays longer than max_items become a digest that keeps the names visible:
//   {"array_of": n, "fnv1a": <hash of the compact dump>, "first": <first item, digested too>,
//    "columns": {field: <hash of that field over every item>, ...}}   (columns: arrays of objects)
// so a renamed field shows up as a renamed column, and a changed value names its column.
// (nlohmann-json prints doubles so that they read back exactly: the hashes are bit for bit.)
inline nlohmann::json with_long_arrays_hashed(const nlohmann::json& j, size_t max_items = 16) {
    if (j.is_object()) {
        nlohmann::json out = nlohmann::json::object();
        for (auto it = j.begin(); it != j.end(); ++it) out[it.key()] = with_long_arrays_hashed(*it, max_items);
        return out;
    }
    if (!j.is_array()) return j;
    if (j.size() <= max_items) {
        nlohmann::json out = nlohmann::json::array();
        for (const auto& v : j) out.push_back(with_long_arrays_hashed(v, max_items));
        return out;
    }
    nlohmann::json d = {{"array_of", j.size()}, {"fnv1a", fnv1a(j.dump())}, {"first", with_long_arrays_hashed(j[0], max_items)}};
    if (j[0].is_object()) {
        std::map<std::string, nlohmann::json> columns;  // field -> values over every item
        for (const auto& item : j) {
            nlohmann::json flat = nlohmann::json::object();
            detail::flatten(item, "", flat);
            for (auto it = flat.begin(); it != flat.end(); ++it) columns[it.key()].push_back(*it);
        }
        nlohmann::json c = nlohmann::json::object();
        for (const auto& [k, values] : columns) c[k] = fnv1a(values.dump());
        d["columns"] = c;
    }
    return d;
}

inline std::string golden_path(const std::string& name) { return test_data("golden/" + name + ".json"); }

inline bool updating() {
    const char* u = std::getenv("MOGRAPH_UPDATE_GOLDEN");
    return u && std::string(u) == "1";
}

// Compares `actual` with tests/data/golden/<name>.json, one top-level field at a time (so a
// failure names the field and gtest prints a line diff of its pretty-printed JSON).
inline void expect_matches_golden(const std::string& name, const nlohmann::json& actual) {
    const std::string path = golden_path(name);
    if (updating()) {
        std::ofstream(path, std::ios::binary) << actual.dump(2) << "\n";
        std::printf("golden: recorded %s\n", path.c_str());
        return;
    }
    const std::string text = read_file(path);
    ASSERT_FALSE(text.empty()) << "no golden file " << path << " (record it with MOGRAPH_UPDATE_GOLDEN=1)";
    const nlohmann::json expected = nlohmann::json::parse(text, nullptr, false);
    ASSERT_FALSE(expected.is_discarded()) << path << " is not JSON";
    ASSERT_TRUE(expected.is_object() && actual.is_object()) << "golden values are JSON objects";
    std::set<std::string> keys;
    for (auto it = expected.begin(); it != expected.end(); ++it) keys.insert(it.key());
    for (auto it = actual.begin(); it != actual.end(); ++it) keys.insert(it.key());
    int differing = 0;
    for (const auto& k : keys) {
        const std::string want = expected.contains(k) ? expected[k].dump(2) : "<missing>";
        const std::string got = actual.contains(k) ? actual[k].dump(2) : "<missing>";
        EXPECT_EQ(want, got) << name << ": field '" << k << "' differs from " << path;
        differing += want != got;
    }
    if (differing) {
        const std::string out = scratch_dir() + name + ".actual.json";
        std::ofstream(out, std::ios::binary) << actual.dump(2) << "\n";
        ADD_FAILURE() << name << ": " << differing << " field(s) differ; the actual values are in " << out
                      << " (MOGRAPH_UPDATE_GOLDEN=1 re-records when the change is intended)";
    }
}

}  // namespace mograph::test::golden
