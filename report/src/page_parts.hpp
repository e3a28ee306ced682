// Internal: the sections of the report page and the helpers they share.
#pragma once

#include <set>
#include <string>
#include <string_view>

#include "mmca/report/page.hpp"

namespace mmca::report {

std::string esc(std::string_view s);
/// j[key] as text (strings unquoted, numbers as JSON), `fallback` when absent or null.
std::string str(const nlohmann::json& j, const char* key, const std::string& fallback);
/// The "not computed" box: what is missing and how to get it (`how` is HTML).
std::string missing(const std::string& what, const std::string& how);
std::string code(const std::string& s);
/// j[key] when it is an array (an object), else a static empty one: no temporaries.
const nlohmann::json& array_of(const nlohmann::json& j, const char* key);
const nlohmann::json& object_of(const nlohmann::json& j, const char* key);
/// An inline figure (zoomable).
std::string figure(const std::string& svg);

std::string section_properties(const PageInput& in);
std::string section_reach(const PageInput& in);
std::string section_sweep(const PageInput& in);
std::string section_timeline(const PageInput& in);

}  // namespace mmca::report
