#include "mmca/dsl/source_manager.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <system_error>

namespace mmca::dsl {

struct SourceManager::File {
  std::string name;
  std::string canonical;
  std::string text;
  // Byte offset of the start of each line; built on first position query (thread-safe).
  mutable std::once_flag lines_once;
  mutable std::vector<std::uint32_t> line_starts;

  const std::vector<std::uint32_t>& lines() const {
    std::call_once(lines_once, [this] {
      line_starts.push_back(0);
      const std::size_t n = text.size();
      for (std::size_t i = 0; i < n; ++i) {
        const char c = text[i];
        if (c == '\n') {
          line_starts.push_back(static_cast<std::uint32_t>(i + 1));
        } else if (c == '\r') {
          if (i + 1 < n && text[i + 1] == '\n') ++i;  // CRLF is one line end
          line_starts.push_back(static_cast<std::uint32_t>(i + 1));
        }
      }
    });
    return line_starts;
  }

  // Code points before every kBlock-th byte, built on the first column query in a long line, so
  // that a column costs at most kBlock bytes of counting, not the line's length (a 30,000-term
  // expression on one line has 200,000 columns to resolve).
  static constexpr std::size_t kBlock = 256;
  mutable std::once_flag blocks_once;
  mutable std::vector<std::uint32_t> block_points;

  // Code points in text[0, offset).
  std::uint32_t points_before(std::uint32_t offset) const {
    std::call_once(blocks_once, [this] {
      block_points.reserve(text.size() / kBlock + 1);
      std::uint32_t n = 0;
      for (std::size_t i = 0; i < text.size(); ++i) {
        if (i % kBlock == 0) block_points.push_back(n);
        if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) ++n;
      }
      if (text.size() % kBlock == 0) block_points.push_back(n);
    });
    const std::size_t block = offset / kBlock;
    std::uint32_t n = block_points[block];
    for (std::size_t i = block * kBlock; i < offset; ++i)
      if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) ++n;
    return n;
  }
};

SourceManager::SourceManager() = default;
SourceManager::~SourceManager() = default;
SourceManager::SourceManager(SourceManager&&) noexcept = default;
SourceManager& SourceManager::operator=(SourceManager&&) noexcept = default;

namespace {
std::string canonical_path(const std::string& path) {
  std::error_code ec;
  auto p = std::filesystem::weakly_canonical(std::filesystem::path(path), ec);
  if (ec) return std::filesystem::absolute(path, ec).lexically_normal().string();
  return p.string();
}

// Offsets are 32-bit: a file is capped at 4 GiB - 1 (far beyond any spec).
constexpr std::size_t kMaxFileSize = 0xFFFFFFFEu;
}  // namespace

FileId SourceManager::add_buffer(std::string name, std::string text) {
  auto f = std::make_unique<File>();
  f->name = std::move(name);
  f->text = std::move(text);
  if (f->text.size() > kMaxFileSize) f->text.resize(kMaxFileSize);
  files_.push_back(std::move(f));
  return static_cast<FileId>(files_.size() - 1);
}

std::optional<FileId> SourceManager::find_file(const std::string& path) const {
  const std::string canon = canonical_path(path);
  for (std::size_t i = 0; i < files_.size(); ++i)
    if (!files_[i]->canonical.empty() && files_[i]->canonical == canon)
      return static_cast<FileId>(i);
  return std::nullopt;
}

std::optional<FileId> SourceManager::load_file(const std::string& path, std::string& error) {
  if (auto id = find_file(path)) return id;
  if (!unsaved_.empty()) {
    const std::string canon = canonical_path(path);
    if (auto it = unsaved_.find(canon); it != unsaved_.end()) {
      const FileId id = add_buffer(path, it->second);
      files_[static_cast<std::size_t>(id)]->canonical = canon;
      return id;
    }
  }
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    error = "cannot read '" + path + "': is a directory";
    return std::nullopt;
  }
  // One read into a buffer of the file's size (a 14 MB spec is read in one go, not copied
  // through a string stream).
  std::FILE* in = std::fopen(path.c_str(), "rb");
  if (!in) {
    error = "cannot open '" + path + "': " + std::strerror(errno);
    return std::nullopt;
  }
  std::string text;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec) {
    if (size > kMaxFileSize) {
      std::fclose(in);
      error = "cannot read '" + path + "': file too large";
      return std::nullopt;
    }
    text.resize(static_cast<std::size_t>(size));
    text.resize(std::fread(text.data(), 1, text.size(), in));
  }
  // Whatever the size said (a pipe, a file that grows): read to the end.
  char chunk[65536];
  for (std::size_t got; (got = std::fread(chunk, 1, sizeof chunk, in)) > 0;) {
    if (text.size() + got > kMaxFileSize) {
      std::fclose(in);
      error = "cannot read '" + path + "': file too large";
      return std::nullopt;
    }
    text.append(chunk, got);
  }
  const bool failed = std::ferror(in) != 0;
  std::fclose(in);
  if (failed) {
    error = "cannot read '" + path + "'";
    return std::nullopt;
  }
  const FileId id = add_buffer(path, std::move(text));
  files_[static_cast<std::size_t>(id)]->canonical = canonical_path(path);
  return id;
}

const SourceManager::File& SourceManager::file(FileId id) const {
  return *files_.at(static_cast<std::size_t>(id));
}

const std::string& SourceManager::name(FileId id) const {
  return file(id).name;
}
const std::string& SourceManager::path(FileId id) const {
  return file(id).canonical;
}
std::string_view SourceManager::text(FileId id) const {
  return file(id).text;
}

