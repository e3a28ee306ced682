// The wire: Content-Length framing, file URIs, and LSP positions (UTF-16 code units by default).
#include <cctype>
#include <istream>
#include <ostream>

#include "mmca/lsp/server.hpp"

namespace mmca::lsp {

std::optional<std::string> read_message(std::istream& in, std::string& error) {
  error.clear();
  std::optional<std::size_t> length;
  std::string line;
  bool any_header = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) {
      if (!any_header) continue;  // stray blank line between messages
      break;
    }
    any_header = true;
    const auto colon = line.find(':');
    if (colon == std::string::npos) {
      error = "malformed header line '" + line + "'";
      return std::nullopt;
    }
    std::string key = line.substr(0, colon);
    for (char& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (key == "content-length") {
      const std::string value = line.substr(colon + 1);
      std::size_t used = 0;
      try {
        const unsigned long long n = std::stoull(value, &used);
        if (n > (1ull << 30)) throw std::out_of_range("too large");
        length = static_cast<std::size_t>(n);
      } catch (const std::exception&) {
        error = "bad Content-Length '" + value + "'";
        return std::nullopt;
      }
    }
  }
  if (!any_header) return std::nullopt;  // end of input
  if (!length) {
    error = "a message without Content-Length";
    return std::nullopt;
  }
  std::string body(*length, '\0');
  in.read(body.data(), static_cast<std::streamsize>(*length));
  if (static_cast<std::size_t>(in.gcount()) != *length) {
    error = "the input ended inside a message (" + std::to_string(in.gcount()) + " of " +
            std::to_string(*length) + " bytes)";
    return std::nullopt;
  }
  return body;
}

void write_message(std::ostream& out, const nlohmann::json& message) {
  // Replace invalid UTF-8 (source text quoted in messages may be any bytes) instead of throwing.
  const std::string body = message.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  out << "Content-Length: " << body.size() << "\r\n\r\n" << body;
  out.flush();
}

namespace {
int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}
}  // namespace

std::optional<std::string> uri_to_path(const std::string& uri) {
  const std::string scheme = "file://";
  if (uri.compare(0, scheme.size(), scheme) != 0) return std::nullopt;
  std::string rest = uri.substr(scheme.size());
  // file://host/path: only the local host (empty or localhost) is a path here.
  const auto slash = rest.find('/');
  if (slash == std::string::npos) return std::nullopt;
  const std::string host = rest.substr(0, slash);
  if (!host.empty() && host != "localhost") return std::nullopt;
  rest = rest.substr(slash);
  std::string path;
  for (std::size_t i = 0; i < rest.size(); ++i) {
    if (rest[i] == '%' && i + 2 < rest.size()) {
      const int hi = hex_value(rest[i + 1]), lo = hex_value(rest[i + 2]);
      if (hi >= 0 && lo >= 0) {
        path += static_cast<char>(hi * 16 + lo);
        i += 2;
        continue;
      }
    }
    path += rest[i];
  }
  return path;
}

std::string path_to_uri(const std::string& path) {
  static const char* hex = "0123456789ABCDEF";
  std::string uri = "file://";
  for (unsigned char c : path) {
    if (std::isalnum(c) || c == '/' || c == '-' || c == '_' || c == '.' || c == '~') {
      uri += static_cast<char>(c);
    } else {
      uri += '%';
      uri += hex[c >> 4];
      uri += hex[c & 15];
    }
  }
  return uri;
}

namespace {

// Length of the UTF-8 sequence starting with byte `c` (1 for invalid lead bytes: counted as one
// replacement character, as the diagnostics renderer does).
std::size_t sequence_length(unsigned char c) {
  if (c < 0x80) return 1;
  if ((c >> 5) == 0x6) return 2;
  if ((c >> 4) == 0xE) return 3;
  if ((c >> 3) == 0x1E) return 4;
  return 1;
}

std::size_t line_start(std::string_view text, int line) {
  std::size_t pos = 0;
  for (int l = 0; l < line; ++l) {
    const auto nl = text.find_first_of("\r\n", pos);
    if (nl == std::string_view::npos) return text.size();
    pos = nl + 1;
    if (text[nl] == '\r' && pos < text.size() && text[pos] == '\n') ++pos;
  }
  return pos;
}

}  // namespace

nlohmann::json offset_to_position(std::string_view text, std::uint32_t offset, bool utf8) {
  const std::size_t end = std::min<std::size_t>(offset, text.size());
  int line = 0;
  std::size_t start = 0;
  for (std::size_t i = 0; i < end; ++i) {
    if (text[i] == '\n' || (text[i] == '\r' && !(i + 1 < text.size() && text[i + 1] == '\n'))) {
      ++line;
      start = i + 1;
    }
  }
  std::size_t character = 0;
  if (utf8) {
    character = end - start;
  } else {
    for (std::size_t i = start; i < end;) {
      const std::size_t n = sequence_length(static_cast<unsigned char>(text[i]));
      character += n == 4 ? 2 : 1;  // astral code points are a surrogate pair
      i += n;
    }
  }
  return {{"line", line}, {"character", character}};
}

std::uint32_t position_to_offset(std::string_view text, int line, int character, bool utf8) {
  if (line < 0) return 0;
  std::size_t pos = line_start(text, line);
  int units = 0;
  while (pos < text.size() && text[pos] != '\n' && text[pos] != '\r' && units < character) {
    const std::size_t n = sequence_length(static_cast<unsigned char>(text[pos]));
    units += utf8 ? static_cast<int>(n) : (n == 4 ? 2 : 1);
    pos = std::min(text.size(), pos + n);
  }
  return static_cast<std::uint32_t>(pos);
}

}  // namespace mmca::lsp
