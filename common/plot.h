#pragma once
/**
 * @file
 * Figures of CSV columns, drawn by gnuplot into PNG files. A figure is data
 * (panels, curves as gnuplot `using` expressions, labels), so the programs
 * and problems describe what to plot and this file alone writes gnuplot and
 * runs it: as a program with an argument list, never through a shell.
 */

#include <string>
#include <vector>

namespace cosserat::plot
{
/// One curve: gnuplot `using` expressions for x and y, e.g. "(-100*$2)" and "7".
struct Curve
{
  std::string x, y;
  std::string color = ""; ///< "#rrggbb"; empty: gnuplot's first colour
  bool points = true;     ///< lines with small points (else lines only)
};

/// One panel: axis labels and its curves.
struct Panel
{
  std::string x_label, y_label;
  std::vector<Curve> curves;
};

/// A figure of panels stacked in rows (or side by side in columns).
struct Figure
{
  std::string title;
  std::vector<Panel> panels;
  unsigned int width = 900, height = 900; ///< pixels
  bool side_by_side = false;
  /// Rows of the CSV to skip before the data (the header).
  unsigned int header_rows = 1;

  bool empty() const { return panels.empty(); }
};

/// The gnuplot script drawing @p figure from @p csv into @p png.
std::string gnuplot_script(const Figure& figure, const std::string& csv,
                           const std::string& png);

/// Whether a gnuplot executable is on PATH.
bool gnuplot_available();

/**
 * Write the script of @p figure to @p script (kept beside the PNG, so the
 * figure can be restyled by hand) and run gnuplot on it. Returns "" when the
 * PNG was written, otherwise why not ("gnuplot not found", "gnuplot
 * failed on ...").
 */
std::string draw(const Figure& figure, const std::string& csv, const std::string& png,
                 const std::string& script);

/// Run gnuplot on an existing script in @p directory (or the current one);
/// returns "" on success, otherwise why not.
std::string run_gnuplot(const std::string& script, const std::string& directory = "");
} // namespace cosserat::plot
