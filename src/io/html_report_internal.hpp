#pragma once
// Internals of report.html (html_report.cpp), exposed for its tests.

#include <string>

namespace cadapt::detail {

/// The page's style sheet and script (html_report_script.cpp).
extern const char* const kReportCss;
extern const char* const kReportScript;

/// A JSON string literal safe inside a <script> element (no '<', '>', '&', U+2028/9 raw).
std::string script_json_string(const std::string& v);

/// A library's text safe to inline in <script>/<style>: no "</script", "</style", "<!--".
std::string inline_safe(const std::string& text);

}  // namespace cadapt::detail
