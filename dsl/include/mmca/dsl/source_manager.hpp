// The source manager: owns the text of every file a compilation reads (spec, libraries, imports,
// in-memory buffers) and maps byte offsets to line and column when a diagnostic is printed.
//
// Everything else in the front end speaks in byte offsets (a SourceRange is a file id and a
// half-open byte range); lines and columns are computed only on demand, from a line table built
// lazily the first time a file is asked for a position. Analyses that report findings against a
// compiled program use the same manager: ir::SourceLoc (line/column) maps back to a SourceRange
// with range_from_line_col(), so their findings get the same caret rendering.
//
// Line ends may be LF, CRLF or a lone CR; a missing final newline is fine. Columns are 1-based and
// count Unicode code points (a tab is one column; the caret line repeats the tab so it aligns).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mmca::dsl {

/// Index of a file in its SourceManager (dense, in the order files were added). -1: no file.
using FileId = int;
inline constexpr FileId kNoFile = -1;

/// A half-open byte range [begin, end) in one file. An empty range (begin == end) marks a point,
/// e.g. "expected ';'" at the end of a line.
struct SourceRange {
  FileId file = kNoFile;
  std::uint32_t begin = 0;
  std::uint32_t end = 0;

  bool valid() const { return file != kNoFile; }
  std::uint32_t length() const { return end - begin; }
  /// The smallest range covering both (same file required; else returns *this).
  SourceRange to(const SourceRange& last) const {
    if (file != last.file) return *this;
    return {file, begin < last.begin ? begin : last.begin, end > last.end ? end : last.end};
  }
  friend bool operator==(const SourceRange&, const SourceRange&) = default;
};

/// A 1-based position. `column` counts code points from the start of the line.
struct LineCol {
  int line = 0;
  int column = 0;
  friend bool operator==(const LineCol&, const LineCol&) = default;
};

/// A resolved range: start position and inclusive end position (the last character), the form
/// the JSON, SARIF and IR locations use. For an empty range end == start.
struct ResolvedRange {
  LineCol start;
  LineCol end;
};

class SourceManager {
 public:
  SourceManager();
  ~SourceManager();
  SourceManager(SourceManager&&) noexcept;
  SourceManager& operator=(SourceManager&&) noexcept;
  SourceManager(const SourceManager&) = delete;
  SourceManager& operator=(const SourceManager&) = delete;

  /// Adds an in-memory buffer under a display name (tests, fuzzing, stdin). Never fails.
  FileId add_buffer(std::string name, std::string text);

  /// Reads a file. The display name is `path` as given; the identity (for find_file) is its
  /// canonical path. On failure returns nullopt and sets `error` ("cannot open 'x': No such file").
  /// A file already loaded (same canonical path) is not read again: its id is returned.
  std::optional<FileId> load_file(const std::string& path, std::string& error);

  /// Texts that load_file uses instead of reading the file, by canonical path: an editor's
  /// unsaved buffers (the language server), so a spec is checked against the libraries as the
  /// user sees them.
  void set_unsaved(std::map<std::string, std::string> texts) { unsaved_ = std::move(texts); }

  /// The id of an already loaded file with the same canonical path as `path`, if any.
  std::optional<FileId> find_file(const std::string& path) const;

  int file_count() const { return static_cast<int>(files_.size()); }
  bool valid(FileId id) const { return id >= 0 && id < file_count(); }
  /// Display name (path as given, or the buffer name).
  const std::string& name(FileId id) const;
  /// Canonical path ("" for in-memory buffers).
  const std::string& path(FileId id) const;
  std::string_view text(FileId id) const;
  std::string_view text(const SourceRange& range) const;

  /// Position of a byte offset (clamped to the file). Builds the file's line table on first use.
  LineCol line_col(FileId id, std::uint32_t offset) const;
  /// The same, faster for a sequence of queries that mostly moves forward through a file (as
  /// lowering does): `hint` (start it at 0, one per file) remembers the line last found.
  LineCol line_col(FileId id, std::uint32_t offset, std::size_t& hint) const;
  /// Start and inclusive end of a range, as printed in JSON/SARIF/IR.
  ResolvedRange resolve(const SourceRange& range) const;
  ResolvedRange resolve(const SourceRange& range, std::size_t& hint) const;
  /// Text of a 1-based line without its line terminator ("" past the end).
  std::string_view line_text(FileId id, int line) const;
  int line_count(FileId id) const;
  /// Byte offset of the start of a 1-based line (clamped).
  std::uint32_t line_offset(FileId id, int line) const;

  /// The inverse of resolve(): a range from 1-based line/column positions with an inclusive end
  /// (as in ir::SourceLoc). nullopt if the file id is invalid; positions are clamped to the file.
  std::optional<SourceRange> range_from_line_col(FileId id, int line, int column, int end_line,
                                                 int end_column) const;

 private:
  struct File;
  const File& file(FileId id) const;
  std::vector<std::unique_ptr<File>> files_;    // stable addresses: text views stay valid
  std::map<std::string, std::string> unsaved_;  // canonical path -> text
};

}  // namespace mmca::dsl
