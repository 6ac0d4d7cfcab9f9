#pragma once
/// @file
/// The per-cycle log (sim/cycle_log.hpp) as an NPZ file (io/npz.hpp), written after the run
/// from the preallocated buffers: one array per column of kCycleColumns, (N,) for scalar columns
/// and (N, width) for the others, and `meta`, a 0-d JSON string
///   {"format": "uvms-cycle-log", "version": 2, "n_links": n, "rows": N,
///    "columns": [{"name", "shape", "unit", "dtype", "timing", "doc"}, ...],
///    "meta": {the writer's: scenario, mode, versions, summary, ...}};
/// a log with m > 0 thrusters also has "n_thrusters": m and the thruster columns.
/// Read with `numpy.load(path)` or `uvms.read_log(path)`.

#include <cstdint>
#include <string>
#include <vector>

#include "uvms/io/npz.hpp"
#include "uvms/sim/cycle_log.hpp"

namespace uvms::io {

/// The `meta` text of a log of `rows` rows for chain size n and m thrusters;
/// `writer_meta_json` a JSON object.
inline std::string cycle_log_meta_json(int n_links, std::int64_t rows,
                                       const std::string& writer_meta_json, int n_thrusters = 0) {
  return "{\"format\": \"uvms-cycle-log\", \"version\": 2, \"n_links\": " +
         std::to_string(n_links) +
         (n_thrusters > 0 ? ", \"n_thrusters\": " + std::to_string(n_thrusters) : "") +
         ", \"rows\": " + std::to_string(rows) +
         ", \"columns\": " + cycle_log_schema_json(n_links, n_thrusters) +
         ", \"meta\": " + writer_meta_json + "}";
}

/// Write the retained rows of `log` to `path` (throws std::runtime_error naming the path).
inline void write_cycle_log(const CycleLog& log, const std::string& path,
                            const std::string& writer_meta_json = "{}") {
  NpzWriter z;
  const std::int64_t N = log.size();
  for (std::size_t c = 0; c < kCycleColumns.size(); ++c) {
    if (!log.present(c)) continue;
    const LogColumn& col = kCycleColumns[c];
    std::vector<std::int64_t> shape{N};
    if (!col.scalar) shape.push_back(log.width(c));
    if (col.type == LogColumn::kFloat64) {
      const std::vector<double> v = log.column<double>(c);
      z.add(col.name, col.dtype(), shape, v.data(), sizeof(double) * v.size());
    } else {
      const std::vector<std::int64_t> v = log.column<std::int64_t>(c);
      z.add(col.name, col.dtype(), shape, v.data(), sizeof(std::int64_t) * v.size());
    }
  }
  z.add_string("meta", cycle_log_meta_json(log.n_links(), N, writer_meta_json, log.n_thrusters()));
  z.write(path);
}

}  // namespace uvms::io