std::string_view SourceManager::text(const SourceRange& range) const {
  if (!valid(range.file)) return {};
  std::string_view t = text(range.file);
  const std::size_t b = std::min<std::size_t>(range.begin, t.size());
  const std::size_t e = std::clamp<std::size_t>(range.end, b, t.size());
  return t.substr(b, e - b);
}

namespace {
// Columns count code points: UTF-8 continuation bytes (10xxxxxx) do not start a column.
int count_code_points(std::string_view s) {
  int n = 0;
  for (unsigned char c : s)
    if ((c & 0xC0) != 0x80) ++n;
  return n;
}
}  // namespace

LineCol SourceManager::line_col(FileId id, std::uint32_t offset) const {
  std::size_t hint = 0;
  return line_col(id, offset, hint);
}

LineCol SourceManager::line_col(FileId id, std::uint32_t offset, std::size_t& hint) const {
  const File& f = file(id);
  const auto& starts = f.lines();
  offset = std::min<std::uint32_t>(offset, static_cast<std::uint32_t>(f.text.size()));
  auto contains = [&](std::size_t line) {
    return starts[line] <= offset && (line + 1 == starts.size() || offset < starts[line + 1]);
  };
  std::size_t line_index = hint < starts.size() ? hint : 0;
  // The previous line or one of the next few: a short walk; anything else: binary search for
  // the last line start <= offset.
  std::size_t steps = 0;
  while (!contains(line_index) && starts[line_index] <= offset && steps < 8) {
    ++line_index;
    ++steps;
  }
  if (!contains(line_index)) {
    auto it = std::upper_bound(starts.begin(), starts.end(), offset);
    line_index = static_cast<std::size_t>(it - starts.begin()) - 1;
  }
  hint = line_index;
  const std::uint32_t start = starts[line_index];
  const int column =
      offset - start <= 4 * File::kBlock
          ? 1 + count_code_points(std::string_view(f.text).substr(start, offset - start))
          : 1 + static_cast<int>(f.points_before(offset) - f.points_before(start));
  return {static_cast<int>(line_index) + 1, column};
}

ResolvedRange SourceManager::resolve(const SourceRange& range) const {
  std::size_t hint = 0;
  return resolve(range, hint);
}

ResolvedRange SourceManager::resolve(const SourceRange& range, std::size_t& hint) const {
  if (!valid(range.file)) return {};
  ResolvedRange r;
  r.start = line_col(range.file, range.begin, hint);
  if (range.end <= range.begin) {
    r.end = r.start;
  } else {
    // Inclusive end: the start of the last character of the range.
    std::string_view t = text(range.file);
    std::uint32_t last = std::min<std::uint32_t>(range.end, static_cast<std::uint32_t>(t.size()));
    if (last > range.begin) --last;
    while (last > range.begin && (static_cast<unsigned char>(t[last]) & 0xC0) == 0x80) --last;
    std::size_t end_hint = hint;
    r.end = line_col(range.file, last, end_hint);
  }
  return r;
}

int SourceManager::line_count(FileId id) const {
  return static_cast<int>(file(id).lines().size());
}

std::uint32_t SourceManager::line_offset(FileId id, int line) const {
  const auto& starts = file(id).lines();
  if (line < 1) return 0;
  if (static_cast<std::size_t>(line) > starts.size())
    return static_cast<std::uint32_t>(file(id).text.size());
  return starts[static_cast<std::size_t>(line) - 1];
}

std::string_view SourceManager::line_text(FileId id, int line) const {
  const File& f = file(id);
  const auto& starts = f.lines();
  if (line < 1 || static_cast<std::size_t>(line) > starts.size()) return {};
  const std::size_t b = starts[static_cast<std::size_t>(line) - 1];
  std::size_t e = static_cast<std::size_t>(line) < starts.size()
                      ? starts[static_cast<std::size_t>(line)]
                      : f.text.size();
  while (e > b && (f.text[e - 1] == '\n' || f.text[e - 1] == '\r')) --e;
  return std::string_view(f.text).substr(b, e - b);
}

std::optional<SourceRange> SourceManager::range_from_line_col(FileId id, int line, int column,
                                                              int end_line, int end_column) const {
  if (!valid(id)) return std::nullopt;
  auto offset_of = [&](int l, int c) -> std::uint32_t {
    std::string_view text_of_line = line_text(id, l);
    std::uint32_t off = line_offset(id, l);
    // Walk `c - 1` code points into the line.
    std::size_t i = 0;
    int col = 1;
    while (i < text_of_line.size() && col < c) {
      ++i;
      while (i < text_of_line.size() &&
             (static_cast<unsigned char>(text_of_line[i]) & 0xC0) == 0x80)
        ++i;
      ++col;
    }
    return off + static_cast<std::uint32_t>(i);
  };
  SourceRange r{id, offset_of(line, column), 0};
  if (end_line <= 0) {
    r.end = r.begin;
    return r;
  }
  // Inclusive end column -> exclusive end offset: one code point past the end position.
  std::uint32_t e = offset_of(end_line, end_column);
  std::string_view t = text(id);
  if (e < t.size()) {
    ++e;
    while (e < t.size() && (static_cast<unsigned char>(t[e]) & 0xC0) == 0x80) ++e;
  }
  r.end = std::max(r.begin, e);
  return r;
}

}  // namespace mmca::dsl
