// The cycle records of a run kept in memory, with the names of their values: what a command
// writes as a CSV, plots, or reduces to statistics after the run.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "mmca/ir/ir.hpp"
#include "mmca/runtime/trace.hpp"

namespace mmca::runtime {

class TraceTable {
 public:
  TraceTable() = default;
  /// `columns` names TraceRecord::values (Engine::trace_columns()).
  explicit TraceTable(std::vector<std::string> columns) : columns_(std::move(columns)) {}

  const std::vector<std::string>& columns() const { return columns_; }
  /// Index of the column `name`, or -1.
  int column(const std::string& name) const;

  std::size_t size() const { return records_.size(); }
  bool empty() const { return records_.empty(); }
  const TraceRecord& record(std::size_t i) const { return records_[i]; }
  const std::vector<TraceRecord>& records() const { return records_; }
  double time_s(std::size_t i) const { return static_cast<double>(records_[i].t_ns) * 1e-9; }
  /// Value `k` places after column `c` in record i; NaN when the column is missing (c < 0) or
  /// the record has fewer values.
  double value(std::size_t i, int c, int k = 0) const;

  void reserve(std::size_t n) { records_.reserve(n); }
  /// Appends a cycle record, or counts it as dropped beyond `capacity`.
  void push(const TraceRecord& r, std::size_t capacity);
  std::uint64_t dropped() const { return dropped_; }

 private:
  std::vector<std::string> columns_;
  std::vector<TraceRecord> records_;
  std::uint64_t dropped_ = 0;
};

/// One column of a trace CSV: its header and its value in cycle record i.
struct CsvColumn {
  std::string header;
  std::function<double(std::size_t i)> value;
};

/// Writes `t,node,<columns...>` with a row per cycle record (9 significant digits); `node_name`
/// gives the node a record ran in.
void write_csv(std::ostream& out, const TraceTable& table, const std::vector<CsvColumn>& columns,
               const std::function<std::string(const TraceRecord&)>& node_name);

/// `count` consecutive channel values starting at column `first` as CSV columns named
/// prefix1..prefixN (or with the names given).
void add_channel_columns(std::vector<CsvColumn>& out, const TraceTable& table,
                         const std::string& first, const std::vector<std::string>& headers);

/// The program's model variables (Session's "model.NAME" columns; the built-in t_node left
/// out) as CSV columns of the same names.
void add_model_columns(std::vector<CsvColumn>& out, const TraceTable& table,
                       const ir::Program& program);

}  // namespace mmca::runtime
