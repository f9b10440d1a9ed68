#include "support/chromium.hpp"

#include <cstdlib>
#include <fstream>

#include "metricsfm/io/atomic_file.hpp"

namespace fs = std::filesystem;

namespace metricsfm::test {

std::string Chromium() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (fs::exists(p)) return p;
  return "";
}

namespace {

// Headless Chromium with its own profile in `work`, killed after `seconds`; the page's URL and
// what to do with it follow.
std::string ChromiumCommand(const fs::path& work, int seconds) {
  return "timeout " + std::to_string(seconds) + " " + Chromium() +
         " --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --no-first-run --user-data-dir=" +
         (work / "chromium-profile").string() + " --window-size=1000,1600 ";
}

}  // namespace

bool RenderInChromium(const fs::path& page, const fs::path& png, std::string& dom) {
  const std::string common = ChromiumCommand(png.parent_path(), 90);
  const fs::path dom_file = png.parent_path() / (png.stem().string() + ".dom.html");
  const std::string url = "file://" + fs::absolute(page).string();
  if (std::system((common + "--screenshot=" + png.string() + " '" + url + "' >/dev/null 2>&1").c_str()) != 0) return false;
  if (std::system((common + "--dump-dom '" + url + "' > " + dom_file.string() + " 2>/dev/null").c_str()) != 0) return false;
  dom = ReadFileToString(dom_file);
  return fs::exists(png);
}

std::string ProbeInChromium(const fs::path& page, const std::string& script, const fs::path& work) {
  fs::create_directories(work);
  const fs::path probe_page = work / "probe.html", dom_file = work / "probe.dom.html";
  {
    std::ofstream f(probe_page, std::ios::binary);
    f << ReadFileToString(page) << "\n<script>\n" << script << "\n</script>\n";
  }
  const std::string command = ChromiumCommand(work, 120) + "--dump-dom 'file://" + fs::absolute(probe_page).string() + "' > " +
                              dom_file.string() + " 2>/dev/null";
  if (std::system(command.c_str()) != 0) return "";
  const std::string dom = ReadFileToString(dom_file);
  const std::string open = "<pre id=\"probe\">";
  const std::size_t a = dom.find(open), b = a == std::string::npos ? a : dom.find("</pre>", a);
  return b == std::string::npos ? "" : dom.substr(a + open.size(), b - a - open.size());
}

}  // namespace metricsfm::test
