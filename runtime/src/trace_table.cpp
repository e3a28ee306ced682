#include "mmca/runtime/trace_table.hpp"

#include <algorithm>
#include <iomanip>
#include <limits>

namespace mmca::runtime {

int TraceTable::column(const std::string& name) const {
  const auto it = std::find(columns_.begin(), columns_.end(), name);
  return it == columns_.end() ? -1 : static_cast<int>(it - columns_.begin());
}

double TraceTable::value(std::size_t i, int c, int k) const {
  if (c < 0 || c + k >= static_cast<int>(columns_.size()) ||
      c + k >= static_cast<int>(records_[i].value_count))
    return std::numeric_limits<double>::quiet_NaN();
  return records_[i].values[static_cast<std::size_t>(c) + static_cast<std::size_t>(k)];
}

void TraceTable::push(const TraceRecord& r, std::size_t capacity) {
  if (records_.size() >= capacity) {
    ++dropped_;
    return;
  }
  records_.push_back(r);
}

void write_csv(std::ostream& out, const TraceTable& table, const std::vector<CsvColumn>& columns,
               const std::function<std::string(const TraceRecord&)>& node_name) {
  const auto precision = out.precision(9);
  out << "t,node";
  for (const auto& c : columns) out << "," << c.header;
  out << "\n";
  for (std::size_t i = 0; i < table.size(); ++i) {
    out << table.time_s(i) << "," << node_name(table.record(i));
    for (const auto& c : columns) out << "," << c.value(i);
    out << "\n";
  }
  out.precision(precision);
}

void add_channel_columns(std::vector<CsvColumn>& out, const TraceTable& table,
                         const std::string& first, const std::vector<std::string>& headers) {
  const int c = table.column(first);
  for (std::size_t k = 0; k < headers.size(); ++k) {
    out.push_back({headers[k], [&table, c, k](std::size_t i) {
                     return table.value(i, c, static_cast<int>(k));
                   }});
  }
}

}  // namespace mmca::runtime

namespace mmca::runtime {

void add_model_columns(std::vector<CsvColumn>& out, const TraceTable& table,
                       const ir::Program& program) {
  for (const auto& v : program.variables) {
    if (v.builtin) continue;  // t_node: the runtime's Context::t_node, not a traced state
    const int c = table.column("model." + v.name);
    if (c < 0) continue;
    out.push_back({"model." + v.name, [&table, c](std::size_t i) { return table.value(i, c); }});
  }
}

}  // namespace mmca::runtime
