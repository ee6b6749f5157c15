#pragma once
// Pieces of the bench's self-contained HTML reports (campaign, recover).

#include <filesystem>
#include <string>

namespace twinbench {

/// `s` with <, >, & and " escaped.
std::string Html(const std::string& s);
/// `v` with `digits` decimals; a dash when it is not finite.
std::string Num(double v, int digits = 3);
/// `v` as %.3g; a dash when it is not finite or not positive.
std::string Sci(double v);
/// The SVG gnuplot wrote, without its XML prologue, to sit inside the page. Throws
/// std::runtime_error naming the file when it cannot be read.
std::string InlineSvg(const std::filesystem::path& svg);
/// The picture (.png or .jpg) as an <img> with its bytes inline (a data: URI), so that the
/// page stays one file. Throws std::runtime_error naming the file when it cannot be read.
std::string InlineImage(const std::filesystem::path& image, const std::string& alt);
/// The page's head: title and the reports' shared style.
std::string HtmlHead(const std::string& title);

}  // namespace twinbench
