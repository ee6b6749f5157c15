#include "tools/html.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace twinbench {

std::string Html(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '<') {
      out += "&lt;";
    } else if (c == '>') {
      out += "&gt;";
    } else if (c == '&') {
      out += "&amp;";
    } else if (c == '"') {
      out += "&quot;";
    } else {
      out += c;
    }
  }
  return out;
}

std::string Num(double v, int digits) {
  if (!std::isfinite(v)) return "&ndash;";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string Sci(double v) {
  if (!std::isfinite(v) || v <= 0.0) return "&ndash;";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string InlineSvg(const std::filesystem::path& svg) {
  std::ifstream in(svg);
  if (!in) throw std::runtime_error(svg.string() + ": cannot read the plot");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::size_t at = text.find("<svg");
  return at == std::string::npos ? text : text.substr(at);
}

std::string InlineImage(const std::filesystem::path& image, const std::string& alt) {
  const std::string ext = image.extension().string();
  const char* type = ext == ".png"                     ? "image/png"
                     : ext == ".jpg" || ext == ".jpeg" ? "image/jpeg"
                                                       : nullptr;
  if (!type) throw std::runtime_error(image.string() + ": not a .png or .jpg picture");
  std::ifstream in(image, std::ios::binary);
  if (!in) throw std::runtime_error(image.string() + ": cannot read the picture");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string bytes = ss.str();
  // Base64 (RFC 4648), for a data: URI.
  static const char kDigits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string b64;
  b64.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    unsigned v = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      v = v << 8 | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    }
    for (std::size_t k = 0; k < 4; ++k) {
      b64 += k <= n ? kDigits[(v >> (18 - 6 * k)) & 63] : '=';
    }
  }
  return "<img alt=\"" + Html(alt) + "\" src=\"data:" + type + ";base64," + b64 + "\">";
}

std::string HtmlHead(const std::string& title) {
  return "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" + Html(title) +
         "</title>\n<style>\n"
         "body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}\n"
         "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px "
         "8px;text-align:right}th{background:#eee}td:first-child{text-align:left}\n"
         ".pass{color:#070;font-weight:bold}.fail{color:#b00;font-weight:bold}\n"
         "pre{background:#f6f6f6;padding:1em;overflow:auto;font-size:85%}\n"
         "figure{margin:1.5em 0}svg{max-width:100%;height:auto}\n</style></head><body>\n";
}

}  // namespace twinbench
